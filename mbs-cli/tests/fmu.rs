//! The FMUs of `mbs fmu` and `pts fmu`, checked by an independent importer, FMPy
//! (`.ci/requirements.txt`): `validate_fmu` finds no problem in them, its own reader of
//! `modelDescription.xml` sees the spec's parameters (tunable, with units), inputs, outputs
//! and states, and its simulations reproduce the project's runs:
//! - the quarter-car with its bump scenario (co-simulation and model exchange) against
//!   `mbs simulate`'s CSV;
//! - the PTS chapter-5 run through `pts fmu`'s FMU against `pts simulate`'s comfort figures
//!   (the README's FMPy script is run on it too).
//!
//! Both FMU crates are built in the dev profile (model and runtime optimised) into the
//! persistent `target/tmp/mbs-new-target` that `tests/new.rs` uses, so their dependencies
//! are compiled once for both tests (the first build of that directory takes minutes on a
//! loaded 2-core machine, later ones seconds).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{fresh_dir, mbs_ok, read_csv, workspace};

/// The shared target directory of the scaffolded and FMU crates.
fn shared_target() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("mbs-new-target")
}

/// Run a Python script in `dir` and return its standard output; FMPy missing is a failure
/// that says how to install it.
fn python(dir: &Path, script: &str) -> String {
    let probe = Command::new("python3")
        .args(["-c", "import fmpy, numpy"])
        .output()
        .expect("run python3");
    assert!(
        probe.status.success(),
        "the Python package `fmpy` (and numpy) is missing: python3 -m pip install -r \
         .ci/requirements.txt (fmpy==0.3.32)\n{}",
        String::from_utf8_lossy(&probe.stderr)
    );
    let out = Command::new("python3")
        .args(["-c", script])
        .current_dir(dir)
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "python failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// FMPy's checks and reading of `fmu`, and its simulation of it as `kind` with the given
/// extra `simulate_fmu` arguments, sampled every `interval` s: `validate_fmu`'s problems,
/// the variables as `name causality variability unit start` lines, then a CSV of `columns`.
fn fmpy_run(
    dir: &Path,
    fmu: &str,
    kind: &str,
    extra: &str,
    interval: f64,
    columns: &[&str],
) -> (String, Vec<Vec<f64>>) {
    let script = format!(
        "import fmpy, numpy\n\
         from fmpy.validation import validate_fmu\n\
         print('problems', validate_fmu({fmu:?}))\n\
         md = fmpy.read_model_description({fmu:?})\n\
         for v in md.modelVariables:\n\
         \x20   print('variable', v.name, v.causality, v.variability, v.unit, v.start)\n\
         r = fmpy.simulate_fmu({fmu:?}, fmi_type={kind:?}, output_interval={interval}, output={columns:?}{extra})\n\
         numpy.savetxt('fmpy.csv', numpy.column_stack([r[c] for c in ['time'] + {columns:?}]), delimiter=',', fmt='%.17g')\n"
    );
    let text = python(dir, &script);
    let csv = std::fs::read_to_string(dir.join("fmpy.csv")).unwrap();
    let rows = csv
        .lines()
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    (text, rows)
}

/// Largest deviation of column `c` of `rows` (time in column 0) from `reference(t)`,
/// relative to the reference's largest magnitude (at least `floor`).
fn deviation(rows: &[Vec<f64>], reference: &[Vec<f64>], c: usize, rc: usize, floor: f64) -> f64 {
    assert_eq!(rows.len(), reference.len(), "samples");
    let scale = reference.iter().fold(floor, |m, r| m.max(r[rc].abs()));
    rows.iter()
        .zip(reference)
        .map(|(a, b)| {
            assert!((a[0] - b[0]).abs() < 1e-9, "times {} and {}", a[0], b[0]);
            (a[c] - b[rc]).abs() / scale
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_quarter_car_fmu_is_valid_for_fmpy_and_reproduces_mbs_simulate() {
    let dir = fresh_dir("fmu_quarter_car");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    // The bump scenario at tight tolerances, as tests/new.rs runs it: the generated model in
    // the FMU and the generic one of `mbs simulate` agree to rounding, and the adaptive step
    // sequences then differ by far less than the 1e-8 compared below.
    let example = std::fs::read_to_string(workspace("examples/quarter_car/bump.toml")).unwrap();
    let tight = example.replace("rtol = 1e-9\natol = 1e-12\n", "").replace(
        "start = \"equilibrium\"\n",
        "start = \"equilibrium\"\nrtol = 1e-11\natol = 1e-13\n",
    );
    let scenario = dir.join("tight.toml");
    std::fs::write(&scenario, tight).unwrap();
    let fmu = dir.join("quarter_car.fmu");
    let started = std::time::Instant::now();
    let text = mbs_ok(&[
        "fmu".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--scenario-name".as_ref(),
        "bump".as_ref(),
        "--out".as_ref(),
        fmu.as_os_str(),
        "--build-dir".as_ref(),
        dir.join("build").as_os_str(),
        "--target-dir".as_ref(),
        shared_target().as_os_str(),
        "--debug".as_ref(),
        "--offline".as_ref(),
        "--source".as_ref(),
        "path".as_ref(),
        "--mbs".as_ref(),
        workspace("").as_os_str(),
    ]);
    eprintln!("mbs fmu: {:.1} s: {text}", started.elapsed().as_secs_f64());
    assert!(text.contains("4 continuous states"), "{text}");
    // Nothing but the FMU (and the build directory) is left: no temporary archive.
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["build", "quarter_car.fmu", "tight.toml"]);

    mbs_ok(&[
        "simulate".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        dir.join("generic").as_os_str(),
        "--no-plots".as_ref(),
    ]);
    let (header, generic) = read_csv(&dir.join("generic/bump.csv"));
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h.split(' ').next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not in {header:?}"))
    };
    let columns = ["z_s", "z_u", "body_acceleration_z", "wheel_position_z"];
    let started = std::time::Instant::now();
    let (text, cs) = fmpy_run(&dir, "quarter_car.fmu", "CoSimulation", "", 1e-3, &columns);
    eprintln!(
        "FMPy co-simulation: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert!(text.contains("problems []"), "{text}");
    // FMPy's own reading of modelDescription.xml: the spec's names, roles and units.
    for line in [
        // m_s is `400.0 # kg, sprung mass` in the spec: no unit annotation, so no unit (the
        // comment is its description).
        "variable m_s parameter tunable None 400.0",
        "variable F_road input continuous N 0.0",
        "variable body_acceleration_z output continuous m/s^2 None",
        "variable z_s local continuous m ",
        "variable der(z_s) local continuous m/s ",
        "variable der(der(z_s)) local continuous m/s^2 None",
    ] {
        assert!(text.contains(line), "{line} not in\n{text}");
    }
    let mut worst = 0.0f64;
    for (c, name) in columns.iter().enumerate() {
        let d = deviation(&cs, &generic, c + 1, column(name), 1e-3);
        eprintln!("co-simulation {name}: {d:.2e} of the column's scale");
        worst = worst.max(d);
    }
    // Measured 7.2e-10 (the wheel acceleration through the bumps); tests/new.rs holds the
    // generated model to the generic one at 1e-8 on this scenario, here 5e-9.
    assert!(worst < 5e-9, "co-simulation deviates by {worst:e}");

    // Model exchange: FMPy's CVODE (BDF, variable order) integrates the FMU's derivatives
    // at relative tolerance 1e-10 (absolute: that times the states' nominal, the scenario's
    // atol/rtol). Its error against the tight reference is CVODE's global error, measured
    // at 4.9e-9 of the scale (the body acceleration); the bound leaves a factor 4.
    let started = std::time::Instant::now();
    let (_, me) = fmpy_run(
        &dir,
        "quarter_car.fmu",
        "ModelExchange",
        ", relative_tolerance=1e-10",
        1e-3,
        &columns,
    );
    eprintln!(
        "FMPy model exchange: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let mut worst = 0.0f64;
    for (c, name) in columns.iter().enumerate() {
        let d = deviation(&me, &generic, c + 1, column(name), 1e-3);
        eprintln!("model exchange {name}: {d:.2e} of the column's scale");
        worst = worst.max(d);
    }
    assert!(worst < 2e-8, "model exchange deviates by {worst:e}");
}

/// The README's FMPy script (the first ```python block of the FMU section).
fn readme_script() -> String {
    let readme = std::fs::read_to_string(workspace("README.md")).unwrap();
    let section = &readme[readme.find("an FMU (FMI 3.0)").expect("FMU section")..];
    let start = section.find("```python\n").expect("python block") + "```python\n".len();
    let end = section[start..].find("```").unwrap();
    section[start..start + end].to_owned()
}

/// The sampled comfort figures of |a| (mg): peak over the run, peak and RMS over 5–10 s.
fn figures(samples: &[(f64, f64)]) -> [f64; 3] {
    let peak = samples.iter().map(|s| s.1).fold(0.0, f64::max);
    let window: Vec<f64> = samples
        .iter()
        .filter(|s| (5.0..=10.0).contains(&s.0))
        .map(|s| s.1)
        .collect();
    let peak_window = window.iter().copied().fold(0.0, f64::max);
    let rms = (window.iter().map(|a| a * a).sum::<f64>() / window.len() as f64).sqrt();
    [peak, peak_window, rms]
}

#[test]
fn the_pts_fmu_reproduces_the_comfort_figures_of_pts_simulate() {
    use pts_model::summary::MILLI_G;
    let dir = fresh_dir("fmu_pts2d");
    let started = std::time::Instant::now();
    let built = pts_model::commands::fmu::build(&pts_model::commands::fmu::FmuArgs {
        out: dir.join("pts2d.fmu"),
        build_dir: Some(dir.join("build")),
        target_dir: Some(shared_target()),
        debug: true,
        offline: true,
    })
    .unwrap();
    eprintln!("pts fmu: {:.1} s", started.elapsed().as_secs_f64());
    assert_eq!(built.states, 15);

    // `pts simulate`'s run (library call of the command; generated model, 1 kHz samples).
    let model = pts_model::solver::generated_model();
    let reference = pts_model::simulation::simulate(
        &model,
        &pts_model::simulation::SimulationOptions::default(),
        |_| {},
    )
    .unwrap();
    let expected = figures(
        &reference
            .samples
            .iter()
            .map(|s| {
                (
                    s.t,
                    s.cabin_acceleration[0].hypot(s.cabin_acceleration[1]) / MILLI_G,
                )
            })
            .collect::<Vec<_>>(),
    );

    let columns = ["cabin_acceleration_x", "cabin_acceleration_z"];
    let through = |kind: &str, extra: &str| {
        let started = std::time::Instant::now();
        let (text, rows) = fmpy_run(&dir, "pts2d.fmu", kind, extra, 1e-3, &columns);
        eprintln!("FMPy {kind}: {:.1} s", started.elapsed().as_secs_f64());
        assert!(text.contains("problems []"), "{text}");
        figures(
            &rows
                .iter()
                .map(|r| (r[0], r[1].hypot(r[2]) / MILLI_G))
                .collect::<Vec<_>>(),
        )
    };
    let relative = |got: [f64; 3]| {
        (0..3)
            .map(|k| ((got[k] - expected[k]) / expected[k]).abs())
            .fold(0.0, f64::max)
    };
    // Co-simulation: the same Dormand–Prince at the scenario's rtol 1e-10, atol 1e-12 on
    // the same generated equations (a run-time-sized loop closure in the FMU, the fixed-size
    // one in `pts simulate`: equal to rounding); the target of the issue is 1e-6 relative.
    let cs = through("CoSimulation", "");
    eprintln!(
        "co-simulation figures {cs:?} mg, pts simulate {expected:?} mg, largest relative \
         difference {:.2e}",
        relative(cs)
    );
    assert!(relative(cs) < 1e-6);
    // Model exchange: FMPy's CVODE at relative tolerance 1e-10 (absolute: 1e-12, through the
    // states' nominal 1e-2 = the scenario's atol/rtol); its global error on the start-up
    // transient's peak is what separates the figures: measured 2.3e-5 relative on the peak
    // (6.8e-6 on the window's peak, 2.5e-6 on its RMS); bound with a factor 2.
    let me = through("ModelExchange", ", relative_tolerance=1e-10");
    eprintln!(
        "model-exchange figures {me:?} mg, largest relative difference {:.2e}",
        relative(me)
    );
    assert!(relative(me) < 5e-5);

    // The README's script on this FMU prints the peak of `pts simulate`.
    let printed = python(&dir, &readme_script());
    assert!(
        printed.contains(&format!("peak |a| = {:.3} mg", expected[0])),
        "{printed}"
    );
}

//! `mbs equilibrium`, `mbs modes` and `mbs linearize`: the static equilibrium under the inputs
//! of a scenario at t = 0 (all inputs zero without one), the modes about it (natural and damped
//! frequency, damping ratio, the shape scaled so that its largest component is 1, and each
//! minimal coordinate's share of the mode's kinetic energy; unstable modes flagged), and the
//! state-space model `(A, B, C, D)` with state, input and output names as JSON, CSV and a
//! MATLAB/Octave script.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use mbs_runtime::names::{Units, minimal_names};
use mbs_runtime::run::{apply_parameters, start_state};
use mbs_runtime::{
    Equilibrium, GenericModel, LinearModel, Mode, ModelNames, Multibody, SignalExcitation,
    StaticsOptions, equilibrium, linearize as linearize_model, modes as modes_of,
};
use mbs_spec::Model;
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

use crate::output::{CliError, create_dir, stdout, write_file};
use crate::scenarios::{apply_sets, load_model, parse_assignment, select};

/// Options shared by the analysis commands.
#[derive(Debug, Clone, Args)]
pub struct AnalysisArgs {
    /// The spec file (TOML).
    pub spec: PathBuf,
    /// A scenario file or the name of one of the spec's `[[scenarios]]`: its inputs at t = 0,
    /// parameters and start are used (a file must hold exactly one scenario).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Set a parameter (spec units), after the scenario's own; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub sets: Vec<(String, f64)>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The model, its spec, the inputs held and the equilibrium.
struct Setup {
    spec: Model,
    model: GenericModel,
    inputs: Vec<f64>,
    equilibrium: Equilibrium,
}

fn setup(args: &AnalysisArgs) -> Result<Setup, CliError> {
    let (spec, mut model) = load_model(&args.spec)?;
    let scenario = match &args.scenario {
        None => None,
        Some(choice) => {
            let mut chosen = select(&args.spec, &spec, Some(choice))?;
            if chosen.len() != 1 {
                return Err(CliError::Usage(format!(
                    "--scenario `{choice}` holds {} scenarios; name one of the spec's or use a file with one",
                    chosen.len()
                )));
            }
            chosen.pop()
        }
    };
    let mut inputs = vec![0.0; model.dimensions().inputs];
    let mut guess = mbs_runtime::reference_minimal(&model)?;
    if let Some(scenario) = &scenario {
        apply_parameters(&mut model, scenario)?;
        let excitation = SignalExcitation::new(&model, &scenario.inputs)?;
        use mbs_runtime::Excitation;
        excitation.inputs_at(0.0, &vec![0.0; excitation.extra_states()], &mut inputs);
        guess = start_state(&model, scenario, &excitation)?.0;
    }
    apply_sets(&mut model, &args.sets)?;
    let equilibrium = equilibrium(&model, &inputs, &guess, StaticsOptions::default())
        .map_err(|e| CliError::Failed(format!("no static equilibrium found: {e}")))?;
    Ok(Setup {
        spec,
        model,
        inputs,
        equilibrium,
    })
}

#[derive(Serialize)]
struct NamedValue<'a> {
    name: &'a str,
    value: f64,
    unit: &'a str,
}

fn minimal_units(setup: &Setup) -> Vec<&'static str> {
    let units = Units::of(&setup.spec);
    (0..setup.model.dimensions().open_coordinates)
        .filter(|&i| setup.model.is_minimal(i))
        .map(|i| units.coordinates[i])
        .collect()
}

/// `mbs equilibrium`.
pub fn equilibrium_report(args: &AnalysisArgs) -> Result<(), CliError> {
    let s = setup(args)?;
    let names = minimal_names(&s.model);
    let units = minimal_units(&s);
    let input_units = Units::of(&s.spec).inputs;
    let coordinates: Vec<NamedValue<'_>> = names
        .iter()
        .zip(&s.equilibrium.minimal)
        .zip(&units)
        .map(|((name, &value), unit)| NamedValue { name, value, unit })
        .collect();
    let inputs: Vec<NamedValue<'_>> = (0..s.inputs.len())
        .map(|j| NamedValue {
            name: s.model.input_name(j),
            value: s.inputs[j],
            unit: input_units[j],
        })
        .collect();
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            coordinates: Vec<NamedValue<'a>>,
            inputs: Vec<NamedValue<'a>>,
            residual: f64,
            iterations: usize,
        }
        let out = Out {
            coordinates,
            inputs,
            residual: s.equilibrium.residual,
            iterations: s.equilibrium.iterations,
        };
        return stdout(&(json(&out)? + "\n"));
    }
    let mut text = String::from("static equilibrium (minimal coordinates)\n");
    for c in &coordinates {
        let _ = writeln!(text, "{:<24} {:>24.12e} {}", c.name, c.value, c.unit);
    }
    let _ = writeln!(text, "under the inputs");
    for u in &inputs {
        let _ = writeln!(text, "{:<24} {:>24.12e} {}", u.name, u.value, u.unit);
    }
    let _ = writeln!(
        text,
        "residual {:e} (N, N m) after {} Newton iterations",
        s.equilibrium.residual, s.equilibrium.iterations
    );
    stdout(&text)
}

fn json<T: Serialize>(value: &T) -> Result<String, CliError> {
    serde_json::to_string_pretty(value)
        .map_err(|e| CliError::Failed(format!("cannot encode JSON: {e}")))
}

fn linear(s: &Setup) -> Result<LinearModel, CliError> {
    let dims = s.model.dimensions();
    let inputs: Vec<usize> = (0..dims.inputs).collect();
    let outputs: Vec<usize> = (0..dims.outputs).collect();
    Ok(linearize_model(
        &s.model,
        &s.equilibrium.minimal,
        &s.inputs,
        &inputs,
        &outputs,
    )?)
}

/// One mode as reported.
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    /// Undamped natural frequency (Hz).
    pub frequency_hz: f64,
    /// Damped frequency (Hz), zero for a real eigenvalue.
    pub damped_frequency_hz: f64,
    /// Damping ratio (negative: unstable).
    pub damping_ratio: f64,
    /// The eigenvalue `[Re, Im]` (1/s).
    pub eigenvalue: [f64; 2],
    /// `Re λ > 0`: the motion grows.
    pub unstable: bool,
    /// Per minimal coordinate: name, shape `[Re, Im]` (largest component 1, in the
    /// coordinate's unit per unit of that component), kinetic-energy share.
    pub shape: Vec<ShapeEntry>,
}

/// One coordinate of a mode shape.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeEntry {
    /// Minimal coordinate name.
    pub coordinate: String,
    /// Unit of the coordinate.
    pub unit: String,
    /// Shape component `[Re, Im]`.
    pub value: [f64; 2],
    /// Share of the mode's kinetic energy: `Re(φ̄_i (M φ)_i) / (φᴴ M φ)`; the shares add up to
    /// 1 (a coupled mass matrix can make one slightly negative).
    pub energy_share: f64,
}

/// The kinetic-energy shares of shape `phi` under the mass matrix `mass`.
pub fn energy_shares(mass: &DMatrix<f64>, phi: &[Complex<f64>]) -> Vec<f64> {
    let n = phi.len();
    let m_phi: Vec<Complex<f64>> = (0..n)
        .map(|i| (0..n).map(|j| phi[j] * mass[(i, j)]).sum())
        .collect();
    let parts: Vec<f64> = (0..n).map(|i| (phi[i].conj() * m_phi[i]).re).collect();
    let total: f64 = parts.iter().sum();
    parts.iter().map(|p| p / total).collect()
}

/// The modes of the setup, as reported.
fn mode_reports(s: &Setup, lin: &LinearModel) -> Result<Vec<ModeReport>, CliError> {
    let names = minimal_names(&s.model);
    let units = minimal_units(s);
    let modes: Vec<Mode> = modes_of(&lin.a)?;
    let scale = lin.a.amax().max(1.0);
    Ok(modes
        .iter()
        .map(|m| {
            let phi: Vec<Complex<f64>> = m.shape.iter().copied().collect();
            let shares = energy_shares(&lin.mass, &phi);
            ModeReport {
                frequency_hz: m.frequency_hz,
                damped_frequency_hz: m.damped_frequency_hz,
                damping_ratio: m.damping_ratio,
                eigenvalue: [m.eigenvalue.re, m.eigenvalue.im],
                // Above rounding of the eigenvalue solver (relative to the largest entry of A).
                unstable: m.eigenvalue.re > 1e-9 * scale,
                shape: names
                    .iter()
                    .zip(&phi)
                    .zip(&shares)
                    .zip(&units)
                    .map(|(((name, p), share), unit)| ShapeEntry {
                        coordinate: (*name).to_owned(),
                        unit: (*unit).to_owned(),
                        value: [p.re, p.im],
                        energy_share: *share,
                    })
                    .collect(),
            }
        })
        .collect())
}

/// `mbs modes`.
pub fn modes(args: &AnalysisArgs) -> Result<(), CliError> {
    let s = setup(args)?;
    let lin = linear(&s)?;
    let reports = mode_reports(&s, &lin)?;
    let unstable = reports.iter().any(|m| m.unstable);
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            stable: bool,
            modes: &'a [ModeReport],
        }
        return stdout(
            &(json(&Out {
                stable: !unstable,
                modes: &reports,
            })? + "\n"),
        );
    }
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{:>4} {:>14} {:>10} {:>14}  kinetic-energy shares",
        "mode", "f_n [Hz]", "zeta", "f_d [Hz]"
    );
    for (k, m) in reports.iter().enumerate() {
        let mut shares: Vec<&ShapeEntry> = m.shape.iter().collect();
        shares.sort_by(|a, b| b.energy_share.total_cmp(&a.energy_share));
        let top: Vec<String> = shares
            .iter()
            .take(3)
            .map(|e| format!("{} {:.1} %", e.coordinate, 100.0 * e.energy_share))
            .collect();
        let _ = writeln!(
            text,
            "{:>4} {:>14.6} {:>10.6} {:>14.6}  {}{}",
            k + 1,
            m.frequency_hz,
            m.damping_ratio,
            m.damped_frequency_hz,
            top.join(", "),
            if m.unstable { "  UNSTABLE" } else { "" }
        );
    }
    if unstable {
        let _ = writeln!(
            text,
            "warning: the equilibrium is unstable (an eigenvalue has a positive real part)"
        );
    }
    stdout(&text)
}

/// The state-space model with its names, as written to `<model>_linear.json`.
#[derive(Debug, Clone, Serialize)]
pub struct StateSpace {
    /// Model name.
    pub model: String,
    /// State names `[y…, y_dot…]` with units.
    pub states: Vec<String>,
    /// Input names with units.
    pub inputs: Vec<String>,
    /// Output component names with units.
    pub outputs: Vec<String>,
    /// `A`, row-major rows.
    pub a: Vec<Vec<f64>>,
    /// `B`.
    pub b: Vec<Vec<f64>>,
    /// `C`.
    pub c: Vec<Vec<f64>>,
    /// `D`.
    pub d: Vec<Vec<f64>>,
    /// The equilibrium's minimal coordinates (m, rad).
    pub equilibrium: Vec<f64>,
    /// The inputs held (N, N m).
    pub held_inputs: Vec<f64>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// A matrix as CSV: a header of column names, then a row name and the values per row.
fn matrix_csv(m: &[Vec<f64>], rows: &[String], cols: &[String]) -> String {
    let mut text = String::from("row");
    for c in cols {
        text.push(',');
        text.push_str(c);
    }
    text.push('\n');
    for (name, row) in rows.iter().zip(m) {
        text.push_str(name);
        for v in row {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    text
}

/// A matrix as an Octave/MATLAB literal (`[]` with the right size when empty).
fn matrix_m(name: &str, m: &[Vec<f64>], cols: usize) -> String {
    if m.is_empty() || cols == 0 {
        return format!("{name} = zeros({}, {cols});\n", m.len());
    }
    let body: Vec<String> = m
        .iter()
        .map(|row| {
            row.iter()
                .map(|v| format!("{v:e}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    format!("{name} = [\n  {}\n];\n", body.join(";\n  "))
}

fn cell(name: &str, items: &[String]) -> String {
    let quoted: Vec<String> = items
        .iter()
        .map(|s| format!("'{}'", s.replace('\'', "''")))
        .collect();
    format!("{name} = {{{}}};\n", quoted.join(", "))
}

/// The state-space model about the setup's equilibrium.
fn state_space(s: &Setup, lin: &LinearModel) -> StateSpace {
    let units = Units::of(&s.spec);
    let names = minimal_names(&s.model);
    let mu = minimal_units(s);
    let mut states: Vec<String> = names
        .iter()
        .zip(&mu)
        .map(|(n, u)| format!("{n} [{u}]"))
        .collect();
    states.extend(
        names
            .iter()
            .zip(&mu)
            .map(|(n, u)| format!("{n}_dot [{}]", Units::velocity(u))),
    );
    let inputs = (0..s.model.dimensions().inputs)
        .map(|j| format!("{} [{}]", s.model.input_name(j), units.inputs[j]))
        .collect();
    let outputs = (0..s.model.dimensions().outputs)
        .map(|k| format!("{} [{}]", s.model.output_name(k), units.outputs[k]))
        .collect();
    StateSpace {
        model: s.spec.name.clone(),
        states,
        inputs,
        outputs,
        a: rows(&lin.a),
        b: rows(&lin.b),
        c: rows(&lin.c),
        d: rows(&lin.d),
        equilibrium: s.equilibrium.minimal.clone(),
        held_inputs: s.inputs.clone(),
    }
}

/// `mbs linearize`: writes `<model>_linear.json`, `<model>_{A,B,C,D}.csv` and
/// `<model>_linear.m` into `out`.
pub fn linearize(args: &AnalysisArgs, out: &Path) -> Result<(), CliError> {
    let s = setup(args)?;
    let lin = linear(&s)?;
    let ss = state_space(&s, &lin);
    create_dir(out)?;
    let stem = &ss.model;
    let mut written = Vec::new();
    let mut put = |name: String, text: String| -> Result<(), CliError> {
        let path = out.join(name);
        write_file(&path, text.as_bytes())?;
        written.push(path.display().to_string());
        Ok(())
    };
    put(format!("{stem}_linear.json"), json(&ss)? + "\n")?;
    put(
        format!("{stem}_A.csv"),
        matrix_csv(&ss.a, &ss.states, &ss.states),
    )?;
    put(
        format!("{stem}_B.csv"),
        matrix_csv(&ss.b, &ss.states, &ss.inputs),
    )?;
    put(
        format!("{stem}_C.csv"),
        matrix_csv(&ss.c, &ss.outputs, &ss.states),
    )?;
    put(
        format!("{stem}_D.csv"),
        matrix_csv(&ss.d, &ss.outputs, &ss.inputs),
    )?;
    let n = ss.states.len();
    let mut m = format!(
        "% @generated by `mbs linearize`: the linear model of `{stem}` about its static\n\
         % equilibrium, x' = A x + B u, y = C x + D u (SI units, names below).\n"
    );
    m += &matrix_m("A", &ss.a, n);
    m += &matrix_m("B", &ss.b, ss.inputs.len());
    m += &matrix_m("C", &ss.c, n);
    m += &matrix_m("D", &ss.d, ss.inputs.len());
    m += &cell("state_names", &ss.states);
    m += &cell("input_names", &ss.inputs);
    m += &cell("output_names", &ss.outputs);
    m += "% With the Control System Toolbox (MATLAB) or the control package (Octave):\n\
          % sys = ss(A, B, C, D, 'StateName', state_names, 'InputName', input_names, ...\n\
          %          'OutputName', output_names);\n";
    put(format!("{stem}_linear.m"), m)?;
    let mut text = format!(
        "linear model of `{stem}`: {} states, {} inputs, {} outputs\n",
        n,
        ss.inputs.len(),
        ss.outputs.len()
    );
    for w in &written {
        let _ = writeln!(text, "wrote {w}");
    }
    if args.json {
        stdout(&(json(&ss)? + "\n"))
    } else {
        stdout(&text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_shares_of_a_diagonal_mass_matrix() {
        // T_i ∝ m_i |φ_i|²: masses 1, 3 and shape (1, 0.5) give 1 : 0.75, i.e. 4/7 and 3/7.
        let mass = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 3.0]);
        let shares = energy_shares(&mass, &[Complex::new(1.0, 0.0), Complex::new(0.0, 0.5)]);
        assert!((shares[0] - 4.0 / 7.0).abs() < 1e-15 && (shares[1] - 3.0 / 7.0).abs() < 1e-15);
    }

    #[test]
    fn octave_literals_keep_their_size() {
        assert_eq!(matrix_m("D", &[vec![], vec![]], 0), "D = zeros(2, 0);\n");
        assert_eq!(
            matrix_m("A", &[vec![1.0, 2.0], vec![3.0, 4.5]], 2),
            "A = [\n  1e0 2e0;\n  3e0 4.5e0\n];\n"
        );
    }
}

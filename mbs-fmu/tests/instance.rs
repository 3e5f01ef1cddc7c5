//! The FMU instance in Rust, without a shared library (the generic solver as the model; the
//! FMPy tests in `mbs-cli/tests/fmu.rs` run the built FMU): model-exchange derivatives against
//! hand-derived formulas (a spring–mass, a pendulum closed by a distance constraint, so the
//! loop closure inside is checked), co-simulation against `simulate_scenario` sample for
//! sample, the errors an importer gets, and the `modelDescription.xml` read back.

use std::path::{Path, PathBuf};

use mbs_fmu::{Header, Instance, Interface, Mode, Role, model_description};
use mbs_runtime::GenericModel;
use mbs_spec::scenario::Scenario;

fn workspace(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

fn instance(spec: &str, scenario: Option<(&str, &str)>, interface: Interface) -> Instance {
    let source = std::fs::read_to_string(workspace(spec)).unwrap();
    let model = mbs_spec::parse_str(&source, spec).unwrap();
    let scenario = match scenario {
        Some((file, name)) => {
            let text = std::fs::read_to_string(workspace(file)).unwrap();
            mbs_fmu::instance::scenario_of(&model, Some(&text), Some(name)).unwrap()
        }
        None => Scenario::new("fmu", 1.0),
    };
    let generic = GenericModel::new(&model).unwrap();
    Instance::with_model(&model, &source, &scenario, Box::new(generic), interface).unwrap()
}

fn vr(instance: &Instance, name: &str) -> u32 {
    instance
        .variables()
        .named(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

fn into_continuous_time(i: &mut Instance) {
    i.enter_initialization_mode(None, 0.0, None).unwrap();
    i.exit_initialization_mode().unwrap();
    i.enter_continuous_time_mode().unwrap();
}

#[test]
fn model_exchange_gives_the_spring_mass_acceleration() {
    let mut i = instance(
        "tests/specs/spring_mass.toml",
        None,
        Interface::ModelExchange,
    );
    assert_eq!(i.state_count(), 2);
    let f = vr(&i, "F");
    i.set(f, 5.0).unwrap();
    into_continuous_time(&mut i);
    i.set_time(0.3).unwrap();
    i.set_continuous_states(&[0.1, 0.2]).unwrap();
    let mut dx = [0.0; 2];
    i.derivatives(&mut dx).unwrap();
    // m z̈ = −k z − d ż + F − m g (spring relaxed at z = 0, anchor above): with m = 2 kg,
    // k = 800 N/m, d = 4 N s/m, g = 9.81 m/s².
    let expected = (-800.0 * 0.1 - 4.0 * 0.2 + 5.0) / 2.0 - 9.81;
    assert_eq!(dx[0], 0.2);
    assert!((dx[1] - expected).abs() < 1e-12, "{} vs {expected}", dx[1]);
    // The same through the variables: der(z) is the velocity state, der(der(z)) the
    // acceleration, the output the mass height.
    assert_eq!(i.get(vr(&i, "der(z)")).unwrap(), 0.2);
    assert!((i.get(vr(&i, "der(der(z))")).unwrap() - expected).abs() < 1e-12);
    assert_eq!(i.get(vr(&i, "mass_position_z")).unwrap(), 0.1);
    assert_eq!(i.get(vr(&i, "time")).unwrap(), 0.3);
}

#[test]
fn model_exchange_closes_the_loop_of_the_distance_pendulum() {
    let mut i = instance(
        "tests/specs/distance_pendulum.toml",
        None,
        Interface::ModelExchange,
    );
    // States: x (minimal) and its velocity; z is dependent, closed inside.
    assert_eq!(i.state_count(), 2);
    into_continuous_time(&mut i);
    let (l, g) = (0.8, 9.81);
    let (x, xd) = (-0.3, 0.5);
    i.set_continuous_states(&[x, xd]).unwrap();
    let mut dx = [0.0; 2];
    i.derivatives(&mut dx).unwrap();
    // x = −L sin φ, z = −L cos φ; φ̈ = −(g/L) sin φ; ẍ = −L (cos φ φ̈ − sin φ φ̇²).
    let phi = (-x / l).asin();
    let phid = -xd / (l * phi.cos());
    let phidd = -(g / l) * phi.sin();
    let expected = -l * (phi.cos() * phidd - phi.sin() * phid * phid);
    assert!(
        (dx[1] - expected).abs() < 1e-12 * expected.abs().max(1.0),
        "{} vs {expected}",
        dx[1]
    );
    // The bob's height is the closed dependent coordinate.
    let z = i.get(vr(&i, "bob_position_z")).unwrap();
    assert!((z - (-l * phi.cos())).abs() < 1e-12, "{z}");
}

#[test]
fn co_simulation_reproduces_the_scenario_run_sample_for_sample() {
    let spec_path = "examples/quarter_car/quarter_car.toml";
    let scenario_file = "examples/quarter_car/bump.toml";
    let mut i = instance(
        spec_path,
        Some((scenario_file, "bump")),
        Interface::CoSimulation,
    );
    let spec = mbs_spec::load(&workspace(spec_path)).unwrap();
    let mut scenario = mbs_spec::scenario::load_scenarios(&workspace(scenario_file), &spec)
        .unwrap()
        .remove(0);
    // The co-simulation integrates an `auto` scenario with Dormand–Prince 5(4) (it has no
    // switch to Radau5), where `mbs simulate` would pick DOP853 at this rtol: the reference
    // run is asked for Dormand–Prince explicitly.
    assert_eq!(scenario.integrator, mbs_spec::scenario::Integrator::Auto);
    scenario.integrator = mbs_spec::scenario::Integrator::DormandPrince;
    let generic = GenericModel::new(&spec).unwrap();
    let run = mbs_runtime::simulate_scenario(&generic, &scenario, |_| {}).unwrap();
    i.enter_initialization_mode(None, 0.0, Some(scenario.t_end))
        .unwrap();
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.mode(), Mode::Step);
    let outputs: Vec<u32> = i
        .variables()
        .list
        .iter()
        .filter(|v| matches!(v.role, Role::Output(_)))
        .map(|v| v.value_reference)
        .collect();
    assert_eq!(outputs.len(), run.output_count);
    let h = 1.0 / scenario.rate_hz;
    let mut worst = 0.0f64;
    for (n, t) in run.times.iter().enumerate() {
        if n > 0 {
            // The importer's time grid: n·h, as FMPy computes it.
            let reached = i.do_step(i.time(), *t - i.time()).unwrap();
            assert!((reached - n as f64 * h).abs() < 1e-12);
        }
        for (k, vr) in outputs.iter().enumerate() {
            let scale = (0..run.len())
                .map(|m| run.output(m, k).abs())
                .fold(1e-3, f64::max);
            worst = worst.max((i.get(*vr).unwrap() - run.output(n, k)).abs() / scale);
        }
    }
    // The same integrator on the same equations, continuing its steps across the
    // communication points as the scenario run continues them across its samples: only the
    // order of floating-point operations in the sampling can differ.
    assert!(
        worst < 1e-12,
        "largest deviation {worst} of the output's scale"
    );
}

#[test]
fn importer_mistakes_are_errors_with_names() {
    let mut i = instance(
        "pts-model/specs/pts2d.toml",
        Some(("pts-model/specs/pts2d_chapter5.toml", "chapter5")),
        Interface::CoSimulation,
    );
    // A range the spec states.
    let k = vr(&i, "k_A");
    let e = i.set(k, -1.0).unwrap_err();
    assert!(e.contains("k_A") && e.contains("-1"), "{e}");
    i.enter_initialization_mode(None, 0.0, Some(1.0)).unwrap();
    i.exit_initialization_mode().unwrap();
    // States only through the integrator in co-simulation.
    let e = i.set(vr(&i, "x_b"), 0.0).unwrap_err();
    assert!(e.contains("`x_b` cannot be set"), "{e}");
    let e = i.do_step(0.5, 0.001).unwrap_err();
    assert!(e.contains("not the FMU's time"), "{e}");
    let e = i.set_time(0.0).unwrap_err();
    assert!(e.contains("ModelExchange"), "{e}");
    assert!(i.get(100_000).unwrap_err().contains("no variable"));
    // An input that is not finite.
    let e = i.set(vr(&i, "F_A1"), f64::NAN).unwrap_err();
    assert!(e.contains("F_A1"), "{e}");
}

#[test]
fn the_model_description_reads_back() {
    let spec_path = "pts-model/specs/pts2d.toml";
    let i = instance(
        spec_path,
        Some(("pts-model/specs/pts2d_chapter5.toml", "chapter5")),
        Interface::CoSimulation,
    );
    let header = Header {
        model_name: "pts2d".into(),
        model_identifier: "pts2d_fmu".into(),
        token: "{0-1-2-3-4}".into(),
        description: "PTS <planar> & \"cabin\"".into(),
        generation_tool: "test".into(),
        experiment: Some((10.0, 1e-10, 1e-3)),
    };
    let xml = model_description(&header, i.variables());
    let document = roxmltree::Document::parse(&xml).unwrap();
    let root = document.root_element();
    assert_eq!(root.attribute("fmiVersion"), Some("3.0"));
    assert_eq!(
        root.attribute("description"),
        Some("PTS <planar> & \"cabin\"")
    );
    let units: Vec<&str> = root
        .descendants()
        .filter(|n| n.has_tag_name("Unit"))
        .filter_map(|n| n.attribute("name"))
        .collect();
    let variables: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("Float64"))
        .collect();
    assert_eq!(variables.len(), i.variables().list.len());
    for (n, (node, variable)) in variables.iter().zip(&i.variables().list).enumerate() {
        // Value references are the positions, names and units those of the table.
        assert_eq!(
            node.attribute("valueReference"),
            Some(n.to_string().as_str())
        );
        assert_eq!(node.attribute("name"), Some(variable.name.as_str()));
        if let Some(unit) = node.attribute("unit") {
            assert!(units.contains(&unit), "unit {unit} not defined");
        }
        if let Some(start) = node.attribute("start") {
            assert_eq!(start.parse::<f64>().ok(), variable.start);
        }
        if let Some(of) = node.attribute("derivative") {
            let of: usize = of.parse().unwrap();
            assert!(
                of < n,
                "{} is the derivative of a later variable",
                variable.name
            );
        }
    }
    let by_name = |name: &str| {
        *variables
            .iter()
            .find(|v| v.attribute("name") == Some(name))
            .unwrap()
    };
    // A parameter with the spec's unit and its line comment as description, tunable.
    let k_a = by_name("k_A");
    assert_eq!(k_a.attribute("causality"), Some("parameter"));
    assert_eq!(k_a.attribute("variability"), Some("tunable"));
    assert_eq!(k_a.attribute("unit"), Some("N/m"));
    assert!(!k_a.attribute("description").unwrap().is_empty());
    // Inputs and outputs by the spec's names.
    assert_eq!(by_name("T_d").attribute("causality"), Some("input"));
    assert_eq!(by_name("T_d").attribute("unit"), Some("N m"));
    let a_z = by_name("cabin_acceleration_z");
    assert_eq!(a_z.attribute("causality"), Some("output"));
    assert_eq!(a_z.attribute("unit"), Some("m/s^2"));
    // 6 minimal coordinates, their velocities, 3 filter states of F(s).
    assert_eq!(i.variables().states, 15);
    let derivatives = root
        .descendants()
        .filter(|n| n.has_tag_name("ContinuousStateDerivative"))
        .count();
    assert_eq!(derivatives, 15);
    assert_eq!(
        by_name("der(der(x_b))").attribute("derivative"),
        by_name("der(x_b)").attribute("valueReference")
    );
    let experiment = root
        .descendants()
        .find(|n| n.has_tag_name("DefaultExperiment"))
        .unwrap();
    assert_eq!(experiment.attribute("tolerance"), Some("1e-10"));
}

//! Re-partitioning during a run (issue 14): a four-bar whose spec makes the rocker angle `t3`
//! the minimal coordinate, swinging under gravity with its crank turning fully. At each of
//! the rocker's extremes the crank and the coupler are in line, and there the dependent block
//! `C_d = ∂c/∂(t1, t2)` is singular: `∂c/∂t1 = ω × r_joint` and `∂c/∂t2 = ω × (r_joint −
//! r_pin)` are parallel when the origin, the crank pin and the joint are collinear. The
//! rocker angle reverses there, so no integration in `t3` can pass it.
//!
//! The reference is the multiplier formulation (open-loop coordinates, projected onto the
//! closure), which has no partition to degenerate, integrated at rtol 1e-13.

use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, GenericModel, Method, MultiplierSystem,
    OdeSystem, PartitionedSystem, Partitioning, RepartitionOptions, integrate_repartitioned,
    integrate_sampled,
};

/// The crank-rocker of `scaled_tolerance.rs` (crank `a = 0.2`, coupler `b = 0.5`, rocker
/// `c = 0.4`, ground `d = 0.45` m; Grashof, the crank turns fully), with the rocker angle as
/// the spec's minimal coordinate.
const FOUR_BAR: &str = r#"
[model]
name = "rocker_driven_four_bar"
dimension = "planar"
gravity = [0, "-g"]

[parameters]
g = 9.81
a = 0.2
b = 0.5
c = 0.4
d = 0.45
m = 1.0

[[coordinates]]
name = "t1"
kind = "rotational"
reference = 1.0
minimal = false

[[coordinates]]
name = "t2"
kind = "rotational"
reference = -2.36290593
minimal = false

[[coordinates]]
name = "t3"
kind = "rotational"
reference = -2.21037024

[[frames]]
name = "crank"
rotations = [{ axis = "y", angle = "t1" }]

[[frames]]
name = "coupler"
parent = "crank"
translation = ["a", 0]
rotations = [{ axis = "y", angle = "t2" }]

[[frames]]
name = "rocker"
translation = ["d", 0]
rotations = [{ axis = "y", angle = "t3" }]

[[bodies]]
name = "crank_body"
frame = "crank"
mass = "m"
inertia = "m*a^2/12"
cog = ["a/2", 0]

[[bodies]]
name = "coupler_body"
frame = "coupler"
mass = "m"
inertia = "m*b^2/12"
cog = ["b/2", 0]

[[bodies]]
name = "rocker_body"
frame = "rocker"
mass = "m"
inertia = "m*c^2/12"
cog = ["c/2", 0]

[[points]]
name = "coupler_end"
frame = "coupler"
position = ["b", 0]

[[points]]
name = "rocker_end"
frame = "rocker"
position = ["c", 0]

[[closures]]
type = "point"
name = "joint_c"
a = "coupler_end"
b = "rocker_end"
"#;

const T_END: f64 = 2.0;
const INTERVAL: f64 = 0.01;
const ATOL: f64 = 1e-12;

fn four_bar() -> GenericModel {
    let model = mbs_spec::parse_str(FOUR_BAR, "four_bar.toml").unwrap_or_else(|e| panic!("{e}"));
    GenericModel::new(&model).unwrap()
}

/// The start: crank at 1 rad turning at 12 rad/s (enough to carry it over the top against
/// gravity: it turns 2.2 times in 2 s), closed by a crank-minimal closure. The rocker is then
/// 0.065 s from its extreme (crank and coupler folded, `t2 → −π`).
fn start(model: &GenericModel) -> (Vec<f64>, Vec<f64>) {
    let mut closure = Partitioning::with_minimal(model, &[0], Default::default()).unwrap();
    closure.close_positions(model, 0.0, &[1.0]).unwrap();
    closure.close_velocities(&[12.0]).unwrap();
    (
        closure.open_coordinates().to_vec(),
        closure.open_velocities().to_vec(),
    )
}

/// `y^b` at every sample from the multiplier formulation at `rtol`.
fn multiplier_run(model: &GenericModel, rtol: f64) -> Vec<[f64; 3]> {
    let (yb, ydb) = start(model);
    let mut system = MultiplierSystem::new(model, ConstantInputs(Vec::new())).unwrap();
    let mut x = system.initial_state(&yb, &ydb).unwrap();
    let mut samples = Vec::new();
    DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(rtol, 1e-3 * rtol),
    )
    .integrate(
        &mut system,
        0.0,
        &mut x,
        T_END,
        INTERVAL,
        |_: f64, x: &[f64]| {
            samples.push([x[0], x[1], x[2]]);
            Ok(())
        },
    )
    .unwrap();
    samples
}

/// The largest difference of `y^b` (rad) over the samples.
fn worst(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

/// The spec's (rocker) partition through `integrate_repartitioned` at `rtol`: the run and
/// `(t, y^b)` at every sample.
fn repartitioned_run(
    model: &GenericModel,
    rtol: f64,
) -> (mbs_runtime::RepartitionedRun, Vec<(f64, [f64; 3])>) {
    let (yb, ydb) = start(model);
    let mut system = PartitionedSystem::new(model, ConstantInputs(Vec::new())).unwrap();
    assert_eq!(system.closure().minimal_indices(), [2]);
    system.closure_mut().set_warm_start(&yb).unwrap();
    let mut x = system.initial_state(&[yb[2]], &[ydb[2]]).unwrap();
    let mut samples = Vec::new();
    let run = integrate_repartitioned(
        Method::Auto,
        &mut system,
        0.0,
        &mut x,
        T_END,
        INTERVAL,
        rtol,
        ATOL,
        RepartitionOptions::default(),
        |system, t, _x| {
            let y = system.closure().open_coordinates();
            samples.push((t, [y[0], y[1], y[2]]));
            Ok(())
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // x ends in the final partition's minimal coordinates.
    let k = system.closure().minimal_indices()[0];
    assert_eq!(x[0], system.closure().open_coordinates()[k]);
    (run, samples)
}

#[test]
fn a_four_bar_passing_its_rocker_dead_centre_is_re_partitioned_and_matches_multipliers() {
    let model = four_bar();
    let reference = multiplier_run(&model, 1e-13);
    // The crank turns fully (the rocker passes its extremes, twice per turn).
    let turns = (reference.last().unwrap()[0] - 1.0) / std::f64::consts::TAU;
    assert!(turns > 2.0, "the crank turns {turns} times");

    let (run, samples) = repartitioned_run(&model, 1e-10);
    for event in &run.repartitions {
        eprintln!("{event}");
    }
    // Auto keeps Dormand–Prince 5(4) for a re-partitioned closure (DOP853's longer steps
    // decide the switch nearer the singular block: 5.5e-7, 2.3e-7, 4.0e-9 rad against the
    // multipliers at rtol 1e-10, 1e-11, 1e-12, not falling steadily with the tolerance).
    assert!(
        run.last_integration.reason.contains("auto: dopri5"),
        "{}",
        run.last_integration.reason
    );
    // Measured: one switch, rocker → crank at t = 0.0646 s, pivot ratio 9.9e-3 → 0.97. The
    // crank of a Grashof crank-rocker determines the loop everywhere, so it stays.
    assert_eq!(run.repartitions.len(), 1, "{:?}", run.repartitions);
    let first = &run.repartitions[0];
    assert_eq!(
        (first.old_names.as_slice(), first.new_names.as_slice()),
        (&["t3".to_owned()][..], &["t1".to_owned()][..])
    );
    assert_eq!(
        (first.old_minimal.as_slice(), first.new_minimal.as_slice()),
        (&[2][..], &[0][..])
    );
    assert!(first.pivot_ratio_before < RepartitionOptions::default().threshold);
    assert!(first.pivot_ratio_after > 0.5, "{first}");
    // Folded crank and coupler: t2 = −π at the singular position; the switch comes before.
    assert!((0.05..0.07).contains(&first.time), "{first}");
    // The samples continue on one grid across the restart: every one, once.
    assert_eq!(samples.len(), reference.len());
    for (i, (t, _)) in samples.iter().enumerate() {
        assert!((t - i as f64 * INTERVAL).abs() < 1e-12, "sample {i} at {t}");
    }
    let ours: Vec<[f64; 3]> = samples.iter().map(|s| s.1).collect();
    let at_1e10 = worst(&ours, &reference);
    let multipliers_1e10 = worst(&multiplier_run(&model, 1e-10), &reference);
    let (_, finer) = repartitioned_run(&model, 1e-11);
    let finer: Vec<[f64; 3]> = finer.iter().map(|s| s.1).collect();
    let at_1e11 = worst(&finer, &reference);
    eprintln!(
        "{} accepted steps; worst |Δy^b| against multipliers at rtol 1e-13: re-partitioned \
         {at_1e10:e} rad (rtol 1e-10), {at_1e11:e} rad (rtol 1e-11); multipliers at rtol 1e-10 \
         {multipliers_1e10:e} rad",
        run.accepted_steps
    );
    // Measured: 2.3e-7 rad at rtol 1e-10 and 1.4e-8 at 1e-11 (multipliers at 1e-10: 7.0e-9;
    // the crank partition throughout: 1.9e-8). Over 2.2 crank turns the trajectory amplifies
    // an early error about 30-fold (the error doubles every 0.1 s up to t = 0.8 s, where the
    // crank slows over the top), and the stretch integrated in the rocker angle leaves the
    // largest one: near its extreme a rocker-angle error of ε moves the crank by ε / (pivot
    // ratio), up to 100 ε before the switch. The bounds leave a factor 2; falling 16-fold with
    // the tolerance, the difference is integration error, not a state lost in the restart
    // (which would stay as a floor).
    assert!(at_1e10 < 5e-7, "rtol 1e-10: worst |Δy^b| {at_1e10:e} rad");
    assert!(at_1e11 < 3e-8, "rtol 1e-11: worst |Δy^b| {at_1e11:e} rad");
}

#[test]
fn without_re_partitioning_the_rocker_partition_cannot_pass_its_dead_centre() {
    let model = four_bar();
    let (yb, ydb) = start(&model);
    let mut system = PartitionedSystem::new(&model, ConstantInputs(Vec::new())).unwrap();
    system.closure_mut().set_warm_start(&yb).unwrap();
    let mut x = system.initial_state(&[yb[2]], &[ydb[2]]).unwrap();
    let reference = multiplier_run(&model, 1e-13);
    let mut off = 0.0_f64;
    let mut k = 0;
    let outcome = integrate_sampled(
        Method::Auto,
        &mut system,
        0.0,
        &mut x,
        T_END,
        INTERVAL,
        1e-10,
        ATOL,
        |_t, x: &[f64]| {
            off = off.max((x[0] - reference[k][2]).abs());
            k += 1;
            Ok(())
        },
    );
    // Measured: the run does not fail, but the rocker angle, which must reverse at the dead
    // centre, does not follow the mechanism: t3 is up to 1.22 rad off.
    match outcome {
        Err(e) => eprintln!("fails after {k} samples: {e}"),
        Ok(_) => {
            eprintln!("runs through, worst |Δt3| {off:e} rad");
            assert!(off > 0.1, "worst |Δt3| {off:e} rad");
        }
    }
}

#[test]
fn with_nothing_to_re_partition_the_driver_is_the_plain_integration() {
    // The crank partition of the Grashof crank-rocker never degenerates (its pivot ratio
    // stays near 1): integrate_repartitioned must sample the same run as integrate_sampled.
    let model = four_bar();
    let (yb, ydb) = start(&model);
    let closure = || {
        let mut c = Partitioning::with_minimal(&model, &[0], Default::default()).unwrap();
        c.set_warm_start(&yb).unwrap();
        c
    };
    let mut plain = Vec::new();
    let mut system =
        PartitionedSystem::with_closure(&model, ConstantInputs(Vec::new()), closure()).unwrap();
    let mut x = system.initial_state(&[yb[0]], &[ydb[0]]).unwrap();
    // Under `auto` the driver runs Dormand–Prince 5(4) (closed loops it may re-partition),
    // where plain `auto` would pick DOP853 at this rtol: the plain run asks for it.
    integrate_sampled(
        Method::DormandPrince,
        &mut system,
        0.0,
        &mut x,
        T_END,
        INTERVAL,
        1e-10,
        ATOL,
        |t, x: &[f64]| {
            plain.push((t, x[0], x[1]));
            Ok(())
        },
    )
    .unwrap();
    let mut driven = Vec::new();
    let mut system =
        PartitionedSystem::with_closure(&model, ConstantInputs(Vec::new()), closure()).unwrap();
    let mut x = system.initial_state(&[yb[0]], &[ydb[0]]).unwrap();
    let run = integrate_repartitioned(
        Method::Auto,
        &mut system,
        0.0,
        &mut x,
        T_END,
        INTERVAL,
        1e-10,
        ATOL,
        RepartitionOptions::default(),
        |_, t, x| {
            driven.push((t, x[0], x[1]));
            Ok(())
        },
    )
    .unwrap();
    assert!(run.repartitions.is_empty(), "{:?}", run.repartitions);
    assert_eq!(plain.len(), driven.len());
    // Same steps. The driver also closes the loops at the samples and at the start, on the
    // integrating system; with the checkpoint-anchored closure that changes no later
    // evaluation (measured: bit for bit equal); 1e-12 rad (and 1e-10 rad/s) allows for a
    // Newton correction of rounding where it would.
    let mut worst = 0.0_f64;
    for (a, b) in plain.iter().zip(&driven) {
        assert_eq!(a.0, b.0);
        worst = worst.max((a.1 - b.1).abs()).max((a.2 - b.2).abs() * 1e-2);
    }
    eprintln!("plain vs driven: {worst:e}");
    assert!(worst <= 1e-12, "{worst:e}");
    assert_eq!(
        run.accepted_steps,
        run.last_integration.total().accepted,
        "one stretch: the hook saw every accepted step"
    );
}

//! The loop closures' Newton tolerance scaled to the model's size (issue 14): a four-bar and
//! the same four-bar scaled by `s = 1e-3` (every length, gravity too, so that the angles move
//! exactly as in the metre-scale model: `θ̈` scales with `g/ℓ`; inertias with `s²`).
//!
//! With the tolerance scaled (`ℓ` from the model, capped at 1 m), the millimetre four-bar
//! closes to the same *relative* accuracy as the metre-scale one, so both formulations give it
//! the metre-scale angles. With the old absolute `1e-12 m` (`length_scale: Some(1.0)`) the
//! multiplier formulation lets the millimetre loop drift a thousand times further relative to
//! its size before it projects.

use mbs_runtime::{
    ClosureOptions, ConstantInputs, DormandPrince, DormandPrinceOptions, GenericModel, Multibody,
    MultiplierSystem, OdeSystem, PartitionedSystem, Partitioning, START_TOLERANCE,
    consistent_start, length_scale,
};

/// A planar four-bar: crank `a` about the origin (angle `t1`, minimal), coupler `b` on the
/// crank pin (`t2`, relative), rocker `c` about `(d, 0)` (`t3`), the coupler's end closed on
/// the rocker's. Grashof (`a + b ≤ c + d`): the crank turns fully. Lengths times `s`.
const FOUR_BAR: &str = r#"
[model]
name = "four_bar"
dimension = "planar"
gravity = [0, "-g*s"]

[parameters]
s = 1.0
g = 9.81
a = "0.2*s"
b = "0.5*s"
c = "0.4*s"
d = "0.45*s"
m = 1.0

[[coordinates]]
name = "t1"
kind = "rotational"
reference = 1.0

[[coordinates]]
name = "t2"
kind = "rotational"
reference = -2.36290593
minimal = false

[[coordinates]]
name = "t3"
kind = "rotational"
reference = -2.21037024
minimal = false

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

fn four_bar(scale: &str) -> GenericModel {
    let text = FOUR_BAR.replace("s = 1.0", &format!("s = {scale}"));
    let model = mbs_spec::parse_str(&text, "four_bar.toml").unwrap_or_else(|e| panic!("{e}"));
    GenericModel::new(&model).unwrap()
}

/// The model's size is the largest distance from the origin at the reference configuration:
/// the frame origins (the crank pin at `a`, the rocker pivot at `d`) and the joint at
/// `√((a cos t1 + b cos(t1 + t2))² + (a sin t1 + b sin(t1 + t2))²)`; scaled by `s`.
#[test]
fn the_length_scale_follows_the_model() {
    let (metre, milli) = (four_bar("1.0"), four_bar("0.001"));
    let l = metre.characteristic_length();
    let (t1, t2) = (1.0f64, -2.36290593f64);
    let joint = ((0.2 * t1.cos() + 0.5 * (t1 + t2).cos()).powi(2)
        + (0.2 * t1.sin() + 0.5 * (t1 + t2).sin()).powi(2))
    .sqrt();
    // Frame origins: the crank pin (0.2), the rocker pivot (0.45); points: the joint.
    let expected = [0.2, 0.45, joint].into_iter().fold(0.0, f64::max);
    assert!(
        (l - expected).abs() <= 1e-15,
        "ℓ = {l}, expected {expected}"
    );
    assert!((milli.characteristic_length() - 1e-3 * l).abs() <= 1e-18);
    assert_eq!(length_scale(&metre), l.min(1.0));
    assert_eq!(length_scale(&milli), milli.characteristic_length());
}

/// `t1` after 2 s of swinging from rest, and the loop's violation `max |c| / ℓ` at the end,
/// from the multiplier formulation with `options`, at rtol 1e-8: loose enough that the loop
/// drifts between the projections, which then hold it to the closure tolerance.
fn multiplier_run(model: &GenericModel, options: ClosureOptions) -> (f64, f64) {
    let mut system =
        MultiplierSystem::with_options(model, ConstantInputs(Vec::new()), options).unwrap();
    let mut yb = vec![0.0; 3];
    model.reference_coordinates(&mut yb).unwrap();
    let mut x = system.initial_state(&yb, &[0.0; 3]).unwrap();
    system.project(0.0, &mut x).unwrap();
    DormandPrince::new(
        system.dimension(),
        DormandPrinceOptions::with_tolerances(1e-8, 1e-10),
    )
    .integrate(&mut system, 0.0, &mut x, 2.0, 2.0, |_: f64, _: &[f64]| {
        Ok(())
    })
    .unwrap();
    let (c, _) = system.constraint_violation(&x).unwrap();
    (x[0], c / model.characteristic_length())
}

#[test]
fn a_millimetre_four_bar_closes_as_accurately_as_a_metre_one() {
    let (metre, milli) = (four_bar("1.0"), four_bar("0.001"));
    let (t_metre, v_metre) = multiplier_run(&metre, ClosureOptions::default());
    let (t_milli, v_milli) = multiplier_run(&milli, ClosureOptions::default());
    let old = ClosureOptions {
        length_scale: Some(1.0),
        ..ClosureOptions::default()
    };
    let (t_old, v_old) = multiplier_run(&milli, old);
    eprintln!(
        "metre: t1 = {t_metre}, |c|/ℓ = {v_metre:e}; millimetre: t1 = {t_milli} ({:e} off), \
         |c|/ℓ = {v_milli:e}; millimetre with 1e-12 m: t1 off by {:e}, |c|/ℓ = {v_old:e}",
        t_milli - t_metre,
        t_old - t_metre
    );
    // Same relative tolerance (measured: |c|/ℓ 2.5e-16 and 0, t1 4.4e-15 apart): the
    // millimetre loop is held as tightly relative to its size as the metre one, within the
    // 1e-12 of the projection, and the same projections make the same angles up to rounding
    // (1e-12 rad leaves a factor 200).
    assert!(
        v_metre <= 1e-12 && v_milli <= 1e-12,
        "{v_metre:e}, {v_milli:e}"
    );
    assert!(
        (t_milli - t_metre).abs() <= 1e-12,
        "t1 differs by {:e}",
        t_milli - t_metre
    );
    // The old absolute 1e-12 m is 1e-9 of the millimetre loop: measured |c|/ℓ 2.2e-9 and t1
    // 9e-9 rad off the metre run.
    assert!(v_old > 1e-10, "old {v_old:e}");
    assert!(
        (t_old - t_metre).abs() > 1e-10,
        "old t1 off by {:e}",
        t_old - t_metre
    );
}

/// The partitioned closure on the millimetre four-bar: the dependent angles equal the metre
/// model's at the same crank angles (they are scale-free) to rounding.
#[test]
fn partitioning_closes_the_millimetre_loop_to_rounding() {
    let (metre, milli) = (four_bar("1.0"), four_bar("0.001"));
    let mut a = Partitioning::new(&metre).unwrap();
    let mut b = Partitioning::new(&milli).unwrap();
    for k in 0..200 {
        let t1 = 1.0 + 0.0314 * k as f64;
        a.close_positions(&metre, 0.0, &[t1]).unwrap();
        b.close_positions(&milli, 0.0, &[t1]).unwrap();
        for i in 1..3 {
            let (x, y) = (a.open_coordinates()[i], b.open_coordinates()[i]);
            assert!(
                (x - y).abs() <= 1e-13,
                "t1 = {t1}: coordinate {i} {x} vs {y}"
            );
        }
    }
    let _ = PartitionedSystem::new(&milli, ConstantInputs(Vec::new())).unwrap();
}

/// The consistency check of a given start (`START_TOLERANCE`) is scaled like the Newton
/// tolerance: the same start, in angles, is accepted or refused alike on the metre and the
/// millimetre four-bar, where an absolute 1e-8 m accepted on the millimetre one what it
/// refused on the metre one.
#[test]
fn a_given_start_is_judged_relative_to_the_model_size() {
    let (metre, milli) = (four_bar("1.0"), four_bar("0.001"));
    let reference = [1.0, -2.36290593, -2.21037024];
    // The consistent rocker angle at t1 = 1 rad (scale-free: the same for both).
    let consistent = consistent_start(
        &metre,
        &reference,
        &[Some(1.0), None, None],
        &[None; 3],
        START_TOLERANCE,
    )
    .unwrap()
    .open;
    let with_rocker = |model: &GenericModel, off: f64| {
        consistent_start(
            model,
            &reference,
            &[Some(1.0), None, Some(consistent[2] + off)],
            &[None; 3],
            START_TOLERANCE,
        )
    };
    // 1e-9 rad off the consistent rocker angle (nine significant digits): the joint misses
    // by c · 1e-9 ≈ 4e-10 m on the metre model, 4e-13 m on the millimetre one, both within
    // 1e-8 ℓ (ℓ = 0.45 m and 0.45 mm, the rocker pivot).
    assert!(with_rocker(&metre, 1e-9).is_ok());
    assert!(with_rocker(&milli, 1e-9).is_ok());
    // 1e-7 rad off: refused on both, naming the coordinate and the closure.
    for model in [&metre, &milli] {
        let error = with_rocker(model, 1e-7).unwrap_err().to_string();
        assert!(
            error.contains("violates the loop closure")
                && error.contains("`t3`")
                && error.contains("closure `joint_c`"),
            "{error}"
        );
    }
    // On the millimetre model that start misses the joint by about 4e-11 m: an absolute
    // 1e-8 m would have accepted it.
    let mut yb = consistent.clone();
    yb[2] += 1e-7;
    let mut c = [0.0; 2];
    milli.closing_conditions(&yb, &mut c).unwrap();
    let miss = c[0].abs().max(c[1].abs());
    assert!(miss > 1e-12 && miss < 1e-9, "misses by {miss:e} m");
    // The multiplier formulation's check of a complete start, likewise.
    let system = MultiplierSystem::new(&milli, ConstantInputs(Vec::new())).unwrap();
    let error = system
        .consistent_initial_state(&yb, &[0.0; 3], START_TOLERANCE)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("violates the loop closure in position"),
        "{error}"
    );
    yb[2] = consistent[2] + 1e-9;
    system
        .consistent_initial_state(&yb, &[0.0; 3], START_TOLERANCE)
        .unwrap();
}

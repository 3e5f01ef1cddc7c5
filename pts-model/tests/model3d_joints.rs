//! Rail joints of the spatial model (`specs/pts3d.toml`): every rail length a step of its
//! size (smoothed over `w_J`) and a kink of its size, per rail and direction, and a run at
//! constant speed that feels them at `v / L_R`; the ride's comfort figures from every step,
//! independent of the output rate.

use mbs_runtime::Multibody;
use mbs_spec::{Expr, Symbol};
use pts_model::model3d::Pts3dModel;
use pts_model::ride::profile::TravelProfile;
use pts_model::ride::run::{RideOptions, constant_speed_run, ride};
use pts_model::summary::MILLI_G;

/// The spec's contact line of the upper left shoe, x or y (`component` 0 or 1), as a function
/// of the sledge height `z_s` (m), with the parameters `set` (the rest at the spec values).
fn rail_line(component: usize, set: &[(&str, f64)]) -> impl Fn(f64) -> f64 + use<> {
    let spec = pts_model::model3d::spec().unwrap();
    let frame = spec.frames.iter().find(|f| f.name == "rail_lu").unwrap();
    let expr: Expr = frame.translation[component].clone();
    let mut values = spec.parameter_values();
    for (name, value) in set {
        let i = spec
            .parameters
            .iter()
            .position(|p| p.name == *name)
            .unwrap();
        values[i] = *value;
    }
    let z_s = spec
        .coordinates
        .iter()
        .position(|c| c.name == "z_s")
        .unwrap();
    move |z| {
        expr.eval(&|s| match s {
            Symbol::Parameter(p) => values[p.0],
            Symbol::Coordinate(c) if c.0 == z_s => z,
            _ => f64::NAN,
        })
    }
}

/// By hand (MODEL3D.md): at every joint `z_s + h_G = z_J + k L_R` the line is continuous, rises
/// by `h_S (1 − w_J/L_R) + κ L_R (w_J/L_R)(1 − w_J/L_R)/2` over the `w_J` after it, and its slope
/// rises by `κ` (going up); the line repeats every `L_R`. Frontal and lateral, the left rail's own values.
#[test]
fn rail_joints_are_a_step_and_a_kink_of_their_size() {
    let (h_g, z_j, l_r, w_j) = (0.9, 2.5, 5.0, 0.005);
    let (step, kink) = (0.2e-3, 1e-4);
    for (component, step_name, kink_name, base) in [
        (0, "h_Sxl", "kappa_xl", -0.1),
        (1, "h_Syl", "kappa_yl", 0.6),
    ] {
        let line = rail_line(component, &[(step_name, step), (kink_name, kink)]);
        for k in [-1.0, 0.0, 3.0] {
            let joint = z_j + k * l_r - h_g;
            // Continuous: r′ ≤ 0.06 in the smoothing, so 2e-10 m of travel moves ≤ 1.2e-11 m.
            let jump = line(joint + 1e-10) - line(joint - 1e-10);
            assert!(
                jump.abs() < 1e-11,
                "{step_name}: a jump of {jump:e} m at {joint}"
            );
            let u = w_j / l_r;
            let rise = step * (1.0 - u) + kink * l_r * u * (1.0 - u) / 2.0;
            let measured = line(joint + w_j) - line(joint);
            assert!(
                (measured - rise).abs() < 1e-14,
                "{step_name}: rises {measured:e} m over w_J after {joint}, by hand {rise:e}"
            );
            // One-sided slopes 1 cm either side of the joint (beyond the step's smoothing on
            // the right): the kink κ, plus the curvature −κ/L_R over the 2 cm between them.
            let h = 1e-6;
            let slope = |z: f64| (line(z + h) - line(z - h)) / (2.0 * h);
            let change = slope(joint + 0.01) - slope(joint - 0.01);
            let by_hand = kink - kink / l_r * 0.02;
            // Central differences of a quadratic are exact but for rounding: 1e-16/1e-6.
            assert!(
                (change - by_hand).abs() < 1e-9,
                "{kink_name}: the slope changes by {change:e} at {joint}, by hand {by_hand:e}"
            );
            // Periodic: one rail length on, the same line.
            let z = joint + 1.234;
            assert!((line(z + l_r) - line(z)).abs() < 1e-15);
        }
        // Zero step and kink: the straight rail of the planar reduction.
        let straight = rail_line(component, &[]);
        assert_eq!(straight(3.21), base);
    }
}

/// A constant-speed run over frontal joint steps only (both rails, no waviness): the sledge's
/// frontal acceleration peaks when a shoe pair passes a joint, the upper shoes at
/// `z_s = z_J − h_G + k L_R`, the lower ones at `z_J + h_G + k L_R`, so the peaks of each pair
/// come every `L_R / v`: the joint excitation at `v / L_R`. (The acceleration, by differences
/// of the 2 kHz velocity samples: the sledge's velocity also carries the slow swing of frame
/// and cabin that the passages excite, its acceleration mostly the guides' fast response.)
#[test]
fn a_constant_speed_run_feels_the_joints_every_rail_length() {
    let mut model = Pts3dModel::new();
    for name in ["h_Sxl", "h_Sxr"] {
        model.set_parameter(name, 0.2e-3).unwrap();
    }
    let (h_g, z_j, l_r) = (0.9, 2.5, 5.0);
    let speed = 2.5;
    let options = RideOptions {
        rate_hz: 2000.0,
        tolerances: (1e-7, 1e-9),
        ..RideOptions::default()
    };
    let duration = 7.0;
    let (samples, _) = constant_speed_run(&model, speed, duration, 0.0, &options).unwrap();
    let v_x: Vec<(f64, f64)> = samples
        .windows(2)
        .map(|w| {
            let dt = w[1].t - w[0].t;
            let dv = w[1].sledge_lateral_velocity[0] - w[0].sledge_lateral_velocity[0];
            (0.5 * (w[0].t + w[1].t), (dv / dt).abs())
        })
        .collect();
    // Passages: upper shoes at 0.64, 2.64, 4.64, 6.64 s, lower at 1.36, 3.36, 5.36 s; the one
    // at 0.64 s is left out, as it falls in the start's own transient (the run starts from the
    // rest equilibrium at speed, and the first response peaks 15 ms late).
    let mut all_passages: Vec<f64> = (0..4)
        .flat_map(|k| {
            let k = f64::from(k);
            [(z_j - h_g + k * l_r) / speed, (z_j + h_g + k * l_r) / speed]
        })
        .collect();
    all_passages.sort_by(f64::total_cmp);
    let passages: Vec<f64> = all_passages
        .iter()
        .copied()
        .filter(|&t| t > 1.0 && t + 0.3 < duration)
        .collect();
    // The response to a passage: the first local maximum of |a_x| reaching half of the largest
    // |a_x| within 0.3 s after it (the sledge rings at its guide mode, ~30 Hz, ζ ≈ 0.06, for
    // ~0.1 s; its first swing is the largest or nearly so).
    let window = |p: f64| {
        v_x.iter()
            .copied()
            .filter(|&(t, _)| t >= p && t < p + 0.3)
            .collect::<Vec<_>>()
    };
    let mut times = Vec::new();
    let mut heights = Vec::new();
    for &p in &passages {
        let w = window(p);
        let top = w.iter().fold(0.0_f64, |m, s| m.max(s.1));
        let first = w
            .windows(3)
            .find(|x| x[1].1 > x[0].1 && x[1].1 >= x[2].1 && x[1].1 >= 0.5 * top)
            .map(|x| x[1].0)
            .unwrap_or_else(|| panic!("no response after the passage at {p} s"));
        times.push(first);
        heights.push(top);
    }
    // Away from every passage (from 1 s, after the start, outside 10 ms before to 0.3 s
    // after each) |a_x| stays below a third of the passages' peaks: the joints are the
    // excitation, nothing in between.
    let smallest_peak = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let quiet = v_x
        .iter()
        .filter(|&&(t, _)| {
            t > 1.0
                && all_passages
                    .iter()
                    .all(|&p| !(p - 0.01..p + 0.3).contains(&t))
        })
        .fold(0.0_f64, |m, s| m.max(s.1));
    eprintln!(
        "passages {passages:?} s; responses at {times:?} s, peaks {heights:?} m/s²; \
         between passages at most {quiet} m/s²"
    );
    assert!(quiet < smallest_peak / 3.0, "{quiet} vs {smallest_peak}");
    // The time between the responses of one shoe pair is L_R / v = 2 s (the response to each
    // passage is the same, to the sample spacing of 0.5 ms and the cabin's slow tail).
    for pair in [0, 1] {
        let own: Vec<f64> = times.iter().skip(pair).step_by(2).copied().collect();
        for w in own.windows(2) {
            let period = w[1] - w[0];
            assert!(
                (period - l_r / speed).abs() <= 1e-3,
                "responses at {w:?}: {period} s apart, L_R / v = {} s",
                l_r / speed
            );
        }
    }
    // Each response lies within 25 ms after its passage (the step takes w_J / v = 2 ms).
    for (t, p) in times.iter().zip(&passages) {
        assert!(t - p < 0.025, "response at {t} s to the passage at {p} s");
    }
}

/// The ride's comfort figures come from every accepted step: at 50 and 1000 output samples
/// per second the same to 1e-6 relative (the two runs differ only by rounding in the loops'
/// Newton warm starts at the samples), while the peak of the 50 Hz samples misses the joint
/// spikes (every step's figure is what the samples would give at an infinite rate).
#[test]
fn ride_figures_do_not_depend_on_the_output_rate() {
    let mut model = Pts3dModel::new();
    for (name, value) in [
        ("A_xl", 1.5e-3),
        ("A_xr", 1.5e-3),
        ("h_Sxl", 0.2e-3),
        ("h_Sxr", 0.2e-3),
        ("h_Syl", 0.2e-3),
        ("kappa_yr", 1e-4),
    ] {
        model.set_parameter(name, value).unwrap();
    }
    let run = |rate_hz: f64| {
        let profile = TravelProfile::new(4.0, 2.0, 1.0, 2.0).unwrap();
        ride(
            &model,
            profile,
            &RideOptions {
                rate_hz,
                tolerances: (1e-7, 1e-9),
                settle_s: 0.5,
            },
        )
        .unwrap()
    };
    let (coarse_samples, coarse) = run(50.0);
    let (_, fine) = run(1000.0);
    for (c, f) in coarse.axes.iter().zip(&fine.axes) {
        eprintln!("a_{}: 50 Hz {c:?}, 1 kHz {f:?}", c.axis);
        for (a, b) in [(c.peak_mg, f.peak_mg), (c.rms_mg, f.rms_mg)] {
            assert!(
                (a - b).abs() <= 1e-6 * b.abs() && b > 0.0,
                "a_{}: {a} mg at 50 Hz, {b} mg at 1 kHz",
                c.axis
            );
        }
    }
    // The samples alone at 50 Hz: the a_x peak is missed by more than 5 %.
    let sampled = coarse_samples
        .iter()
        .fold(0.0_f64, |m, s| m.max(s.cabin_acceleration[0].abs()))
        / MILLI_G;
    eprintln!("a_x peak of the 50 Hz samples {sampled} mg");
    assert!(
        sampled < 0.95 * coarse.axes[0].peak_mg,
        "samples {sampled} mg, steps {} mg",
        coarse.axes[0].peak_mg
    );
}

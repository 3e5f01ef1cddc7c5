//! Prescribed (rheonomic) coordinates against closed forms: the two base-excited oscillators
//! of `specs/prescribed_motion.toml` (base `z_b = A sin ωt`, ω = 2π f), integrated from rest
//! at their static positions until the transient has died out, then their steady-state
//! amplitude and phase (Fourier projection over whole periods) against the frequency
//! responses derived by hand:
//! - hung on a spring and damper from the base (absolute coordinate `z1`):
//!   `m₁ z̈₁ + d₁ (ż₁ − ż_b) + k₁ (z₁ − z_b + L₁) = −m₁ g`, so around `z₁ₛ = −L₁ − m₁ g/k₁`
//!   the motion is `A |H₁| sin(ωt + arg H₁)` with `H₁ = (k₁ + i d₁ ω)/(k₁ − m₁ω² + i d₁ ω)`
//!   (the damper sees the base velocity);
//! - riding on the base (relative coordinate `x2`): `m₂ (ẍ₂ + z̈_b) + d₂ ẋ₂ + k₂ x₂ = −m₂ g`,
//!   so around `−m₂ g/k₂` it is `A |H₂| sin(ωt + arg H₂)` with
//!   `H₂ = m₂ω²/(k₂ − m₂ω² + i d₂ ω)` (the base acceleration as an inertial force, `M_fp ÿ_p`).
//!
//! Both the generated model and the generic solver are run; each derives the motion's terms
//! on its own (symbolic `diff` by `t`, jets along `t`).

use mbs_runtime::PartitionedSystem;
use mbs_runtime::{ConstantInputs, DormandPrince, DormandPrinceOptions, GenericModel, Multibody};

#[allow(dead_code)]
mod prescribed_motion {
    include!(concat!(env!("OUT_DIR"), "/agree_prescribed_motion.rs"));
}

// The spec's parameters.
const G: f64 = 9.81;
const A: f64 = 0.01;
const F: f64 = 1.5;
const M1: f64 = 2.0;
const K1: f64 = 800.0;
const D1: f64 = 8.0;
const L1: f64 = 0.5;
const M2: f64 = 1.0;
const K2: f64 = 300.0;
const D2: f64 = 3.0;

/// `(|H|, arg H)` of `H = (re_n + i im_n) / (re_d + i im_d)`.
fn response(re_n: f64, im_n: f64, re_d: f64, im_d: f64) -> (f64, f64) {
    let (gain_n, phase_n) = (re_n.hypot(im_n), im_n.atan2(re_n));
    let (gain_d, phase_d) = (re_d.hypot(im_d), im_d.atan2(re_d));
    (gain_n / gain_d, phase_n - phase_d)
}

/// Mean, amplitude and phase of `w(t) ≈ mean + a sin(ωt + φ)` from samples over whole
/// periods (the rectangle rule over uniformly spaced samples of whole periods is exact for
/// a sinusoid: discrete orthogonality).
fn fit(samples: &[(f64, f64)], omega: f64) -> (f64, f64, f64) {
    let n = samples.len() as f64;
    let mean = samples.iter().map(|s| s.1).sum::<f64>() / n;
    let (mut s, mut c) = (0.0, 0.0);
    for &(t, w) in samples {
        s += (w - mean) * (omega * t).sin();
        c += (w - mean) * (omega * t).cos();
    }
    let (s, c) = (2.0 * s / n, 2.0 * c / n);
    // a sin(ωt + φ) = a cos φ sin ωt + a sin φ cos ωt.
    (mean, s.hypot(c), c.atan2(s))
}

fn steady_state(model: &dyn Multibody) -> [(f64, f64, f64); 2] {
    let omega = 2.0 * std::f64::consts::PI * F;
    let period = 1.0 / F;
    let per_period = 200;
    let dt = period / per_period as f64;
    // Transients decay as exp(−d t / 2m): rates 2 1/s and 1.5 1/s, so after 40 periods
    // (26.7 s) they are below e^−40 of their start.
    let (settle, measured) = (40, 3);
    let mut sys = PartitionedSystem::new(model, ConstantInputs(vec![0.0; 3])).unwrap();
    // z1, x2, phi, r, z5 at their static positions (r, z5 anywhere: they do not couple).
    let y0 = [-L1 - M1 * G / K1, -M2 * G / K2, 0.0, 0.3, 0.3];
    let mut x = sys.initial_state(&y0, &[0.0; 5]).unwrap();
    let mut samples: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
    let first = settle * per_period;
    let last = (settle + measured) * per_period;
    let mut k = 0usize;
    DormandPrince::new(10, DormandPrinceOptions::with_tolerances(1e-11, 1e-13))
        .integrate(
            &mut sys,
            0.0,
            &mut x,
            last as f64 * dt,
            dt,
            |t: f64, x: &[f64]| {
                if (first..last).contains(&k) {
                    samples[0].push((t, x[0]));
                    samples[1].push((t, x[1]));
                }
                k += 1;
                Ok(())
            },
        )
        .unwrap();
    assert_eq!(
        samples[0].len(),
        measured * per_period,
        "samples over whole periods"
    );
    [fit(&samples[0], omega), fit(&samples[1], omega)]
}

fn check(name: &str, model: &dyn Multibody) {
    let omega = 2.0 * std::f64::consts::PI * F;
    let (gain1, phase1) = response(K1, D1 * omega, K1 - M1 * omega * omega, D1 * omega);
    let (gain2, phase2) = response(M2 * omega * omega, 0.0, K2 - M2 * omega * omega, D2 * omega);
    let [(mean1, amp1, ph1), (mean2, amp2, ph2)] = steady_state(model);
    // Integration at rtol 1e-11 and a transient below e^−40: both far below these bounds,
    // which are still tight enough to fail for a damper that misses the base velocity
    // (amplitude off by the factor √(1 + (d₁ω/k₁)²) − 1 = 0.44 %, phase by 0.094 rad) or a
    // missing base acceleration (x2 would not move at all).
    let (amplitude_tol, phase_tol, mean_tol) = (1e-6, 1e-6, 1e-9);
    let cases = [
        (
            "absolute z1",
            mean1,
            -L1 - M1 * G / K1,
            amp1,
            A * gain1,
            ph1,
            phase1,
        ),
        (
            "relative x2",
            mean2,
            -M2 * G / K2,
            amp2,
            A * gain2,
            ph2,
            phase2,
        ),
    ];
    for (what, mean, mean_want, amp, amp_want, ph, ph_want) in cases {
        eprintln!(
            "{name} {what}: amplitude {amp:.9e} m (closed form {amp_want:.9e}, relative error \
             {:.1e}), phase {ph:.9} rad ({ph_want:.9}, error {:.1e}), mean error {:.1e} m",
            (amp - amp_want) / amp_want,
            ph - ph_want,
            mean - mean_want
        );
        assert!(
            ((amp - amp_want) / amp_want).abs() < amplitude_tol,
            "{name} {what}: amplitude {amp:e} vs closed form {amp_want:e}"
        );
        assert!(
            (ph - ph_want).abs() < phase_tol,
            "{name} {what}: phase {ph} vs closed form {ph_want}"
        );
        assert!(
            (mean - mean_want).abs() < mean_tol,
            "{name} {what}: mean {mean} vs static {mean_want}"
        );
    }
}

#[test]
fn base_excited_oscillators_reach_the_closed_form_steady_state() {
    check(
        "generated",
        &prescribed_motion::AgreePrescribedMotionModel::new(),
    );
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/prescribed_motion.toml");
    let model = mbs_spec::load(&path).unwrap();
    check("generic", &GenericModel::new(&model).unwrap());
}

/// A slider on a radial spring on a turntable driven at the prescribed angle `θ = Ω t`:
/// `m (r̈ − Ω² r) + k (r − r₀) = 0` (the centrifugal term comes from the prescribed rotation
/// alone), so `r(t) = r* + (r(0) − r*) cos(ω t)` with `r* = k r₀ / (k − m Ω²)` and
/// `ω = √(k/m − Ω²)`. Both models (the generic one from the text, the generated one through
/// the derive macro on the same spec file would need a build step: the generated-vs-generic
/// check covers it on the turntable of `prescribed_motion.toml`).
#[test]
fn slider_on_a_driven_turntable_oscillates_about_the_shifted_equilibrium() {
    const TURNTABLE: &str = r#"
[model]
name = "turntable"
dimension = "planar"
gravity = [0, 0]
[parameters]
Omega = 3.0     # rad/s
m = 0.5         # kg
k = 50.0        # N/m
r0 = 0.2        # m
[[coordinates]]
name = "theta"
kind = "rotational"
prescribed = "Omega*t"
[[coordinates]]
name = "r"
kind = "translational"
reference = 0.2
[[frames]]
name = "table"
rotations = [{ axis = "y", angle = "theta" }]
[[frames]]
name = "slide"
parent = "table"
translation = ["r", 0]
[[bodies]]
name = "slider"
frame = "slide"
mass = "m"
inertia = 0.001
[[couplings]]
type = "coordinate"
name = "radial_spring"
coordinate = "r"
stiffness = "k"
free_value = "r0"
"#;
    let (omega_table, m, k, r0) = (3.0f64, 0.5, 50.0, 0.2);
    let r_star = k * r0 / (k - m * omega_table * omega_table);
    let omega = (k / m - omega_table * omega_table).sqrt();
    let model = mbs_spec::parse_str(TURNTABLE, "turntable.toml").unwrap();
    let model = GenericModel::new(&model).unwrap();
    let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![])).unwrap();
    let r_start = 0.25;
    let mut x = sys.initial_state(&[r_start], &[0.0]).unwrap();
    let mut worst: f64 = 0.0;
    DormandPrince::new(2, DormandPrinceOptions::with_tolerances(1e-12, 1e-14))
        .integrate(&mut sys, 0.0, &mut x, 2.0, 0.01, |t: f64, x: &[f64]| {
            let want = r_star + (r_start - r_star) * (omega * t).cos();
            worst = worst.max((x[0] - want).abs());
            Ok(())
        })
        .unwrap();
    eprintln!(
        "turntable: r* = {r_star} m, ω = {omega} rad/s, worst |r − closed form| = {worst:e} m"
    );
    // rtol 1e-12 over ~3 periods of an undamped oscillator: ~1e-11 m; 1e-9 m leaves room and
    // still fails for a missing centrifugal term (r* would be r₀, 0.0125 m away).
    assert!(worst < 1e-9, "worst deviation {worst:e} m");
}

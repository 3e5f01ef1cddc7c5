//! Force laws of the state against independent values: a mass on a progressive (cubic)
//! spring written as a load in its coordinate conserves `½ m ż² + ½ k₁ z² + ¼ k₃ z⁴` (the
//! integral of the law by hand), and the quarter car of `specs/force_laws.toml` gives
//! hand-derived generalized forces for its tyre (in contact and lifted off), bump stop and
//! Coulomb damper, and their derivatives in the residual Jacobian.

use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, Evaluation, GenericModel, Multibody,
    PartitionedSystem, ResidualJacobians,
};

#[allow(dead_code)]
mod force_laws {
    include!(concat!(env!("OUT_DIR"), "/agree_force_laws.rs"));
}

#[allow(dead_code)]
mod symbolic {
    use mbs_runtime::Multibody;

    /// The quarter car with its residual Jacobians as symbolic matrices (entry-wise `diff`
    /// through `min`, `max`, `sign`, `abs`), where the default emits them as tangents.
    #[derive(Debug, Multibody)]
    #[mbs(spec = "specs/force_laws.toml", jacobians = "symbolic")]
    pub struct ForceLawsSymbolic;
}

const CUBIC_SPRING: &str = r#"
[model]
name = "cubic_spring"
dimension = "planar"
gravity = [0, 0]

[parameters]
m = 2.0      # kg
k1 = 50.0    # N/m
k3 = 4.0e3   # N/m³

[[joints]]
type = "prismatic"
name = "slider"
axis = "z"
coordinate = "z"

[[bodies]]
name = "mass"
frame = "slider"
mass = "m"
inertia = 0

[[points]]
name = "centre"
frame = "slider"

[[loads]]
type = "force"
name = "progressive_spring"
at = "centre"
components = [0, "-(k1 * z + k3 * z^3)"]
"#;

/// Energy of the cubic spring: kinetic plus `∫ (k₁ z + k₃ z³) dz = ½ k₁ z² + ¼ k₃ z⁴` (J).
fn cubic_energy(z: f64, zd: f64) -> f64 {
    let (m, k1, k3) = (2.0, 50.0, 4.0e3);
    0.5 * m * zd * zd + 0.5 * k1 * z * z + 0.25 * k3 * z.powi(4)
}

#[test]
fn cubic_spring_conserves_its_energy() {
    let model = mbs_spec::parse_str(CUBIC_SPRING, "cubic_spring.toml").unwrap();
    let model = GenericModel::new(&model).unwrap();
    let mut sys = PartitionedSystem::new(&model, ConstantInputs(vec![])).unwrap();
    // 0.3 m amplitude: the cubic term (k₃ z² = 360 N/m) dominates the linear one (50 N/m),
    // so a linear spring in its place would not conserve this energy.
    let mut x = sys.initial_state(&[0.3], &[0.0]).unwrap();
    let e0 = cubic_energy(x[0], x[1]);
    let mut worst: f64 = 0.0;
    let mut turned = false;
    DormandPrince::new(2, DormandPrinceOptions::with_tolerances(1e-12, 1e-12))
        .integrate(&mut sys, 0.0, &mut x, 5.0, 0.05, |_, x| {
            worst = worst.max(((cubic_energy(x[0], x[1]) - e0) / e0).abs());
            turned |= x[0] < -0.29;
            Ok(())
        })
        .unwrap();
    assert!(turned, "the mass reached the other side");
    // DOPRI5 at 1e-12 keeps the energy of smooth oscillators to ~1e-10 over a few periods.
    assert!(worst < 1e-9, "relative energy drift {worst:e}");
}

/// The quarter car's parameters (as in the spec).
const M_B: f64 = 300.0;
const M_W: f64 = 40.0;
/// Carriage and pendulum bob ride on the body: their weight acts on `z_b` too.
const M_RIDING: f64 = 5.0 + 2.0;
const G: f64 = 9.81;
const K1: f64 = 2.0e4;
const K3: f64 = 4.0e6;
const D: f64 = 1.5e3;
const F_C: f64 = 60.0;
const K_STOP: f64 = 2.0e5;
const GAP: f64 = 0.08;
const K_T: f64 = 2.0e5;
const D_T: f64 = 200.0;
const H_W: f64 = 0.2;

fn both() -> (force_laws::AgreeForceLawsModel, GenericModel) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/force_laws.toml");
    let model = mbs_spec::load(&path).unwrap();
    (
        force_laws::AgreeForceLawsModel::new(),
        GenericModel::new(&model).unwrap(),
    )
}

/// `q^b` and `∂r/∂u` of both models at `(y, ẏ, u)`, `ÿ = 0`, `t = 0`.
fn forces(model: &dyn Multibody, y: &[f64], yd: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let dims = model.dimensions();
    let mut ev = Evaluation::new(dims);
    model.evaluate(y, yd, u, 0.0, &mut ev).unwrap();
    let mut jac = ResidualJacobians::new(dims);
    model
        .residual_jacobians(y, yd, &[0.0; 4], u, 0.0, &mut jac)
        .unwrap();
    let d_road: Vec<f64> = (0..4).map(|i| jac.d_inputs[(i, 0)]).collect();
    (ev.q.as_slice().to_vec(), d_road)
}

fn close(what: &str, got: f64, want: f64) {
    // Sums of a few products of exact decimal inputs: rounding only.
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
        "{what}: {got} vs hand value {want}"
    );
}

#[test]
fn tyre_pushes_in_contact_and_lets_go_when_lifted_off() {
    let (generated, generic) = both();
    for model in [&generated as &dyn Multibody, &generic] {
        // Suspension relaxed (δ = 0), body at rest, wheel rising at ż_w.
        // In contact: road 10 mm above the wheel, ż_w = 0.01 m/s:
        // tyre = k_t·0.01 − d_t·0.01 = 1998 N; damper on the wheel −(d ż_w + f_c sign ż_w).
        let y = [0.5, 0.3, 0.0, 0.0];
        let (q, d_road) = forces(model, &y, &[0.0, 0.01, 0.0, 0.0], &[0.31, 0.0]);
        let tyre = K_T * 0.01 - D_T * 0.01;
        close("q_w in contact", q[1], -M_W * G - (D * 0.01 + F_C) + tyre);
        // r = … − q: ∂r_w/∂z_r = −k_t in contact, and nothing else sees the road.
        close("∂r_w/∂z_r in contact", d_road[1], -K_T);
        close("∂r_b/∂z_r", d_road[0], 0.0);
        // Lifted off: road at the wheel, wheel rising at 0.1 m/s: k_t·0 − d_t·0.1 < 0, so 0.
        let (q, d_road) = forces(model, &y, &[0.0, 0.1, 0.0, 0.0], &[0.3, 0.0]);
        close("q_w lifted off", q[1], -M_W * G - (D * 0.1 + F_C));
        close("∂r_w/∂z_r lifted off", d_road[1], 0.0);
    }
}

#[test]
fn bump_stop_and_progressive_spring_match_the_hand_force() {
    let (generated, generic) = both();
    for model in [&generated as &dyn Multibody, &generic] {
        // δ = z_b − z_w − h_w = 0.1 m, 20 mm into the stop; everything at rest, so the
        // damper's Coulomb part is f_c·sign(0) = 0 (with `f64::signum` it would be 60 N).
        let y = [0.6, 0.3, 0.0, 0.0];
        let (q, _) = forces(model, &y, &[0.0; 4], &[0.0, 0.0]);
        let delta: f64 = 0.6 - 0.3 - H_W;
        let spring = K1 * delta + K3 * delta.powi(3);
        let stop = K_STOP * (delta - GAP);
        close("q_b", q[0], -(M_B + M_RIDING) * G - spring - stop);
        close("q_w", q[1], -M_W * G + spring + stop);
        // Inside the free travel (δ = 0.05 m < gap) the stop is silent.
        let y = [0.55, 0.3, 0.0, 0.0];
        let (q, _) = forces(model, &y, &[0.0; 4], &[0.0, 0.0]);
        let delta: f64 = 0.55 - 0.3 - H_W;
        close(
            "q_b free",
            q[0],
            -(M_B + M_RIDING) * G - K1 * delta - K3 * delta.powi(3),
        );
    }
}

#[test]
fn stiffness_of_the_laws_matches_finite_differences() {
    // ∂r/∂y from the symbolic derivatives (generated) against central differences of q on
    // a state where no law sits on a kink; h = 1e-6 m, error O(h²·q‴) ≪ the 1e-6 tolerance.
    let (generated, _) = both();
    let y = [0.61, 0.28, 0.02, 0.1];
    let yd = [0.3, -0.2, 0.004, 0.5];
    let u = [0.3, 0.05];
    let dims = generated.dimensions();
    let mut jac = ResidualJacobians::new(dims);
    generated
        .residual_jacobians(&y, &yd, &[0.0; 4], &u, 0.0, &mut jac)
        .unwrap();
    let h = 1e-6;
    for j in 0..4 {
        for (which, analytic) in [(0, &jac.d_coordinates), (1, &jac.d_velocities)] {
            let shifted = |s: f64| {
                let (mut y2, mut yd2) = (y, yd);
                if which == 0 {
                    y2[j] += s;
                } else {
                    yd2[j] += s;
                }
                let mut ev = Evaluation::new(dims);
                generated.evaluate(&y2, &yd2, &u, 0.0, &mut ev).unwrap();
                // r = M ÿ + k − q at ÿ = 0.
                (0..4).map(|i| ev.k[i] - ev.q[i]).collect::<Vec<f64>>()
            };
            let (plus, minus) = (shifted(h), shifted(-h));
            for i in 0..4 {
                let fd = (plus[i] - minus[i]) / (2.0 * h);
                let a = analytic[(i, j)];
                assert!(
                    (a - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                    "∂r_{i}/∂{}_{j}: {a} vs finite difference {fd}",
                    ["y", "yd"][which]
                );
            }
        }
    }
}

#[test]
fn symbolic_jacobian_matrices_agree_with_the_generic_solver() {
    // The generic solver's dual numbers against the symbolic matrices at states spread over
    // the kinks' both sides (seeded, reproducible); 1e-9 relative in the max-norm of each
    // matrix: both are exact derivatives, so only rounding of entries up to ~1e7 remains.
    let (_, generic) = both();
    let symbolic = symbolic::ForceLawsSymbolicModel::new();
    let dims = symbolic.dimensions();
    let (mut a, mut b) = (ResidualJacobians::new(dims), ResidualJacobians::new(dims));
    let mut seed: u64 = 0x5eed;
    let mut next = |lo: f64, hi: f64| {
        // SplitMix64: a fixed, dependency-free sequence.
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    };
    for state in 0..200 {
        let y = [
            0.5 + next(-0.2, 0.2),
            0.3 + next(-0.1, 0.1),
            next(-0.5, 0.5),
            next(-1.0, 1.0),
        ];
        let yd = [
            next(-1.0, 1.0),
            next(-1.0, 1.0),
            next(-0.02, 0.02),
            next(-2.0, 2.0),
        ];
        let ydd = [
            next(-5.0, 5.0),
            next(-5.0, 5.0),
            next(-5.0, 5.0),
            next(-5.0, 5.0),
        ];
        let u = [0.3 + next(-0.05, 0.05), next(-0.5, 0.5)];
        symbolic
            .residual_jacobians(&y, &yd, &ydd, &u, 0.0, &mut a)
            .unwrap();
        generic
            .residual_jacobians(&y, &yd, &ydd, &u, 0.0, &mut b)
            .unwrap();
        for (what, x, z) in [
            ("dr/dy", &a.d_coordinates, &b.d_coordinates),
            ("dr/dyd", &a.d_velocities, &b.d_velocities),
            ("dr/du", &a.d_inputs, &b.d_inputs),
        ] {
            let scale = x.iter().chain(z.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
            let error = (x - z).amax();
            assert!(
                error <= 1e-9 * scale,
                "state {state}: {what} differs by {error:e}"
            );
        }
    }
}

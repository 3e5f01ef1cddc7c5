//! The design model and the skyhook design.
//!
//! The design model is the planar model linearized about its Eq. 4 equilibrium
//! ([`mbs_runtime::linearize`], inputs `F_A1`, `F_A2`, outputs the cabin CoG acceleration
//! `a_x`, `a_z`), with the two actuator lags appended as states (the force is the plant input,
//! the command the actuator's), sampled with a zero-order hold at the controller period:
//! `x_{k+1} = Φ x_k + Γ u_k`, `y_k = C x_k`, `x = [δy, δẏ, δF_1, δF_2]`, `u` the command
//! offsets from the static share (N), `y` the measured acceleration (m/s²). The acceleration
//! depends on the actuator force directly (`D` of the linearization), which is a state here,
//! so `y` has no feedthrough from `u`.
//!
//! Skyhook: each measured acceleration is integrated to an absolute velocity estimate by a
//! leaky integrator (`v̂_k = α v̂_{k−1} + T y_k`, `α = e^{−2π f_l T}`; the leak removes drift
//! and sensor offsets below `f_l`), and the actuators push with the force a damper to the sky
//! would on the vertical motion: `ΔF_1 = ΔF_2 = −c v̂_z / (2 D_zz)`, with `D_zz` the vertical
//! acceleration per actuator force of the linearization and `c` (1/s) the damping per unit
//! mass (see [`skyhook_law`] for why vertical only). The
//! design picks `c` from a logarithmic grid to maximise the smallest damping ratio of the
//! sampled closed-loop poles of the design model.

use mbs_runtime::{LinearModel, Multibody, linearize};
use nalgebra::DMatrix;

use super::actuator::ActuatorParameters;
use super::analysis::closed_loop_poles;
use super::state_space::DiscreteLti;
use crate::error::PtsError;
use crate::scenario::{eq4_inputs, input_index};
use crate::simulation::{eq4_equilibrium, output_index};

/// Controller sample rate (Hz): 1 kHz, fifty times the actuator bandwidth, as the output rate
/// of `pts simulate`.
pub const SAMPLE_RATE_HZ: f64 = 1000.0;

/// Leak corner of the skyhook integrators (Hz): a decade below the 1 Hz excitation.
pub const SKYHOOK_LEAK_HZ: f64 = 0.1;

/// The sampled design model.
#[derive(Clone, Debug)]
pub struct DesignModel {
    /// The linearization (inputs `F_A1`, `F_A2`; outputs `a_x`, `a_z` at `C_c`).
    pub linear: LinearModel,
    /// The actuators.
    pub actuator: ActuatorParameters,
    /// Sample period `T` (s).
    pub period_s: f64,
    /// Continuous augmented `A` (plant + actuator lags).
    pub a: DMatrix<f64>,
    /// Continuous augmented `B` (commands into the lags).
    pub b: DMatrix<f64>,
    /// `Φ = e^{A T}`.
    pub phi: DMatrix<f64>,
    /// `Γ = ∫₀ᵀ e^{A s} ds B`.
    pub gamma: DMatrix<f64>,
    /// `C = [C_lin, D_lin]`.
    pub c: DMatrix<f64>,
}

impl DesignModel {
    /// Linearize `model` about Eq. 4 and sample it at `period_s` (s) with `actuator`.
    pub fn new<M: Multibody + ?Sized>(
        model: &M,
        actuator: ActuatorParameters,
        period_s: f64,
    ) -> Result<Self, PtsError> {
        actuator.check()?;
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(PtsError::Usage(format!(
                "the controller period must be positive, got {period_s} s"
            )));
        }
        let eq = eq4_equilibrium(model)?;
        let u = eq4_inputs(model)?;
        let inputs = [input_index(model, "F_A1")?, input_index(model, "F_A2")?];
        let acc = output_index(model, "cabin_acceleration")?;
        let linear = linearize(model, &eq.minimal, &u, &inputs, &[acc, acc + 1])?;
        Ok(Self::from_linear(linear, actuator, period_s))
    }

    /// The same linearization with other actuators (e.g. a lower bandwidth).
    pub fn with_actuator(&self, actuator: ActuatorParameters) -> Result<Self, PtsError> {
        actuator.check()?;
        Ok(Self::from_linear(
            self.linear.clone(),
            actuator,
            self.period_s,
        ))
    }

    fn from_linear(linear: LinearModel, actuator: ActuatorParameters, period_s: f64) -> Self {
        let n = linear.a.nrows();
        let tau = actuator.time_constant_s();
        let mut a = DMatrix::zeros(n + 2, n + 2);
        a.view_mut((0, 0), (n, n)).copy_from(&linear.a);
        a.view_mut((0, n), (n, 2)).copy_from(&linear.b);
        let mut b = DMatrix::zeros(n + 2, 2);
        for i in 0..2 {
            a[(n + i, n + i)] = -1.0 / tau;
            b[(n + i, i)] = 1.0 / tau;
        }
        let mut c = DMatrix::zeros(2, n + 2);
        c.view_mut((0, 0), (2, n)).copy_from(&linear.c);
        c.view_mut((0, n), (2, 2)).copy_from(&linear.d);
        // ZOH: exp([[A, B], [0, 0]] T) = [[Φ, Γ], [0, I]].
        let m = n + 4;
        let mut block = DMatrix::zeros(m, m);
        block
            .view_mut((0, 0), (n + 2, n + 2))
            .copy_from(&(&a * period_s));
        block
            .view_mut((0, n + 2), (n + 2, 2))
            .copy_from(&(&b * period_s));
        let e = block.exp();
        let phi = e.view((0, 0), (n + 2, n + 2)).into_owned();
        let gamma = e.view((0, n + 2), (n + 2, 2)).into_owned();
        DesignModel {
            linear,
            actuator,
            period_s,
            a,
            b,
            phi,
            gamma,
            c,
        }
    }

    /// `D = ∂a/∂F` (m/s² per N), the instantaneous acceleration per actuator force.
    pub fn force_to_acceleration(&self) -> &DMatrix<f64> {
        &self.linear.d
    }
}

/// A skyhook design: the gain and the resulting controller.
#[derive(Clone, Debug)]
pub struct Skyhook {
    /// Damping per unit mass `c` (1/s).
    pub gain_per_s: f64,
    /// Leak corner of the velocity estimate (Hz).
    pub leak_hz: f64,
    /// Force per unit acceleration demand `[ΔF_1, ΔF_2]` from `[a_x, a_z]` (N per m/s²).
    pub allocation: DMatrix<f64>,
    /// The sampled law (input: measured `[a_x, a_z]`, output: command offsets, N).
    pub controller: DiscreteLti,
}

/// The skyhook law with gain `gain_per_s` (1/s) on `design`: a vertical skyhook damper, both
/// actuators sharing the force `−c v̂_z / D_zz` equally, where `D_zz` is the mean vertical
/// acceleration per actuator force (m/s² per N) — `1/D_zz` is the effective vertical mass.
///
/// Why vertical only: the actuators stand vertical, their instantaneous effect on `a_x` (the
/// first row of `D`) is 20–70 times smaller than on `a_z`, and the full decoupling `D⁻¹` turns
/// that into gains that destabilise the sampled loop for every `c` ≥ 1 1/s (measured with
/// [`closed_loop_poles`]). The horizontal motion is the frame's rotation about `B_s`, which a
/// damper to the sky on the cabin cannot reach without a model of it: that is the LQG's job.
pub fn skyhook_law(
    design: &DesignModel,
    gain_per_s: f64,
    leak_hz: f64,
) -> Result<Skyhook, PtsError> {
    let t = design.period_s;
    let d = design.force_to_acceleration();
    let dzz = 0.5 * (d[(1, 0)] + d[(1, 1)]);
    if !(dzz.is_finite() && dzz > 0.0) {
        return Err(PtsError::Usage(format!(
            "the actuators do not accelerate the cabin upwards (D_zz = {dzz} m/s² per N)"
        )));
    }
    // Commands [ΔF_1, ΔF_2] from [v̂_x, v̂_z]: both −c/(2 D_zz) · v̂_z.
    let allocation = DMatrix::from_row_slice(2, 2, &[0.0, 0.5 / dzz, 0.0, 0.5 / dzz]);
    let alpha = (-2.0 * std::f64::consts::PI * leak_hz * t).exp();
    let eye = DMatrix::<f64>::identity(2, 2);
    let k = &allocation * (-gain_per_s);
    let controller = DiscreteLti::new(&eye * alpha, &eye * t, &k * alpha, &k * t, t);
    Ok(Skyhook {
        gain_per_s,
        leak_hz,
        allocation,
        controller,
    })
}

/// The skyhook design: `c` from 40 values between 1 and 1000 1/s (logarithmic), the one whose
/// sampled closed loop has the largest smallest damping ratio.
pub fn design_skyhook(design: &DesignModel) -> Result<Skyhook, PtsError> {
    let mut best: Option<(f64, Skyhook)> = None;
    for i in 0..40 {
        let c = 10f64.powf(3.0 * f64::from(i) / 39.0);
        let law = skyhook_law(design, c, SKYHOOK_LEAK_HZ)?;
        let poles = closed_loop_poles(design, &law.controller)?;
        if poles.iter().any(|p| p.magnitude >= 1.0) {
            continue;
        }
        let zeta = poles
            .iter()
            .map(|p| p.damping_ratio)
            .fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|(z, _)| zeta > *z) {
            best = Some((zeta, law));
        }
    }
    best.map(|(_, law)| law).ok_or_else(|| {
        PtsError::Usage("no skyhook gain in 1–1000 1/s stabilises the design model".to_owned())
    })
}

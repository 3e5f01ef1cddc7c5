//! The excitation of chapter 5 (Figs. 5 and 6) as an [`Excitation`]: the Eq. 4 inputs held, the
//! disturbance torque `T_d = F(s){A_Td sin 2πt}` through `F(s) = 517.8/(s + 5)³` (filter state
//! zero at t = 0) and the unfiltered disturbance force `F_dx = A_Fd sin 2πt`.

use std::f64::consts::PI;

use mbs_runtime::{Excitation, LinearFilter, Multibody};

use crate::error::PtsError;
use crate::paper;

/// Index of the model input called `name`.
pub fn input_index<M: Multibody + ?Sized>(model: &M, name: &str) -> Result<usize, PtsError> {
    (0..model.dimensions().inputs)
        .find(|&i| model.input_name(i) == name)
        .ok_or_else(|| PtsError::Missing(format!("an input named `{name}`")))
}

/// The inputs of Eq. 4 as the paper prints them, one per model input (disturbances zero).
pub fn eq4_inputs<M: Multibody + ?Sized>(model: &M) -> Result<Vec<f64>, PtsError> {
    (0..model.dimensions().inputs)
        .map(|i| {
            let name = model.input_name(i);
            paper::eq4_input(name).ok_or_else(|| {
                PtsError::Missing(format!("an Eq. 4 value for input `{name}` (unknown input)"))
            })
        })
        .collect()
}

/// The chapter-5 rail disturbance on top of held inputs. Extra states: the three states of the
/// torque filter.
#[derive(Clone, Debug)]
pub struct RailDisturbance {
    held: Vec<f64>,
    torque_input: usize,
    force_input: usize,
    torque_amplitude: f64,
    force_amplitude: f64,
    angular_frequency: f64,
    filter: LinearFilter,
}

impl RailDisturbance {
    /// The paper's scenario for `model`: Eq. 4 inputs held, `A_Td = 17084 N m`,
    /// `A_Fd = 3871 N`, 1 Hz.
    pub fn paper<M: Multibody + ?Sized>(model: &M) -> Result<Self, PtsError> {
        Self::new(
            model,
            eq4_inputs(model)?,
            paper::DISTURBANCE_TORQUE_AMPLITUDE,
            paper::DISTURBANCE_FORCE_AMPLITUDE,
            paper::EXCITATION_FREQUENCY_HZ,
        )
    }

    /// Held inputs `held` (one per model input), the torque `T_d` of amplitude
    /// `torque_amplitude` (N m) through `F(s)` and the force `F_dx` of amplitude
    /// `force_amplitude` (N), both at `frequency_hz` (Hz), added to the held values.
    pub fn new<M: Multibody + ?Sized>(
        model: &M,
        held: Vec<f64>,
        torque_amplitude: f64,
        force_amplitude: f64,
        frequency_hz: f64,
    ) -> Result<Self, PtsError> {
        let inputs = model.dimensions().inputs;
        if held.len() != inputs {
            return Err(PtsError::Usage(format!(
                "{} held inputs given, the model has {inputs}",
                held.len()
            )));
        }
        let filter = LinearFilter::from_transfer_function(
            &paper::FILTER_NUMERATOR,
            &paper::FILTER_DENOMINATOR,
        )?;
        Ok(RailDisturbance {
            held,
            torque_input: input_index(model, "T_d")?,
            force_input: input_index(model, "F_dx")?,
            torque_amplitude,
            force_amplitude,
            angular_frequency: 2.0 * PI * frequency_hz,
            filter,
        })
    }

    /// The held inputs (N, N m).
    pub fn held_inputs(&self) -> &[f64] {
        &self.held
    }

    /// The torque before the filter, `A_Td sin ωt` (N m).
    pub fn raw_torque(&self, t: f64) -> f64 {
        self.torque_amplitude * (self.angular_frequency * t).sin()
    }

    /// The disturbance force `F_dx = A_Fd sin ωt` (N).
    pub fn force(&self, t: f64) -> f64 {
        self.force_amplitude * (self.angular_frequency * t).sin()
    }

    /// The filtered disturbance torque `T_d` (N m) for filter state `extra`.
    pub fn torque(&self, t: f64, extra: &[f64]) -> f64 {
        self.filter.output(extra, self.raw_torque(t))
    }
}

impl Excitation for RailDisturbance {
    fn extra_states(&self) -> usize {
        self.filter.order()
    }

    fn inputs(&self, t: f64, _y: &[f64], _yd: &[f64], extra: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&self.held);
        u[self.torque_input] += self.torque(t, extra);
        u[self.force_input] += self.force(t);
    }

    fn extra_derivatives(
        &self,
        t: f64,
        _y: &[f64],
        _yd: &[f64],
        extra: &[f64],
        _u: &[f64],
        dx: &mut [f64],
    ) {
        self.filter.derivative(extra, self.raw_torque(t), dx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::generic_model;
    use mbs_runtime::{DormandPrince, DormandPrinceOptions, OdeSystem, RuntimeError};

    /// The filter alone as an ODE, driven by the scenario's raw torque.
    struct FilterOnly<'a>(&'a RailDisturbance);

    impl OdeSystem for FilterOnly<'_> {
        fn dimension(&self) -> usize {
            3
        }
        fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
            self.0.extra_derivatives(t, &[], &[], x, &[], dx);
            Ok(())
        }
    }

    /// `T_d(t) = ∫₀ᵗ h(τ) A sin(ω (t − τ)) dτ` with the impulse response of 517.8/(s+5)³,
    /// `h(τ) = 517.8 τ² e^{−5τ} / 2`, by composite Simpson on 20 000 intervals.
    fn convolution(a: f64, w: f64, t: f64) -> f64 {
        let n = 20_000;
        let dt = t / f64::from(n);
        let f = |tau: f64| 517.8 * tau * tau * (-5.0 * tau).exp() / 2.0 * a * (w * (t - tau)).sin();
        let mut s = f(0.0) + f(t);
        for i in 1..n {
            let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
            s += weight * f(f64::from(i) * dt);
        }
        s * dt / 3.0
    }

    #[test]
    fn filtered_torque_matches_the_convolution_with_the_impulse_response() {
        let model = generic_model().unwrap();
        let scenario = RailDisturbance::paper(&model).unwrap();
        let mut system = FilterOnly(&scenario);
        let mut x = vec![0.0; 3];
        let mut dopri = DormandPrince::new(3, DormandPrinceOptions::with_tolerances(1e-12, 1e-12));
        let mut worst: f64 = 0.0;
        dopri
            .integrate(&mut system, 0.0, &mut x, 3.0, 0.25, |t, x| {
                let expected = convolution(17084.0, 2.0 * PI, t);
                worst = worst.max((scenario.torque(t, x) - expected).abs());
                Ok(())
            })
            .unwrap();
        // Simpson's error at dt = 1.5e-4 is ~1e-9 of the amplitude; 1e-5 N m is 6e-10 relative.
        assert!(worst < 1e-5, "worst deviation {worst} N m");
    }

    #[test]
    fn inputs_hold_eq4_and_add_the_disturbances() {
        let model = generic_model().unwrap();
        let scenario = RailDisturbance::paper(&model).unwrap();
        let mut u = vec![0.0; 7];
        let extra = [1.0, 2.0, 3.0];
        scenario.inputs(0.125, &[], &[], &extra, &mut u);
        let (td, fd) = (
            input_index(&model, "T_d").unwrap(),
            input_index(&model, "F_dx").unwrap(),
        );
        // Filter output for state [1, 2, 3] in controllable canonical form: 517.8 · x_1.
        assert!((u[td] - 517.8).abs() < 1e-9, "{}", u[td]);
        assert!((u[fd] - 3871.0 * (PI / 4.0).sin()).abs() < 1e-9);
        assert_eq!(u[input_index(&model, "F_A1").unwrap()], 5003.0);
        assert_eq!(u[input_index(&model, "F_bz").unwrap()], 1.2e4);
        assert_eq!(u[input_index(&model, "T_b").unwrap()], -9479.0);
        assert_eq!(scenario.extra_states(), 3);
    }
}

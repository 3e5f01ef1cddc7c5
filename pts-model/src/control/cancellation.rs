//! The actuator forces the complete cancellation of the chapter-5 rail excitation needs: the
//! steady 1 Hz force amplitudes at which the cabin CoG acceleration `[a_x, a_z]` is zero, from
//! the model linearized about its Eq. 4 equilibrium.
//!
//! With `G(s) = C (sI − A)⁻¹ B + D` of the linearization from `[F_A1, F_A2, T_d, F_dx]` to
//! `[a_x, a_z]`, `ω = 2π · 1 Hz`, and the disturbance phasors `T̂_d = A_Td F(jω)` (the torque
//! filter `F(s) = 517.8/(s + 5)³`) and `F̂_dx = A_Fd`, the forced response is
//! `â_d = G_T T̂_d + G_F F̂_dx` and the cancelling forces `F̂ = −G_A⁻¹ â_d`, `G_A` the two
//! actuator columns (well conditioned at 1 Hz, issue 18). The controller's internal model
//! drives the 1 Hz acceleration to zero, so in the steady state its actuators oscillate with
//! `|F̂_i|` about their static share, whatever the controller: this is what the plant asks of
//! the actuators, and where it exceeds the room between the static share and a force limit
//! no linear law can cancel the excitation inside the limits.

use std::f64::consts::PI;

use mbs_runtime::{Multibody, linearize};
use nalgebra::{Complex, DMatrix, DVector};

use crate::error::PtsError;
use crate::paper;
use crate::scenario::{eq4_inputs, input_index};
use crate::simulation::{eq4_equilibrium, output_index};

/// `F(jω)` of the chapter-5 torque filter (descending-power coefficients).
fn torque_filter(omega: f64) -> Complex<f64> {
    let s = Complex::new(0.0, omega);
    let poly = |c: &[f64]| c.iter().fold(Complex::new(0.0, 0.0), |acc, &k| acc * s + k);
    poly(&paper::FILTER_NUMERATOR) / poly(&paper::FILTER_DENOMINATOR)
}

/// The steady force amplitudes `[|F̂_1|, |F̂_2|]` (N) that cancel the chapter-5 excitation at
/// the cabin CoG of `model` (module docs), about its Eq. 4 equilibrium with Eq. 4 held.
pub fn cancellation_amplitudes_n<M: Multibody + ?Sized>(model: &M) -> Result<[f64; 2], PtsError> {
    let eq = eq4_equilibrium(model)?;
    let u = eq4_inputs(model)?;
    let inputs = [
        input_index(model, "F_A1")?,
        input_index(model, "F_A2")?,
        input_index(model, "T_d")?,
        input_index(model, "F_dx")?,
    ];
    let acc = output_index(model, "cabin_acceleration")?;
    let lin = linearize(model, &eq.minimal, &u, &inputs, &[acc, acc + 1])?;
    let omega = 2.0 * PI * paper::EXCITATION_FREQUENCY_HZ;
    let n = lin.a.nrows();
    let complex = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let shifted =
        DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, omega) - complex(&lin.a);
    let response = shifted
        .lu()
        .solve(&complex(&lin.b))
        .ok_or_else(|| PtsError::Usage("the linearization has a pole at 1 Hz".to_owned()))?;
    let g = complex(&lin.c) * response + complex(&lin.d);
    let disturbance = DVector::from_vec(vec![
        torque_filter(omega) * paper::DISTURBANCE_TORQUE_AMPLITUDE,
        Complex::new(paper::DISTURBANCE_FORCE_AMPLITUDE, 0.0),
    ]);
    let forced = g.columns(2, 2) * disturbance;
    let forces = g
        .columns(0, 2)
        .into_owned()
        .lu()
        .solve(&(-forced))
        .ok_or_else(|| {
            PtsError::Usage("the actuators cannot move the cabin CoG at 1 Hz".to_owned())
        })?;
    Ok([forces[0].norm(), forces[1].norm()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_torque_filter_has_unit_gain_and_its_phase_at_1_hz() {
        // |j2π + 5|³ = 517.8 (MODEL.md), phase −3 atan(2π/5).
        let w = 2.0 * PI;
        let f = torque_filter(w);
        assert!((f.norm() - 1.0).abs() < 1e-4, "{f}");
        assert!((f.arg() + 3.0 * (w / 5.0).atan()).abs() < 1e-12, "{f}");
    }
}

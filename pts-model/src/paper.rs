//! The numbers the paper prints (chapter 5, Eq. 4, Table 2) and the ones `MODEL.md` derives
//! from them, in SI units.

/// Eq. 4: actuator force of each actuator, `F_A1 = F_A2` (N), as printed (rounded).
pub const ACTUATOR_FORCE: f64 = 5003.0;
/// Eq. 4: the virtual input force `F_b = [F_bx, F_bz]` (N), as printed (`F_bz` rounded to 1.2e4).
pub const FRAME_FORCE: [f64; 2] = [0.0, 1.2e4];
/// Eq. 4: the virtual input torque `T_b` (N m), as printed (rounded).
pub const FRAME_TORQUE: f64 = -9479.0;

/// Chapter 5: amplitude `A_Td` of the disturbance torque (N m).
pub const DISTURBANCE_TORQUE_AMPLITUDE: f64 = 17084.0;
/// Chapter 5: amplitude `A_Fd` of the disturbance force (N; the paper prints "Nm").
pub const DISTURBANCE_FORCE_AMPLITUDE: f64 = 3871.0;
/// Chapter 5: excitation frequency (Hz): 10 m/s over a 10 m period of two rails.
pub const EXCITATION_FREQUENCY_HZ: f64 = 1.0;
/// Numerator of the torque filter `F(s) = 517.8 / (s + 5)³`, descending powers of `s`.
pub const FILTER_NUMERATOR: [f64; 1] = [517.8];
/// Denominator of the torque filter, `(s + 5)³ = s³ + 15 s² + 75 s + 125`.
pub const FILTER_DENOMINATOR: [f64; 4] = [1.0, 15.0, 75.0, 125.0];

/// Chapter 5: the integration horizon of Figs. 5 and 6 (s).
pub const SCENARIO_DURATION_S: f64 = 10.0;

/// The input names of the spec, in the order of the spec's `[[inputs]]`.
pub const INPUT_NAMES: [&str; 7] = ["F_A1", "F_A2", "F_bx", "F_bz", "T_b", "F_dx", "T_d"];

/// The paper's Eq. 4 value of a held input by name (the disturbances `F_dx`, `T_d` are zero).
pub fn eq4_input(name: &str) -> Option<f64> {
    match name {
        "F_A1" | "F_A2" => Some(ACTUATOR_FORCE),
        "F_bx" => Some(FRAME_FORCE[0]),
        "F_bz" => Some(FRAME_FORCE[1]),
        "T_b" => Some(FRAME_TORQUE),
        "F_dx" | "T_d" => Some(0.0),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_has_unity_gain_at_the_excitation_frequency() {
        // |j2π + 5|³ = (25 + 4π²)^{3/2} = 517.8 to four figures (MODEL.md).
        let w = 2.0 * std::f64::consts::PI * EXCITATION_FREQUENCY_HZ;
        let gain = FILTER_NUMERATOR[0] / (25.0 + w * w).powf(1.5);
        assert!((gain - 1.0).abs() < 1e-4, "gain {gain}");
        // (s + 5)³ expanded.
        assert_eq!(FILTER_DENOMINATOR, [1.0, 3.0 * 5.0, 3.0 * 25.0, 125.0]);
    }

    #[test]
    fn every_input_has_an_eq4_value() {
        for name in INPUT_NAMES {
            assert!(eq4_input(name).is_some(), "{name}");
        }
        assert_eq!(eq4_input("F_x"), None);
    }
}

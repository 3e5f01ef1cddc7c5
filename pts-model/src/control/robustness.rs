//! Robustness of a controller designed on the nominal model: the chapter-5 run on models with
//! the cabin mass and the stiffnesses off their Table 2 values, and the actuator bandwidth at
//! which the loop fails.
//!
//! The parameter grid is a plain loop over `--set`-style overrides (the same
//! [`crate::solver::apply_settings`] path as `pts simulate --set`), one closed-loop run per
//! point, plus the spectral radius of the law's sampled closed loop on that point's own
//! linearization (which tells a loop the linear model already loses from one that only the
//! nonlinear run, through actuator saturation, loses), and the 1 Hz force amplitudes the
//! complete cancellation needs there ([`super::cancellation`]). The five stiffnesses of Table 2 are `k_xB`, `k_zB` (frame bushing, N/m), `k_betaB`
//! (frame bushing, N m/rad), `k_A` (actuator stroke, N/m) and `k_betaA` (actuator pivots,
//! N m/rad); each damping constant is defined as √(its stiffness) in the spec, so it follows.
//! Two grids:
//! - [`Grid::Common`]: cabin mass × one factor on all five stiffnesses, each of 0.8, 1, 1.2
//!   (3² = 9 runs);
//! - [`Grid::Corners`]: the mass and each stiffness independently at 0.8 or 1.2
//!   (2⁶ = 64 runs).

use mbs_runtime::Multibody;
use serde::Serialize;

use super::analysis::closed_loop_poles;
use super::cancellation::cancellation_amplitudes_n;
use super::design::DesignModel;
use super::simulation::{ControlOptions, simulate_controlled};
use super::state_space::DiscreteLti;
use crate::error::PtsError;

/// The stiffnesses of Table 2 (spec names).
pub const STIFFNESSES: [&str; 5] = ["k_xB", "k_zB", "k_betaB", "k_A", "k_betaA"];
/// The cabin mass (spec name, kg).
pub const CABIN_MASS: &str = "m_c";
/// The relative deviation of the grid (±20 %).
pub const DEVIATION: f64 = 0.2;

/// Which grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// Mass × common stiffness factor, 3 × 3.
    Common,
    /// Mass and each stiffness independently at ±20 %, 2⁶.
    Corners,
}

/// One grid point's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridPoint {
    /// The overrides `(name, value)` of this point.
    pub settings: Vec<(String, f64)>,
    /// Factor on the cabin mass.
    pub mass_factor: f64,
    /// Factors on [`STIFFNESSES`], in that order.
    pub stiffness_factors: [f64; 5],
    /// Peak `|a|` over 5–10 s (mg).
    pub peak_mg: f64,
    /// RMS of `|a|` over 5–10 s (mg).
    pub rms_mg: f64,
    /// Smallest and largest actuator force (N).
    pub force_range_n: [f64; 2],
    /// Spectral radius of the sampled closed loop of the law on this point's own design
    /// model (the point's model linearized about its Eq. 4, nominal actuators): below 1 when
    /// the linear loop is stable, whatever the nonlinear run does (actuator saturation).
    pub linear_spectral_radius: f64,
    /// The steady 1 Hz force amplitudes `[F_A1, F_A2]` (N) that cancel the excitation on this
    /// point's linearization ([`super::cancellation`]): above the room between the static
    /// share and a force limit, the actuators cannot cancel it completely.
    pub cancellation_amplitude_n: [f64; 2],
}

/// The factor sets `(mass, [stiffnesses])` of `grid`.
pub fn grid_factors(grid: Grid) -> Vec<(f64, [f64; 5])> {
    let (lo, hi) = (1.0 - DEVIATION, 1.0 + DEVIATION);
    match grid {
        Grid::Common => {
            let levels = [lo, 1.0, hi];
            levels
                .iter()
                .flat_map(|&m| levels.iter().map(move |&k| (m, [k; 5])))
                .collect()
        }
        Grid::Corners => (0..64u32)
            .map(|bits| {
                let f = |i: u32| if bits & (1 << i) != 0 { hi } else { lo };
                (f(0), [f(1), f(2), f(3), f(4), f(5)])
            })
            .collect(),
    }
}

/// Run `law` on every point of `grid`; `build` makes a fresh nominal model.
pub fn run_grid(
    build: &dyn Fn() -> Result<Box<dyn Multibody>, PtsError>,
    law: &DiscreteLti,
    grid: Grid,
    options: &ControlOptions,
) -> Result<Vec<GridPoint>, PtsError> {
    run_points(build, law, &grid_factors(grid), options)
}

/// Run `law` with the factor sets `(mass, [stiffnesses])` of `factors`.
pub fn run_points(
    build: &dyn Fn() -> Result<Box<dyn Multibody>, PtsError>,
    law: &DiscreteLti,
    factors: &[(f64, [f64; 5])],
    options: &ControlOptions,
) -> Result<Vec<GridPoint>, PtsError> {
    let nominal = build()?;
    let value = |name: &str| {
        nominal
            .parameter(name)
            .ok_or_else(|| PtsError::Missing(format!("a parameter named `{name}`")))
    };
    let mass = value(CABIN_MASS)?;
    let stiffness: Vec<f64> = STIFFNESSES
        .iter()
        .map(|n| value(n))
        .collect::<Result<_, _>>()?;
    let mut points = Vec::new();
    for &(mf, kf) in factors {
        let mut settings = vec![(CABIN_MASS.to_owned(), mass * mf)];
        for (i, name) in STIFFNESSES.iter().enumerate() {
            settings.push(((*name).to_owned(), stiffness[i] * kf[i]));
        }
        let mut model = build()?;
        crate::solver::apply_settings(model.as_mut(), &settings)?;
        let mut controller = law.clone();
        controller.reset();
        let design = DesignModel::new(model.as_ref(), options.actuator, law.period_s)?;
        let linear_spectral_radius = closed_loop_poles(&design, law)?
            .iter()
            .map(|p| p.magnitude)
            .fold(0.0, f64::max);
        let cancellation_amplitude_n = cancellation_amplitudes_n(model.as_ref())?;
        let run = simulate_controlled(model.as_ref(), Some(controller), options)?;
        let comfort = run.comfort();
        let window = |v: Option<f64>| {
            v.ok_or_else(|| PtsError::Usage("the robustness runs need t_end > 5 s".to_owned()))
        };
        points.push(GridPoint {
            settings,
            mass_factor: mf,
            stiffness_factors: kf,
            peak_mg: window(comfort.peak_abs_acc_mg_5_10)?,
            rms_mg: window(comfort.rms_abs_acc_mg_5_10)?,
            force_range_n: run.force_range_n(),
            linear_spectral_radius,
            cancellation_amplitude_n,
        });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_have_their_points() {
        let common = grid_factors(Grid::Common);
        assert_eq!(common.len(), 9);
        assert!(common.contains(&(0.8, [1.2; 5])));
        assert!(common.contains(&(1.0, [1.0; 5])));
        let corners = grid_factors(Grid::Corners);
        assert_eq!(corners.len(), 64);
        // All distinct, all at ±20 %.
        for (i, a) in corners.iter().enumerate() {
            assert!(corners[i + 1..].iter().all(|b| b != a));
            assert!(a.1.iter().chain([&a.0]).all(|f| *f == 0.8 || *f == 1.2));
        }
    }
}

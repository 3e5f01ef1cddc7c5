//! Closed-loop poles and stability margins of a sampled controller on the design model.
//!
//! Closed loop: `[x; ξ]_{k+1} = [[Φ + Γ D_c C, Γ C_c], [B_c C, A_c]] [x; ξ]_k`. A pole `z`
//! maps to `s = ln z / T`; frequency `|s|/2π`, damping ratio `−Re s/|s|`.
//!
//! Margins at actuator input `i`, the loop broken there with the other loop closed: inject
//! `w` in place of command `i`, read the controller's command `i` as `r`; the loop transfer
//! is `L(z) = −r/w` (negative-feedback convention, the loop closes with `w = r`), evaluated on
//! `z = e^{jωT}` over 2000 logarithmic frequencies from 0.01 Hz to Nyquist. Gain margin: at
//! each phase crossover (`Im L` changes sign with `Re L < 0`), `−20 log₁₀|L|` dB, the one of
//! smallest magnitude reported (`None` if the phase never crosses −180°: infinite; negative:
//! the loop gain exceeds 1 there, so the loop tolerates a gain *reduction* of that much before
//! it goes unstable — a conditionally stable loop). Phase margin: at each gain crossover (`|L|`
//! crosses 1), the angle between `L` and −1, `|180° + arg L|` wrapped to 0…180°, the smallest
//! reported (`None` if `|L|` never crosses 1). Crossings are located by linear interpolation between
//! grid points.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::design::DesignModel;
use super::eigen::eigenvalues;
use super::state_space::DiscreteLti;
use crate::error::PtsError;

/// One closed-loop pole.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pole {
    /// `|z|` (stable below 1).
    pub magnitude: f64,
    /// `|s|/2π` (Hz).
    pub frequency_hz: f64,
    /// `−Re s / |s|`.
    pub damping_ratio: f64,
}

/// Margins at one actuator input.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Margins {
    /// The input (`F_A1` or `F_A2`).
    pub input: &'static str,
    /// Gain margin (dB); `None`: infinite.
    pub gain_margin_db: Option<f64>,
    /// Frequency of the phase crossover it is taken at (Hz).
    pub phase_crossover_hz: Option<f64>,
    /// Phase margin (degrees); `None`: the loop gain never reaches 1.
    pub phase_margin_deg: Option<f64>,
    /// Frequency of the gain crossover it is taken at (Hz).
    pub gain_crossover_hz: Option<f64>,
}

fn closed_loop_matrix(design: &DesignModel, k: &DiscreteLti) -> DMatrix<f64> {
    let n = design.phi.nrows();
    let m = k.a.nrows();
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&design.phi + &design.gamma * &k.d * &design.c));
    a.view_mut((0, n), (n, m))
        .copy_from(&(&design.gamma * &k.c));
    a.view_mut((n, 0), (m, n)).copy_from(&(&k.b * &design.c));
    a.view_mut((n, n), (m, m)).copy_from(&k.a);
    a
}

/// The sampled closed-loop poles of `controller` on `design`.
pub fn closed_loop_poles(
    design: &DesignModel,
    controller: &DiscreteLti,
) -> Result<Vec<Pole>, PtsError> {
    check_period(design, controller)?;
    let a = closed_loop_matrix(design, controller);
    let t = design.period_s;
    let mut poles: Vec<Pole> = eigenvalues(&a)?
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let s = z.ln() / t;
            let w = s.norm();
            Pole {
                magnitude: z.norm(),
                frequency_hz: w / (2.0 * PI),
                damping_ratio: if w > 0.0 { -s.re / w } else { 1.0 },
            }
        })
        .collect();
    poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    Ok(poles)
}

fn check_period(design: &DesignModel, controller: &DiscreteLti) -> Result<(), PtsError> {
    if (design.period_s - controller.period_s).abs() > 1e-12 * design.period_s {
        return Err(PtsError::Usage(format!(
            "the controller runs at {} s, the design model is sampled at {} s",
            controller.period_s, design.period_s
        )));
    }
    Ok(())
}

/// `L_i(e^{jωT})` for input `i` at `omega` (rad/s).
pub fn loop_transfer(
    design: &DesignModel,
    k: &DiscreteLti,
    input: usize,
    omega: f64,
) -> Result<Complex<f64>, PtsError> {
    let n = design.phi.nrows();
    let m = k.a.nrows();
    // Other loop closed: the controller's outputs with row `input` removed.
    let mut keep = DMatrix::<f64>::identity(2, 2);
    keep[(input, input)] = 0.0;
    let mut a = closed_loop_matrix(design, k);
    let open = &design.gamma * &keep;
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&design.phi + &open * &k.d * &design.c));
    a.view_mut((0, n), (n, m)).copy_from(&(&open * &k.c));
    let bw = DVector::from_fn(
        n + m,
        |r, _| if r < n { design.gamma[(r, input)] } else { 0.0 },
    );
    let mut cr = DVector::zeros(n + m);
    for j in 0..n {
        cr[j] = (k.d.row(input) * design.c.column(j))[(0, 0)];
    }
    for j in 0..m {
        cr[n + j] = k.c[(input, j)];
    }
    let z = Complex::from_polar(1.0, omega * design.period_s);
    let sys = DMatrix::from_fn(n + m, n + m, |r, c| {
        let diag = if r == c { z } else { Complex::new(0.0, 0.0) };
        diag - Complex::new(a[(r, c)], 0.0)
    });
    let rhs = bw.map(|v| Complex::new(v, 0.0));
    let x = sys.lu().solve(&rhs).ok_or_else(|| {
        PtsError::Usage(format!(
            "the loop has a pole on the unit circle at {omega} rad/s"
        ))
    })?;
    let r: Complex<f64> = cr.iter().zip(x.iter()).map(|(c, x)| x * *c).sum();
    Ok(-r)
}

/// Margins at each actuator input.
pub fn margins(design: &DesignModel, k: &DiscreteLti) -> Result<Vec<Margins>, PtsError> {
    check_period(design, k)?;
    let nyquist = 0.5 / design.period_s;
    let n = 2000;
    let freqs: Vec<f64> = (0..n)
        .map(|i| 0.01 * (nyquist * 0.999 / 0.01).powf(i as f64 / (n - 1) as f64))
        .collect();
    let mut result = Vec::new();
    for (input, name) in [(0, "F_A1"), (1, "F_A2")] {
        let l: Vec<Complex<f64>> = freqs
            .iter()
            .map(|f| loop_transfer(design, k, input, 2.0 * PI * f))
            .collect::<Result<_, _>>()?;
        let mut gm: Option<(f64, f64)> = None;
        let mut pm: Option<(f64, f64)> = None;
        for i in 1..n {
            let (a, b) = (l[i - 1], l[i]);
            if (a.im > 0.0) != (b.im > 0.0) {
                let s = a.im / (a.im - b.im);
                let re = a.re + s * (b.re - a.re);
                if re < 0.0 {
                    let g = -20.0 * (-re).log10();
                    let f = freqs[i - 1] + s * (freqs[i] - freqs[i - 1]);
                    if gm.is_none_or(|(old, _)| g.abs() < old.abs()) {
                        gm = Some((g, f));
                    }
                }
            }
            if (a.norm() > 1.0) != (b.norm() > 1.0) {
                let s = (a.norm() - 1.0) / (a.norm() - b.norm());
                let c = a + (b - a) * s;
                let p = 180.0 + c.arg().to_degrees();
                let p = if p > 180.0 { 360.0 - p } else { p };
                let f = freqs[i - 1] + s * (freqs[i] - freqs[i - 1]);
                if pm.is_none_or(|(old, _)| p < old) {
                    pm = Some((p, f));
                }
            }
        }
        result.push(Margins {
            input: name,
            gain_margin_db: gm.map(|g| g.0),
            phase_crossover_hz: gm.map(|g| g.1),
            phase_margin_deg: pm.map(|p| p.0),
            gain_crossover_hz: pm.map(|p| p.1),
        });
    }
    Ok(result)
}

/// The highest actuator bandwidth (Hz) at which `controller` (designed for `design`'s
/// actuators) leaves the sampled design-model loop unstable, scanning 200 logarithmic values
/// from the design bandwidth down to 0.01 Hz and refining the first unstable one by bisection
/// to 0.1 %. `None`: stable over the whole range.
pub fn bandwidth_stability_limit(
    design: &DesignModel,
    controller: &DiscreteLti,
) -> Result<Option<f64>, PtsError> {
    let stable = |bandwidth_hz: f64| -> Result<bool, PtsError> {
        let mut actuator = design.actuator;
        actuator.bandwidth_hz = bandwidth_hz;
        let d = design.with_actuator(actuator)?;
        Ok(closed_loop_poles(&d, controller)?
            .iter()
            .all(|p| p.magnitude < 1.0))
    };
    let top = design.actuator.bandwidth_hz;
    let n = 200;
    let mut previous = top;
    for i in 0..n {
        let b = top * (0.01 / top).powf(f64::from(i) / f64::from(n - 1));
        if !stable(b)? {
            let (mut lo, mut hi) = (b, previous);
            while hi / lo > 1.001 {
                let mid = (lo * hi).sqrt();
                if stable(mid)? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(Some(lo));
        }
        previous = b;
    }
    Ok(None)
}

//! Modal analysis: natural frequencies (Hz), damping ratios and mode shapes, lowest first.
//!
//! [`modes`] takes a state matrix `A` with state `[δy, δẏ]` (as from
//! [`crate::linearize::linearize`]): eigenvalues from nalgebra's Schur-based
//! `complex_eigenvalues`, eigenvectors by complex inverse iteration (nalgebra has no complex
//! eigenvectors for non-symmetric matrices). [`undamped_modes`] solves `K φ = ω² M φ` for
//! symmetric `K` and positive definite `M` by Cholesky and a symmetric eigen-decomposition.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::RuntimeError;

/// One eigenvalue of `A` (one per complex-conjugate pair, the one with `Im λ > 0`).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue `λ = −ζ ω_n ± j ω_d` (1/s).
    pub eigenvalue: Complex<f64>,
    /// Undamped natural frequency `|λ| / 2π` (Hz).
    pub frequency_hz: f64,
    /// Damped frequency `Im λ / 2π` (Hz); zero for a real eigenvalue.
    pub damped_frequency_hz: f64,
    /// Damping ratio `ζ = −Re λ / |λ|` (1 for a decaying real eigenvalue, negative if
    /// unstable, 0 for `λ = 0`).
    pub damping_ratio: f64,
    /// Mode shape in the minimal coordinates (the position part of the eigenvector), scaled so
    /// that its largest component is real and equal to 1.
    pub shape: DVector<Complex<f64>>,
}

/// An undamped normal mode.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalMode {
    /// `ω²` (1/s²); negative for an unstable (buckling) direction.
    pub omega_squared: f64,
    /// Natural frequency `√ω² / 2π` (Hz), zero if `ω² ≤ 0`.
    pub frequency_hz: f64,
    /// Mode shape, scaled so that its largest-magnitude component is +1.
    pub shape: DVector<f64>,
}

fn eigen_error(message: impl Into<String>) -> RuntimeError {
    RuntimeError::Eigen {
        message: message.into(),
    }
}

/// Eigenvector of `a` for eigenvalue `lambda` by inverse iteration.
fn eigenvector(
    a: &DMatrix<f64>,
    lambda: Complex<f64>,
) -> Result<DVector<Complex<f64>>, RuntimeError> {
    let n = a.nrows();
    let shift = lambda + Complex::new(1e-10 * (1.0 + lambda.norm()), 0.0);
    let m = DMatrix::from_fn(n, n, |i, j| {
        let v = Complex::new(a[(i, j)], 0.0);
        if i == j { v - shift } else { v }
    });
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |i, _| {
        Complex::new(1.0 + 0.1 * i as f64, 0.05 * i as f64)
    });
    for _ in 0..4 {
        v = lu
            .solve(&v)
            .ok_or_else(|| eigen_error("inverse iteration hit an exactly singular shift"))?;
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(eigen_error("inverse iteration diverged"));
        }
        v /= Complex::new(norm, 0.0);
    }
    Ok(v)
}

/// Modes of the state matrix `a` (2f × 2f, state `[δy, δẏ]`), sorted by natural frequency.
pub fn modes(a: &DMatrix<f64>) -> Result<Vec<Mode>, RuntimeError> {
    let n = a.nrows();
    if n != a.ncols() || !n.is_multiple_of(2) {
        return Err(eigen_error(format!(
            "the state matrix must be square with even size, got {}×{}",
            a.nrows(),
            a.ncols()
        )));
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(eigen_error("the state matrix has non-finite entries"));
    }
    let f = n / 2;
    let eigenvalues = a.complex_eigenvalues();
    let scale = a.amax().max(1.0);
    let mut out = Vec::new();
    for &lambda in eigenvalues.iter() {
        if lambda.im < -1e-12 * scale {
            continue;
        }
        let lambda = if lambda.im.abs() <= 1e-12 * scale {
            Complex::new(lambda.re, 0.0)
        } else {
            lambda
        };
        let v = eigenvector(a, lambda)?;
        let mut shape = v.rows(0, f).into_owned();
        let (mut best, mut big) = (0, 0.0);
        for (i, s) in shape.iter().enumerate() {
            if s.norm() > big {
                big = s.norm();
                best = i;
            }
        }
        if big > 0.0 {
            let pivot = shape[best];
            shape /= pivot;
        }
        let w = lambda.norm();
        out.push(Mode {
            eigenvalue: lambda,
            frequency_hz: w / (2.0 * std::f64::consts::PI),
            damped_frequency_hz: lambda.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if w > 0.0 { -lambda.re / w } else { 0.0 },
            shape,
        });
    }
    out.sort_by(|p, q| p.frequency_hz.total_cmp(&q.frequency_hz));
    Ok(out)
}

/// What an eigenvalue of the linearized system says about the equilibrium.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// A decaying oscillation (`Re λ < 0`, `Im λ ≠ 0`): a mode with a frequency and a damping
    /// ratio.
    Oscillatory,
    /// A real negative eigenvalue: a motion that creeps back without oscillating (overdamped);
    /// it has a time constant `−1/λ`, not a frequency.
    Overdamped,
    /// `λ ≈ 0`: a direction in which the equilibrium is neutral (a free motion, or a spring
    /// set to zero); small disturbances neither grow nor return.
    Neutral,
    /// `Re λ > 0`: a disturbance in this direction grows; the equilibrium is unstable.
    Unstable,
}

/// Below this `|λ|`, relative to the largest `|λ|` of the system, an eigenvalue counts as zero
/// (and a real part as zero): the eigenvalues of a `2f × 2f` state matrix carry an absolute
/// error of about `ε · max |λ|`, far below `1e-9` of it.
pub const NEGLIGIBLE_EIGENVALUE: f64 = 1e-9;

/// Classify `mode` within a system whose largest `|λ|` is `scale` (1/s).
pub fn mode_kind(mode: &Mode, scale: f64) -> ModeKind {
    let tiny = NEGLIGIBLE_EIGENVALUE * scale.max(f64::MIN_POSITIVE);
    let lambda = mode.eigenvalue;
    if lambda.norm() <= tiny {
        ModeKind::Neutral
    } else if lambda.re > tiny {
        ModeKind::Unstable
    } else if lambda.im == 0.0 {
        ModeKind::Overdamped
    } else {
        ModeKind::Oscillatory
    }
}

/// The largest `|λ|` of `modes` (1/s), the scale [`mode_kind`] judges against.
pub fn eigenvalue_scale(modes: &[Mode]) -> f64 {
    modes
        .iter()
        .fold(0.0, |m, mode| m.max(mode.eigenvalue.norm()))
}

/// The share of each coordinate in `mode`'s shape, `|φ_i|² / Σ |φ_j|²` (sums to 1).
pub fn shape_shares(mode: &Mode) -> Vec<f64> {
    let total: f64 = mode.shape.iter().map(|c| c.norm_sqr()).sum();
    mode.shape
        .iter()
        .map(|c| {
            if total > 0.0 {
                c.norm_sqr() / total
            } else {
                0.0
            }
        })
        .collect()
}

/// The coordinates that make up at least 5 % of `mode`, largest first, as
/// "`beta_1` 48 %, `beta_2` 48 %"; `names[i]` names shape component `i` (a minimal
/// coordinate).
pub fn describe_shape(mode: &Mode, names: &[&str]) -> String {
    let shares = shape_shares(mode);
    let mut order: Vec<usize> = (0..shares.len()).collect();
    order.sort_by(|&a, &b| shares[b].total_cmp(&shares[a]));
    let parts: Vec<String> = order
        .iter()
        .filter(|&&i| shares[i] >= 0.05)
        .map(|&i| {
            let name = names.get(i).copied().unwrap_or("?");
            format!("`{name}` {:.0} %", 100.0 * shares[i])
        })
        .collect();
    parts.join(", ")
}

/// `Ok` if no eigenvalue of `modes` has a positive real part; otherwise
/// [`RuntimeError::UnstableEquilibrium`] listing each growing eigenvalue with the coordinates
/// it moves (`names[i]` names shape component `i`), so that the eigenvalues are not mistaken
/// for modes.
///
/// # Errors
/// [`RuntimeError::UnstableEquilibrium`].
pub fn require_stable(modes: &[Mode], names: &[&str]) -> Result<(), RuntimeError> {
    let scale = eigenvalue_scale(modes);
    let unstable: Vec<String> = modes
        .iter()
        .filter(|m| mode_kind(m, scale) == ModeKind::Unstable)
        .map(|m| {
            let growth = if m.eigenvalue.im == 0.0 {
                format!(
                    "λ = {:.4e} 1/s (real: grows e-fold every {:.3e} s without oscillating)",
                    m.eigenvalue.re,
                    1.0 / m.eigenvalue.re
                )
            } else {
                format!(
                    "λ = {:.4e} ± {:.4e}i 1/s (an oscillation at {:.4} Hz that grows e-fold \
                     every {:.3e} s)",
                    m.eigenvalue.re,
                    m.eigenvalue.im,
                    m.damped_frequency_hz,
                    1.0 / m.eigenvalue.re
                )
            };
            format!("{growth}, moving {}", describe_shape(m, names))
        })
        .collect();
    if unstable.is_empty() {
        Ok(())
    } else {
        Err(RuntimeError::UnstableEquilibrium {
            count: unstable.len(),
            details: unstable.join("; "),
        })
    }
}

/// Undamped modes `K φ = ω² M φ`, lowest first. `K` must be symmetric to `1e-8` relative.
pub fn undamped_modes(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<Vec<NormalMode>, RuntimeError> {
    let n = mass.nrows();
    if mass.shape() != (n, n) || stiffness.shape() != (n, n) {
        return Err(eigen_error(
            "mass and stiffness must be square and of equal size",
        ));
    }
    let asym = (stiffness - stiffness.transpose()).amax();
    if asym > 1e-8 * stiffness.amax().max(f64::MIN_POSITIVE) {
        return Err(eigen_error(format!(
            "the stiffness matrix is not symmetric (|K − Kᵀ| = {asym:e}); use `modes` on the state matrix"
        )));
    }
    let k = 0.5 * (stiffness + stiffness.transpose());
    let chol = mass
        .clone()
        .cholesky()
        .ok_or_else(|| eigen_error("the mass matrix is not positive definite"))?;
    let l = chol.l();
    let l_inv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| eigen_error("the mass matrix is singular"))?;
    let s = &l_inv * &k * l_inv.transpose();
    let s = 0.5 * (&s + s.transpose());
    let eig = s.symmetric_eigen();
    let mut out: Vec<NormalMode> = (0..n)
        .map(|i| {
            let w2 = eig.eigenvalues[i];
            let mut shape = l_inv.transpose() * eig.eigenvectors.column(i);
            let pivot = shape
                .iter()
                .fold(0.0_f64, |b, v| if v.abs() > b.abs() { *v } else { b });
            if pivot != 0.0 {
                shape /= pivot;
            }
            NormalMode {
                omega_squared: w2,
                frequency_hz: w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                shape,
            }
        })
        .collect();
    out.sort_by(|p, q| p.omega_squared.total_cmp(&q.omega_squared));
    Ok(out)
}

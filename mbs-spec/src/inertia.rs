//! Body inertia: the planar scalar `I_yy` or the spatial tensor (six entries or a 3×3
//! matrix), checked for sign, symmetry and positive definiteness at the parameters' values.

use std::ops::Range;

use crate::check::{Allowed, Checker};
use crate::expr::Expr;
use crate::model::Dimension;
use crate::raw::{RawValue, Value};

/// The inertia tensor: a scalar `I_yy` in the plane (zero allowed: a point mass), in space
/// `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` or a symmetric 3×3 matrix, positive definite.
pub(crate) fn inertia(c: &mut Checker<'_>, value: &Value, body: &str) -> Option<[Expr; 6]> {
    let zero = || Expr::ZERO;
    match c.dimension? {
        Dimension::Planar => {
            if let RawValue::List(_) = value.get_ref() {
                c.error(
                    value.span(),
                    "a planar body's `inertia` is the single value I_yy, found an array",
                    Some("write `inertia = 20.0` (kg m², about the CoG)".into()),
                );
                return None;
            }
            let i_yy = c.scalar(value, "`inertia`", Allowed::Parameters)?;
            c.require_sign(
                &i_yy,
                value.span(),
                &format!("the inertia of body `{body}`"),
                true,
            );
            Some([zero(), i_yy, zero(), zero(), zero(), zero()])
        }
        Dimension::Spatial => {
            let tensor = spatial_inertia(c, value)?;
            let values: Option<Vec<f64>> = tensor.iter().map(|e| c.evaluate(e)).collect();
            if let Some(v) = values {
                let (xx, yy, zz, xy, xz, yz) = (v[0], v[1], v[2], v[3], v[4], v[5]);
                // Sylvester's criterion: all leading principal minors positive.
                let minor2 = xx * yy - xy * xy;
                let det =
                    xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
                if v.iter().any(|x| !x.is_finite()) {
                    // Reported by the finiteness check, at the entry.
                } else if !(xx > 0.0 && minor2 > 0.0 && det > 0.0) {
                    c.error(
                        value.span(),
                        format!("the inertia of body `{body}` is not positive definite"),
                        Some("the principal moments must be positive and the products of inertia small enough".into()),
                    );
                } else {
                    let [a, b, big] = principal_moments([xx, yy, zz, xy, xz, yz]);
                    // The moments come out of a closed-form eigen-solve, accurate to a few
                    // ulps of the largest: 1e-9 relative leaves a thin plate (A + B = C
                    // exactly) accepted and flags any real violation.
                    if a + b < big * (1.0 - 1e-9) {
                        c.error(
                            value.span(),
                            format!(
                                "the inertia of body `{body}` violates the triangle inequality: \
                                 principal moments {a:.6e} + {b:.6e} < {big:.6e} kg m²"
                            ),
                            Some(
                                "no rigid body has such a tensor (A + B ≥ C for its principal \
                                 moments A ≤ B ≤ C); check the diagonal and the products of inertia"
                                    .into(),
                            ),
                        );
                    }
                }
            }
            Some(tensor)
        }
    }
}

fn spatial_inertia(c: &mut Checker<'_>, value: &Value) -> Option<[Expr; 6]> {
    let shape_error = |c: &mut Checker<'_>, span: Range<usize>| {
        c.error(
            span,
            "a spatial body's `inertia` is [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3×3 matrix",
            Some("kg m², about the CoG, in the body frame's axes".into()),
        );
        None
    };
    let RawValue::List(items) = value.get_ref() else {
        return shape_error(c, value.span());
    };
    let is_matrix = items.len() == 3
        && items
            .iter()
            .all(|r| matches!(r.get_ref(), RawValue::List(row) if row.len() == 3));
    if is_matrix {
        let mut m: Vec<Vec<Option<Expr>>> = Vec::new();
        for row in items {
            let RawValue::List(row) = row.get_ref() else {
                return None;
            };
            m.push(
                row.iter()
                    .map(|e| c.scalar(e, "`inertia`", Allowed::Parameters))
                    .collect(),
            );
        }
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let (Some(a), Some(b)) = (&m[i][j], &m[j][i]) else {
                continue;
            };
            let (va, vb) = (c.evaluate(a), c.evaluate(b));
            if a != b && va != vb {
                let RawValue::List(row) = items[j].get_ref() else {
                    return None;
                };
                c.error(
                    row[i].span(),
                    "the inertia matrix is not symmetric",
                    Some(format!(
                        "entry ({}, {}) must equal entry ({}, {})",
                        j + 1,
                        i + 1,
                        i + 1,
                        j + 1
                    )),
                );
                return None;
            }
        }
        let take = |i: usize, j: usize| m[i][j].clone();
        return Some([
            take(0, 0)?,
            take(1, 1)?,
            take(2, 2)?,
            take(0, 1)?,
            take(0, 2)?,
            take(1, 2)?,
        ]);
    }
    if items.len() != 6
        || items
            .iter()
            .any(|e| matches!(e.get_ref(), RawValue::List(_)))
    {
        return shape_error(c, value.span());
    }
    let entries: Vec<Option<Expr>> = items
        .iter()
        .map(|e| c.scalar(e, "`inertia`", Allowed::Parameters))
        .collect();
    let entries: Vec<Expr> = entries.into_iter().collect::<Option<_>>()?;
    entries.try_into().ok()
}

/// The eigenvalues, ascending, of the symmetric tensor `[xx, yy, zz, xy, xz, yz]` (its
/// entries): the principal moments of inertia. Closed form (the trigonometric solution of
/// the characteristic cubic, Smith 1961), written out rather than taken from a linear-algebra
/// crate because the spec crate needs only this one 3×3 case.
pub(crate) fn principal_moments([xx, yy, zz, xy, xz, yz]: [f64; 6]) -> [f64; 3] {
    let off = xy * xy + xz * xz + yz * yz;
    if off == 0.0 {
        let mut d = [xx, yy, zz];
        d.sort_by(f64::total_cmp);
        return d;
    }
    let q = (xx + yy + zz) / 3.0;
    let p = (((xx - q).powi(2) + (yy - q).powi(2) + (zz - q).powi(2) + 2.0 * off) / 6.0).sqrt();
    // B = (A − q I) / p; r = det(B) / 2 ∈ [−1, 1] up to rounding.
    let (a, b, c) = ((xx - q) / p, (yy - q) / p, (zz - q) / p);
    let (d, e, f) = (xy / p, xz / p, yz / p);
    let det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let middle = 3.0 * q - largest - smallest;
    [smallest, middle, largest]
}

#[cfg(test)]
mod tests {
    use super::principal_moments;

    /// A rotated diagonal tensor diag(1, 2, 3) (rotation about z by 0.3 rad, then about x
    /// by 0.7 rad, written out): the eigenvalues are 1, 2, 3 to rounding.
    #[test]
    fn principal_moments_of_a_rotated_tensor() {
        let d = [1.0, 2.0, 3.0];
        let (c1, s1, c2, s2) = (0.3f64.cos(), 0.3f64.sin(), 0.7f64.cos(), 0.7f64.sin());
        // R = Rx(0.7) · Rz(0.3)
        let r = [
            [c1, -s1, 0.0],
            [c2 * s1, c2 * c1, -s2],
            [s2 * s1, s2 * c1, c2],
        ];
        let m = |i: usize, j: usize| (0..3).map(|k| r[i][k] * d[k] * r[j][k]).sum::<f64>();
        let e = principal_moments([m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)]);
        for (got, want) in e.iter().zip(d) {
            assert!((got - want).abs() < 1e-14, "{e:?}");
        }
        assert_eq!(
            principal_moments([3.0, 1.0, 2.0, 0.0, 0.0, 0.0]),
            [1.0, 2.0, 3.0]
        );
    }
}

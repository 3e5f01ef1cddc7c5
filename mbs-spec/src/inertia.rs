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
                if !(xx > 0.0 && minor2 > 0.0 && det > 0.0) {
                    c.error(
                        value.span(),
                        format!("the inertia of body `{body}` is not positive definite"),
                        Some("the principal moments must be positive and the products of inertia small enough".into()),
                    );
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

//! The closure fields that need more than a lookup: the closed directions of a point closure
//! restricted to some axes, and the kept length of a distance closure (positive, in metres).

use crate::check::{Allowed, Checker};
use crate::expr::Expr;
use crate::model::{Axis, Dimension};
use crate::raw::{RawDistanceClosure, RawPointClosure};

/// The closed directions of a point closure (`axes`, axes of its `frame`): every axis of the
/// dimension if absent; in the plane only `x` and `z`; each at most once.
pub(crate) fn point_axes(c: &mut Checker<'_>, k: &RawPointClosure) -> Option<Vec<Axis>> {
    let dimension = c.dimension?;
    let Some(list) = &k.axes else {
        return Some(match dimension {
            Dimension::Planar => vec![Axis::X, Axis::Z],
            Dimension::Spatial => vec![Axis::X, Axis::Y, Axis::Z],
        });
    };
    if list.get_ref().is_empty() {
        c.error(list.span(), "`axes` must list at least one axis", None);
        return None;
    }
    let mut axes = Vec::new();
    let mut ok = true;
    for axis in list.get_ref() {
        let parsed = match (axis.get_ref().as_str(), dimension) {
            ("x", _) => Axis::X,
            ("z", _) => Axis::Z,
            ("y", Dimension::Spatial) => Axis::Y,
            ("y", Dimension::Planar) => {
                c.error(
                    axis.span(),
                    "a planar model has no motion along `y`",
                    Some("close `x`, `z` or both".into()),
                );
                ok = false;
                continue;
            }
            (other, _) => {
                c.error(
                    axis.span(),
                    format!("unknown axis `{other}`"),
                    Some("`x`, `y` or `z`".into()),
                );
                ok = false;
                continue;
            }
        };
        if axes.contains(&parsed) {
            c.error(
                axis.span(),
                format!(
                    "axis `{}` is listed twice in closure `{}`",
                    axis.get_ref(),
                    k.name.get_ref()
                ),
                None,
            );
            ok = false;
            continue;
        }
        axes.push(parsed);
    }
    ok.then_some(axes)
}

/// The kept length of a distance closure: parameters only, positive at the spec values.
pub(crate) fn distance_length(c: &mut Checker<'_>, k: &RawDistanceClosure) -> Option<Expr> {
    let length = c.scalar(&k.length, "`length`", Allowed::Parameters)?;
    c.require_sign(
        &length,
        k.length.span(),
        &format!("the length of closure `{}`", k.name.get_ref()),
        false,
    );
    Some(length)
}

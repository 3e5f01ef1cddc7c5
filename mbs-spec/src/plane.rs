//! The plane of a planar model (`plane` in `[model]`): `"xz"` (the default, the paper's: z up,
//! angles about +y, turning +x toward −z) or `"xy"` (the textbook's: y up, angles about +z,
//! counter-clockwise, turning +x toward +y).
//!
//! The checked model is always stored in the x–z form (see `model.rs`). An x–y spec is
//! translated to it right after the joint shorthands are expanded, on the raw spec, so every
//! later check and both derivations see one convention:
//! - vectors `[x, y]` are stored as `[x, 0, y]` (the spec's y is the model's z; no sign change);
//! - slides along `y` become slides along the model's `z`;
//! - a rotation by θ about `z` (counter-clockwise) becomes a rotation by `−θ` about the model's
//!   `y` (which turns +x toward −z, so `R_y(−θ)` turns +x toward +z, the spec's +y);
//! - a torque `T` about `z` (counter-clockwise positive) becomes `−T` about `y`;
//! - rotation closures about `z` constrain the model's `y`; point closures along `y`, the
//!   model's `z`.
//!
//! Coordinates keep their values and signs (an angle coordinate is the counter-clockwise
//! angle); outputs `[x, z]` of the model are the spec's `[x, y]`.

use toml::Spanned;

use crate::check::Checker;
use crate::raw::{Name, RawClosure, RawLoad, RawSpec, RawValue, Value};

/// Whether the spec declares `plane = "xy"`; reports a bad `plane`.
pub(crate) fn is_xy(c: &mut Checker<'_>, raw: &RawSpec) -> bool {
    let Some(model) = &raw.model else {
        return false;
    };
    let Some(plane) = &model.plane else {
        return false;
    };
    let planar = model.dimension.get_ref() == "planar";
    match plane.get_ref().as_str() {
        "xz" | "xy" if !planar => {
            c.error(
                plane.span(),
                "`plane` is for planar models",
                Some("remove it, or use `dimension = \"planar\"`".into()),
            );
            false
        }
        "xz" => false,
        "xy" => true,
        other => {
            c.error(
                plane.span(),
                format!("unknown plane `{other}`"),
                Some(
                    "`xz` (z up, angles turn +x toward −z) or `xy` (y up, counter-clockwise)"
                        .into(),
                ),
            );
            false
        }
    }
}

/// Translate an x–y spec (joints already expanded) into the x–z form.
pub(crate) fn to_xz(c: &mut Checker<'_>, raw: &mut RawSpec) {
    for frame in &mut raw.frames {
        for (axis, _) in &mut frame.slides {
            slide_axis(c, axis);
        }
        for rotation in &mut frame.rotations {
            let rotation = rotation.get_mut();
            if rotation_axis(c, &mut rotation.axis) {
                negate(&mut rotation.angle);
            }
        }
    }
    for load in &mut raw.loads {
        if let RawLoad::Torque(t) = load {
            negate(&mut t.components);
        }
    }
    for closure in &mut raw.closures {
        match closure {
            RawClosure::Rotation(k) => {
                if let Some(axes) = &mut k.axes {
                    for axis in axes.get_mut() {
                        rotation_axis(c, axis);
                    }
                }
            }
            RawClosure::Point(k) => {
                if let Some(axes) = &mut k.axes {
                    for axis in axes.get_mut() {
                        slide_axis(c, axis);
                    }
                }
            }
            RawClosure::Distance(_) => {}
        }
    }
}

/// `x` stays, `y` becomes the model's `z`, `z` is an error; anything else is left for the
/// later checks to report.
fn slide_axis(c: &mut Checker<'_>, axis: &mut Name) {
    match axis.get_ref().as_str() {
        "y" => *axis = Spanned::new(axis.span(), "z".to_owned()),
        "z" => {
            c.error(
                axis.span(),
                "an x–y model has no motion along `z`",
                Some("slide along `x` or `y`".into()),
            );
            // Keep it readable for the later checks without a second report.
            *axis = Spanned::new(axis.span(), "x".to_owned());
        }
        _ => {}
    }
}

/// `z` becomes the model's `y` (returns `true`: the angle changes sign); `x` and `y` are
/// errors; anything else is left for the later checks.
fn rotation_axis(c: &mut Checker<'_>, axis: &mut Name) -> bool {
    match axis.get_ref().as_str() {
        "z" => {
            *axis = Spanned::new(axis.span(), "y".to_owned());
            true
        }
        "x" | "y" => {
            c.error(
                axis.span(),
                format!(
                    "an x–y model rotates only about `z`, found `{}`",
                    axis.get_ref()
                ),
                Some("use `dimension = \"spatial\"` for rotations about x or y".into()),
            );
            *axis = Spanned::new(axis.span(), "y".to_owned());
            false
        }
        _ => false,
    }
}

/// `v` ↦ `−v` for a number or an expression; a list is left for the later checks.
fn negate(value: &mut Value) {
    let span = value.span();
    let negated = match value.get_ref() {
        RawValue::Number(v) => RawValue::Number(-v),
        RawValue::Text(text) => RawValue::Text(format!("-({text})")),
        RawValue::List(_) => return,
    };
    *value = Spanned::new(span, negated);
}

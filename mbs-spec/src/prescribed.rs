//! Prescribed (rheonomic) coordinates: `[[coordinates]]` entries with `prescribed = "…"`, a
//! motion given as a function of time rather than computed (a road under a tyre, a shaking
//! table, a driven crank angle).
//!
//! ```toml
//! [[coordinates]]
//! name = "z_base"
//! kind = "translational"
//! prescribed = "A*sin(2*pi*f*t)"        # m; parameters and `t`
//!
//! [[coordinates]]
//! name = "z_road"
//! kind = "translational"
//! prescribed = "z_r"                    # inputs too, with both derivatives given:
//! prescribed_velocity = "zd_r"          # m/s
//! prescribed_acceleration = "zdd_r"     # m/s²
//! ```
//!
//! Such a coordinate is not a state: [`split`] moves it out of the coordinate list before
//! validation (so a free coordinate's index stays its `y^b` index), and validation puts it
//! into [`crate::Model::prescribed`]. Its expression may use parameters and `t`; inputs only
//! when `prescribed_velocity` and `prescribed_acceleration` are both given (the derivative of
//! an input is not known otherwise). It may not be `minimal` (it is not an unknown) nor have a
//! `reference` (its value is its expression), and only frame placements may mention it. A
//! closure on a frame it moves makes the closing conditions depend on time (`c(y^b, t)`, a
//! crank driven at a given angle), and on the inputs for a motion given by inputs
//! (`c(y^b, u, t)`: a crank turned by a motor's commanded angle; the loop closures solve it at
//! the step's inputs). Outputs on frames it moves depend on `t` and `u`.

use crate::check::{Allowed, Checker, Namespace, SymbolRef};
use crate::model::{CoordinateKind, Model, PrescribedCoordinate};
use crate::raw::RawSpec;
use crate::{Expr, Symbol};

/// Move the `[[coordinates]]` entries that set any `prescribed…` field into
/// [`RawSpec::prescribed`], keeping both lists in spec order.
pub(crate) fn split(raw: &mut RawSpec) {
    let (prescribed, free): (Vec<_>, Vec<_>) = std::mem::take(&mut raw.coordinates)
        .into_iter()
        .partition(|q| {
            q.prescribed.is_some()
                || q.prescribed_velocity.is_some()
                || q.prescribed_acceleration.is_some()
        });
    raw.coordinates = free;
    raw.prescribed = prescribed;
}

/// Put the prescribed coordinates into the expression namespace.
pub(crate) fn declare(c: &mut Checker<'_>, raw: &RawSpec, symbols: &mut Namespace<SymbolRef>) {
    for (j, q) in raw.prescribed.iter().enumerate() {
        c.declare(symbols, &q.name, SymbolRef::Prescribed(j));
    }
}

/// Check each prescribed coordinate's own fields and resolve its motion.
pub(crate) fn prescribed(c: &mut Checker<'_>, raw: &RawSpec) -> Option<Vec<PrescribedCoordinate>> {
    let mut result = Vec::new();
    let mut ok = true;
    for q in &raw.prescribed {
        let name = q.name.get_ref();
        let kind = match q.kind.get_ref().as_str() {
            "translational" => Some(CoordinateKind::Translational),
            "rotational" => Some(CoordinateKind::Rotational),
            other => {
                c.error(
                    q.kind.span(),
                    format!("unknown coordinate kind `{other}`"),
                    Some("`translational` (metres) or `rotational` (radians)".into()),
                );
                None
            }
        };
        if let Some(minimal) = &q.minimal {
            c.error(
                minimal.span(),
                format!("prescribed coordinate `{name}` cannot be `minimal`"),
                Some(
                    "its motion is given, so it is not one of the unknowns; remove `minimal`"
                        .into(),
                ),
            );
            ok = false;
        }
        if let Some(reference) = &q.reference {
            c.error(
                reference.span(),
                format!("prescribed coordinate `{name}` takes no `reference`"),
                Some("its value at every time is its `prescribed` expression".into()),
            );
            ok = false;
        }
        let Some(motion) = &q.prescribed else {
            c.error(
                q.name.span(),
                format!("coordinate `{name}` gives a prescribed derivative but no `prescribed`"),
                Some("add `prescribed = \"…\"`, its value as a function of `t`".into()),
            );
            ok = false;
            continue;
        };
        let position = c.scalar(motion, "`prescribed`", Allowed::Motion);
        let derivatives = match (&q.prescribed_velocity, &q.prescribed_acceleration) {
            (None, None) => None,
            (Some(v), Some(a)) => {
                let v = c.scalar(v, "`prescribed_velocity`", Allowed::Motion);
                let a = c.scalar(a, "`prescribed_acceleration`", Allowed::Motion);
                match (v, a) {
                    (Some(v), Some(a)) => Some(Some([v, a])),
                    _ => None,
                }
            }
            (Some(one), None) | (None, Some(one)) => {
                c.error(
                    one.span(),
                    format!(
                        "prescribed coordinate `{name}` needs both `prescribed_velocity` and \
                         `prescribed_acceleration`, or neither"
                    ),
                    Some("without them both derivatives are derived from `prescribed`".into()),
                );
                None
            }
        };
        let given = q.prescribed_velocity.is_some() || q.prescribed_acceleration.is_some();
        if let (Some(position), false) = (&position, given)
            && uses_input(position)
        {
            c.error(
                motion.span(),
                format!(
                    "prescribed coordinate `{name}` uses an input, whose derivative is not known"
                ),
                Some(
                    "give `prescribed_velocity` and `prescribed_acceleration` too (inputs with \
                     the first and second derivative), or write the motion in `t` and parameters"
                        .into(),
                ),
            );
            ok = false;
        }
        match (kind, position, derivatives, given) {
            (Some(kind), Some(position), derivatives, _) if !given || derivatives.is_some() => {
                result.push(PrescribedCoordinate {
                    name: name.clone(),
                    kind,
                    position,
                    derivatives: derivatives.flatten(),
                });
            }
            _ => ok = false,
        }
    }
    ok.then_some(result)
}

fn uses_input(e: &Expr) -> bool {
    let mut found = false;
    e.for_each_symbol(&mut |s| found |= matches!(s, Symbol::Input(_)));
    found
}

/// Checks that need the whole model: every prescribed coordinate moves a frame, and no
/// bushing sits on a frame one moves.
pub(crate) fn check_use(c: &mut Checker<'_>, raw: &RawSpec, model: &Model) {
    if model.prescribed.is_empty() {
        return;
    }
    let mut used = vec![false; model.prescribed.len()];
    for f in &model.frames {
        let mut note = |s: Symbol| {
            if let Symbol::Prescribed(p) = s {
                used[p.0] = true;
            }
        };
        f.translation
            .iter()
            .for_each(|e| e.for_each_symbol(&mut note));
        (f.rotations.iter()).for_each(|r| r.angle.for_each_symbol(&mut note));
    }
    for (q, used) in raw.prescribed.iter().zip(&used) {
        if !used {
            c.error(
                q.name.span(),
                format!(
                    "prescribed coordinate `{}` does not move any frame",
                    q.name.get_ref()
                ),
                Some("use it in a frame's `translation` or `rotations`, or remove it".into()),
            );
        }
    }
    let moved = model.frames_moved_by_prescribed();
    for coupling in &model.couplings {
        let crate::Coupling::Bushing {
            name, a, b, axes, ..
        } = coupling
        else {
            continue;
        };
        if moved[a.0] || moved[b.0] || moved[axes.0] {
            let span = raw.couplings.iter().find_map(|r| match r {
                crate::raw::RawCoupling::Bushing(k) if k.name.get_ref() == name => {
                    Some(k.name.span())
                }
                _ => None,
            });
            c.error(
                span.unwrap_or(0..0),
                format!("bushing `{name}` is on a frame that a prescribed coordinate moves"),
                Some(
                    "not supported yet; a `spring` between two points may connect a prescribed \
                     frame"
                        .into(),
                ),
            );
        }
    }
    // Closures may move with a motion of `t`, parameters and inputs (a driven crank, a crank
    // turned by a motor's commanded angle): `c(y^b, u, t)`, closed at the step's inputs.
}

//! Checks on the finished model for specs that are well-formed but cannot run, or do not do
//! what they say: parameters and inputs nothing uses, coordinates that move no mass (the mass
//! matrix has a zero row), and point-to-point springs of zero length. Each is located at the
//! spec text it is about; an error where the run cannot start, a warning otherwise.

use std::collections::BTreeSet;

use crate::check::Checker;
use crate::expr::{Expr, Symbol};
use crate::model::*;
use crate::raw::{RawCoupling, RawSpec};

/// Run every check of this module on a model built from `raw`.
pub(crate) fn check(c: &mut Checker<'_>, raw: &RawSpec, model: &Model) {
    unused_symbols(c, raw, model);
    coordinates_moving_no_mass(c, raw, model);
    zero_length_springs(c, raw, model);
}

/// Every expression of the model outside the parameter definitions.
fn model_expressions(model: &Model) -> Vec<&Expr> {
    let mut all: Vec<&Expr> = model.gravity.iter().collect();
    for f in &model.frames {
        all.extend(f.translation.iter());
        all.extend(f.rotations.iter().map(|r| &r.angle));
    }
    for p in &model.prescribed {
        all.push(&p.position);
        all.extend(p.derivatives.iter().flatten());
    }
    for b in &model.bodies {
        all.push(&b.mass);
        all.extend(b.cog.iter());
        all.extend(b.inertia.iter());
    }
    for p in &model.points {
        all.extend(p.position.iter());
    }
    for k in &model.couplings {
        match k {
            Coupling::PointToPoint {
                stiffness,
                damping,
                free_length,
                ..
            } => all.extend([stiffness, damping, free_length]),
            Coupling::Bushing {
                translational_stiffness,
                translational_damping,
                rotational_stiffness,
                rotational_damping,
                ..
            } => {
                for v in [
                    translational_stiffness,
                    translational_damping,
                    rotational_stiffness,
                    rotational_damping,
                ] {
                    all.extend(v.iter());
                }
            }
            Coupling::OnCoordinate {
                stiffness,
                damping,
                free_value,
                ..
            } => all.extend([stiffness, damping, free_value]),
        }
    }
    for l in &model.loads {
        match l {
            Load::Force { components, .. } | Load::Torque { components, .. } => {
                all.extend(components.iter());
            }
        }
    }
    for k in &model.closures {
        if let Closure::Distance { length, .. } = k {
            all.push(length);
        }
    }
    all
}

/// Parameters no field uses (directly, or through a used derived parameter) and inputs no
/// load uses: warnings at their names. The model runs; the value simply has no effect.
fn unused_symbols(c: &mut Checker<'_>, raw: &RawSpec, model: &Model) {
    let n = model.parameters.len();
    let mut used_parameters = vec![false; n];
    let mut used_inputs = BTreeSet::new();
    let mut note = |s: Symbol, used: &mut Vec<bool>| match s {
        Symbol::Parameter(p) => used[p.0] = true,
        Symbol::Input(u) => {
            used_inputs.insert(u.0);
        }
        Symbol::Coordinate(_)
        | Symbol::Velocity(_)
        | Symbol::Time
        | Symbol::Prescribed(_)
        | Symbol::Kinematic(_) => {}
    };
    for e in model_expressions(model) {
        e.for_each_symbol(&mut |s| note(s, &mut used_parameters));
    }
    // The model keeps the coordinates' references as numbers only: their parameters are
    // read from the raw text.
    for q in &raw.coordinates {
        if let Some(reference) = &q.reference {
            mark_raw_parameters(c, reference, &mut used_parameters);
        }
    }
    // Dependencies first in `model.parameters`: walk backwards, so a used derived
    // parameter marks what it is defined from before those are looked at.
    for i in (0..n).rev() {
        if let (true, ParameterDefinition::Derived(definition)) =
            (used_parameters[i], &model.parameters[i].definition)
        {
            definition.for_each_symbol(&mut |s| {
                if let Symbol::Parameter(p) = s {
                    used_parameters[p.0] = true;
                }
            });
        }
    }
    for (spec_index, p) in raw.parameters.iter().enumerate() {
        let final_index = c.parameter_order[spec_index];
        if !used_parameters[final_index] {
            c.warning(
                p.name.span(),
                format!("parameter `{}` is not used", p.name.get_ref()),
                Some("use it in a field, or remove it".into()),
            );
        }
    }
    for (i, u) in raw.inputs.iter().enumerate() {
        if !used_inputs.contains(&i) {
            c.warning(
                u.span(),
                format!("input `{}` is not used by any load", u.get_ref()),
                Some("use it in a load's `components`, or remove it".into()),
            );
        }
    }
}

/// Mark the parameters a raw parameter-only field mentions (by name).
fn mark_raw_parameters(c: &Checker<'_>, value: &crate::raw::Value, used: &mut [bool]) {
    let crate::raw::RawValue::Text(text) = value.get_ref() else {
        return;
    };
    // Names are identifiers; anything else in the text is an operator, number or bracket.
    for name in text.split(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_')) {
        if let Some(crate::check::SymbolRef::Parameter(i)) = c.symbols.get(name)
            && let Some(&j) = c.parameter_order.get(i)
        {
            used[j] = true;
        }
    }
}

/// The value of a parameter-only expression at the spec values; `None` if it depends on
/// anything else.
fn value(model: &Model, e: &Expr) -> Option<f64> {
    let mut parameters_only = true;
    e.for_each_symbol(&mut |s| parameters_only &= matches!(s, Symbol::Parameter(_)));
    parameters_only.then(|| {
        e.eval(&|s| match s {
            Symbol::Parameter(p) => model.parameters[p.0].value,
            _ => f64::NAN,
        })
    })
}

/// Whether an expression is zero at the spec values (not if it depends on coordinates).
fn is_zero(model: &Model, e: &Expr) -> bool {
    value(model, e) == Some(0.0)
}

/// The coordinates an expression mentions.
fn coordinates_of(e: &Expr, out: &mut BTreeSet<usize>) {
    e.for_each_symbol(&mut |s| {
        if let Symbol::Coordinate(q) = s {
            out.insert(q.0);
        }
    });
}

/// A coordinate moves mass if some body's centre of gravity moves with it, or some body
/// with non-zero inertia turns with it. Checked exactly for the cases where it does not:
/// the coordinate only enters rotations, and every body below such a rotation is a point
/// mass (zero inertia) sitting at the rotation's centre (zero translations below it, zero
/// `cog`). Then the mass matrix has a zero row and column: without closures the run cannot
/// start (an error); with closures the reduced mass matrix may still be regular (a warning).
fn coordinates_moving_no_mass(c: &mut Checker<'_>, raw: &RawSpec, model: &Model) {
    let frames = &model.frames;
    let mut moves_mass = vec![false; model.coordinates.len()];
    for b in &model.bodies {
        let turning_matters = !b.inertia.iter().all(|e| is_zero(model, e))
            || !b.cog.iter().all(|e| is_zero(model, e));
        // Walk from the body's frame to the world; `offset` is whether some translation
        // between the current frame and the body is non-zero (the body sits off the
        // current frame's origin).
        let mut offset = turning_matters;
        let mut frame = Some(b.frame);
        while let Some(FrameId(f)) = frame {
            let Some(fr) = frames.get(f) else { break };
            let mut turned = BTreeSet::new();
            for r in &fr.rotations {
                coordinates_of(&r.angle, &mut turned);
            }
            if offset {
                for q in turned {
                    moves_mass[q] = true;
                }
            }
            let mut shifted = BTreeSet::new();
            for t in &fr.translation {
                coordinates_of(t, &mut shifted);
            }
            for q in shifted {
                moves_mass[q] = true;
            }
            if !fr.translation.iter().all(|e| is_zero(model, e)) {
                offset = true;
            }
            frame = fr.parent;
        }
    }
    let open_loop = model.closures.is_empty();
    for (i, q) in raw.coordinates.iter().enumerate() {
        if moves_mass.get(i) != Some(&false) {
            continue;
        }
        let message = format!(
            "coordinate `{}` moves no mass: it only turns point masses about their own \
             centre of gravity, so the mass matrix is singular",
            q.name.get_ref()
        );
        let hint = Some(
            "give the turning body an `inertia` (kg m²) or a `cog` off the rotation axis, or \
             remove the coordinate"
                .to_owned(),
        );
        if open_loop {
            c.error(q.name.span(), message, hint);
        } else {
            c.warning(q.name.span(), message, hint);
        }
    }
}

/// Point-to-point springs whose length is zero: both points on one frame at one position
/// (the length is always zero, the force direction never defined: an error); on one frame
/// elsewhere (the spring never deforms: a warning); on different frames with free length
/// zero (the direction is undefined, the force NaN, whenever the points meet: a warning).
fn zero_length_springs(c: &mut Checker<'_>, raw: &RawSpec, model: &Model) {
    let raw_springs = raw.couplings.iter().filter_map(|k| match k {
        RawCoupling::PointToPoint(k) => Some(k),
        _ => None,
    });
    let springs = model.couplings.iter().filter_map(|k| match k {
        Coupling::PointToPoint {
            name,
            a,
            b,
            free_length,
            ..
        } => Some((name, *a, *b, free_length)),
        _ => None,
    });
    for (raw_spring, (name, a, b, free_length)) in raw_springs.zip(springs) {
        let (Some(pa), Some(pb)) = (model.points.get(a.0), model.points.get(b.0)) else {
            continue;
        };
        let same_place = pa.position.iter().zip(&pb.position).all(
            |(x, y)| matches!((value(model, x), value(model, y)), (Some(u), Some(v)) if u == v),
        );
        if pa.frame == pb.frame && same_place {
            c.error(
                raw_spring.b.span(),
                format!(
                    "coupling `{name}` joins two points at the same place on one frame: its \
                     length is always zero and its direction undefined"
                ),
                Some("use a `bushing` for a spring without length".into()),
            );
        } else if pa.frame == pb.frame {
            c.warning(
                raw_spring.b.span(),
                format!("coupling `{name}` joins two points of one frame: it never deforms"),
                Some("attach `a` and `b` to points on different frames".into()),
            );
        } else if is_zero(model, free_length) {
            let span = raw_spring
                .free_length
                .as_ref()
                .map_or(raw_spring.name.span(), |v| v.span());
            c.warning(
                span,
                format!(
                    "coupling `{name}` has free length 0: its direction, and so its force, is \
                     undefined (NaN) whenever its points meet"
                ),
                Some(
                    "give it a positive `free_length` (m), or use a `bushing` for a spring \
                     without length"
                        .into(),
                ),
            );
        }
    }
}

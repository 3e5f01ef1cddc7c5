//! Validation, part two: the elements placed on frames (bodies, points, couplings, loads,
//! closures, outputs), with their numeric checks (positive mass, positive definite inertia,
//! non-negative spring constants) at the parameters' spec values.

use std::ops::Range;

use crate::check::{Allowed, Checker, Deflects, Namespace, SymbolRef};
use crate::expr::{CoordinateId, Expr};
use crate::model::*;
use crate::raw::*;
use crate::validate::FrameNames;

/// The checked elements; each list is complete or the whole is `None`.
pub(crate) struct Elements {
    pub bodies: Vec<Body>,
    pub points: Vec<Point>,
    pub couplings: Vec<Coupling>,
    pub loads: Vec<Load>,
    pub closures: Vec<Closure>,
    pub outputs: Vec<Output>,
}

/// Name lookups shared by the element checks.
struct Lookup<'a> {
    frames: &'a FrameNames,
    broken_frames: &'a [String],
    points: Namespace<PointId>,
    broken_points: &'a [String],
}

impl Lookup<'_> {
    fn frame(&self, c: &mut Checker<'_>, name: &Name) -> Option<FrameId> {
        c.reference(self.frames, self.broken_frames, name).flatten()
    }

    fn optional_frame(
        &self,
        c: &mut Checker<'_>,
        name: Option<&Name>,
        default: Option<FrameId>,
    ) -> Option<FrameId> {
        match name {
            Some(name) => self.frame(c, name),
            None => default,
        }
    }

    fn point(&self, c: &mut Checker<'_>, name: &Name) -> Option<PointId> {
        c.reference(&self.points, self.broken_points, name)
    }
}

/// Check every element; `None` if any of them is broken.
pub(crate) fn elements(
    c: &mut Checker<'_>,
    raw: &RawSpec,
    frames: &FrameNames,
    broken_frames: &[String],
    broken_points: &[String],
) -> Option<Elements> {
    let mut lookup = Lookup {
        frames,
        broken_frames,
        points: Namespace::new("point"),
        broken_points,
    };
    let mut points = Vec::new();
    let mut points_ok = true;
    for (i, p) in raw.points.iter().enumerate() {
        c.declare(&mut lookup.points, &p.name, PointId(i));
        let frame = lookup.frame(c, &p.frame);
        let position = c.vector(p.position.as_ref(), "`position`", Allowed::Parameters);
        match (frame, position) {
            (Some(frame), Some(position)) => points.push(Point {
                name: p.name.get_ref().clone(),
                frame,
                position,
            }),
            _ => points_ok = false,
        }
    }
    kinematic_names(c, raw, broken_points);
    let bodies = collect(c, &lookup, &raw.bodies, body, |b| &b.name, "body");
    let couplings = collect(
        c,
        &lookup,
        &raw.couplings,
        coupling,
        coupling_name,
        "coupling",
    );
    let loads = collect(c, &lookup, &raw.loads, load, load_name, "load");
    let closures = collect(c, &lookup, &raw.closures, closure, closure_name, "closure");
    let outputs = collect(c, &lookup, &raw.outputs, output, |o| &o.name, "output");
    Some(Elements {
        bodies: bodies?,
        points: points_ok.then_some(points)?,
        couplings: couplings?,
        loads: loads?,
        closures: closures?,
        outputs: outputs?,
    })
}

/// The couplings and points the kinematic quantities of load components may name
/// (`deflection(s)`, `position_z(P)`); duplicates are reported where the elements are.
fn kinematic_names(c: &mut Checker<'_>, raw: &RawSpec, broken_points: &[String]) {
    let spatial = c.dimension == Some(Dimension::Spatial);
    let xy = c.xy;
    let names = &mut c.kinematic_names;
    for (i, k) in raw.couplings.iter().enumerate() {
        let deflects = match k {
            RawCoupling::PointToPoint(_) | RawCoupling::OnCoordinate(_) => Deflects::Scalar,
            RawCoupling::Bushing(_) => Deflects::Several("a bushing"),
            RawCoupling::Rotational(_) if spatial => {
                Deflects::Several("a spatial rotational coupling")
            }
            RawCoupling::Rotational(_) if xy => Deflects::Negated,
            RawCoupling::Rotational(_) => Deflects::Scalar,
        };
        (names.couplings)
            .entry(coupling_name(k).get_ref().clone())
            .or_insert((i, deflects));
    }
    for (i, p) in raw.points.iter().enumerate() {
        names.points.entry(p.name.get_ref().clone()).or_insert(i);
    }
    names.broken.extend(broken_points.iter().cloned());
    let elements = raw.broken.iter().filter(|(n, _)| *n == "element");
    names.broken.extend(elements.map(|(_, name)| name.clone()));
}

/// Check every element of a section and its name (valid, unique within the section).
fn collect<R, T>(
    c: &mut Checker<'_>,
    lookup: &Lookup<'_>,
    raw: &[R],
    check: fn(&mut Checker<'_>, &Lookup<'_>, &R) -> Option<T>,
    name: fn(&R) -> &Name,
    kind: &'static str,
) -> Option<Vec<T>> {
    let checked: Vec<Option<T>> = raw.iter().map(|r| check(c, lookup, r)).collect();
    let mut names: Namespace<()> = Namespace::new(kind);
    for r in raw {
        c.declare(&mut names, name(r), ());
    }
    checked.into_iter().collect()
}

fn coupling_name(k: &RawCoupling) -> &Name {
    match k {
        RawCoupling::PointToPoint(k) => &k.name,
        RawCoupling::Bushing(k) => &k.name,
        RawCoupling::Rotational(k) => &k.name,
        RawCoupling::OnCoordinate(k) => &k.name,
    }
}

fn load_name(l: &RawLoad) -> &Name {
    match l {
        RawLoad::Force(l) => &l.name,
        RawLoad::Torque(l) => &l.name,
    }
}

fn closure_name(k: &RawClosure) -> &Name {
    match k {
        RawClosure::Point(k) => &k.name,
        RawClosure::Rotation(k) => &k.name,
        RawClosure::Distance(k) => &k.name,
    }
}

fn body(c: &mut Checker<'_>, lookup: &Lookup<'_>, b: &RawBody) -> Option<Body> {
    let name = b.name.get_ref();
    let frame = lookup.frame(c, &b.frame);
    let mass = c.scalar(&b.mass, "`mass`", Allowed::Parameters);
    if let Some(mass) = &mass {
        c.require_sign(
            mass,
            b.mass.span(),
            &format!("the mass of body `{name}`"),
            false,
        );
    }
    let inertia = crate::inertia::inertia(c, &b.inertia, name);
    let cog = c.vector(b.cog.as_ref(), "`cog`", Allowed::Parameters);
    Some(Body {
        name: name.clone(),
        frame: frame?,
        mass: mass?,
        cog: cog?,
        inertia: inertia?,
    })
}

/// A stiffness or damping expression that must not be negative.
fn constant(
    c: &mut Checker<'_>,
    value: Option<&Value>,
    field: &str,
    element: &str,
) -> Option<Expr> {
    let expr = c.scalar_or_zero(value, field, Allowed::Parameters)?;
    if let Some(value) = value {
        c.require_sign(
            &expr,
            value.span(),
            &format!("{field} of `{element}`"),
            true,
        );
    }
    Some(expr)
}

/// Per-axis constants (vector or rotational), each non-negative.
fn constants(
    c: &mut Checker<'_>,
    value: Option<&Value>,
    field: &str,
    element: &str,
    rotational: bool,
) -> Option<[Expr; 3]> {
    let exprs = if rotational {
        c.rotational(value, field, Allowed::Parameters)?
    } else {
        c.vector(value, field, Allowed::Parameters)?
    };
    if let Some(value) = value {
        for e in &exprs {
            c.require_sign(e, value.span(), &format!("{field} of `{element}`"), true);
        }
    }
    Some(exprs)
}

fn distinct<T: PartialEq>(
    c: &mut Checker<'_>,
    a: Option<T>,
    b: Option<T>,
    span: Range<usize>,
    what: &str,
) {
    if a.is_some() && a == b {
        c.error(
            span,
            format!("{what} joins an element to itself"),
            Some("`a` and `b` must differ".into()),
        );
    }
}

fn coupling(c: &mut Checker<'_>, lookup: &Lookup<'_>, k: &RawCoupling) -> Option<Coupling> {
    match k {
        RawCoupling::PointToPoint(k) => {
            let name = k.name.get_ref();
            let (a, b) = (lookup.point(c, &k.a), lookup.point(c, &k.b));
            distinct(c, a, b, k.b.span(), &format!("coupling `{name}`"));
            let stiffness = constant(c, Some(&k.stiffness), "`stiffness`", name);
            let damping = constant(c, k.damping.as_ref(), "`damping`", name);
            let free_length = constant(c, k.free_length.as_ref(), "`free_length`", name);
            Some(Coupling::PointToPoint {
                name: name.clone(),
                a: a?,
                b: b?,
                stiffness: stiffness?,
                damping: damping?,
                free_length: free_length?,
            })
        }
        RawCoupling::Bushing(k) => {
            let name = k.name.get_ref();
            let (a, b) = (lookup.frame(c, &k.a), lookup.frame(c, &k.b));
            distinct(c, a, b, k.b.span(), &format!("coupling `{name}`"));
            let axes = lookup.optional_frame(c, k.axes.as_ref(), a);
            let ts = constants(
                c,
                k.translational_stiffness.as_ref(),
                "`translational_stiffness`",
                name,
                false,
            );
            let td = constants(
                c,
                k.translational_damping.as_ref(),
                "`translational_damping`",
                name,
                false,
            );
            let rs = constants(
                c,
                k.rotational_stiffness.as_ref(),
                "`rotational_stiffness`",
                name,
                true,
            );
            let rd = constants(
                c,
                k.rotational_damping.as_ref(),
                "`rotational_damping`",
                name,
                true,
            );
            Some(Coupling::Bushing {
                name: name.clone(),
                a: a?,
                b: b?,
                axes: axes?,
                translational_stiffness: ts?,
                translational_damping: td?,
                rotational_stiffness: rs?,
                rotational_damping: rd?,
            })
        }
        RawCoupling::Rotational(k) => {
            let name = k.name.get_ref();
            let (a, b) = (lookup.frame(c, &k.a), lookup.frame(c, &k.b));
            distinct(c, a, b, k.b.span(), &format!("coupling `{name}`"));
            let axes = lookup.optional_frame(c, k.axes.as_ref(), a);
            let rs = constants(c, Some(&k.stiffness), "`stiffness`", name, true);
            let rd = constants(c, k.damping.as_ref(), "`damping`", name, true);
            let zeros = || [Expr::ZERO, Expr::ZERO, Expr::ZERO];
            Some(Coupling::Bushing {
                name: name.clone(),
                a: a?,
                b: b?,
                axes: axes?,
                translational_stiffness: zeros(),
                translational_damping: zeros(),
                rotational_stiffness: rs?,
                rotational_damping: rd?,
            })
        }
        RawCoupling::OnCoordinate(k) => {
            let name = k.name.get_ref();
            let coordinate = match c.symbols.get(k.coordinate.get_ref()) {
                Some(SymbolRef::Coordinate(i)) => Some(CoordinateId(i)),
                Some(SymbolRef::Broken) => None,
                Some(_) => {
                    c.error(
                        k.coordinate.span(),
                        format!("`{}` is not a coordinate", k.coordinate.get_ref()),
                        Some("a coordinate coupling acts on a `[[coordinates]]` entry".into()),
                    );
                    None
                }
                None => {
                    let hint = crate::names::closest(k.coordinate.get_ref(), c.symbols.names())
                        .map(|n| format!("did you mean `{n}`?"));
                    c.error(
                        k.coordinate.span(),
                        format!("unknown coordinate `{}`", k.coordinate.get_ref()),
                        hint,
                    );
                    None
                }
            };
            let stiffness = constant(c, Some(&k.stiffness), "`stiffness`", name);
            let damping = constant(c, k.damping.as_ref(), "`damping`", name);
            let free_value =
                c.scalar_or_zero(k.free_value.as_ref(), "`free_value`", Allowed::Parameters);
            Some(Coupling::OnCoordinate {
                name: name.clone(),
                coordinate: coordinate?,
                stiffness: stiffness?,
                damping: damping?,
                free_value: free_value?,
            })
        }
    }
}

fn load(c: &mut Checker<'_>, lookup: &Lookup<'_>, l: &RawLoad) -> Option<Load> {
    match l {
        RawLoad::Force(l) => {
            let point = lookup.point(c, &l.at);
            let components = c.vector(Some(&l.components), "`components`", Allowed::Load);
            let axes = lookup.optional_frame(c, l.axes.as_ref(), Some(FrameId::WORLD));
            let reaction = l.reaction.as_ref().map(|r| lookup.point(c, r));
            if let Some(r) = &l.reaction {
                distinct(
                    c,
                    point,
                    reaction.flatten(),
                    r.span(),
                    &format!("the reaction of load `{}`", l.name.get_ref()),
                );
            }
            Some(Load::Force {
                name: l.name.get_ref().clone(),
                point: point?,
                components: components?,
                axes: axes?,
                reaction: reaction.map_or(Some(None), |r| r.map(Some))?,
            })
        }
        RawLoad::Torque(l) => {
            let frame = lookup.frame(c, &l.frame);
            let components = c.rotational(Some(&l.components), "`components`", Allowed::Load);
            let axes = lookup.optional_frame(c, l.axes.as_ref(), Some(FrameId::WORLD));
            let reaction = l.reaction.as_ref().map(|r| lookup.frame(c, r));
            if let Some(r) = &l.reaction {
                distinct(
                    c,
                    frame,
                    reaction.flatten(),
                    r.span(),
                    &format!("the reaction of load `{}`", l.name.get_ref()),
                );
            }
            Some(Load::Torque {
                name: l.name.get_ref().clone(),
                frame: frame?,
                components: components?,
                axes: axes?,
                reaction: reaction.map_or(Some(None), |r| r.map(Some))?,
            })
        }
    }
}

fn closure(c: &mut Checker<'_>, lookup: &Lookup<'_>, k: &RawClosure) -> Option<Closure> {
    match k {
        RawClosure::Point(k) => {
            let (a, b) = (lookup.point(c, &k.a), lookup.point(c, &k.b));
            distinct(
                c,
                a,
                b,
                k.b.span(),
                &format!("closure `{}`", k.name.get_ref()),
            );
            if k.axes.is_none() && k.frame.is_none() {
                return Some(Closure::Point {
                    name: k.name.get_ref().clone(),
                    a: a?,
                    b: b?,
                });
            }
            let frame = match &k.frame {
                Some(f) => lookup.frame(c, f),
                None => Some(FrameId::WORLD),
            };
            let axes = crate::closures::point_axes(c, k);
            Some(Closure::PointAlong {
                name: k.name.get_ref().clone(),
                a: a?,
                b: b?,
                frame: frame?,
                axes: axes?,
            })
        }
        RawClosure::Distance(k) => {
            let (a, b) = (lookup.point(c, &k.a), lookup.point(c, &k.b));
            distinct(
                c,
                a,
                b,
                k.b.span(),
                &format!("closure `{}`", k.name.get_ref()),
            );
            let length = crate::closures::distance_length(c, k);
            Some(Closure::Distance {
                name: k.name.get_ref().clone(),
                a: a?,
                b: b?,
                length: length?,
            })
        }
        RawClosure::Rotation(k) => {
            let (a, b) = (lookup.frame(c, &k.a), lookup.frame(c, &k.b));
            distinct(
                c,
                a,
                b,
                k.b.span(),
                &format!("closure `{}`", k.name.get_ref()),
            );
            let axes = closure_axes(c, k);
            Some(Closure::Rotation {
                name: k.name.get_ref().clone(),
                a: a?,
                b: b?,
                axes: axes?,
            })
        }
    }
}

fn closure_axes(c: &mut Checker<'_>, k: &RawRotationClosure) -> Option<Vec<Axis>> {
    let dimension = c.dimension?;
    let Some(list) = &k.axes else {
        if dimension == Dimension::Planar {
            return Some(vec![Axis::Y]);
        }
        c.error(
            k.name.span(),
            format!(
                "closure `{}` needs `axes` in a spatial model",
                k.name.get_ref()
            ),
            Some("e.g. `axes = [\"x\", \"y\", \"z\"]`".into()),
        );
        return None;
    };
    if list.get_ref().is_empty() {
        c.error(list.span(), "`axes` must list at least one axis", None);
        return None;
    }
    let mut axes = Vec::new();
    for axis in list.get_ref() {
        let parsed = match (axis.get_ref().as_str(), dimension) {
            ("y", _) => Axis::Y,
            ("x" | "z", Dimension::Planar) => {
                c.error(
                    axis.span(),
                    format!(
                        "a planar model rotates only about `y`, found `{}`",
                        axis.get_ref()
                    ),
                    None,
                );
                return None;
            }
            ("x", _) => Axis::X,
            ("z", _) => Axis::Z,
            (other, _) => {
                c.error(
                    axis.span(),
                    format!("unknown axis `{other}`"),
                    Some("`x`, `y` or `z`".into()),
                );
                return None;
            }
        };
        if axes.contains(&parsed) {
            c.error(
                axis.span(),
                format!("axis `{}` is listed twice", axis.get_ref()),
                None,
            );
            return None;
        }
        axes.push(parsed);
    }
    Some(axes)
}

fn output(c: &mut Checker<'_>, lookup: &Lookup<'_>, o: &RawOutput) -> Option<Output> {
    let point = lookup.point(c, &o.point);
    let quantity = match o.quantity.get_ref().as_str() {
        "position" => Some(Quantity::Position),
        "velocity" => Some(Quantity::Velocity),
        "acceleration" => Some(Quantity::Acceleration),
        other => {
            c.error(
                o.quantity.span(),
                format!("unknown quantity `{other}`"),
                Some("`position`, `velocity` or `acceleration`".into()),
            );
            None
        }
    };
    Some(Output {
        name: o.name.get_ref().clone(),
        point: point?,
        quantity: quantity?,
    })
}

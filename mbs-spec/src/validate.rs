//! Validation, part one: the model header, the symbols (parameters in dependency order,
//! coordinates, inputs) and the frame tree. Part two, the elements on the frames, is in
//! `elements`. Every check reports into the [`Checker`] and carries on, so one run finds
//! every problem.

use std::collections::BTreeSet;

use crate::check::{Allowed, Checker, Namespace, SymbolRef};
use crate::elements;
use crate::expr::{BinaryOp, CoordinateId, Expr, ParameterId, Symbol};
use crate::model::*;
use crate::physical::{Bound, ParameterRange};
use crate::raw::{RawFrame, RawParameter, RawSpec};
use toml::Spanned;

/// Check a raw spec and build the model; `None` if anything was reported.
pub(crate) fn validate(c: &mut Checker<'_>, raw: &RawSpec) -> Option<Model> {
    let header = model_header(c, raw);
    let broken = |namespace: &str| -> Vec<String> {
        raw.broken
            .iter()
            .filter(|(n, _)| *n == namespace)
            .map(|(_, name)| name.clone())
            .collect()
    };
    declare_symbols(c, raw, &broken("symbol"));
    let parameters = parameters(c, raw);
    let gravity = raw
        .model
        .as_ref()
        .and_then(|m| c.vector(Some(&m.gravity), "`gravity`", Allowed::Parameters));
    let coordinates = coordinates(c, raw);
    let prescribed = crate::prescribed::prescribed(c, raw);
    let inputs: Vec<Input> = raw
        .inputs
        .iter()
        .map(|n| Input {
            name: n.get_ref().clone(),
        })
        .collect();
    let (frames, frame_names) = frames(c, raw, &broken("frame"));
    check_coordinates_used(c, raw, &frames);
    let elements = elements::elements(c, raw, &frame_names, &broken("frame"), &broken("point"));
    let closures_q = elements.as_ref().map(|e| {
        e.closures
            .iter()
            .map(|cl| cl.equations(c.dimension.unwrap_or(Dimension::Planar)))
            .sum::<usize>()
    });
    if let (Some(q), Some(coordinates)) = (closures_q, coordinates.as_ref()) {
        check_loop_count(c, raw, coordinates, q);
    }
    c.check_finite_values();
    if !c.diagnostics.is_empty() {
        return None;
    }
    let (name, dimension) = header?;
    let elements = elements?;
    let written_xy = (raw.model.as_ref())
        .and_then(|m| m.plane.as_ref())
        .is_some_and(|p| p.get_ref() == "xy");
    let model = Model {
        name,
        dimension,
        plane: if written_xy && dimension == Dimension::Planar {
            crate::model::Plane::Xy
        } else {
            crate::model::Plane::Xz
        },
        gravity: gravity?,
        parameters: parameters?,
        coordinates: coordinates?,
        prescribed: prescribed?,
        inputs,
        frames,
        bodies: elements.bodies,
        points: elements.points,
        couplings: elements.couplings,
        loads: elements.loads,
        closures: elements.closures,
        outputs: elements.outputs,
    };
    crate::prescribed::check_use(c, raw, &model);
    crate::usage::check(c, raw, &model);
    c.diagnostics.is_empty().then_some(model)
}

fn model_header(c: &mut Checker<'_>, raw: &RawSpec) -> Option<(String, Dimension)> {
    let model = raw.model.as_ref()?;
    let problem = crate::names::name_problem(model.name.get_ref())
        .or_else(|| crate::names::model_name_problem(model.name.get_ref()));
    let name_ok = match problem {
        Some((message, hint)) => {
            c.error(model.name.span(), message, Some(hint));
            false
        }
        None => true,
    };
    let dimension = match model.dimension.get_ref().as_str() {
        "planar" => Some(Dimension::Planar),
        "spatial" => Some(Dimension::Spatial),
        other => {
            c.error(
                model.dimension.span(),
                format!("unknown dimension `{other}`"),
                Some("`planar` (x–z plane, rotations about y) or `spatial`".into()),
            );
            None
        }
    };
    c.dimension = dimension;
    if raw.bodies.is_empty() && !raw.broken.iter().any(|(n, _)| *n == "element") {
        c.error(
            model.name.span(),
            "the model has no bodies",
            Some("add a `[[bodies]]` table".into()),
        );
    }
    if !name_ok {
        return None;
    }
    Some((model.name.get_ref().clone(), dimension?))
}

/// Put parameters, coordinates and inputs into the one expression namespace.
fn declare_symbols(c: &mut Checker<'_>, raw: &RawSpec, broken: &[String]) {
    let mut symbols = std::mem::replace(&mut c.symbols, Namespace::new("symbol"));
    for (i, p) in raw.parameters.iter().enumerate() {
        c.declare(&mut symbols, &p.name, SymbolRef::Parameter(i));
    }
    for (i, q) in raw.coordinates.iter().enumerate() {
        c.declare(&mut symbols, &q.name, SymbolRef::Coordinate(i));
    }
    crate::prescribed::declare(c, raw, &mut symbols);
    for (i, u) in raw.inputs.iter().enumerate() {
        c.declare(&mut symbols, u, SymbolRef::Input(i));
    }
    // Unreadable elements keep their names, so that references to them stay quiet.
    for name in broken {
        if symbols.get(name).is_none() {
            symbols.insert_builtin(name, SymbolRef::Broken);
        }
    }
    c.symbols = symbols;
    c.parameter_order = (0..raw.parameters.len()).collect();
}

/// Resolve parameter definitions, report self-references and cycles, order them dependencies
/// first (spec order where free), and evaluate them.
fn parameters(c: &mut Checker<'_>, raw: &RawSpec) -> Option<Vec<Parameter>> {
    let n = raw.parameters.len();
    let definitions: Vec<Option<Expr>> = raw
        .parameters
        .iter()
        .map(|p| {
            c.scalar(
                &p.value,
                &format!("parameter `{}`", p.name.get_ref()),
                Allowed::Parameters,
            )
        })
        .collect();
    let mut dependencies: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); n];
    for (i, definition) in definitions.iter().enumerate() {
        if let Some(definition) = definition {
            definition.for_each_symbol(&mut |s| {
                if let Symbol::Parameter(ParameterId(j)) = s {
                    dependencies[i].insert(j);
                }
            });
        }
    }
    for (i, p) in raw.parameters.iter().enumerate() {
        if dependencies[i].contains(&i) {
            c.error(
                p.value.span(),
                format!(
                    "parameter `{}` is defined in terms of itself",
                    p.name.get_ref()
                ),
                Some("give it a number, or define it from other parameters".into()),
            );
        }
    }
    // Kahn's algorithm, always taking the earliest ready parameter in spec order.
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while let Some(next) =
        (0..n).find(|&i| !placed[i] && dependencies[i].iter().all(|&j| placed[j]))
    {
        placed[next] = true;
        order.push(next);
    }
    report_parameter_cycles(c, raw, &dependencies, &placed);
    let ordered = order.len();
    order.extend((0..n).filter(|&i| !placed[i]));
    for (position, &spec_index) in order.iter().enumerate() {
        c.parameter_order[spec_index] = position;
    }
    c.parameter_values = vec![None; n];
    let mut result = Vec::with_capacity(n);
    for &i in &order[..ordered] {
        let Some(definition) = &definitions[i] else {
            continue;
        };
        let definition = remap_parameters(definition, &c.parameter_order);
        let value = c.evaluate(&definition);
        let p = &raw.parameters[i];
        let range = parameter_range(c, p);
        if let Some(v) = value {
            if v.is_finite() && v.abs() > crate::check::MAGNITUDE_LIMIT {
                c.error(
                    p.value.span(),
                    crate::check::beyond_limit(&format!("parameter `{}`", p.name.get_ref()), v),
                    Some(crate::check::BEYOND_LIMIT_HINT.into()),
                );
            } else if v.is_finite() {
                c.parameter_values[c.parameter_order[i]] = Some(v);
                if !range.admits(v) {
                    let unit = range
                        .unit
                        .as_deref()
                        .map_or(String::new(), |u| format!(" {u}"));
                    c.error(
                        p.value.span(),
                        format!(
                            "parameter `{}` = {v}{unit} is outside its range: it {}",
                            p.name.get_ref(),
                            range.rule()
                        ),
                        Some(
                            "the range is the parameter's annotation (`min`, `min_exclusive`, \
                             `max`, `max_exclusive`): change the value, or the range if the \
                             physics allows it"
                                .into(),
                        ),
                    );
                }
            } else {
                c.non_finite_parameters
                    .push((p.value.span(), p.name.get_ref().clone(), v));
            }
        }
        let definition = match definition {
            Expr::Number(v) => ParameterDefinition::Literal(v),
            other => ParameterDefinition::Derived(other),
        };
        result.push(Parameter {
            name: p.name.get_ref().clone(),
            definition,
            value: value.unwrap_or(f64::NAN),
            range,
        });
    }
    (result.len() == n).then_some(result)
}

/// The range annotation of `p`, checked: finite bounds, at most one lower and one upper
/// bound, and a range that is not empty. A bad bound is reported (located) and left out.
fn parameter_range(c: &mut Checker<'_>, p: &RawParameter) -> ParameterRange {
    let name = p.name.get_ref();
    let bound = |c: &mut Checker<'_>, key: &str, value: &Option<Spanned<f64>>, inclusive| {
        let spanned = value.as_ref()?;
        let v = *spanned.get_ref();
        if !v.is_finite() {
            c.error(
                spanned.span(),
                format!("`{key}` of parameter `{name}` is {v}: a bound must be finite"),
                Some(format!("leave `{key}` out for no bound on that side")),
            );
            return None;
        }
        Some((
            Bound {
                value: v,
                inclusive,
            },
            spanned.span(),
        ))
    };
    let one_of = |c: &mut Checker<'_>, inclusive_key, exclusive_key, r: (&_, &_)| {
        let a = bound(c, inclusive_key, r.0, true);
        let b = bound(c, exclusive_key, r.1, false);
        match (a, b) {
            (Some(_), Some((_, span))) => {
                c.error(
                    span,
                    format!("parameter `{name}` has both `{inclusive_key}` and `{exclusive_key}`"),
                    Some(format!(
                        "give one: `{inclusive_key}` includes the limit, `{exclusive_key}` \
                         excludes it"
                    )),
                );
                None
            }
            (a, b) => a.or(b),
        }
    };
    let r = &p.range;
    let min = one_of(c, "min", "min_exclusive", (&r.min, &r.min_exclusive));
    let max = one_of(c, "max", "max_exclusive", (&r.max, &r.max_exclusive));
    if let (Some((lo, _)), Some((hi, span))) = (&min, &max) {
        let empty =
            lo.value > hi.value || (lo.value == hi.value && !(lo.inclusive && hi.inclusive));
        if empty {
            c.error(
                span.clone(),
                format!(
                    "the range of parameter `{name}` is empty: no value lies between {} and {}",
                    lo.value, hi.value
                ),
                Some("the lower bound must be below the upper one".into()),
            );
            return ParameterRange::default();
        }
    }
    ParameterRange {
        min: min.map(|(b, _)| b),
        max: max.map(|(b, _)| b),
        unit: r.unit.as_ref().map(|u| u.get_ref().clone()),
    }
}

/// Report each definition cycle among the parameters that could not be ordered, once.
fn report_parameter_cycles(
    c: &mut Checker<'_>,
    raw: &RawSpec,
    dependencies: &[BTreeSet<usize>],
    placed: &[bool],
) {
    let mut reported = vec![false; placed.len()];
    for start in 0..placed.len() {
        if placed[start] || reported[start] {
            continue;
        }
        // Walk unplaced dependencies (never self-loops, reported already) until one repeats.
        let mut path = vec![start];
        let mut current = start;
        while let Some(&next) = dependencies[current]
            .iter()
            .find(|&&j| !placed[j] && j != current)
        {
            if let Some(position) = path.iter().position(|&p| p == next) {
                let cycle = &path[position..];
                if cycle.iter().all(|&p| !reported[p]) {
                    let first = *cycle.iter().min().unwrap_or(&next);
                    let rotate = cycle.iter().position(|&p| p == first).unwrap_or(0);
                    let mut names: Vec<String> = cycle[rotate..]
                        .iter()
                        .chain(&cycle[..rotate])
                        .map(|&p| format!("`{}`", raw.parameters[p].name.get_ref()))
                        .collect();
                    names.push(names[0].clone());
                    c.error(
                        raw.parameters[first].value.span(),
                        format!("parameters are defined in a cycle: {}", names.join(" → ")),
                        Some("break the cycle by giving one of them a number".into()),
                    );
                }
                for &p in cycle {
                    reported[p] = true;
                }
                break;
            }
            path.push(next);
            current = next;
        }
    }
}

/// Replace spec-order parameter ids by dependency-order ids.
fn remap_parameters(expr: &Expr, order: &[usize]) -> Expr {
    match expr {
        Expr::Symbol(Symbol::Parameter(ParameterId(i))) => {
            Expr::Symbol(Symbol::Parameter(ParameterId(order[*i])))
        }
        Expr::Number(_) | Expr::Symbol(_) => expr.clone(),
        Expr::Neg(a) => Expr::Neg(Box::new(remap_parameters(a, order))),
        Expr::Binary(op, a, b) => Expr::Binary(
            *op,
            Box::new(remap_parameters(a, order)),
            Box::new(remap_parameters(b, order)),
        ),
        Expr::Call(f, args) => Expr::Call(
            *f,
            args.iter().map(|a| remap_parameters(a, order)).collect(),
        ),
    }
}

fn coordinates(c: &mut Checker<'_>, raw: &RawSpec) -> Option<Vec<Coordinate>> {
    let mut result = Vec::new();
    let mut ok = true;
    for q in &raw.coordinates {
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
        let reference = c.scalar_or_zero(q.reference.as_ref(), "`reference`", Allowed::Parameters);
        let reference_value = reference.as_ref().and_then(|r| c.evaluate(r));
        match (kind, reference_value) {
            (Some(kind), Some(reference)) => result.push(Coordinate {
                name: q.name.get_ref().clone(),
                kind,
                reference,
                minimal: q.minimal.as_ref().is_none_or(|m| *m.get_ref()),
            }),
            _ => ok = false,
        }
    }
    if raw.coordinates.is_empty()
        && raw.model.is_some()
        && !raw.broken.iter().any(|(n, _)| *n == "symbol")
    {
        let span = raw.model.as_ref().map_or(0..0, |m| m.name.span());
        c.error(
            span,
            "the model has no coordinates",
            Some("add `[[coordinates]]` tables".into()),
        );
    }
    ok.then_some(result)
}

/// Frame namespace values: the final id, or `None` for a frame that could not be placed.
pub(crate) type FrameNames = Namespace<Option<FrameId>>;

/// Resolve parents, report unknown parents and cycles, order parents first, and check each
/// frame's placement.
fn frames(c: &mut Checker<'_>, raw: &RawSpec, broken: &[String]) -> (Vec<Frame>, FrameNames) {
    let n = raw.frames.len();
    // Spec index + 1, 0 being the world.
    let mut names: Namespace<usize> = Namespace::new("frame");
    names.insert_builtin("world", 0);
    let declared: Vec<bool> = raw
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| c.declare(&mut names, &f.name, i + 1))
        .collect();
    let parents: Vec<Option<usize>> = raw
        .frames
        .iter()
        .enumerate()
        .map(|(i, f)| match &f.parent {
            None => Some(0),
            Some(parent) if parent.get_ref() == f.name.get_ref() => {
                c.error(
                    parent.span(),
                    format!("frame `{}` is its own parent", parent.get_ref()),
                    Some("frames form a tree rooted at `world`".into()),
                );
                None
            }
            Some(parent) => c.reference(&names, broken, parent).filter(|_| declared[i]),
        })
        .collect();
    let mut final_id: Vec<Option<FrameId>> = vec![None; n + 1];
    final_id[0] = Some(FrameId::WORLD);
    let mut order = Vec::new();
    while let Some(next) = (0..n)
        .find(|&i| final_id[i + 1].is_none() && parents[i].is_some_and(|p| final_id[p].is_some()))
    {
        final_id[next + 1] = Some(FrameId(order.len() + 1));
        order.push(next);
    }
    report_frame_cycles(c, raw, &parents, &final_id);
    let placements: Vec<_> = raw.frames.iter().map(|f| placement(c, f)).collect();
    let mut frames = vec![Frame {
        name: "world".into(),
        parent: None,
        translation: [Expr::ZERO, Expr::ZERO, Expr::ZERO],
        rotations: Vec::new(),
    }];
    for &i in &order {
        if let (Some(translation), Some(rotations)) = placements[i].clone() {
            let parent = parents[i].and_then(|p| final_id[p]);
            frames.push(Frame {
                name: raw.frames[i].name.get_ref().clone(),
                parent,
                translation,
                rotations,
            });
        }
    }
    let mut frame_names: FrameNames = Namespace::new("frame");
    frame_names.insert_builtin("world", Some(FrameId::WORLD));
    for (i, f) in raw.frames.iter().enumerate() {
        if declared[i] {
            frame_names.insert_builtin(f.name.get_ref(), final_id[i + 1]);
        }
    }
    (frames, frame_names)
}

fn report_frame_cycles(
    c: &mut Checker<'_>,
    raw: &RawSpec,
    parents: &[Option<usize>],
    final_id: &[Option<FrameId>],
) {
    let mut reported = vec![false; parents.len()];
    for start in 0..parents.len() {
        if final_id[start + 1].is_some() || reported[start] {
            continue;
        }
        let mut path = vec![start];
        let mut current = start;
        while let Some(parent) = parents[current].filter(|&p| p != 0).map(|p| p - 1) {
            if final_id[parent + 1].is_some() || reported[parent] {
                break;
            }
            if let Some(position) = path.iter().position(|&p| p == parent) {
                let cycle = &path[position..];
                let first = *cycle.iter().min().unwrap_or(&parent);
                let rotate = cycle.iter().position(|&p| p == first).unwrap_or(0);
                let mut names: Vec<String> = cycle[rotate..]
                    .iter()
                    .chain(&cycle[..rotate])
                    .map(|&p| format!("`{}`", raw.frames[p].name.get_ref()))
                    .collect();
                names.push(names[0].clone());
                let span = raw.frames[first]
                    .parent
                    .as_ref()
                    .map_or(raw.frames[first].name.span(), |p| p.span());
                c.error(
                    span,
                    format!(
                        "frames form a cycle: {} (each arrow points to the parent)",
                        names.join(" → ")
                    ),
                    Some("frames form a tree rooted at `world`".into()),
                );
                for &p in cycle {
                    reported[p] = true;
                }
                break;
            }
            path.push(parent);
            current = parent;
        }
    }
}

/// A frame's translation and rotations.
fn placement(c: &mut Checker<'_>, f: &RawFrame) -> (Option<[Expr; 3]>, Option<Vec<Rotation>>) {
    let field = if f.from_joint {
        "`at`"
    } else {
        "`translation`"
    };
    let mut translation = c.vector(f.translation.as_ref(), field, Allowed::Kinematic);
    for (axis, coordinate) in &f.slides {
        let component = match (axis.get_ref().as_str(), c.dimension) {
            ("x", _) => Some(0),
            ("z", _) => Some(2),
            ("y", Some(Dimension::Spatial)) => Some(1),
            ("y", _) => {
                c.error(
                    axis.span(),
                    "a planar model has no motion along `y`",
                    Some("slide along `x` or `z`".into()),
                );
                None
            }
            (other, _) => {
                c.error(
                    axis.span(),
                    format!("unknown axis `{other}`"),
                    Some("`x`, `y` or `z`".into()),
                );
                None
            }
        };
        let symbol = match c.symbols.get(coordinate.get_ref()) {
            Some(SymbolRef::Coordinate(i)) => {
                Some(Expr::Symbol(Symbol::Coordinate(CoordinateId(i))))
            }
            Some(SymbolRef::Parameter(_) | SymbolRef::Input(_)) => {
                c.error(
                    coordinate.span(),
                    format!("`{}` is not a coordinate", coordinate.get_ref()),
                    None,
                );
                None
            }
            _ => None,
        };
        translation = match (translation, component, symbol) {
            (Some(mut t), Some(i), Some(q)) => {
                t[i] = if t[i].is_zero() {
                    q
                } else {
                    Expr::Binary(BinaryOp::Add, Box::new(t[i].clone()), Box::new(q))
                };
                Some(t)
            }
            _ => None,
        };
    }
    let mut rotations = Some(Vec::new());
    for r in &f.rotations {
        let r = r.get_ref();
        let axis = match (r.axis.get_ref().as_str(), c.dimension) {
            ("y", _) => Some(Axis::Y),
            ("x" | "z", Some(Dimension::Planar)) => {
                c.error(
                    r.axis.span(),
                    format!(
                        "a planar model rotates only about `y`, found `{}`",
                        r.axis.get_ref()
                    ),
                    Some("use `dimension = \"spatial\"` for rotations about x or z".into()),
                );
                None
            }
            ("x", _) => Some(Axis::X),
            ("z", _) => Some(Axis::Z),
            (other, _) => {
                c.error(
                    r.axis.span(),
                    format!("unknown axis `{other}`"),
                    Some("`x`, `y` or `z`".into()),
                );
                None
            }
        };
        let angle = c.scalar(&r.angle, "`angle`", Allowed::Kinematic);
        match (axis, angle, rotations.as_mut()) {
            (Some(axis), Some(angle), Some(list)) => list.push(Rotation { axis, angle }),
            _ => rotations = None,
        }
    }
    (translation, rotations)
}

/// Every coordinate must move some frame, or the mass matrix is singular.
fn check_coordinates_used(c: &mut Checker<'_>, raw: &RawSpec, frames: &[Frame]) {
    let mut used = BTreeSet::new();
    let mut note = |s: Symbol| {
        if let Symbol::Coordinate(q) = s {
            used.insert(q.0);
        }
    };
    for f in frames {
        f.translation
            .iter()
            .for_each(|e| e.for_each_symbol(&mut note));
        f.rotations
            .iter()
            .for_each(|r| r.angle.for_each_symbol(&mut note));
    }
    if frames.len() != raw.frames.len() + 1 || raw.broken.iter().any(|(n, _)| *n == "frame") {
        return; // some frame is broken; its coordinates may be fine
    }
    for (i, q) in raw.coordinates.iter().enumerate() {
        if !used.contains(&i)
            && matches!(
                c.symbols.get(q.name.get_ref()),
                Some(SymbolRef::Coordinate(_))
            )
        {
            c.error(
                q.name.span(),
                format!("coordinate `{}` does not move any frame", q.name.get_ref()),
                Some("use it in a frame's `translation` or `rotations`, or remove it".into()),
            );
        }
    }
}

/// `f = f^b − q`: the minimal coordinates must be as many as the loops leave free.
fn check_loop_count(c: &mut Checker<'_>, raw: &RawSpec, coordinates: &[Coordinate], q: usize) {
    let open = coordinates.len();
    let minimal = coordinates.iter().filter(|q| q.minimal).count();
    if open.checked_sub(q) != Some(minimal) {
        const HEADER: &str = "[[coordinates]]";
        let span = match c.source.find(HEADER) {
            Some(at) => at..at + HEADER.len(),
            None => raw.coordinates_span.clone().unwrap_or(0..0),
        };
        let message = format!(
            "loop count mismatch: f^b = {open} coordinates minus q = {q} closing conditions \
             leaves f = {}, but {minimal} coordinates are minimal",
            open as isize - q as isize
        );
        c.error(span, message, Some("mark exactly f^b − q coordinates `minimal = true` (the default), the others `minimal = false`".into()));
    }
}

//! The validation context: collects diagnostics, resolves names in namespaces, and turns raw
//! values into checked expressions and vectors, reporting every problem it finds.

use std::collections::BTreeMap;
use std::ops::Range;

use crate::diagnostic::Diagnostic;
use crate::expr::{
    CoordinateId, CouplingId, Expr, Function, InputId, Kinematic, ParameterId, Symbol,
};
use crate::expr_parse::{self, Ast, AstKind};
use crate::model::Dimension;
use crate::names;
use crate::raw::{Name, RawValue, Value};

/// The largest magnitude a number of the spec may have at the parameters' values (in SI
/// units): no quantity of a machine model comes near it, and products of up to three such
/// numbers (a mass times gravity times a lever) stay far below `f64::MAX` ≈ 1.8e308, so the
/// generated and the generic evaluation never overflow to ±∞ on spec values where the
/// mathematics is finite (`1e308 kg` on a horizontal slider: its weight overflows, while its
/// projection on the slide is exactly 0).
pub const MAGNITUDE_LIMIT: f64 = 1e100;

/// Which symbols an expression field may mention; parameters are always allowed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Allowed {
    /// Parameters only: geometry, inertia, spring constants, gravity.
    Parameters,
    /// Parameters and coordinates: frame placements.
    Kinematic,
    /// Parameters, inputs, time `t`, coordinates, their velocities `der(y)` and the named
    /// kinematic quantities ([`Kinematic`]): load components (force laws of the state).
    Load,
    /// Parameters, inputs and time `t`: the motion of a prescribed coordinate.
    Motion,
}

impl Allowed {
    fn describe(self) -> &'static str {
        match self {
            Allowed::Parameters => "parameters",
            Allowed::Kinematic => "parameters and coordinates",
            Allowed::Load => {
                "parameters, inputs, `t`, coordinates, `der(coordinate)` and the named \
                 kinematic quantities (`deflection(coupling)`, `position_x(point)`, ...)"
            }
            Allowed::Motion => "parameters, inputs and `t`",
        }
    }
}

/// A name in the expression namespace, before parameters are put in dependency order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SymbolRef {
    /// Index of the parameter in spec order.
    Parameter(usize),
    /// Index of the coordinate.
    Coordinate(usize),
    /// Index of the input.
    Input(usize),
    /// Index of the prescribed coordinate (in `RawSpec::prescribed`, = `Model::prescribed`).
    Prescribed(usize),
    /// An element that could not be read: references are silently unresolved.
    Broken,
}

/// One namespace: name → (value, span of its definition).
#[derive(Debug)]
pub(crate) struct Namespace<T> {
    kind: &'static str,
    entries: BTreeMap<String, (T, Range<usize>)>,
}

impl<T: Copy> Namespace<T> {
    /// An empty namespace whose entries are called `kind` in messages.
    pub fn new(kind: &'static str) -> Self {
        Namespace {
            kind,
            entries: BTreeMap::new(),
        }
    }

    /// Look a name up.
    pub fn get(&self, name: &str) -> Option<T> {
        self.entries.get(name).map(|(t, _)| *t)
    }

    /// Add a name the spec does not declare itself (the world frame).
    pub fn insert_builtin(&mut self, name: &str, value: T) {
        self.entries.insert(name.to_owned(), (value, 0..0));
    }

    /// All names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(String::as_str)
    }
}

/// The validation context for one spec.
#[derive(Debug)]
pub(crate) struct Checker<'a> {
    /// The spec text.
    pub source: &'a str,
    /// Its file name.
    pub file: &'a str,
    /// Everything found so far.
    pub diagnostics: Vec<Diagnostic>,
    /// The model's dimension, once known.
    pub dimension: Option<Dimension>,
    /// Parameters, coordinates and inputs.
    pub symbols: Namespace<SymbolRef>,
    /// Spec index of a parameter → its index in dependency order (identity until ordered).
    pub parameter_order: Vec<usize>,
    /// Parameter values by final index; `None` where a parameter could not be evaluated.
    pub parameter_values: Vec<Option<f64>>,
    /// Every expression text read so far, for [`Checker::check_finite_values`].
    parsed: Vec<ParsedField>,
    /// Warnings: the model can be built, but probably does not do what was meant.
    pub warnings: Vec<Diagnostic>,
    /// Parameters whose value is not finite: `(span of the definition, name, value)`,
    /// reported by [`Checker::check_finite_values`] at the operation that causes it.
    pub non_finite_parameters: Vec<(Range<usize>, String, f64)>,
    /// Whether the planar model is written in the x–y plane (its `y` is the model's `z`).
    pub xy: bool,
    /// The couplings and points the kinematic quantities of load components may name; filled
    /// before the loads are read.
    pub kinematic_names: KinematicNames,
}

/// What `deflection(name)` of a coupling is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Deflects {
    /// One deflection, as the model stores it.
    Scalar,
    /// One deflection, the negative of the model's (a rotational coupling of an x–y model:
    /// counter-clockwise in the spec, about the model's y).
    Negated,
    /// Several (a bushing, a spatial rotational coupling): the reason, for the message.
    Several(&'static str),
}

/// Names of couplings and points, for the kinematic quantities.
#[derive(Debug, Default)]
pub(crate) struct KinematicNames {
    /// Coupling name → (index in `Model::couplings`, what its deflection is).
    pub couplings: BTreeMap<String, (usize, Deflects)>,
    /// Point name → index in `Model::points`.
    pub points: BTreeMap<String, usize>,
    /// Names of couplings and points that could not be read: references stay quiet.
    pub broken: Vec<String>,
}

/// The named kinematic quantities, as written: `(name, what it takes, axis letter)`.
const KINEMATIC_CALLS: &[(&str, &str, Option<char>)] = &[
    ("deflection", "coupling", None),
    ("deflection_rate", "coupling", None),
    ("position_x", "point", Some('x')),
    ("position_y", "point", Some('y')),
    ("position_z", "point", Some('z')),
    ("velocity_x", "point", Some('x')),
    ("velocity_y", "point", Some('y')),
    ("velocity_z", "point", Some('z')),
];

/// Whether `name` is one of the named kinematic quantities.
pub(crate) fn is_kinematic_call(name: &str) -> bool {
    KINEMATIC_CALLS.iter().any(|(n, _, _)| *n == name)
}

/// An expression field as parsed, kept to evaluate its parameter-only parts once every
/// parameter has a value.
#[derive(Debug)]
struct ParsedField {
    ast: Ast,
    /// Where the expression text starts in the file (`None`: escapes, use `span`).
    origin: Option<usize>,
    /// The span of the whole field value.
    span: Range<usize>,
    field: String,
}

/// The value of a syntax node at the parameters' spec values.
enum Evaluated {
    /// A finite value.
    Finite(f64),
    /// Depends on coordinates, inputs or time, or on a parameter without a value.
    Unknown,
    /// Not finite; reported already.
    Reported,
}

impl<'a> Checker<'a> {
    /// A fresh context.
    pub fn new(source: &'a str, file: &'a str) -> Self {
        Checker {
            source,
            file,
            diagnostics: Vec::new(),
            dimension: None,
            symbols: Namespace::new("symbol"),
            parameter_order: Vec::new(),
            parameter_values: Vec::new(),
            parsed: Vec::new(),
            warnings: Vec::new(),
            non_finite_parameters: Vec::new(),
            xy: false,
            kinematic_names: KinematicNames::default(),
        }
    }

    /// Report a warning at `span`.
    pub fn warning(
        &mut self,
        span: Range<usize>,
        message: impl Into<String>,
        hint: Option<String>,
    ) {
        let diagnostic = Diagnostic::warning(self.source, self.file, span, message, hint);
        self.warnings.push(diagnostic);
    }

    /// Report an error at `span`.
    pub fn error(&mut self, span: Range<usize>, message: impl Into<String>, hint: Option<String>) {
        let diagnostic = Diagnostic::new(self.source, self.file, span, message, hint);
        self.diagnostics.push(diagnostic);
    }

    /// The 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        self.source[..offset.min(self.source.len())]
            .matches('\n')
            .count()
            + 1
    }

    /// Check a name and add it to `namespace`; reports invalid and duplicate names. Returns
    /// whether it was added.
    pub fn declare<T: Copy>(
        &mut self,
        namespace: &mut Namespace<T>,
        name: &Name,
        value: T,
    ) -> bool {
        if let Some((message, hint)) = names::name_problem(name.get_ref()) {
            self.error(name.span(), message, Some(hint));
            return false;
        }
        if let Some((_, first)) = namespace.entries.get(name.get_ref()) {
            let line = self.line_of(first.start);
            self.error(
                name.span(),
                format!("duplicate {} name `{}`", namespace.kind, name.get_ref()),
                Some(format!(
                    "`{}` is already defined on line {line}",
                    name.get_ref()
                )),
            );
            return false;
        }
        namespace
            .entries
            .insert(name.get_ref().clone(), (value, name.span()));
        true
    }

    /// Resolve a reference to an element of `namespace`; `broken` lists names of unreadable
    /// elements, which resolve to `None` without a further error.
    pub fn reference<T: Copy>(
        &mut self,
        namespace: &Namespace<T>,
        broken: &[String],
        name: &Name,
    ) -> Option<T> {
        if let Some(t) = namespace.get(name.get_ref()) {
            return Some(t);
        }
        if !broken.contains(name.get_ref()) {
            let hint = names::closest(name.get_ref(), namespace.names())
                .map(|c| format!("did you mean `{c}`?"));
            self.error(
                name.span(),
                format!("unknown {} `{}`", namespace.kind, name.get_ref()),
                hint,
            );
        }
        None
    }

    /// Where the text of a TOML string value starts in the source, if the string is written
    /// without escapes (then spans inside the expression map exactly onto the file).
    fn text_origin(&self, span: &Range<usize>, text: &str) -> Option<usize> {
        let written = self.source.get(span.clone())?;
        for quote in ["\"\"\"", "'''", "\"", "'"] {
            if written.len() >= 2 * quote.len()
                && written.starts_with(quote)
                && written.ends_with(quote)
            {
                let inner = &written[quote.len()..written.len() - quote.len()];
                return (inner == text).then_some(span.start + quote.len());
            }
        }
        None
    }

    /// A single expression from a raw value.
    pub fn scalar(&mut self, value: &Value, field: &str, allowed: Allowed) -> Option<Expr> {
        let span = value.span();
        match value.get_ref() {
            RawValue::Number(v) if v.abs() > MAGNITUDE_LIMIT && v.is_finite() => {
                self.error(
                    span,
                    beyond_limit(field, *v),
                    Some(BEYOND_LIMIT_HINT.into()),
                );
                None
            }
            RawValue::Number(v) if v.is_finite() => Some(Expr::Number(*v)),
            RawValue::Number(v) => {
                self.error(span, format!("{field} must be finite, found `{v}`"), None);
                None
            }
            RawValue::Text(text) => {
                let origin = self.text_origin(&span, text);
                let at = |inner: Range<usize>| match origin {
                    Some(o) => o + inner.start..o + inner.end,
                    None => span.clone(),
                };
                match expr_parse::parse(text) {
                    Ok(ast) => {
                        let resolved = self.resolve(&ast, field, allowed, &at);
                        if resolved.is_some() {
                            self.parsed.push(ParsedField {
                                ast,
                                origin,
                                span: span.clone(),
                                field: field.to_owned(),
                            });
                        }
                        resolved
                    }
                    Err(error) => {
                        self.error(
                            at(error.span),
                            format!("in {field}: {}", error.message),
                            error.hint,
                        );
                        None
                    }
                }
            }
            RawValue::List(_) => {
                self.error(
                    span,
                    format!("{field} must be a single expression, found an array"),
                    None,
                );
                None
            }
        }
    }

    /// A scalar that defaults to zero when absent.
    pub fn scalar_or_zero(
        &mut self,
        value: Option<&Value>,
        field: &str,
        allowed: Allowed,
    ) -> Option<Expr> {
        match value {
            Some(value) => self.scalar(value, field, allowed),
            None => Some(Expr::ZERO),
        }
    }

    /// A position-like vector with the components of the dimension (`[x, z]` or `[x, y, z]`),
    /// stored spatially; zero when absent.
    pub fn vector(
        &mut self,
        value: Option<&Value>,
        field: &str,
        allowed: Allowed,
    ) -> Option<[Expr; 3]> {
        let Some(value) = value else {
            return Some([Expr::ZERO, Expr::ZERO, Expr::ZERO]);
        };
        let components = self.dimension.map(Dimension::components);
        self.list(value, field, allowed, components, &["x", "y", "z"])
    }

    /// A rotation-like vector: the scalar `y` component in the plane, `[x, y, z]` in space;
    /// zero when absent.
    pub fn rotational(
        &mut self,
        value: Option<&Value>,
        field: &str,
        allowed: Allowed,
    ) -> Option<[Expr; 3]> {
        let Some(value) = value else {
            return Some([Expr::ZERO, Expr::ZERO, Expr::ZERO]);
        };
        match self.dimension {
            Some(Dimension::Planar) => {
                if let RawValue::List(_) = value.get_ref() {
                    self.error(
                        value.span(),
                        format!(
                            "{field} is a single value (about y) in a planar model, found an array"
                        ),
                        None,
                    );
                    return None;
                }
                let y = self.scalar(value, field, allowed)?;
                Some([Expr::ZERO, y, Expr::ZERO])
            }
            Some(Dimension::Spatial) => {
                self.list(value, field, allowed, Some(&[0, 1, 2]), &["x", "y", "z"])
            }
            None => None,
        }
    }

    /// A list of expressions placed at `components` of a spatial 3-vector. With an unknown
    /// dimension (`components == None`) it only checks the entries.
    fn list(
        &mut self,
        value: &Value,
        field: &str,
        allowed: Allowed,
        components: Option<&[usize]>,
        axis_names: &[&str],
    ) -> Option<[Expr; 3]> {
        let RawValue::List(items) = value.get_ref() else {
            let expected = components.map_or(String::new(), |c| describe_components(c, axis_names));
            self.error(
                value.span(),
                format!("{field} must be an array {expected}, found a single value"),
                None,
            );
            return None;
        };
        let entries: Vec<Option<Expr>> = items
            .iter()
            .map(|item| self.scalar(item, field, allowed))
            .collect();
        let components = components?;
        if items.len() != components.len() {
            let dimension = if components.len() == 2 {
                "planar"
            } else {
                "spatial"
            };
            self.error(
                value.span(),
                format!(
                    "{field} must have {} in a {dimension} model, found {}",
                    describe_components(components, axis_names).trim_start_matches("of "),
                    items.len()
                ),
                None,
            );
            return None;
        }
        let mut out = [Expr::ZERO, Expr::ZERO, Expr::ZERO];
        for (&component, entry) in components.iter().zip(entries) {
            out[component] = entry?;
        }
        Some(out)
    }

    /// Resolve the names of a parsed expression; reports every unknown or disallowed name.
    fn resolve(
        &mut self,
        ast: &Ast,
        field: &str,
        allowed: Allowed,
        at: &dyn Fn(Range<usize>) -> Range<usize>,
    ) -> Option<Expr> {
        match &ast.kind {
            AstKind::Number(v) => Some(Expr::Number(*v)),
            AstKind::Neg(a) => Some(Expr::Neg(Box::new(self.resolve(a, field, allowed, at)?))),
            AstKind::Binary(op, a, b) => {
                let a = self.resolve(a, field, allowed, at);
                let b = self.resolve(b, field, allowed, at);
                Some(Expr::Binary(*op, Box::new(a?), Box::new(b?)))
            }
            AstKind::Call(name, _, args) if name == "der" => {
                self.resolve_velocity(ast, args, field, allowed, at)
            }
            AstKind::Call(name, _, args) if is_kinematic_call(name) => {
                self.resolve_kinematic(ast, name, args, field, allowed, at)
            }
            AstKind::Call(name, name_span, args) => {
                let resolved: Vec<Option<Expr>> = args
                    .iter()
                    .map(|a| self.resolve(a, field, allowed, at))
                    .collect();
                let Some(function) = Function::from_name(name) else {
                    let hint = names::closest(name, FUNCTIONS.iter().copied())
                        .map(|c| format!("did you mean `{c}`?"))
                        .unwrap_or_else(|| {
                            format!("the functions are {}", crate::document::list(FUNCTIONS))
                        });
                    self.error(
                        at(name_span.clone()),
                        format!("unknown function `{name}`"),
                        Some(hint),
                    );
                    return None;
                };
                if args.len() != function.arity() {
                    let plural = if function.arity() == 1 { "" } else { "s" };
                    self.error(
                        at(ast.span.clone()),
                        format!(
                            "`{name}` takes {} argument{plural}, found {}",
                            function.arity(),
                            args.len()
                        ),
                        None,
                    );
                    return None;
                }
                let args: Option<Vec<Expr>> = resolved.into_iter().collect();
                Some(Expr::Call(function, args?))
            }
            AstKind::Name(name) => self.resolve_name(name, at(ast.span.clone()), field, allowed),
        }
    }

    /// `der(y)`: the velocity of coordinate `y`, allowed where loads are.
    fn resolve_velocity(
        &mut self,
        ast: &Ast,
        args: &[Ast],
        field: &str,
        allowed: Allowed,
        at: &dyn Fn(Range<usize>) -> Range<usize>,
    ) -> Option<Expr> {
        let coordinate = match args {
            [arg] => match &arg.kind {
                AstKind::Name(name) => match self.symbols.get(name) {
                    Some(SymbolRef::Coordinate(i)) => Some(i),
                    Some(SymbolRef::Broken) => return None,
                    _ => None,
                },
                _ => None,
            },
            _ => None,
        };
        if let [
            Ast {
                kind: AstKind::Name(name),
                span,
                ..
            },
        ] = args
            && coordinate.is_none()
        {
            let hint = names::closest(name, self.symbols.names())
                .map(|c| format!("did you mean `{c}`?"))
                .unwrap_or_else(|| "`der` takes the name of a coordinate".into());
            self.error(
                at(span.clone()),
                format!("`der({name})`: `{name}` is not a coordinate"),
                Some(hint),
            );
            return None;
        }
        let Some(i) = coordinate else {
            self.error(
                at(ast.span.clone()),
                "`der` takes one argument, the name of a coordinate".to_string(),
                Some("write e.g. `der(x)` for the velocity of coordinate `x`".into()),
            );
            return None;
        };
        if allowed != Allowed::Load {
            self.error(
                at(ast.span.clone()),
                format!(
                    "`der(...)` is a velocity, but {field} may only depend on {}",
                    allowed.describe()
                ),
                None,
            );
            return None;
        }
        Some(Expr::Symbol(Symbol::Velocity(CoordinateId(i))))
    }

    /// `deflection(s)`, `deflection_rate(s)`, `position_x(P)`, `velocity_z(P)`, ...: a named
    /// kinematic quantity, allowed where loads are.
    fn resolve_kinematic(
        &mut self,
        ast: &Ast,
        function: &str,
        args: &[Ast],
        field: &str,
        allowed: Allowed,
        at: &dyn Fn(Range<usize>) -> Range<usize>,
    ) -> Option<Expr> {
        let &(_, takes, axis) = KINEMATIC_CALLS.iter().find(|(n, _, _)| *n == function)?;
        if allowed != Allowed::Load {
            self.error(
                at(ast.span.clone()),
                format!(
                    "`{function}(...)` is a kinematic quantity of the state, but {field} may \
                     only depend on {}",
                    allowed.describe()
                ),
                Some("only load components may use the named kinematic quantities".into()),
            );
            return None;
        }
        let (name, span) = match args {
            [
                Ast {
                    kind: AstKind::Name(name),
                    span,
                    ..
                },
            ] => (name.clone(), span.clone()),
            _ => {
                self.error(
                    at(ast.span.clone()),
                    format!("`{function}` takes one argument, the name of a {takes}"),
                    Some(format!(
                        "write e.g. `{function}(name)` with the name of a {takes}"
                    )),
                );
                return None;
            }
        };
        if self.kinematic_names.broken.contains(&name) {
            return None;
        }
        let Some(axis) = axis else {
            let Some(&(index, deflects)) = self.kinematic_names.couplings.get(&name) else {
                let names = self.kinematic_names.couplings.keys().map(String::as_str);
                let hint = names::closest(&name, names).map(|c| format!("did you mean `{c}`?"));
                self.error(
                    at(span),
                    format!("`{function}({name})`: unknown coupling `{name}`"),
                    hint,
                );
                return None;
            };
            let id = CouplingId(index);
            let quantity = if function == "deflection" {
                Kinematic::Deflection(id)
            } else {
                Kinematic::DeflectionRate(id)
            };
            let symbol = Expr::Symbol(Symbol::Kinematic(quantity));
            return match deflects {
                Deflects::Scalar => Some(symbol),
                Deflects::Negated => Some(Expr::Neg(Box::new(symbol))),
                Deflects::Several(what) => {
                    self.error(
                        at(span),
                        format!(
                            "`{function}({name})`: coupling `{name}` is {what}, with a \
                             deflection per axis, not one"
                        ),
                        Some(
                            "`deflection` takes a point-to-point, coordinate or planar \
                             rotational coupling; write the components from the points' \
                             positions (`position_x(...)`) instead"
                                .into(),
                        ),
                    );
                    None
                }
            };
        };
        let Some(&point) = self.kinematic_names.points.get(&name) else {
            let names = self.kinematic_names.points.keys().map(String::as_str);
            let hint = names::closest(&name, names).map(|c| format!("did you mean `{c}`?"));
            self.error(
                at(span),
                format!("`{function}({name})`: unknown point `{name}`"),
                hint,
            );
            return None;
        };
        // The spec's axis in the model's (x–z form) components.
        let component = match (self.dimension?, self.xy, axis) {
            (_, _, 'x') => Some(0),
            (Dimension::Spatial, _, 'y') => Some(1),
            (Dimension::Spatial, _, _) => Some(2),
            (Dimension::Planar, false, 'z') => Some(2),
            (Dimension::Planar, true, 'y') => Some(2),
            (Dimension::Planar, _, _) => None,
        };
        let Some(component) = component else {
            let (plane, other) = if self.xy {
                ("x–y", "y")
            } else {
                ("x–z", "z")
            };
            let kind = function.trim_end_matches(|c| c != '_');
            self.error(
                at(ast.span.clone()),
                format!(
                    "`{function}({name})`: a planar model in the {plane} plane has no `{axis}` \
                     component"
                ),
                Some(format!("use `{kind}x({name})` or `{kind}{other}({name})`")),
            );
            return None;
        };
        let point = crate::model::PointId(point);
        Some(Expr::Symbol(Symbol::Kinematic(
            if function.starts_with("position") {
                Kinematic::Position(point, component)
            } else {
                Kinematic::Velocity(point, component)
            },
        )))
    }

    fn resolve_name(
        &mut self,
        name: &str,
        span: Range<usize>,
        field: &str,
        allowed: Allowed,
    ) -> Option<Expr> {
        let disallowed = |what: &str| {
            (
                format!(
                    "`{name}` is {what}, but {field} may only depend on {}",
                    allowed.describe()
                ),
                None,
            )
        };
        let problem: (String, Option<String>) = match (name, self.symbols.get(name)) {
            ("pi", _) => return Some(Expr::Number(std::f64::consts::PI)),
            ("t", _) if matches!(allowed, Allowed::Load | Allowed::Motion) => {
                return Some(Expr::Symbol(Symbol::Time));
            }
            ("t", _) => disallowed("time"),
            (_, Some(SymbolRef::Broken)) => return None,
            (_, Some(SymbolRef::Parameter(i))) => {
                return Some(Expr::Symbol(Symbol::Parameter(ParameterId(
                    self.parameter_order[i],
                ))));
            }
            (_, Some(SymbolRef::Coordinate(i)))
                if matches!(allowed, Allowed::Kinematic | Allowed::Load) =>
            {
                return Some(Expr::Symbol(Symbol::Coordinate(CoordinateId(i))));
            }
            (_, Some(SymbolRef::Input(i)))
                if matches!(allowed, Allowed::Load | Allowed::Motion) =>
            {
                return Some(Expr::Symbol(Symbol::Input(InputId(i))));
            }
            (_, Some(SymbolRef::Prescribed(i))) if allowed == Allowed::Kinematic => {
                return Some(Expr::Symbol(Symbol::Prescribed(crate::PrescribedId(i))));
            }
            (_, Some(SymbolRef::Prescribed(_))) => (
                format!(
                    "`{name}` is a prescribed coordinate, but {field} may only depend on {}",
                    allowed.describe()
                ),
                Some(
                    "a prescribed coordinate may only be used in frame placements \
                     (`translation`, rotation angles)"
                        .into(),
                ),
            ),
            (_, Some(SymbolRef::Coordinate(_))) => disallowed("a coordinate"),
            (_, Some(SymbolRef::Input(_))) => disallowed("an input"),
            (_, None) if Function::from_name(name).is_some() || is_kinematic_call(name) => (
                format!("`{name}` is a function and needs arguments"),
                Some(format!("call it as `{name}(...)`")),
            ),
            (_, None) => {
                let hint = names::closest(name, self.symbols.names())
                    .map(|c| format!("did you mean `{c}`?"));
                (format!("unknown symbol `{name}`"), hint)
            }
        };
        self.error(span, problem.0, problem.1);
        None
    }

    /// Evaluate a parameters-only expression at the parameters' spec values; `None` if some
    /// parameter has no value (its error is already reported).
    pub fn evaluate(&self, expr: &Expr) -> Option<f64> {
        let mut known = true;
        expr.for_each_symbol(&mut |s| {
            if let Symbol::Parameter(ParameterId(i)) = s {
                known &= self.parameter_values.get(i).copied().flatten().is_some();
            } else {
                known = false;
            }
        });
        known.then(|| {
            expr.eval(&|s| match s {
                Symbol::Parameter(ParameterId(i)) => self.parameter_values[i].unwrap_or(f64::NAN),
                _ => f64::NAN,
            })
        })
    }

    /// Evaluate every parameter-only part of every expression read, at the parameters' spec
    /// values, and report each one that is not finite, at the innermost operation that makes
    /// it so (`0/0` in `-9.81 + 0/0`). Call once every parameter has its value.
    pub fn check_finite_values(&mut self) {
        let parsed = std::mem::take(&mut self.parsed);
        for p in &parsed {
            let at = |inner: &Range<usize>| match p.origin {
                Some(o) => o + inner.start..o + inner.end,
                None => p.span.clone(),
            };
            let text = |inner: &Range<usize>| {
                match p.origin {
                    Some(o) => self
                        .source
                        .get(o + inner.start..o + inner.end)
                        .unwrap_or(""),
                    None => "",
                }
                .to_owned()
            };
            let mut found: Option<(Range<usize>, String, f64)> = None;
            self.evaluate_ast(&p.ast, &mut |span, v| {
                found.get_or_insert((at(span), text(span), v));
            });
            if let Some((span, text, v)) = found {
                let what = if text.is_empty() || span == p.span {
                    format!("{} is not finite at the parameters' values", p.field)
                } else {
                    format!(
                        "in {}: `{text}` is not finite at the parameters' values",
                        p.field
                    )
                };
                self.error(
                    span,
                    format!("{what}: it evaluates to {}", describe_non_finite(v)),
                    Some(
                        "look for a division by zero, `sqrt` or `ln` of a negative value, or a \
                         number beyond ±1.8e308"
                            .into(),
                    ),
                );
            }
        }
        for p in &parsed {
            // A parameter's definition that is beyond the limit as a whole is reported with
            // the parameter already.
            let reported = self
                .diagnostics
                .iter()
                .any(|d| d.span.start <= p.span.start && p.span.end <= d.span.end);
            if let Some((inner, v)) = self.beyond_limit(&p.ast)
                && !reported
            {
                let (span, text) = match p.origin {
                    Some(o) => (
                        o + inner.start..o + inner.end,
                        self.source.get(o + inner.start..o + inner.end),
                    ),
                    None => (p.span.clone(), None),
                };
                let what = match text {
                    Some(text) if span != p.span => format!("in {}: `{text}`", p.field),
                    _ => p.field.clone(),
                };
                self.error(span, beyond_limit(&what, v), Some(BEYOND_LIMIT_HINT.into()));
            }
        }
        for p in &parsed {
            let mut bad = Vec::new();
            self.argument_ranges(&p.ast, &mut bad);
            for (inner, problem) in bad {
                let span = match p.origin {
                    Some(o) => o + inner.start..o + inner.end,
                    None => p.span.clone(),
                };
                let (message, hint) = match problem {
                    RangeProblem::SmoothStep(x0, x1) => (
                        format!(
                            "`smoothstep` needs x0 < x1, but at the parameters' values x0 = {x0} \
                             and x1 = {x1}"
                        ),
                        "swap the edges, or write `1 - smoothstep(x, x1, x0)` for a falling step",
                    ),
                    RangeProblem::Period(period) => (
                        format!(
                            "`mod(x, p)` needs a positive period p, but at the parameters' values \
                             p = {period}"
                        ),
                        "`mod(x, p) = x - p * floor(x / p)` is NaN for p = 0; give the period \
                         (e.g. a rail length) as a positive number",
                    ),
                };
                self.error(span, message, Some(hint.into()));
            }
        }
        // Every non-finite parameter has a non-finite operation in its own definition (its
        // dependencies are finite, or it would have no value), reported above; this is the
        // guarantee that none can slip through unreported.
        for (span, name, v) in std::mem::take(&mut self.non_finite_parameters) {
            let reported = self
                .diagnostics
                .iter()
                .any(|d| d.span.start >= span.start && d.span.end <= span.end);
            if !reported {
                self.error(
                    span,
                    format!("parameter `{name}` evaluates to {}", describe_non_finite(v)),
                    None,
                );
            }
        }
    }

    /// The outermost part of `ast` of numbers and parameters only whose value is finite but
    /// beyond [`MAGNITUDE_LIMIT`]: its span and value. A parameter's own name is skipped (its
    /// definition is checked where it is defined).
    fn beyond_limit(&self, ast: &Ast) -> Option<(Range<usize>, f64)> {
        if !matches!(ast.kind, AstKind::Name(_))
            && let Evaluated::Finite(v) = self.evaluate_ast(ast, &mut |_, _| {})
            && v.abs() > MAGNITUDE_LIMIT
        {
            return Some((ast.span.clone(), v));
        }
        match &ast.kind {
            AstKind::Number(_) | AstKind::Name(_) => None,
            AstKind::Neg(a) => self.beyond_limit(a),
            AstKind::Binary(_, a, b) => self.beyond_limit(a).or_else(|| self.beyond_limit(b)),
            AstKind::Call(_, _, args) => args.iter().find_map(|a| self.beyond_limit(a)),
        }
    }

    /// Every call in `ast` whose arguments of parameters only are out of the function's range:
    /// `smoothstep(x, x0, x1)` with `x0 ≥ x1` (its ramp `(x − x0)/(x1 − x0)` would divide by
    /// zero or run backwards: NaN or a reversed step at run time) and `mod(x, p)` with `p ≤ 0`
    /// (NaN for `p = 0`; a negative period folds into `[p, 0]`, never what a spec means).
    /// Arguments that depend on the state, inputs or time are not checked here: they are
    /// evaluated as the formula says.
    fn argument_ranges(&self, ast: &Ast, bad: &mut Vec<(Range<usize>, RangeProblem)>) {
        match &ast.kind {
            AstKind::Number(_) | AstKind::Name(_) => {}
            AstKind::Neg(a) => self.argument_ranges(a, bad),
            AstKind::Binary(_, a, b) => {
                self.argument_ranges(a, bad);
                self.argument_ranges(b, bad);
            }
            AstKind::Call(name, _, args) => {
                for a in args {
                    self.argument_ranges(a, bad);
                }
                let quiet = &mut |_: &Range<usize>, _: f64| {};
                match (name.as_str(), args.as_slice()) {
                    ("smoothstep", [_, x0, x1]) => {
                        if let (Evaluated::Finite(x0), Evaluated::Finite(x1)) =
                            (self.evaluate_ast(x0, quiet), self.evaluate_ast(x1, quiet))
                            && x0 >= x1
                        {
                            bad.push((ast.span.clone(), RangeProblem::SmoothStep(x0, x1)));
                        }
                    }
                    ("mod", [_, period]) => {
                        // A call of parameters only that is NaN (p = 0) is reported by the
                        // finite-value check already.
                        let whole = self.evaluate_ast(ast, quiet);
                        if let Evaluated::Finite(p) = self.evaluate_ast(period, quiet)
                            && p <= 0.0
                            && !matches!(whole, Evaluated::Reported)
                        {
                            bad.push((ast.span.clone(), RangeProblem::Period(p)));
                        }
                    }
                    _ => {}
                }
            }
        }
    }

    /// Evaluate a syntax tree at the parameters' values; `report` gets the span and value of
    /// the first node (in evaluation order) that is not finite while its operands are.
    fn evaluate_ast(&self, ast: &Ast, report: &mut dyn FnMut(&Range<usize>, f64)) -> Evaluated {
        use crate::expr::BinaryOp;
        let values: Vec<Evaluated> = match &ast.kind {
            AstKind::Number(_) | AstKind::Name(_) => Vec::new(),
            AstKind::Neg(a) => vec![self.evaluate_ast(a, report)],
            AstKind::Binary(_, a, b) => {
                vec![self.evaluate_ast(a, report), self.evaluate_ast(b, report)]
            }
            AstKind::Call(_, _, args) => {
                args.iter().map(|a| self.evaluate_ast(a, report)).collect()
            }
        };
        let mut operands = Vec::with_capacity(values.len());
        for v in values {
            match v {
                Evaluated::Finite(x) => operands.push(x),
                Evaluated::Reported => return Evaluated::Reported,
                Evaluated::Unknown => return Evaluated::Unknown,
            }
        }
        let value = match &ast.kind {
            AstKind::Number(v) => *v,
            AstKind::Name(name) => match (name.as_str(), self.symbols.get(name)) {
                ("pi", _) => std::f64::consts::PI,
                (_, Some(SymbolRef::Parameter(i))) => {
                    let final_index = self.parameter_order.get(i).copied();
                    match final_index.and_then(|j| self.parameter_values.get(j).copied().flatten())
                    {
                        Some(v) => v,
                        None => return Evaluated::Unknown,
                    }
                }
                _ => return Evaluated::Unknown,
            },
            AstKind::Neg(_) => -operands[0],
            AstKind::Binary(op, _, _) => {
                let (a, b) = (operands[0], operands[1]);
                match op {
                    BinaryOp::Add => a + b,
                    BinaryOp::Sub => a - b,
                    BinaryOp::Mul => a * b,
                    BinaryOp::Div => a / b,
                    BinaryOp::Pow => a.powf(b),
                }
            }
            AstKind::Call(name, _, _) => {
                let Some(function) = Function::from_name(name) else {
                    return Evaluated::Unknown;
                };
                // The same evaluation as `Expr::eval`, on the values of the arguments.
                let args: Vec<Expr> = operands.iter().map(|&v| Expr::Number(v)).collect();
                Expr::Call(function, args).eval(&|_| f64::NAN)
            }
        };
        if value.is_finite() {
            Evaluated::Finite(value)
        } else {
            report(&ast.span, value);
            Evaluated::Reported
        }
    }

    /// Report a parameters-only value that is negative (`allow_zero`) or not positive. A
    /// value that is not finite is left to [`Checker::check_finite_values`].
    pub fn require_sign(&mut self, expr: &Expr, span: Range<usize>, what: &str, allow_zero: bool) {
        let Some(v) = self.evaluate(expr) else { return };
        if !v.is_finite() {
            return;
        }
        let bad = v < 0.0 || (!allow_zero && v == 0.0);
        if bad {
            let rule = if allow_zero {
                "must not be negative"
            } else {
                "must be positive"
            };
            self.error(span, format!("{what} {rule}, found {v}"), None);
        }
    }
}

/// The message for a number beyond [`MAGNITUDE_LIMIT`].
pub(crate) fn beyond_limit(field: &str, v: f64) -> String {
    format!("{field} is {v:.3e} at the parameters' values, beyond ±{MAGNITUDE_LIMIT:e}")
}

/// The hint for a number beyond [`MAGNITUDE_LIMIT`].
pub(crate) const BEYOND_LIMIT_HINT: &str = "no quantity of a machine model is that large in SI units, and products of such numbers \
     overflow f64 to infinity; check the exponent and the unit";

/// An argument out of its function's range, found at the parameters' values.
enum RangeProblem {
    /// `smoothstep` with edges `x0 ≥ x1`.
    SmoothStep(f64, f64),
    /// `mod` with a period `p ≤ 0`.
    Period(f64),
}

/// `NaN`, `+∞` or `−∞`, as a message says it.
fn describe_non_finite(v: f64) -> &'static str {
    if v.is_nan() {
        "NaN (not a number)"
    } else if v > 0.0 {
        "+∞"
    } else {
        "−∞"
    }
}

/// The function names, for hints.
const FUNCTIONS: &[&str] = &[
    "sqrt",
    "sin",
    "cos",
    "tan",
    "atan2",
    "exp",
    "ln",
    "abs",
    "sign",
    "min",
    "max",
    "smoothstep",
    "floor",
    "mod",
    "der",
    "deflection",
    "deflection_rate",
    "position_x",
    "position_y",
    "position_z",
    "velocity_x",
    "velocity_y",
    "velocity_z",
];

fn describe_components(components: &[usize], axis_names: &[&str]) -> String {
    let names: Vec<&str> = components.iter().map(|&c| axis_names[c]).collect();
    format!("of {} components [{}]", components.len(), names.join(", "))
}

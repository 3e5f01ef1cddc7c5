//! The symbols of a derivation (parameters, coordinates `y^b`, velocities `ẏ^b`, accelerations
//! `ÿ^b`, inputs `u`, time `t`) and the conversion of spec expressions into arena expressions.

use std::collections::BTreeMap;

use mbs_spec::{BinaryOp, Expr, Function, Kinematic, Load, Model, Symbol};

use crate::symbolic::{Arena, ExprId, SymbolId};

/// What a symbol of the derivation stands for; the index is into the model's lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    /// A parameter (literal or derived), `Model::parameters[i]`.
    Parameter(usize),
    /// Open-loop coordinate `y_i` (m or rad).
    Coordinate(usize),
    /// Velocity `ẏ_i` (m/s or rad/s).
    Velocity(usize),
    /// Acceleration `ÿ_i` (m/s² or rad/s²).
    Acceleration(usize),
    /// Input `u_i`.
    Input(usize),
    /// Time `t` (s).
    Time,
    /// Direction component `δy_i` of a residual tangent.
    CoordinateTangent(usize),
    /// Direction component `δẏ_i` of a residual tangent.
    VelocityTangent(usize),
    /// Direction component `δu_i` of a residual tangent.
    InputTangent(usize),
    /// The `i`-th parameter-only subexpression of the emitted functions, computed once per
    /// parameter set (`Equations::parameter_constants`; emitted as `p.__h[i]`).
    ParameterConstant(usize),
}

/// The interned symbols of one model.
#[derive(Clone, Debug)]
pub struct Symbols {
    /// One per parameter, in model order.
    pub parameters: Vec<SymbolId>,
    /// `y_i`
    pub coordinates: Vec<SymbolId>,
    /// `ẏ_i`
    pub velocities: Vec<SymbolId>,
    /// `ÿ_i`
    pub accelerations: Vec<SymbolId>,
    /// `u_i`
    pub inputs: Vec<SymbolId>,
    /// `t`
    pub time: SymbolId,
    /// `δy_i`, the coordinate part of a tangent direction.
    pub coordinate_tangents: Vec<SymbolId>,
    /// `δẏ_i`, the velocity part of a tangent direction.
    pub velocity_tangents: Vec<SymbolId>,
    /// `δu_i`, the input part of a tangent direction.
    pub input_tangents: Vec<SymbolId>,
    /// `[y_p, ẏ_p, ÿ_p]` of each prescribed coordinate (no role: substituted by the motion
    /// before emission, see [`super::prescribed`]).
    pub prescribed: Vec<[SymbolId; 3]>,
    /// A placeholder per named kinematic quantity the loads read (no role: replaced by the
    /// quantity's expression of the derivation, see [`super::loads`]).
    pub kinematic: BTreeMap<Kinematic, SymbolId>,
    roles: BTreeMap<SymbolId, Role>,
}

impl Symbols {
    /// Intern every symbol of `model` in `arena`.
    pub fn new(arena: &mut Arena, model: &Model) -> Self {
        let mut roles = BTreeMap::new();
        let mut intern = |arena: &mut Arena, name: String, role: Role| {
            let id = arena.symbol(&name);
            roles.insert(id, role);
            id
        };
        let parameters = (model.parameters.iter().enumerate())
            .map(|(i, p)| intern(arena, format!("p.{}", p.name), Role::Parameter(i)))
            .collect();
        let mut per_coordinate = |prefix: &str, role: fn(usize) -> Role| -> Vec<SymbolId> {
            (model.coordinates.iter().enumerate())
                .map(|(i, c)| intern(arena, format!("{prefix}.{}", c.name), role(i)))
                .collect()
        };
        let coordinates = per_coordinate("y", Role::Coordinate);
        let velocities = per_coordinate("yd", Role::Velocity);
        let accelerations = per_coordinate("ydd", Role::Acceleration);
        let coordinate_tangents = per_coordinate("dy", Role::CoordinateTangent);
        let velocity_tangents = per_coordinate("dyd", Role::VelocityTangent);
        let inputs = (model.inputs.iter().enumerate())
            .map(|(i, u)| intern(arena, format!("u.{}", u.name), Role::Input(i)))
            .collect();
        let input_tangents = (model.inputs.iter().enumerate())
            .map(|(i, u)| intern(arena, format!("du.{}", u.name), Role::InputTangent(i)))
            .collect();
        let time = intern(arena, "t".to_owned(), Role::Time);
        let prescribed = super::prescribed::intern(arena, model);
        let mut kinematic = BTreeMap::new();
        for load in &model.loads {
            let (Load::Force { components, .. } | Load::Torque { components, .. }) = load;
            for e in components {
                e.for_each_symbol(&mut |s| {
                    if let Symbol::Kinematic(k) = s {
                        let next = kinematic.len();
                        kinematic
                            .entry(k)
                            .or_insert_with(|| arena.symbol(&format!("kin.{next}")));
                    }
                });
            }
        }
        Symbols {
            prescribed,
            kinematic,
            parameters,
            coordinates,
            velocities,
            accelerations,
            inputs,
            time,
            coordinate_tangents,
            velocity_tangents,
            input_tangents,
            roles,
        }
    }

    /// Give the hoisted parameter-only parts their roles, `ParameterConstant(i)` in order.
    pub fn add_parameter_constants(&mut self, constants: impl IntoIterator<Item = SymbolId>) {
        for (i, s) in constants.into_iter().enumerate() {
            self.roles.insert(s, Role::ParameterConstant(i));
        }
    }

    /// What `symbol` stands for, if it is one of ours.
    pub fn role(&self, symbol: SymbolId) -> Option<Role> {
        self.roles.get(&symbol).copied()
    }

    /// The pairs `(y_i, ẏ_i)` for [`Arena::time_derivative`].
    pub fn coordinate_velocity_pairs(&self) -> Vec<(SymbolId, SymbolId)> {
        self.coordinates
            .iter()
            .copied()
            .zip(self.velocities.iter().copied())
            .collect()
    }

    /// Convert a spec expression. Integer powers become `powi`; parameters stay symbols
    /// (derived parameters are computed from their definitions at the top of each function).
    pub fn convert(&self, arena: &mut Arena, expr: &Expr) -> ExprId {
        match expr {
            Expr::Number(v) => arena.num(*v),
            Expr::Symbol(s) => {
                let id = match s {
                    Symbol::Parameter(p) => self.parameters[p.0],
                    Symbol::Coordinate(c) => self.coordinates[c.0],
                    Symbol::Velocity(c) => self.velocities[c.0],
                    Symbol::Input(u) => self.inputs[u.0],
                    Symbol::Time => self.time,
                    Symbol::Prescribed(j) => self.prescribed[j.0][0],
                    // Interned for every one the loads read; elsewhere validation rejects it.
                    Symbol::Kinematic(k) => match self.kinematic.get(k) {
                        Some(&placeholder) => placeholder,
                        None => return arena.num(f64::NAN),
                    },
                };
                arena.var(id)
            }
            Expr::Neg(a) => {
                let a = self.convert(arena, a);
                arena.neg(a)
            }
            Expr::Binary(op, a, b) => {
                if let (BinaryOp::Pow, Expr::Number(n)) = (op, b.as_ref())
                    && n.fract() == 0.0
                    && n.abs() <= 64.0
                {
                    let base = self.convert(arena, a);
                    // Exact: `n` is an integer of small magnitude.
                    #[allow(clippy::cast_possible_truncation)]
                    return arena.powi(base, *n as i32);
                }
                let (a, b) = (self.convert(arena, a), self.convert(arena, b));
                match op {
                    BinaryOp::Add => arena.add(a, b),
                    BinaryOp::Sub => arena.sub(a, b),
                    BinaryOp::Mul => arena.mul(a, b),
                    BinaryOp::Div => arena.div(a, b),
                    BinaryOp::Pow => arena.pow(a, b),
                }
            }
            Expr::Call(f, args) => {
                let converted: Vec<ExprId> = args.iter().map(|a| self.convert(arena, a)).collect();
                let x = match converted.first() {
                    Some(&x) => x,
                    None => arena.zero(),
                };
                match f {
                    Function::Sqrt => arena.sqrt(x),
                    Function::Sin => arena.sin(x),
                    Function::Cos => arena.cos(x),
                    Function::Tan => arena.tan(x),
                    Function::Exp => arena.exp(x),
                    Function::Ln => arena.ln(x),
                    Function::Abs => arena.abs(x),
                    Function::Sign => arena.sign(x),
                    Function::Floor => arena.floor(x),
                    Function::Min | Function::Max | Function::SmoothStep | Function::Mod => {
                        let arg = |i: usize| converted.get(i).copied();
                        let (Some(second), third) = (arg(1), arg(2)) else {
                            return arena.zero();
                        };
                        match (f, third) {
                            (Function::Min, _) => arena.min(x, second),
                            (Function::Max, _) => arena.max(x, second),
                            (Function::Mod, _) => modulo(arena, x, second),
                            (_, Some(x1)) => smoothstep(arena, x, second, x1),
                            // Validation checks the arity; a missing argument is NaN there.
                            (_, None) => arena.zero(),
                        }
                    }
                    Function::Atan2 => {
                        let second = match converted.get(1) {
                            Some(&x) => x,
                            None => arena.zero(),
                        };
                        arena.atan2(x, second)
                    }
                }
            }
        }
    }

    /// Convert three spec expressions.
    pub fn convert3(&self, arena: &mut Arena, e: &[Expr; 3]) -> [ExprId; 3] {
        [0, 1, 2].map(|i| self.convert(arena, &e[i]))
    }
}

/// `smoothstep(x, x0, x1) = s²(3 − 2s)` with `s = min(max((x − x0)/(x1 − x0), 0), 1)`, built
/// from `min`/`max` so that its derivative (`6 s (1 − s) s'`) is exact everywhere: 0 on the
/// flat parts and at both ends, whatever convention the kinks of `min`/`max` use (the factor
/// `s (1 − s)` vanishes there).
fn smoothstep(arena: &mut Arena, x: ExprId, x0: ExprId, x1: ExprId) -> ExprId {
    let (zero, one) = (arena.zero(), arena.one());
    let rise = arena.sub(x, x0);
    let width = arena.sub(x1, x0);
    let ratio = arena.div(rise, width);
    let lower = arena.max(ratio, zero);
    let s = arena.min(lower, one);
    let three = arena.num(3.0);
    let two = arena.num(2.0);
    let two_s = arena.mul(two, s);
    let rest = arena.sub(three, two_s);
    let s2 = arena.powi(s, 2);
    arena.mul(s2, rest)
}

/// `mod(x, p) = x − p·floor(x/p)` (`mbs_spec::piecewise::modulo`), from `floor`: its
/// derivatives follow by the chain rule, `1` in `x` and `−floor(x/p)` in `p` between the
/// jumps (`d floor = 0`), and NaN stays NaN (`p = 0` gives `x/0`, and `0·∞` or `0/0` on the
/// way).
fn modulo(arena: &mut Arena, x: ExprId, p: ExprId) -> ExprId {
    let ratio = arena.div(x, p);
    let whole = arena.floor(ratio);
    let multiple = arena.mul(p, whole);
    arena.sub(x, multiple)
}

/// Numeric values for every symbol: what the in-process evaluation and the tests bind.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct State {
    /// Every parameter's value in model order (derived ones included, see
    /// [`parameter_values`]).
    pub parameters: Vec<f64>,
    /// `y^b` (m, rad)
    pub y: Vec<f64>,
    /// `ẏ^b` (m/s, rad/s)
    pub yd: Vec<f64>,
    /// `ÿ^b` (m/s², rad/s²)
    pub ydd: Vec<f64>,
    /// `u`
    pub u: Vec<f64>,
    /// `t` (s)
    pub t: f64,
}

impl State {
    /// The value of `symbol` (NaN for a symbol that is not ours or out of range).
    pub fn value(&self, symbols: &Symbols, symbol: SymbolId) -> f64 {
        let get = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        match symbols.role(symbol) {
            Some(Role::Parameter(i)) => get(&self.parameters, i),
            Some(Role::Coordinate(i)) => get(&self.y, i),
            Some(Role::Velocity(i)) => get(&self.yd, i),
            Some(Role::Acceleration(i)) => get(&self.ydd, i),
            Some(Role::Input(i)) => get(&self.u, i),
            Some(Role::Time) => self.t,
            // Tangent directions are not part of a state; evaluate tangents with
            // `Arena::eval` and a closure that supplies them.
            // Parameter constants are evaluated from their definitions
            // (`Equations::evaluate`).
            Some(
                Role::CoordinateTangent(_)
                | Role::VelocityTangent(_)
                | Role::InputTangent(_)
                | Role::ParameterConstant(_),
            )
            | None => f64::NAN,
        }
    }
}

/// All parameter values (derived ones recomputed in order) from the literal ones given by
/// `literal(i)` for parameter `i`.
pub fn parameter_values(model: &Model, literal: &dyn Fn(usize) -> f64) -> Vec<f64> {
    let mut values: Vec<f64> = Vec::with_capacity(model.parameters.len());
    for (i, p) in model.parameters.iter().enumerate() {
        let v = match &p.definition {
            mbs_spec::ParameterDefinition::Literal(_) => literal(i),
            mbs_spec::ParameterDefinition::Derived(e) => e.eval(&|s| match s {
                Symbol::Parameter(q) => values.get(q.0).copied().unwrap_or(f64::NAN),
                _ => f64::NAN,
            }),
        };
        values.push(v);
    }
    values
}

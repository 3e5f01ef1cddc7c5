//! Expressions as the spec writes them: a small tree over numbers, parameters, coordinates,
//! inputs and time, after names have been resolved.
//!
//! This is the *spec-level* representation. It is deliberately simple (a boxed tree) because it
//! only lives at build time and is evaluated a handful of times; the symbolic engine in
//! `mbs-codegen` converts it into its own hash-consed DAG, and the generic solver in
//! `mbs-runtime` evaluates it with its own number types.

use std::fmt;

use crate::piecewise;

/// Index of a parameter in [`crate::Model::parameters`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParameterId(pub usize);

/// Index of a generalized coordinate in [`crate::Model::coordinates`] (the open-loop `y^b`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CoordinateId(pub usize);

/// Index of an input in [`crate::Model::inputs`] (the model's `u`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct InputId(pub usize);

/// Index of a prescribed (rheonomic) coordinate in [`crate::Model::prescribed`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PrescribedId(pub usize);

/// Index of a coupling in [`crate::Model::couplings`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CouplingId(pub usize);

/// A named kinematic quantity of the state, written as a call in load components
/// (`deflection(s)`, `deflection_rate(s)`, `position_z(P)`, `velocity_x(P)`): exactly the
/// expression of the coordinates (and prescribed motions) it stands for, and its time
/// derivative for the rates. Only load components may use them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kinematic {
    /// The deflection `δ` of a coupling with one (m or rad): a point-to-point coupling's
    /// `|r_b − r_a| − free_length`, a coordinate coupling's `y_i − free_value`, a planar
    /// rotational coupling's `φ_b − φ_a` (in the model's x–z form; an x–y spec's
    /// counter-clockwise deflection is its negative, which validation writes out).
    Deflection(CouplingId),
    /// Its time derivative `δ̇` (m/s or rad/s), with the prescribed motions' part.
    DeflectionRate(CouplingId),
    /// World component `axis` (0 = x, 1 = y, 2 = z of the model's axes) of a point's position
    /// (m).
    Position(crate::model::PointId, usize),
    /// World component `axis` of a point's velocity (m/s).
    Velocity(crate::model::PointId, usize),
}

/// A resolved name inside an expression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Symbol {
    /// A named parameter.
    Parameter(ParameterId),
    /// A generalized coordinate of the open loop (metres or radians).
    Coordinate(CoordinateId),
    /// The velocity `ẏ_i` of a generalized coordinate (m/s or rad/s), written `der(name)`;
    /// only load components may use it.
    Velocity(CoordinateId),
    /// A named input `u_i` (SI unit of whatever it drives: N, N m, ...).
    Input(InputId),
    /// Time `t` in seconds.
    Time,
    /// A prescribed coordinate `y_p(t)` (m or rad): not a state, its value (and its time
    /// derivatives) given by [`crate::PrescribedCoordinate`]; only frame placements may use it.
    Prescribed(PrescribedId),
    /// A named kinematic quantity (a coupling's deflection or its rate, a point's position or
    /// velocity component); only load components may use it.
    Kinematic(Kinematic),
}

/// Binary operators, `^` is the power operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a * b`
    Mul,
    /// `a / b`
    Div,
    /// `a ^ b`
    Pow,
}

/// The functions an expression may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Function {
    /// `sqrt(x)`
    Sqrt,
    /// `sin(x)`, x in radians
    Sin,
    /// `cos(x)`, x in radians
    Cos,
    /// `tan(x)`, x in radians
    Tan,
    /// `atan2(y, x)`, in radians
    Atan2,
    /// `exp(x)`
    Exp,
    /// `ln(x)`, natural logarithm
    Ln,
    /// `abs(x)`; its derivative is `sign(x)`, 0 at the kink `x = 0`.
    Abs,
    /// `sign(x)`: −1, 0 or +1 (`sign(0) = 0`, NaN stays NaN); derivative 0 (also at the jump,
    /// by convention).
    Sign,
    /// `min(a, b)`; NaN if either is NaN. Derivative: that of the smaller operand; at a tie
    /// `a = b` the mean of the two (`(a' + b')/2`).
    Min,
    /// `max(a, b)`; NaN if either is NaN. Derivative: that of the larger operand; at a tie
    /// the mean of the two.
    Max,
    /// `smoothstep(x, x0, x1)`: 0 for `x ≤ x0`, 1 for `x ≥ x1`, and `s²(3 − 2s)` with
    /// `s = (x − x0)/(x1 − x0)` in between (the cubic Hermite step, continuously
    /// differentiable: its derivative `6 s (1 − s)/(x1 − x0)` is 0 at both ends). Needs
    /// `x0 < x1`; evaluated as `s = min(max(s, 0), 1)`.
    SmoothStep,
    /// `floor(x)`: the largest integer `≤ x` (`floor(NaN)` is NaN, `floor(±∞) = ±∞`). A
    /// staircase: it jumps by +1 at every integer and is constant in between, so its
    /// derivative is 0 wherever it is defined (and, by convention, 0 at the jumps too, as for
    /// `sign`).
    Floor,
    /// `mod(x, p) = x − p·floor(x/p)`, the floored remainder: for `p > 0` a sawtooth in
    /// `[0, p]` of period `p` (in floating point `p` itself can come out where `x` lies just
    /// below a multiple of `p`), for `p < 0` in `[p, 0]`, NaN for `p = 0`. Derivatives
    /// `∂/∂x = 1`, `∂/∂p = −floor(x/p)` away from the jumps at `x = k p`, where it drops by
    /// `p`. A `p` of parameters only must be positive (checked at the parameters' values).
    Mod,
}

impl Function {
    /// The name as written in a spec.
    pub fn name(self) -> &'static str {
        match self {
            Function::Sqrt => "sqrt",
            Function::Sin => "sin",
            Function::Cos => "cos",
            Function::Tan => "tan",
            Function::Atan2 => "atan2",
            Function::Exp => "exp",
            Function::Ln => "ln",
            Function::Abs => "abs",
            Function::Sign => "sign",
            Function::Min => "min",
            Function::Max => "max",
            Function::SmoothStep => "smoothstep",
            Function::Floor => "floor",
            Function::Mod => "mod",
        }
    }

    /// Number of arguments the function takes.
    pub fn arity(self) -> usize {
        match self {
            Function::Atan2 | Function::Min | Function::Max | Function::Mod => 2,
            Function::SmoothStep => 3,
            _ => 1,
        }
    }

    /// Look a function up by its spec name.
    pub fn from_name(name: &str) -> Option<Function> {
        Some(match name {
            "sqrt" => Function::Sqrt,
            "sin" => Function::Sin,
            "cos" => Function::Cos,
            "tan" => Function::Tan,
            "atan2" => Function::Atan2,
            "exp" => Function::Exp,
            "ln" => Function::Ln,
            "abs" => Function::Abs,
            "sign" => Function::Sign,
            "min" => Function::Min,
            "max" => Function::Max,
            "smoothstep" => Function::SmoothStep,
            "floor" => Function::Floor,
            "mod" => Function::Mod,
            _ => return None,
        })
    }
}

/// A resolved spec expression. `pi` is parsed to [`Expr::Number`].
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A literal number.
    Number(f64),
    /// A resolved name.
    Symbol(Symbol),
    /// `-a`
    Neg(Box<Expr>),
    /// `a op b`
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `f(args..)`; `args.len() == f.arity()`.
    Call(Function, Vec<Expr>),
}

impl Expr {
    /// The literal `0`.
    pub const ZERO: Expr = Expr::Number(0.0);

    /// Evaluate numerically; `value` gives the value of every symbol.
    pub fn eval(&self, value: &dyn Fn(Symbol) -> f64) -> f64 {
        match self {
            Expr::Number(v) => *v,
            Expr::Symbol(s) => value(*s),
            Expr::Neg(a) => -a.eval(value),
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.eval(value), b.eval(value));
                match op {
                    BinaryOp::Add => a + b,
                    BinaryOp::Sub => a - b,
                    BinaryOp::Mul => a * b,
                    BinaryOp::Div => a / b,
                    BinaryOp::Pow => a.powf(b),
                }
            }
            Expr::Call(f, args) => {
                let x = args.first().map_or(f64::NAN, |a| a.eval(value));
                let arg = |i: usize| args.get(i).map_or(f64::NAN, |a| a.eval(value));
                match f {
                    Function::Sqrt => x.sqrt(),
                    Function::Sin => x.sin(),
                    Function::Cos => x.cos(),
                    Function::Tan => x.tan(),
                    Function::Atan2 => {
                        // atan2(y, x): `x` above holds the first argument, y.
                        let second = args.get(1).map_or(f64::NAN, |a| a.eval(value));
                        x.atan2(second)
                    }
                    Function::Exp => x.exp(),
                    Function::Ln => x.ln(),
                    Function::Abs => x.abs(),
                    Function::Sign => piecewise::sign(x),
                    Function::Min => piecewise::min(x, arg(1)),
                    Function::Max => piecewise::max(x, arg(1)),
                    Function::SmoothStep => piecewise::smoothstep(x, arg(1), arg(2)),
                    Function::Floor => piecewise::floor(x),
                    Function::Mod => piecewise::modulo(x, arg(1)),
                }
            }
        }
    }

    /// Call `f` on every symbol the expression mentions (with repetitions).
    pub fn for_each_symbol(&self, f: &mut dyn FnMut(Symbol)) {
        match self {
            Expr::Number(_) => {}
            Expr::Symbol(s) => f(*s),
            Expr::Neg(a) => a.for_each_symbol(f),
            Expr::Binary(_, a, b) => {
                a.for_each_symbol(f);
                b.for_each_symbol(f);
            }
            Expr::Call(_, args) => args.iter().for_each(|a| a.for_each_symbol(f)),
        }
    }

    /// Whether the expression is the literal zero.
    pub fn is_zero(&self) -> bool {
        matches!(self, Expr::Number(v) if *v == 0.0)
    }
}

impl fmt::Display for BinaryOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Pow => "^",
        })
    }
}

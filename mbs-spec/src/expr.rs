//! Expressions as the spec writes them: a small tree over numbers, parameters, coordinates,
//! inputs and time, after names have been resolved.
//!
//! This is the *spec-level* representation. It is deliberately simple (a boxed tree) because it
//! only lives at build time and is evaluated a handful of times; the symbolic engine in
//! `mbs-codegen` converts it into its own hash-consed DAG, and the generic solver in
//! `mbs-runtime` evaluates it with its own number types.

use std::fmt;

/// Index of a parameter in [`crate::Model::parameters`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParameterId(pub usize);

/// Index of a generalized coordinate in [`crate::Model::coordinates`] (the open-loop `y^b`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CoordinateId(pub usize);

/// Index of an input in [`crate::Model::inputs`] (the model's `u`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct InputId(pub usize);

/// A resolved name inside an expression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Symbol {
    /// A named parameter.
    Parameter(ParameterId),
    /// A generalized coordinate of the open loop (metres or radians).
    Coordinate(CoordinateId),
    /// A named input `u_i` (SI unit of whatever it drives: N, N m, ...).
    Input(InputId),
    /// Time `t` in seconds.
    Time,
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
    /// `abs(x)`
    Abs,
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
        }
    }

    /// Number of arguments the function takes.
    pub fn arity(self) -> usize {
        match self {
            Function::Atan2 => 2,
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

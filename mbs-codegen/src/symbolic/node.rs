//! The node types of the expression DAG: typed ids, the elementary functions and the flat
//! [`Node`] that the arena stores once per distinct subexpression.

use std::hash::{Hash, Hasher};

/// Index of a node in an [`Arena`](super::Arena). A child id is always smaller than its parent's.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct ExprId(pub(crate) u32);

/// Index of an interned symbol name in an [`Arena`](super::Arena).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub struct SymbolId(pub(crate) u32);

impl ExprId {
    /// The position of the node in the arena (0-based, in creation order).
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl SymbolId {
    /// The position of the symbol in the arena's symbol table (0-based, in interning order).
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An elementary function of one argument.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum Func {
    /// Square root (principal branch, defined for arguments ≥ 0).
    Sqrt,
    /// Sine of an angle in radians.
    Sin,
    /// Cosine of an angle in radians.
    Cos,
    /// Tangent of an angle in radians.
    Tan,
    /// Natural exponential.
    Exp,
    /// Natural logarithm (defined for arguments > 0).
    Ln,
    /// Absolute value.
    Abs,
    /// `sign(x)`: −1, 0, +1 (0 at `±0`, NaN stays NaN), `mbs_spec::piecewise::sign`.
    Sign,
    /// `floor(x)`: the largest integer `≤ x` (NaN and ±∞ pass through); derivative 0, also
    /// at its jumps (the spec's convention, `mbs_spec::piecewise`).
    Floor,
}

impl Func {
    /// The name of the function that computes this one, in `mbs_runtime::math` (the same as
    /// the `f64` method's).
    #[must_use]
    pub fn method_name(self) -> &'static str {
        match self {
            Func::Sqrt => "sqrt",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
            Func::Floor => "floor",
        }
    }

    /// The free function (a path under [`PIECEWISE_PATH`]) the emitted code calls instead of
    /// an `f64` method, for functions whose `f64` method has other semantics (`f64::signum`
    /// is ±1 at ±0).
    #[must_use]
    pub fn free_function(self) -> Option<&'static str> {
        match self {
            Func::Sign => Some("sign"),
            _ => None,
        }
    }

    /// Evaluates the function with the implementation the emitted code calls
    /// (`mbs_runtime::math`, i.e. the `libm` crate), so that constant folding and
    /// [`Program::eval`](super::Program::eval) give exactly the bits the generated code computes.
    #[must_use]
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sqrt => libm::sqrt(x),
            Func::Sin => libm::sin(x),
            Func::Cos => libm::cos(x),
            Func::Tan => libm::tan(x),
            Func::Exp => libm::exp(x),
            Func::Ln => libm::log(x),
            Func::Abs => x.abs(),
            Func::Sign => mbs_spec::piecewise::sign(x),
            Func::Floor => libm::floor(x),
        }
    }
}

/// One node of the DAG, in canonical form (see the module docs for the invariants).
///
/// `Add` and `Mul` are n-ary. In both, a numeric constant (the constant term, resp. the
/// coefficient) comes first if present and is never the neutral element; the remaining
/// operands are sorted. A `Mul` factor `Powi(b, n)` with `n < 0` is a denominator.
#[derive(Clone, Debug)]
pub enum Node {
    /// A finite numeric constant (`-0.0` is stored as `0.0`).
    Num(f64),
    /// A free symbol.
    Var(SymbolId),
    /// The sum of at least two terms.
    Add(Box<[ExprId]>),
    /// The product of at least two factors.
    Mul(Box<[ExprId]>),
    /// An integer power `base^n`, `n ∉ {0, 1}`.
    Powi(ExprId, i32),
    /// A real power `[base, exponent]`: `base^exponent` (`f64::powf`).
    Pow([ExprId; 2]),
    /// An elementary function applied to an argument.
    Call(Func, ExprId),
    /// The four-quadrant arctangent of `[y, x]`: `atan2(y, x)` (`f64::atan2`).
    Atan2([ExprId; 2]),
    /// The larger of two operands (sorted; NaN if either is), `mbs_spec::piecewise::max`.
    Max([ExprId; 2]),
    /// The smaller of two operands (sorted; NaN if either is), `mbs_spec::piecewise::min`.
    Min([ExprId; 2]),
}

/// The module of the emitted code's piecewise functions (`sign`, `min`, `max`): the one place
/// that names it. It re-exports `mbs_spec::piecewise`, the functions [`Func::apply`] and
/// [`super::Arena::eval`] use, so generated code and in-process evaluation agree bit for bit.
pub const PIECEWISE_PATH: &str = "::mbs_runtime::piecewise";

impl Node {
    /// The children of the node, in order.
    #[must_use]
    pub fn children(&self) -> &[ExprId] {
        match self {
            Node::Num(_) | Node::Var(_) => &[],
            Node::Add(c) | Node::Mul(c) => c,
            Node::Powi(b, _) | Node::Call(_, b) => std::slice::from_ref(b),
            Node::Pow(ab) | Node::Atan2(ab) | Node::Max(ab) | Node::Min(ab) => ab,
        }
    }
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Node::Num(a), Node::Num(b)) => a.to_bits() == b.to_bits(),
            (Node::Var(a), Node::Var(b)) => a == b,
            (Node::Add(a), Node::Add(b)) | (Node::Mul(a), Node::Mul(b)) => a == b,
            (Node::Powi(a, n), Node::Powi(b, m)) => a == b && n == m,
            (Node::Pow(a), Node::Pow(b))
            | (Node::Atan2(a), Node::Atan2(b))
            | (Node::Max(a), Node::Max(b))
            | (Node::Min(a), Node::Min(b)) => a == b,
            (Node::Call(f, a), Node::Call(g, b)) => f == g && a == b,
            _ => false,
        }
    }
}

impl Eq for Node {}

impl Hash for Node {
    fn hash<H: Hasher>(&self, state: &mut H) {
        std::mem::discriminant(self).hash(state);
        match self {
            Node::Num(v) => v.to_bits().hash(state),
            Node::Var(s) => s.hash(state),
            Node::Add(c) | Node::Mul(c) => c.hash(state),
            Node::Powi(b, n) => {
                b.hash(state);
                n.hash(state);
            }
            Node::Pow(ab) | Node::Atan2(ab) | Node::Max(ab) | Node::Min(ab) => ab.hash(state),
            Node::Call(f, a) => {
                f.hash(state);
                a.hash(state);
            }
        }
    }
}

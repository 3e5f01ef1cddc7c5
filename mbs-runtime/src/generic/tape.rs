//! The evaluation plan for expressions: every spec expression is lowered once, at build time,
//! into flat tapes of operations (children always before parents, like a `RecExpr`).
//!
//! - The *parameter tape* holds everything that depends only on parameters and numbers: the
//!   literal parameters, the derived ones, and every constant subexpression of the model (masses,
//!   lengths, stiffnesses, …). Evaluating it gives the *folded* constants; it runs at build and
//!   again on every `set_parameter`, never during `evaluate`.
//! - The *kinematic tape* holds the expressions in coordinates (frame translations and rotation
//!   angles). It is evaluated with second-order forward jets along the velocity: per slot the
//!   value `v`, the gradient `∂v/∂y^b`, the first directional derivative `d1 = ∇v·ẏ` and the
//!   second `d2 = ẏᵀ ∇²v ẏ` (so `d2` is the velocity-product part of `v̈`).
//! - The *load tape* holds the load components (expressions in inputs, time, coordinates,
//!   velocities and the named kinematic quantities: force laws of the state), evaluated as
//!   plain values (duals for Jacobians). A kinematic quantity (`deflection(s)`,
//!   `position_z(P)`, ...) is a leaf [`Op::Kinematic`] that reads its value from the
//!   assembly, computed from the kinematics before the tape runs (`assemble.rs`).
//!
//! - The *motion tape* holds the motions of the prescribed coordinates (expressions in
//!   parameters, `t` and inputs), evaluated with jets along `t` (value, `d/dt`, `d²/dt²`)
//!   where their derivatives are derived, as plain values where the spec gives them.
//!
//! Parameter subtrees inside the other tapes appear as [`Op::Folded`] leaves that read a folded
//! constant, so a parameter change never touches the other tapes.

use mbs_spec::{BinaryOp, Expr, Function, Kinematic, Symbol};

use super::GenericError;
use super::real::Real;

/// One operation; operands are slot indices of earlier operations on the same tape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Op {
    /// (parameter tape) the literal value of parameter `i`.
    Literal(usize),
    /// (parameter tape) a number.
    Number(f64),
    /// (parameter tape) derived parameter `i`: the value of its definition in slot `def`, or
    /// the value it was set to explicitly (which overrides the definition).
    Derived(usize, usize),
    /// (other tapes) the folded constant in parameter-tape slot `p`.
    Folded(usize),
    /// (kinematic tape) coordinate `y_i`.
    Coordinate(usize),
    /// (load tape) velocity `ẏ_i`.
    Velocity(usize),
    /// (load tape) input `u_i`.
    Input(usize),
    /// (load tape) named kinematic quantity `k` of [`Tapes::kinematic`], its value computed
    /// from the kinematics (with the duals' derivative parts).
    Kinematic(usize),
    /// (load and motion tapes) time `t`.
    Time,
    /// (kinematic tape) prescribed coordinate `y_p,j`: its value, velocity and acceleration
    /// are the jet's value, `d1` and `d2` (computed from the motion tape first).
    Prescribed(usize),
    /// `−a`
    Neg(usize),
    /// `a + b`
    Add(usize, usize),
    /// `a − b`
    Sub(usize, usize),
    /// `a · b`
    Mul(usize, usize),
    /// `a / b`
    Div(usize, usize),
    /// `a ^ b`, both variable.
    Pow(usize, usize),
    /// `a ^ p` with `p` the folded constant in parameter-tape slot `p`.
    PowFolded(usize, usize),
    /// A one-argument function.
    Call(Function, usize),
    /// `atan2(a, b)`
    Atan2(usize, usize),
    /// `max(a, b)` (NaN if either is)
    Max(usize, usize),
    /// `min(a, b)` (NaN if either is)
    Min(usize, usize),
}

/// A flat list of operations; slot `k` is the result of `ops[k]`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tape {
    /// The operations, children first.
    pub ops: Vec<Op>,
}

impl Tape {
    fn push(&mut self, op: Op) -> usize {
        debug_assert!(children(op).iter().flatten().all(|&c| c < self.ops.len()));
        self.ops.push(op);
        self.ops.len() - 1
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.ops.len()
    }
}

fn children(op: Op) -> [Option<usize>; 2] {
    match op {
        Op::Neg(a) | Op::Call(_, a) | Op::PowFolded(a, _) => [Some(a), None],
        Op::Add(a, b)
        | Op::Sub(a, b)
        | Op::Mul(a, b)
        | Op::Div(a, b)
        | Op::Pow(a, b)
        | Op::Atan2(a, b)
        | Op::Max(a, b)
        | Op::Min(a, b) => [Some(a), Some(b)],
        _ => [None, None],
    }
}

/// Which tape an expression is lowered into, and so which symbols it may mention.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    /// Parameters and numbers only.
    Parameters,
    /// Also coordinates.
    Kinematics,
    /// Also inputs, time, coordinates and velocities.
    Loads,
    /// Parameters, inputs and time: prescribed motions.
    Motion,
}

/// Where a lowered expression lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Operand {
    /// A slot of the parameter tape.
    Folded(usize),
    /// A slot of the target tape.
    Main(usize),
}

/// The three tapes of a model, built together.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tapes {
    /// Parameters and constants.
    pub parameters: Tape,
    /// Expressions in coordinates.
    pub kinematics: Tape,
    /// Expressions in inputs and time.
    pub loads: Tape,
    /// Prescribed motions, in parameters, inputs and time.
    pub motion: Tape,
    /// Number of prescribed coordinates, for checking their ids.
    pub prescribed: usize,
    /// Parameter-tape slot of each model parameter compiled so far.
    pub parameter_slots: Vec<usize>,
    /// `f^b`, for checking coordinate ids.
    pub coordinates: usize,
    /// Number of inputs, for checking input ids.
    pub inputs: usize,
    /// The named kinematic quantities the load tape reads, each once, in order of first use.
    pub kinematic: Vec<Kinematic>,
}

impl Tapes {
    /// Lower `expr` for a field that may only depend on parameters; returns its parameter-tape
    /// slot. `element` names the spec element for errors.
    pub fn constant(&mut self, expr: &Expr, element: &str) -> Result<usize, GenericError> {
        match self.lower(expr, Target::Parameters, element)? {
            Operand::Folded(p) => Ok(p),
            // `lower` with `Target::Parameters` rejects every non-parameter symbol.
            Operand::Main(_) => Err(GenericError::UnexpectedSymbol {
                element: element.to_string(),
                symbol: "a non-parameter symbol".to_string(),
            }),
        }
    }

    /// Lower `expr` into the kinematic or load tape; returns its slot there.
    pub fn variable(
        &mut self,
        expr: &Expr,
        target: Target,
        element: &str,
    ) -> Result<usize, GenericError> {
        let operand = self.lower(expr, target, element)?;
        Ok(self.materialize(operand, target))
    }

    fn tape(&mut self, target: Target) -> &mut Tape {
        match target {
            Target::Parameters => &mut self.parameters,
            Target::Kinematics => &mut self.kinematics,
            Target::Loads => &mut self.loads,
            Target::Motion => &mut self.motion,
        }
    }

    fn materialize(&mut self, operand: Operand, target: Target) -> usize {
        match (operand, target) {
            (Operand::Folded(p), Target::Parameters) | (Operand::Main(p), _) => p,
            (Operand::Folded(p), _) => self.tape(target).push(Op::Folded(p)),
        }
    }

    fn lower(
        &mut self,
        expr: &Expr,
        target: Target,
        element: &str,
    ) -> Result<Operand, GenericError> {
        let unexpected = |symbol: String| GenericError::UnexpectedSymbol {
            element: element.to_string(),
            symbol,
        };
        Ok(match expr {
            Expr::Number(v) => Operand::Folded(self.parameters.push(Op::Number(*v))),
            Expr::Symbol(Symbol::Parameter(id)) => match self.parameter_slots.get(id.0) {
                Some(&p) => Operand::Folded(p),
                None => return Err(unexpected(format!("parameter #{}", id.0))),
            },
            Expr::Symbol(Symbol::Coordinate(id)) => {
                if matches!(target, Target::Parameters | Target::Motion) || id.0 >= self.coordinates
                {
                    return Err(unexpected(format!("coordinate #{}", id.0)));
                }
                Operand::Main(self.tape(target).push(Op::Coordinate(id.0)))
            }
            Expr::Symbol(Symbol::Velocity(id)) => {
                if target != Target::Loads || id.0 >= self.coordinates {
                    return Err(unexpected(format!("velocity of coordinate #{}", id.0)));
                }
                Operand::Main(self.loads.push(Op::Velocity(id.0)))
            }
            Expr::Symbol(Symbol::Input(id)) => {
                if !matches!(target, Target::Loads | Target::Motion) || id.0 >= self.inputs {
                    return Err(unexpected(format!("input #{}", id.0)));
                }
                Operand::Main(self.tape(target).push(Op::Input(id.0)))
            }
            Expr::Symbol(Symbol::Time) => {
                if !matches!(target, Target::Loads | Target::Motion) {
                    return Err(unexpected("time `t`".to_string()));
                }
                Operand::Main(self.tape(target).push(Op::Time))
            }
            Expr::Symbol(Symbol::Kinematic(quantity)) => {
                if target != Target::Loads {
                    return Err(unexpected(format!("kinematic quantity {quantity:?}")));
                }
                let k = match self.kinematic.iter().position(|q| q == quantity) {
                    Some(k) => k,
                    None => {
                        self.kinematic.push(*quantity);
                        self.kinematic.len() - 1
                    }
                };
                Operand::Main(self.loads.push(Op::Kinematic(k)))
            }
            Expr::Symbol(Symbol::Prescribed(id)) => {
                if target != Target::Kinematics || id.0 >= self.prescribed {
                    return Err(unexpected(format!("prescribed coordinate #{}", id.0)));
                }
                Operand::Main(self.kinematics.push(Op::Prescribed(id.0)))
            }
            Expr::Neg(a) => {
                let a = self.lower(a, target, element)?;
                self.unary(a, target, Op::Neg)
            }
            Expr::Binary(op, a, b) => {
                let (a, b) = (
                    self.lower(a, target, element)?,
                    self.lower(b, target, element)?,
                );
                if let (BinaryOp::Pow, Operand::Main(base), Operand::Folded(p)) = (op, a, b) {
                    return Ok(Operand::Main(
                        self.tape(target).push(Op::PowFolded(base, p)),
                    ));
                }
                let make = match op {
                    BinaryOp::Add => Op::Add,
                    BinaryOp::Sub => Op::Sub,
                    BinaryOp::Mul => Op::Mul,
                    BinaryOp::Div => Op::Div,
                    BinaryOp::Pow => Op::Pow,
                };
                self.binary(a, b, target, make)
            }
            Expr::Call(f, args) => {
                if args.len() != f.arity() {
                    return Err(GenericError::Arity {
                        element: element.to_string(),
                        function: f.name(),
                    });
                }
                if *f == Function::SmoothStep {
                    return self.lower(&smoothstep(args), target, element);
                }
                if *f == Function::Mod {
                    return self.lower(&modulo(args), target, element);
                }
                let a = self.lower(&args[0], target, element)?;
                match f {
                    Function::Atan2 | Function::Max | Function::Min => {
                        let b = self.lower(&args[1], target, element)?;
                        let make = match f {
                            Function::Atan2 => Op::Atan2,
                            Function::Max => Op::Max,
                            _ => Op::Min,
                        };
                        self.binary(a, b, target, make)
                    }
                    _ => self.unary(a, target, |a| Op::Call(*f, a)),
                }
            }
        })
    }

    fn unary(&mut self, a: Operand, target: Target, make: impl Fn(usize) -> Op) -> Operand {
        match a {
            Operand::Folded(p) => Operand::Folded(self.parameters.push(make(p))),
            Operand::Main(s) => Operand::Main(self.tape(target).push(make(s))),
        }
    }

    fn binary(
        &mut self,
        a: Operand,
        b: Operand,
        target: Target,
        make: impl Fn(usize, usize) -> Op,
    ) -> Operand {
        if let (Operand::Folded(pa), Operand::Folded(pb)) = (a, b) {
            return Operand::Folded(self.parameters.push(make(pa, pb)));
        }
        let (sa, sb) = (self.materialize(a, target), self.materialize(b, target));
        Operand::Main(self.tape(target).push(make(sa, sb)))
    }
}

/// The value of one operation from its operands' values; leaves come from `leaf`.
fn value<S: Real>(op: Op, slots: &[S], leaf: impl Fn(Op) -> S) -> S {
    match op {
        Op::Neg(a) => -slots[a],
        Op::Add(a, b) => slots[a] + slots[b],
        Op::Sub(a, b) => slots[a] - slots[b],
        Op::Mul(a, b) => slots[a] * slots[b],
        Op::Div(a, b) => slots[a] / slots[b],
        Op::Pow(a, b) => slots[a].powf(slots[b]),
        Op::Atan2(a, b) => slots[a].atan2(slots[b]),
        Op::Max(a, b) => slots[a].max(slots[b]),
        Op::Min(a, b) => slots[a].min(slots[b]),
        Op::Call(f, a) => call(f, slots[a]),
        leaf_op => leaf(leaf_op),
    }
}

fn call<S: Real>(f: Function, x: S) -> S {
    match f {
        Function::Sqrt => x.sqrt(),
        Function::Sin => x.sin(),
        Function::Cos => x.cos(),
        Function::Tan => x.tan(),
        Function::Exp => x.exp(),
        Function::Ln => x.ln(),
        Function::Abs => x.abs(),
        Function::Sign => x.sign(),
        Function::Floor => x.floor(),
        // Lowered to `Op::Atan2`, `Op::Max`, `Op::Min` and min/max/arithmetic (smoothstep),
        // floor and arithmetic (mod): never a one-argument call on a tape.
        Function::Atan2 | Function::Max | Function::Min | Function::SmoothStep | Function::Mod => {
            S::constant(f64::NAN)
        }
    }
}

/// `smoothstep(x, x0, x1)` as the spec defines it (`mbs_spec::piecewise::smoothstep`), written
/// out in operations the tapes have: `s²(3 − 2s)`, `s = min(max((x − x0)/(x1 − x0), 0), 1)`.
fn smoothstep(args: &[Expr]) -> Expr {
    let bin = |op, a: Expr, b: Expr| Expr::Binary(op, Box::new(a), Box::new(b));
    let call = |f, a: Expr, b: Expr| Expr::Call(f, vec![a, b]);
    let (x, x0, x1) = (args[0].clone(), args[1].clone(), args[2].clone());
    let ratio = bin(
        BinaryOp::Div,
        bin(BinaryOp::Sub, x, x0.clone()),
        bin(BinaryOp::Sub, x1, x0),
    );
    let s = call(
        Function::Min,
        call(Function::Max, ratio, Expr::Number(0.0)),
        Expr::Number(1.0),
    );
    let rest = bin(
        BinaryOp::Sub,
        Expr::Number(3.0),
        bin(BinaryOp::Mul, Expr::Number(2.0), s.clone()),
    );
    bin(BinaryOp::Mul, bin(BinaryOp::Mul, s.clone(), s), rest)
}

/// `mod(x, p)` as the spec defines it (`mbs_spec::piecewise::modulo`), written out in
/// operations the tapes have: `x − p·floor(x/p)`.
fn modulo(args: &[Expr]) -> Expr {
    let bin = |op, a: Expr, b: Expr| Expr::Binary(op, Box::new(a), Box::new(b));
    let (x, p) = (args[0].clone(), args[1].clone());
    let whole = Expr::Call(
        Function::Floor,
        vec![bin(BinaryOp::Div, x.clone(), p.clone())],
    );
    bin(BinaryOp::Sub, x, bin(BinaryOp::Mul, p, whole))
}

impl Tape {
    /// Evaluate the parameter tape: `values` are the parameter values set by parameter index
    /// (literal ones, and derived ones where `overridden`); `out` (one entry per slot) receives
    /// the folded constants.
    pub fn fold_parameters(&self, values: &[f64], overridden: &[bool], out: &mut [f64]) {
        for (k, &op) in self.ops.iter().enumerate() {
            let (done, rest) = out.split_at_mut(k);
            rest[0] = value(op, done, |leaf| match leaf {
                Op::Literal(i) => values[i],
                Op::Derived(i, _) if overridden[i] => values[i],
                Op::Derived(_, def) => done[def],
                Op::Number(v) => v,
                Op::PowFolded(a, p) => done[a].powf(done[p]),
                _ => f64::NAN,
            });
        }
    }

    /// Evaluate the load tape at the state `(y, ẏ)`, inputs `u` and time `t` into `out` (one
    /// entry per slot); `kinematic` holds the values of [`Tapes::kinematic`] at that state.
    pub fn evaluate_values<S: Real>(
        &self,
        folded: &[f64],
        state: (&[S], &[S]),
        kinematic: &[S],
        u: &[S],
        t: S,
        out: &mut [S],
    ) {
        let (y, yd) = state;
        for (k, &op) in self.ops.iter().enumerate() {
            let (done, rest) = out.split_at_mut(k);
            rest[0] = value(op, done, |leaf| match leaf {
                Op::Folded(p) => S::constant(folded[p]),
                Op::Coordinate(i) => y[i],
                Op::Velocity(i) => yd[i],
                Op::Kinematic(k) => kinematic[k],
                Op::Input(i) => u[i],
                Op::Time => t,
                Op::PowFolded(a, p) => done[a].powc(folded[p]),
                // Parameter-tape leaves never appear on the load tape.
                _ => S::constant(f64::NAN),
            });
        }
    }
}

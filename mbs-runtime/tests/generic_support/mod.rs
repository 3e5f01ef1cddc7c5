//! Shared helpers for the generic-solver tests: building `Model` values by hand, a seeded
//! random generator, and finite differences.
#![allow(dead_code)]

use mbs_runtime::generic::GenericModel;
use mbs_runtime::{Evaluation, Multibody};
use mbs_spec::{
    Axis, BinaryOp, Body, Coordinate, CoordinateId, CoordinateKind, Dimension, Expr, Frame,
    FrameId, Function, Input, InputId, Model, Parameter, ParameterDefinition, ParameterId, Point,
    PointId, Rotation, Symbol,
};

/// A number.
pub fn num(v: f64) -> Expr {
    Expr::Number(v)
}
/// Coordinate `y_i`.
pub fn y(i: usize) -> Expr {
    Expr::Symbol(Symbol::Coordinate(CoordinateId(i)))
}
/// Parameter `i`.
pub fn par(i: usize) -> Expr {
    Expr::Symbol(Symbol::Parameter(ParameterId(i)))
}
/// Input `u_i`.
pub fn input(i: usize) -> Expr {
    Expr::Symbol(Symbol::Input(InputId(i)))
}
/// Time.
pub fn time() -> Expr {
    Expr::Symbol(Symbol::Time)
}
fn bin(op: BinaryOp, a: Expr, b: Expr) -> Expr {
    Expr::Binary(op, Box::new(a), Box::new(b))
}
/// a + b
pub fn add(a: Expr, b: Expr) -> Expr {
    bin(BinaryOp::Add, a, b)
}
/// a − b
pub fn sub(a: Expr, b: Expr) -> Expr {
    bin(BinaryOp::Sub, a, b)
}
/// a · b
pub fn mul(a: Expr, b: Expr) -> Expr {
    bin(BinaryOp::Mul, a, b)
}
/// a / b
pub fn div(a: Expr, b: Expr) -> Expr {
    bin(BinaryOp::Div, a, b)
}
/// a ^ b
pub fn pow(a: Expr, b: Expr) -> Expr {
    bin(BinaryOp::Pow, a, b)
}
/// f(a)
pub fn call(f: Function, a: Expr) -> Expr {
    Expr::Call(f, vec![a])
}
/// −a
pub fn neg(a: Expr) -> Expr {
    Expr::Neg(Box::new(a))
}
/// A constant 3-vector.
pub fn v3(v: [f64; 3]) -> [Expr; 3] {
    v.map(Expr::Number)
}
/// The zero 3-vector.
pub fn zero3() -> [Expr; 3] {
    v3([0.0; 3])
}

/// A `Model` under construction.
pub struct Builder {
    pub model: Model,
}

impl Builder {
    /// An empty model with the world frame and gravity −9.81 m/s² along z.
    pub fn new(dimension: Dimension) -> Self {
        Builder {
            model: Model {
                name: "test".into(),
                dimension,
                gravity: v3([0.0, 0.0, -9.81]),
                parameters: vec![],
                coordinates: vec![],
                inputs: vec![],
                frames: vec![Frame {
                    name: "world".into(),
                    parent: None,
                    translation: zero3(),
                    rotations: vec![],
                }],
                bodies: vec![],
                points: vec![],
                couplings: vec![],
                loads: vec![],
                closures: vec![],
                outputs: vec![],
            },
        }
    }

    /// A literal parameter; returns its index.
    pub fn literal(&mut self, name: &str, value: f64) -> usize {
        self.model.parameters.push(Parameter {
            name: name.into(),
            definition: ParameterDefinition::Literal(value),
            value,
        });
        self.model.parameters.len() - 1
    }

    /// A derived parameter with its default value; returns its index.
    pub fn derived(&mut self, name: &str, definition: Expr, value: f64) -> usize {
        self.model.parameters.push(Parameter {
            name: name.into(),
            definition: ParameterDefinition::Derived(definition),
            value,
        });
        self.model.parameters.len() - 1
    }

    /// A coordinate; returns its index.
    pub fn coordinate(&mut self, name: &str, kind: CoordinateKind, minimal: bool) -> usize {
        self.model.coordinates.push(Coordinate {
            name: name.into(),
            kind,
            reference: 0.0,
            minimal,
        });
        self.model.coordinates.len() - 1
    }

    /// An input; returns its index.
    pub fn input(&mut self, name: &str) -> usize {
        self.model.inputs.push(Input { name: name.into() });
        self.model.inputs.len() - 1
    }

    /// A frame.
    pub fn frame(
        &mut self,
        name: &str,
        parent: FrameId,
        translation: [Expr; 3],
        rotations: Vec<(Axis, Expr)>,
    ) -> FrameId {
        self.model.frames.push(Frame {
            name: name.into(),
            parent: Some(parent),
            translation,
            rotations: rotations
                .into_iter()
                .map(|(axis, angle)| Rotation { axis, angle })
                .collect(),
        });
        FrameId(self.model.frames.len() - 1)
    }

    /// A body with constant mass properties; inertia `[I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]`.
    pub fn body(&mut self, name: &str, frame: FrameId, mass: f64, cog: [f64; 3], inertia: [f64; 6]) {
        self.body_expr(name, frame, num(mass), v3(cog), inertia.map(Expr::Number));
    }

    /// A body with mass properties as expressions.
    pub fn body_expr(
        &mut self,
        name: &str,
        frame: FrameId,
        mass: Expr,
        cog: [Expr; 3],
        inertia: [Expr; 6],
    ) {
        self.model.bodies.push(Body {
            name: name.into(),
            frame,
            mass,
            cog,
            inertia,
        });
    }

    /// A point.
    pub fn point(&mut self, name: &str, frame: FrameId, position: [Expr; 3]) -> PointId {
        self.model.points.push(Point {
            name: name.into(),
            frame,
            position,
        });
        PointId(self.model.points.len() - 1)
    }

    /// Compile into a generic model.
    pub fn build(&self) -> GenericModel {
        match GenericModel::new(&self.model) {
            Ok(m) => m,
            Err(e) => panic!("test model does not compile: {e}"),
        }
    }
}

/// A small deterministic generator (splitmix64), so the tests need no extra dependency.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A vector of uniform entries.
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// Evaluate at a state into fresh buffers.
pub fn evaluate(model: &GenericModel, y: &[f64], yd: &[f64], u: &[f64], t: f64) -> Evaluation {
    let mut out = Evaluation::new(model.dimensions());
    model.evaluate(y, yd, u, t, &mut out).expect("evaluate");
    out
}

/// `x + h d`
pub fn shifted(x: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    x.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

/// Central difference of a vector function along direction `d` with step `h`.
pub fn central(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    let (p, m) = (f(&shifted(x, d, h)), f(&shifted(x, d, -h)));
    p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
}

/// Unit vector `e_i` of length `n`.
pub fn unit(n: usize, i: usize) -> Vec<f64> {
    (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect()
}

/// Max-norm of `a − b` relative to `max(1, |b|_∞)`.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |e, (x, z)| e.max((x - z).abs())) / scale
}

/// Assert `a ≈ b` to `tol` relative (max-norm, scale at least 1).
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    let e = rel_err(a, b);
    assert!(e <= tol, "{what}: relative error {e:e} > {tol:e}\n got {a:?}\nwant {b:?}");
}

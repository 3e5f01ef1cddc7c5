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
                plane: Default::default(),
                gravity: v3([0.0, 0.0, -9.81]),
                parameters: vec![],
                coordinates: vec![],
                prescribed: vec![],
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
            range: Default::default(),
        });
        self.model.parameters.len() - 1
    }

    /// A derived parameter with its default value; returns its index.
    pub fn derived(&mut self, name: &str, definition: Expr, value: f64) -> usize {
        self.model.parameters.push(Parameter {
            name: name.into(),
            definition: ParameterDefinition::Derived(definition),
            value,
            range: Default::default(),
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
    pub fn body(
        &mut self,
        name: &str,
        frame: FrameId,
        mass: f64,
        cog: [f64; 3],
        inertia: [f64; 6],
    ) {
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

/// Five-point central difference of a vector function along direction `d` with step `h`:
/// `(8 (f(h) − f(−h)) − (f(2h) − f(−2h))) / 12h`, truncation error O(h⁴), rounding ~ε |f| / h.
pub fn central(f: impl Fn(&[f64]) -> Vec<f64>, x: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    let (p1, m1) = (f(&shifted(x, d, h)), f(&shifted(x, d, -h)));
    let (p2, m2) = (f(&shifted(x, d, 2.0 * h)), f(&shifted(x, d, -2.0 * h)));
    (0..p1.len())
        .map(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h))
        .collect()
}

/// Unit vector `e_i` of length `n`.
pub fn unit(n: usize, i: usize) -> Vec<f64> {
    (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect()
}

/// Max-norm of `a − b` relative to `max(1, |b|_∞)`.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, z)| e.max((x - z).abs()))
        / scale
}

/// Assert `a ≈ b` to `tol` relative (max-norm, scale at least 1).
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    let e = rel_err(a, b);
    assert!(
        e <= tol,
        "{what}: relative error {e:e} > {tol:e}\n got {a:?}\nwant {b:?}"
    );
}

/// A planar model exercising everything: nonlinear joint expressions with every function, all
/// coupling kinds, loads with reactions in rotating axes depending on inputs and time, a point
/// and a rotation closure, and outputs of every quantity. `y^b` has 5 entries, 3 inputs.
pub fn planar_kitchen_sink() -> Builder {
    use mbs_spec::{Closure, Coupling, Load, Output, Quantity};
    let mut b = Builder::new(Dimension::Planar);
    let stiff = b.literal("stiff", 500.0);
    let half = b.derived("half_stiff", div(par(stiff), num(2.0)), 250.0);
    b.coordinate("x", CoordinateKind::Translational, false);
    b.coordinate("z", CoordinateKind::Translational, false);
    b.coordinate("beta1", CoordinateKind::Rotational, true);
    b.coordinate("l", CoordinateKind::Translational, false);
    b.coordinate("beta2", CoordinateKind::Rotational, true);
    for name in ["fx", "fz", "torque"] {
        b.input(name);
    }
    let beta1 = add(
        y(2),
        mul(num(0.1), call(Function::Exp, mul(num(0.2), y(0)))),
    );
    let one = b.frame(
        "one",
        FrameId::WORLD,
        [
            add(y(0), mul(num(0.05), pow(y(1), num(2.0)))),
            num(0.0),
            add(
                y(1),
                mul(
                    num(0.02),
                    call(Function::Ln, add(num(3.0), call(Function::Sin, y(0)))),
                ),
            ),
        ],
        vec![(Axis::Y, beta1)],
    );
    let atan = Expr::Call(Function::Atan2, vec![y(3), add(num(2.0), y(0))]);
    let two = b.frame(
        "two",
        one,
        [
            add(
                y(3),
                mul(num(0.1), call(Function::Tan, mul(num(0.3), y(4)))),
            ),
            num(0.0),
            add(
                mul(num(0.05), atan),
                mul(
                    num(0.01),
                    call(Function::Sqrt, add(num(2.0), mul(y(1), y(1)))),
                ),
            ),
        ],
        vec![
            (Axis::Y, div(y(4), add(num(2.0), call(Function::Cos, y(3))))),
            (
                Axis::Y,
                mul(
                    num(0.05),
                    pow(
                        add(num(2.0), call(Function::Cos, y(1))),
                        add(num(1.0), mul(num(0.1), y(0))),
                    ),
                ),
            ),
        ],
    );
    let three = b.frame(
        "three",
        two,
        [
            num(0.2),
            num(0.0),
            mul(num(0.01), call(Function::Abs, y(0))),
        ],
        vec![(Axis::Y, neg(y(4)))],
    );
    b.body(
        "one",
        one,
        3.0,
        [0.1, 0.0, 0.0],
        [0.0, 0.4, 0.0, 0.0, 0.0, 0.0],
    );
    b.body(
        "two",
        two,
        1.0,
        [0.2, 0.0, -0.1],
        [0.0, 0.1, 0.0, 0.0, 0.0, 0.0],
    );
    b.body(
        "three",
        three,
        0.5,
        [0.05, 0.0, 0.0],
        [0.0, 0.02, 0.0, 0.0, 0.0, 0.0],
    );
    let p = b.point("p", two, v3([0.3, 0.0, 0.1]));
    let q = b.point("q", one, v3([-0.2, 0.0, 0.05]));
    let anchor = b.point("anchor", FrameId::WORLD, v3([0.3, 0.0, 0.8]));
    let pin = b.point("pin", three, v3([0.1, 0.0, 0.0]));
    let sin_t = Expr::Call(Function::Sin, vec![time()]);
    b.model.loads.push(Load::Force {
        name: "push".into(),
        point: p,
        components: [input(0), num(0.0), add(mul(input(1), sin_t), num(2.0))],
        axes: one,
        reaction: Some(q),
    });
    b.model.loads.push(Load::Torque {
        name: "twist".into(),
        frame: two,
        components: [num(0.0), mul(input(2), time()), num(0.0)],
        axes: FrameId::WORLD,
        reaction: Some(one),
    });
    b.model.couplings.push(Coupling::PointToPoint {
        name: "rope".into(),
        a: anchor,
        b: p,
        stiffness: par(stiff),
        damping: num(9.0),
        free_length: num(0.2),
    });
    b.model.couplings.push(Coupling::Bushing {
        name: "bush".into(),
        a: one,
        b: two,
        axes: two,
        translational_stiffness: [num(120.0), num(0.0), par(half)],
        translational_damping: v3([1.0, 0.0, 2.0]),
        rotational_stiffness: v3([0.0, 50.0, 0.0]),
        rotational_damping: v3([0.0, 0.5, 0.0]),
    });
    b.model.couplings.push(Coupling::OnCoordinate {
        name: "stroke".into(),
        coordinate: CoordinateId(3),
        stiffness: num(500.0),
        damping: num(4.0),
        free_value: num(0.3),
    });
    b.model.closures.push(Closure::Point {
        name: "pin".into(),
        a: anchor,
        b: pin,
    });
    b.model.closures.push(Closure::Rotation {
        name: "level".into(),
        a: FrameId::WORLD,
        b: three,
        axes: vec![Axis::Y],
    });
    for (name, quantity) in [
        ("r_p", Quantity::Position),
        ("v_p", Quantity::Velocity),
        ("a_p", Quantity::Acceleration),
    ] {
        b.model.outputs.push(Output {
            name: name.into(),
            point: p,
            quantity,
        });
    }
    b
}

/// A spatial model exercising everything: three bodies with full inertia tensors, chained
/// three-axis rotations with nonlinear angles, a spatial bushing in moving axes, a spring, an
/// on-coordinate spring, loads with reactions in moving axes, a point and a two-axis rotation
/// closure, and outputs. `y^b` has 8 entries, 3 inputs.
pub fn spatial_kitchen_sink() -> Builder {
    use mbs_spec::{Closure, Coupling, Load, Output, Quantity};
    let mut b = Builder::new(Dimension::Spatial);
    b.model.gravity = v3([0.3, -0.5, -9.81]);
    for (name, kind) in [
        ("psi", CoordinateKind::Rotational),
        ("theta", CoordinateKind::Rotational),
        ("phi", CoordinateKind::Rotational),
        ("s", CoordinateKind::Translational),
        ("chi", CoordinateKind::Rotational),
        ("x", CoordinateKind::Translational),
        ("w", CoordinateKind::Translational),
        ("zeta", CoordinateKind::Rotational),
    ] {
        let minimal = matches!(name, "psi" | "theta" | "phi");
        b.coordinate(name, kind, minimal);
    }
    for name in ["f0", "f1", "f2"] {
        b.input(name);
    }
    let a = b.frame(
        "a",
        FrameId::WORLD,
        [y(5), num(0.2), mul(num(0.5), call(Function::Sin, y(6)))],
        vec![
            (Axis::Z, y(0)),
            (Axis::X, y(1)),
            (Axis::Y, add(y(2), mul(num(0.3), pow(y(3), num(2.0))))),
        ],
    );
    let bb = b.frame("b", a, [y(3), num(0.1), num(0.0)], vec![(Axis::X, y(4))]);
    let c = b.frame(
        "c",
        FrameId::WORLD,
        [y(6), num(0.0), num(0.3)],
        vec![(Axis::Z, y(7)), (Axis::X, mul(num(0.2), y(5)))],
    );
    b.body(
        "a",
        a,
        4.0,
        [0.2, 0.1, -0.05],
        [0.9, 1.3, 0.7, 0.12, -0.08, 0.05],
    );
    b.body(
        "b",
        bb,
        1.5,
        [0.0, 0.3, 0.1],
        [0.2, 0.3, 0.25, -0.03, 0.02, 0.04],
    );
    b.body(
        "c",
        c,
        2.5,
        [-0.1, 0.0, 0.2],
        [0.5, 0.4, 0.6, 0.05, 0.01, -0.02],
    );
    let pb = b.point("pb", bb, v3([0.1, 0.2, -0.1]));
    let pa = b.point("pa", a, v3([-0.1, 0.05, 0.2]));
    let pc = b.point("pc", c, v3([0.3, 0.1, 0.0]));
    let ground = b.point("ground", FrameId::WORLD, v3([1.0, -0.5, 0.2]));
    b.model.couplings.push(Coupling::Bushing {
        name: "bush".into(),
        a,
        b: c,
        axes: bb,
        translational_stiffness: v3([100.0, 200.0, 300.0]),
        translational_damping: v3([1.0, 2.0, 3.0]),
        rotational_stiffness: v3([40.0, 50.0, 60.0]),
        rotational_damping: v3([0.4, 0.5, 0.6]),
    });
    b.model.couplings.push(Coupling::PointToPoint {
        name: "rope".into(),
        a: ground,
        b: pb,
        stiffness: num(250.0),
        damping: num(5.0),
        free_length: num(0.3),
    });
    b.model.couplings.push(Coupling::OnCoordinate {
        name: "stroke".into(),
        coordinate: CoordinateId(3),
        stiffness: num(80.0),
        damping: num(1.0),
        free_value: num(0.1),
    });
    b.model.loads.push(Load::Force {
        name: "push".into(),
        point: pb,
        components: [input(0), mul(input(1), time()), num(1.0)],
        axes: c,
        reaction: Some(pa),
    });
    b.model.loads.push(Load::Torque {
        name: "twist".into(),
        frame: c,
        components: [input(2), num(0.5), mul(input(0), input(1))],
        axes: a,
        reaction: Some(bb),
    });
    b.model.closures.push(Closure::Point {
        name: "meet".into(),
        a: pc,
        b: pb,
    });
    b.model.closures.push(Closure::Rotation {
        name: "align".into(),
        a: bb,
        b: c,
        axes: vec![Axis::X, Axis::Z],
    });
    for (name, quantity) in [
        ("r_b", Quantity::Position),
        ("v_b", Quantity::Velocity),
        ("a_b", Quantity::Acceleration),
    ] {
        b.model.outputs.push(Output {
            name: name.into(),
            point: pb,
            quantity,
        });
    }
    b
}

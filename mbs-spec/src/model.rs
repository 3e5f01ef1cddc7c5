//! The checked model: what validation produces, and the one contract that the symbolic
//! derivation (`mbs-codegen`) and the generic solver (`mbs-runtime`) both consume.
//!
//! Everything here is *spatial*: vectors have three components `[x, y, z]`, rotations are 3×3.
//! A planar spec (plane x–z, rotations about +y only) is stored as its spatial special case:
//! its 2-vectors `[x, z]` become `[x, 0, z]`, its scalar inertia `I` becomes `I_yy` (the other
//! entries zero, as they never act), and it has only [`Axis::Y`] rotations. Consumers use
//! [`Dimension::components`] to pick the components that exist (for closing conditions and
//! outputs).
//!
//! # Conventions (SI units throughout)
//! - Frames form a tree rooted at the world frame [`FrameId::WORLD`]; `frames` is ordered so that
//!   a parent always comes before its children. A frame's origin is at
//!   `r = r_parent + R_parent · translation` and its orientation is
//!   `R = R_parent · R_1(angle_1) · R_2(angle_2) ⋯` (the elementary rotations in order).
//!   `R` maps frame coordinates to world coordinates.
//! - The elementary rotation about +y by β is
//!   `[[cos β, 0, sin β], [0, 1, 0], [−sin β, 0, cos β]]`; about +x and +z the usual
//!   right-handed matrices. In the plane this is `r = [[cos β, sin β], [−sin β, cos β]] r_body`.
//! - Couplings produce generalized forces from scalar *deflections* `δ_j(y^b)`; each deflection has
//!   a stiffness `k_j` and a damping `d_j`, its generalized force is `(∂δ_j/∂y^b)ᵀ (k_j δ_j + d_j δ̇_j)`
//!   and belongs to `k^b` (it appears on the left-hand side, as the paper groups it). Each
//!   variant of [`Coupling`] documents its deflections.
//! - Loads (gravity, [`Load`]) belong to `q^b`: a force `F` (world components) at point `P`
//!   contributes `J_T,Pᵀ F`, a torque `T` (world components) on frame `K` contributes `J_R,Kᵀ T`;
//!   a reaction contributes the same with the opposite sign at its own point or frame.

use crate::expr::{CoordinateId, Expr, ParameterId};

/// Planar (x–z plane, rotations about +y) or spatial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dimension {
    /// Motion in the x–z plane, z up, rotations about +y.
    Planar,
    /// Motion in space.
    Spatial,
}

impl Dimension {
    /// The components of a spatial vector that exist in this dimension: `[0, 2]` (x, z) in the
    /// plane, `[0, 1, 2]` in space.
    pub fn components(self) -> &'static [usize] {
        match self {
            Dimension::Planar => &[0, 2],
            Dimension::Spatial => &[0, 1, 2],
        }
    }

    /// The rotation axes that exist: only y in the plane.
    pub fn rotation_components(self) -> &'static [usize] {
        match self {
            Dimension::Planar => &[1],
            Dimension::Spatial => &[0, 1, 2],
        }
    }

    /// Degrees of freedom of one free rigid body: 3 in the plane, 6 in space.
    pub fn body_dofs(self) -> usize {
        match self {
            Dimension::Planar => 3,
            Dimension::Spatial => 6,
        }
    }
}

/// The plane a planar spec is written in. The model is stored in the x–z form either way
/// (`plane.rs` translates an x–y spec); this records what the author wrote, for reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Plane {
    /// x–z, z up, angles turning +x toward −z (the stored form; also every spatial model).
    #[default]
    Xz,
    /// x–y, y up, counter-clockwise angles (`plane = "xy"`).
    Xy,
}

/// A coordinate axis of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x
    X,
    /// y (the only rotation axis in a planar spec)
    Y,
    /// z (up in the paper's plane)
    Z,
}

impl Axis {
    /// 0, 1, 2 for x, y, z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// Index of a frame in [`Model::frames`]; index 0 is the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FrameId(pub usize);

impl FrameId {
    /// The inertial world frame.
    pub const WORLD: FrameId = FrameId(0);
}

/// Index of a point in [`Model::points`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct PointId(pub usize);

/// A named parameter. `value` is evaluated; `definition` is how the spec wrote it.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// A validated Rust identifier.
    pub name: String,
    /// How the spec defines it: a literal number, or an expression over earlier parameters.
    pub definition: ParameterDefinition,
    /// Its numeric value with every parameter at its spec default.
    pub value: f64,
    /// The values it may take, from the spec's annotation (`{ value = 0.3, min_exclusive = 0,
    /// unit = "m" }`); unbounded by default. `check` holds the spec value to it,
    /// `set_parameter` of both models every value set.
    pub range: crate::physical::ParameterRange,
}

/// How a parameter is defined.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterDefinition {
    /// A number given in the spec: a run-time settable parameter.
    Literal(f64),
    /// An expression over parameters that come earlier in [`Model::parameters`] (the list is
    /// ordered so that dependencies come first); recomputed when those change.
    Derived(Expr),
}

/// Whether a coordinate is a length or an angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CoordinateKind {
    /// metres
    Translational,
    /// radians
    Rotational,
}

/// A generalized coordinate of the open loop, an entry of `y^b`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// A validated Rust identifier.
    pub name: String,
    /// Length (m) or angle (rad).
    pub kind: CoordinateKind,
    /// Value in the reference configuration (m or rad); the starting guess of loop closure.
    pub reference: f64,
    /// Whether it is one of the minimal (independent) coordinates `y` after loop closure.
    pub minimal: bool,
}

/// A prescribed (rheonomic) coordinate `y_p(t)`: a coordinate whose motion is given, not
/// computed, e.g. the height of a road under a tyre or the angle of a driven crank. It is not
/// a state and not an entry of `y^b`: `M^b`, `k^b`, `q^b` are over the free coordinates only,
/// and the terms of its motion (`M_fp ÿ_p` and the velocity products with `ẏ_p`) are part of
/// `k^b`. Only frame placements (`translation`, rotation angles) may use it. Closures on a
/// frame it moves depend on `t` ([`Model::closures_depend_on_time`]) and, for a motion given
/// by inputs, on `u` ([`Model::closures_depend_on_inputs`]); outputs on such a frame on both.
#[derive(Clone, Debug, PartialEq)]
pub struct PrescribedCoordinate {
    /// A validated Rust identifier.
    pub name: String,
    /// Length (m) or angle (rad).
    pub kind: CoordinateKind,
    /// Its value `y_p(t)` (m or rad): an expression in parameters and `t` (and inputs when
    /// `derivatives` are given).
    pub position: Expr,
    /// `[ẏ_p, ÿ_p]` (m/s, m/s² or rad/s, rad/s²) as the spec gives them, in parameters, `t`
    /// and inputs; `None`: both are the exact time derivatives of `position`, derived by
    /// the consumer (symbolically in the generated code, by forward jets in the generic solver).
    pub derivatives: Option<[Expr; 2]>,
}

/// A named input, an entry of `u` (N for forces, N m for torques).
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// A validated Rust identifier.
    pub name: String,
}

/// An elementary rotation about a frame axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Rotation {
    /// Axis of the rotation (in the frame being rotated).
    pub axis: Axis,
    /// Angle in radians; an expression in parameters and coordinates.
    pub angle: Expr,
}

/// A frame of the kinematic tree.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// A validated Rust identifier; the world frame is called `world`.
    pub name: String,
    /// The parent; `None` only for the world frame.
    pub parent: Option<FrameId>,
    /// Origin relative to the parent's origin, in the parent's axes (m); expressions in
    /// parameters and coordinates. All zero for the world.
    pub translation: [Expr; 3],
    /// Elementary rotations applied after the translation, in order.
    pub rotations: Vec<Rotation>,
}

/// A rigid body fixed to a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// A validated Rust identifier.
    pub name: String,
    /// The frame the body moves with.
    pub frame: FrameId,
    /// Mass (kg); an expression in parameters.
    pub mass: Expr,
    /// Centre of gravity in the frame's coordinates (m); expressions in parameters.
    pub cog: [Expr; 3],
    /// Inertia tensor about the CoG in the frame's axes (kg m²), as
    /// `[I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]`; expressions in parameters. A planar body has only
    /// `I_yy` (≥ 0; zero for a point mass), the rest are zero. A spatial tensor is positive
    /// definite.
    pub inertia: [Expr; 6],
}

/// A named point fixed to a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// A validated Rust identifier.
    pub name: String,
    /// The frame it is fixed to.
    pub frame: FrameId,
    /// Position in the frame's coordinates (m); expressions in parameters.
    pub position: [Expr; 3],
}

/// A massless spring-damper element. Stiffness in N/m (translational) or N m/rad (rotational),
/// damping in N s/m or N m s/rad; expressions in parameters.
// A bushing carries twelve expressions; boxing them would only complicate every consumer of
// this build-time structure, which is never stored in bulk.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Coupling {
    /// Point-to-point spring-damper: one deflection `δ = |r_b − r_a| − free_length` (m).
    PointToPoint {
        /// A validated Rust identifier.
        name: String,
        /// First end point.
        a: PointId,
        /// Second end point.
        b: PointId,
        /// N/m
        stiffness: Expr,
        /// N s/m
        damping: Expr,
        /// m
        free_length: Expr,
    },
    /// Bushing between the origins of frames `a` and `b`, with per-axis translational and
    /// rotational spring-dampers in the axes of frame `axes`. Deflections:
    /// - translational `δ_i = (R_axesᵀ (r_b − r_a))_i` (m), for the axes of the dimension;
    /// - rotational, in the plane: `δ_y = φ_b − φ_a`, the exact relative angle (the sum of the
    ///   y-rotation angles from the world to `b` minus that to `a`); in space: the small-angle
    ///   rotation vector `δ = ½ vee(R_axesᵀ (R_b R_aᵀ − R_a R_bᵀ) R_axes)` (exact to first
    ///   order in the relative rotation).
    ///
    /// A zero stiffness and damping on an axis leaves that axis free. A rotational
    /// spring-damper between two frames is a bushing with only rotational entries.
    Bushing {
        /// A validated Rust identifier.
        name: String,
        /// First frame.
        a: FrameId,
        /// Second frame.
        b: FrameId,
        /// The frame whose axes the per-axis constants refer to.
        axes: FrameId,
        /// `[k_x, k_y, k_z]` in N/m.
        translational_stiffness: [Expr; 3],
        /// `[d_x, d_y, d_z]` in N s/m.
        translational_damping: [Expr; 3],
        /// `[k_rx, k_ry, k_rz]` in N m/rad.
        rotational_stiffness: [Expr; 3],
        /// `[d_rx, d_ry, d_rz]` in N m s/rad.
        rotational_damping: [Expr; 3],
    },
    /// Spring-damper acting directly on one coordinate: `δ = y_i − free_value`.
    OnCoordinate {
        /// A validated Rust identifier.
        name: String,
        /// The coordinate.
        coordinate: CoordinateId,
        /// N/m or N m/rad.
        stiffness: Expr,
        /// N s/m or N m s/rad.
        damping: Expr,
        /// Value of the coordinate at which the spring is relaxed (m or rad).
        free_value: Expr,
    },
}

impl Coupling {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            Coupling::PointToPoint { name, .. }
            | Coupling::Bushing { name, .. }
            | Coupling::OnCoordinate { name, .. } => name,
        }
    }
}

/// An applied force or torque. Components are expressions in parameters, inputs, time `t`,
/// coordinates, velocities ([`crate::Symbol::Velocity`]) and named kinematic quantities
/// ([`crate::Symbol::Kinematic`]: deflections and their rates, point positions and
/// velocities): force laws of the state, which may use the piecewise functions of
/// [`crate::piecewise`].
#[derive(Clone, Debug, PartialEq)]
pub enum Load {
    /// Force (N) at a point, components in the axes of frame `axes` (so it turns with that frame).
    /// With a reaction point, the opposite force acts there (action–reaction pair).
    Force {
        /// A validated Rust identifier.
        name: String,
        /// Where it acts.
        point: PointId,
        /// Components `[F_x, F_y, F_z]` in the axes of `axes` (N).
        components: [Expr; 3],
        /// The frame whose axes the components refer to.
        axes: FrameId,
        /// Where the reaction `−F` acts, if any.
        reaction: Option<PointId>,
    },
    /// Torque (N m) on a frame, components in the axes of frame `axes`. With a reaction frame,
    /// the opposite torque acts there.
    Torque {
        /// A validated Rust identifier.
        name: String,
        /// The frame it acts on.
        frame: FrameId,
        /// Components `[T_x, T_y, T_z]` in the axes of `axes` (N m); only `T_y` in the plane.
        components: [Expr; 3],
        /// The frame whose axes the components refer to.
        axes: FrameId,
        /// Where the reaction `−T` acts, if any.
        reaction: Option<FrameId>,
    },
}

impl Load {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            Load::Force { name, .. } | Load::Torque { name, .. } => name,
        }
    }
}

/// A loop-closing condition `c(y^b) = 0`.
#[derive(Clone, Debug, PartialEq)]
pub enum Closure {
    /// Points `a` and `b` coincide: `c = r_b − r_a` (world components, m); 2 equations (x, z)
    /// in the plane, 3 in space.
    Point {
        /// A validated Rust identifier.
        name: String,
        /// Point on one side of the cut.
        a: PointId,
        /// Point on the other side.
        b: PointId,
    },
    /// Points `a` and `b` coincide along the listed axes of frame `frame` only:
    /// `c_i = (R_frameᵀ (r_b − r_a))_i` (m), one equation per listed axis (in the plane only
    /// x and z). A point sliding in a slot is closed across the slot and free along it.
    PointAlong {
        /// A validated Rust identifier.
        name: String,
        /// Point on one side of the cut.
        a: PointId,
        /// Point on the other side.
        b: PointId,
        /// The frame whose axes the directions are (the world for fixed directions).
        frame: FrameId,
        /// The closed directions, axes of `frame`, without repetition.
        axes: Vec<Axis>,
    },
    /// Points `a` and `b` keep the distance `length` (m), a massless rigid rod between them;
    /// one equation `c = (|r_b − r_a|² − L²) / (2 L)` (m). This form is smooth everywhere
    /// (no square root, defined where the points meet), equals `|r_b − r_a| − L` to second
    /// order near the constraint, so it is in metres like the point closures (the Newton
    /// tolerance means the same), and its Jacobian row `(r_b − r_a)ᵀ (J_b − J_a) / L` has unit
    /// scale. `L` is an expression in parameters and must be positive.
    Distance {
        /// A validated Rust identifier.
        name: String,
        /// One end.
        a: PointId,
        /// The other end.
        b: PointId,
        /// The kept distance `L` (m); an expression in parameters.
        length: Expr,
    },
    /// Frames `a` and `b` keep their relative orientation about the listed axes (rad): in the
    /// plane one equation `φ_b − φ_a = 0` (only [`Axis::Y`]); in space, per listed axis
    /// `i`, `(½ vee(R_aᵀ R_b − R_bᵀ R_a))_i = 0`.
    Rotation {
        /// A validated Rust identifier.
        name: String,
        /// First frame.
        a: FrameId,
        /// Second frame.
        b: FrameId,
        /// The constrained axes, in frame `a`.
        axes: Vec<Axis>,
    },
}

impl Closure {
    /// The element's name.
    pub fn name(&self) -> &str {
        match self {
            Closure::Point { name, .. }
            | Closure::PointAlong { name, .. }
            | Closure::Distance { name, .. }
            | Closure::Rotation { name, .. } => name,
        }
    }

    /// How many scalar equations this closure adds.
    pub fn equations(&self, dimension: Dimension) -> usize {
        match self {
            Closure::Point { .. } => dimension.components().len(),
            Closure::PointAlong { axes, .. } | Closure::Rotation { axes, .. } => axes.len(),
            Closure::Distance { .. } => 1,
        }
    }

    /// What each of its scalar closing conditions constrains, in the order of `c`: `x`, `y`,
    /// `z` for a point closure (world components; for a point closure along chosen axes, those
    /// axes of its frame), `distance` for a distance closure, `rotation about x|y|z` for a rotation
    /// closure (axes in frame `a`). Runtime errors name a condition as "closure `name` (x)".
    pub fn equation_components(&self, dimension: Dimension) -> Vec<&'static str> {
        const AXES: [&str; 3] = ["x", "y", "z"];
        const ROTATIONS: [&str; 3] = ["rotation about x", "rotation about y", "rotation about z"];
        match self {
            Closure::Point { .. } => dimension.components().iter().map(|&c| AXES[c]).collect(),
            Closure::PointAlong { axes, .. } => axes.iter().map(|a| AXES[a.index()]).collect(),
            Closure::Distance { .. } => vec!["distance"],
            Closure::Rotation { axes, .. } => axes.iter().map(|a| ROTATIONS[a.index()]).collect(),
        }
    }
}

/// What an output measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Position in the world frame (m).
    Position,
    /// Velocity in the world frame (m/s).
    Velocity,
    /// Acceleration in the world frame (m/s²); needs `ÿ^b`.
    Acceleration,
}

/// A named output: a kinematic quantity of a point, world components of the dimension
/// (`[x, z]` in the plane, `[x, y, z]` in space).
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// A validated Rust identifier.
    pub name: String,
    /// The point measured.
    pub point: PointId,
    /// Position, velocity or acceleration.
    pub quantity: Quantity,
}

/// A checked multibody model. Every id inside is valid, every name is a Rust identifier that is
/// not a keyword and unique in its namespace, every expression only mentions what its field
/// allows, the frame tree is acyclic and ordered parents-first, masses are positive and inertia
/// tensors positive definite (planar: `I_yy ≥ 0`, zero allowed for a point mass), and
/// `f = f^b − q` holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The model's name (a validated Rust identifier).
    pub name: String,
    /// Planar or spatial.
    pub dimension: Dimension,
    /// The plane a planar spec was written in (stored as x–z either way).
    pub plane: Plane,
    /// Gravitational acceleration in world components (m/s²); expressions in parameters.
    pub gravity: [Expr; 3],
    /// Parameters, dependencies first.
    pub parameters: Vec<Parameter>,
    /// The open-loop coordinates `y^b`, in spec order (the prescribed ones are not among
    /// them).
    pub coordinates: Vec<Coordinate>,
    /// The prescribed (rheonomic) coordinates, in spec order: given motions, not states.
    pub prescribed: Vec<PrescribedCoordinate>,
    /// The inputs `u`, in spec order.
    pub inputs: Vec<Input>,
    /// The frame tree, world first, parents before children.
    pub frames: Vec<Frame>,
    /// Rigid bodies.
    pub bodies: Vec<Body>,
    /// Named points.
    pub points: Vec<Point>,
    /// Spring-damper couplings.
    pub couplings: Vec<Coupling>,
    /// Applied forces and torques.
    pub loads: Vec<Load>,
    /// Loop-closing conditions.
    pub closures: Vec<Closure>,
    /// Outputs.
    pub outputs: Vec<Output>,
}

impl Model {
    /// `f^b`, the number of open-loop coordinates.
    pub fn open_dofs(&self) -> usize {
        self.coordinates.len()
    }

    /// `q`, the number of scalar closing conditions.
    pub fn constraint_count(&self) -> usize {
        self.closures
            .iter()
            .map(|c| c.equations(self.dimension))
            .sum()
    }

    /// Per scalar closing condition, in the order of `c`: its closure's name and the component
    /// it constrains ([`Closure::equation_components`]).
    pub fn constraint_names(&self) -> Vec<(&str, &'static str)> {
        self.closures
            .iter()
            .flat_map(|c| {
                c.equation_components(self.dimension)
                    .into_iter()
                    .map(move |component| (c.name(), component))
            })
            .collect()
    }

    /// `f`, the number of minimal coordinates.
    pub fn minimal_dofs(&self) -> usize {
        self.coordinates.iter().filter(|c| c.minimal).count()
    }

    /// Indices into `y^b` of the minimal coordinates, in order.
    pub fn minimal_coordinates(&self) -> Vec<CoordinateId> {
        (0..self.coordinates.len())
            .filter(|&i| self.coordinates[i].minimal)
            .map(CoordinateId)
            .collect()
    }

    /// Indices into `y^b` of the dependent coordinates, in order.
    pub fn dependent_coordinates(&self) -> Vec<CoordinateId> {
        (0..self.coordinates.len())
            .filter(|&i| !self.coordinates[i].minimal)
            .map(CoordinateId)
            .collect()
    }

    /// Number of scalar output components.
    pub fn output_components(&self) -> usize {
        self.outputs.len() * self.dimension.components().len()
    }

    /// The loads whose components read the state (coordinates, velocities or named kinematic
    /// quantities): the force laws of the state, in spec order.
    pub fn state_dependent_loads(&self) -> Vec<&Load> {
        self.loads
            .iter()
            .filter(|load| {
                let (Load::Force { components, .. } | Load::Torque { components, .. }) = load;
                let mut reads_state = false;
                for c in components {
                    c.for_each_symbol(&mut |s| {
                        reads_state |= matches!(
                            s,
                            crate::Symbol::Coordinate(_)
                                | crate::Symbol::Velocity(_)
                                | crate::Symbol::Kinematic(_)
                        );
                    });
                }
                reads_state
            })
            .collect()
    }

    /// Per frame (in [`Model::frames`] order), whether a prescribed coordinate moves it: its
    /// own placement or an ancestor's mentions one.
    pub fn frames_moved_by_prescribed(&self) -> Vec<bool> {
        self.frames_moved_by(|_| true)
    }

    /// Per frame, whether one of the prescribed coordinates `which` selects (by index into
    /// [`Model::prescribed`]) moves it.
    pub fn frames_moved_by(&self, which: impl Fn(usize) -> bool) -> Vec<bool> {
        let mut moved = vec![false; self.frames.len()];
        for (k, frame) in self.frames.iter().enumerate() {
            let mut own = false;
            let mut note = |s: crate::Symbol| {
                own |= matches!(s, crate::Symbol::Prescribed(p) if which(p.0));
            };
            frame
                .translation
                .iter()
                .for_each(|e| e.for_each_symbol(&mut note));
            (frame.rotations.iter()).for_each(|r| r.angle.for_each_symbol(&mut note));
            let inherited = frame.parent.is_some_and(|p| moved.get(p.0) == Some(&true));
            moved[k] = own || inherited;
        }
        moved
    }

    /// Per closure (in [`Model::closures`] order), whether a frame in `moved` (per frame, as
    /// [`Model::frames_moved_by`] gives it) carries one of its points or frames.
    pub fn closures_on(&self, moved: &[bool]) -> Vec<bool> {
        let point_moved = |p: PointId| moved[self.points[p.0].frame.0];
        (self.closures.iter())
            .map(|closure| match closure {
                Closure::Point { a, b, .. } | Closure::Distance { a, b, .. } => {
                    point_moved(*a) || point_moved(*b)
                }
                Closure::PointAlong { a, b, frame, .. } => {
                    point_moved(*a) || point_moved(*b) || moved[frame.0]
                }
                Closure::Rotation { a, b, .. } => moved[a.0] || moved[b.0],
            })
            .collect()
    }

    /// Whether the closing conditions depend on time: a closure on a frame a prescribed
    /// coordinate moves (`c(y^b, t)`, with `c_t = ∂c/∂t` in the velocity constraint).
    pub fn closures_depend_on_time(&self) -> bool {
        self.closures_on(&self.frames_moved_by_prescribed())
            .contains(&true)
    }

    /// Per prescribed coordinate (in [`Model::prescribed`] order), whether its motion is given
    /// by inputs: its `position` or its given derivatives mention one.
    pub fn prescribed_by_inputs(&self) -> Vec<bool> {
        let uses_input = |e: &Expr| {
            let mut found = false;
            e.for_each_symbol(&mut |s| found |= matches!(s, crate::Symbol::Input(_)));
            found
        };
        (self.prescribed.iter())
            .map(|p| {
                uses_input(&p.position)
                    || p.derivatives
                        .as_ref()
                        .is_some_and(|[v, a]| uses_input(v) || uses_input(a))
            })
            .collect()
    }

    /// Per closure (in [`Model::closures`] order), whether it is on a frame that a motion
    /// given by inputs moves: its closing conditions are `c(y^b, u, t)`, `c_t` holds the given
    /// `prescribed_velocity` and `γ` the given `prescribed_acceleration`.
    pub fn closures_driven_by_inputs(&self) -> Vec<bool> {
        let by_inputs = self.prescribed_by_inputs();
        self.closures_on(&self.frames_moved_by(|p| by_inputs[p]))
    }

    /// Whether the closing conditions depend on the inputs `u` (a closure on a frame that a
    /// motion given by inputs moves, [`Model::closures_driven_by_inputs`]); such closures
    /// depend on time as well ([`Model::closures_depend_on_time`]).
    pub fn closures_depend_on_inputs(&self) -> bool {
        self.closures_driven_by_inputs().contains(&true)
    }

    /// Whether an output measures a point a prescribed coordinate moves (its value then
    /// depends on `t` and, for a motion given by inputs, on `u`).
    pub fn outputs_depend_on_time(&self) -> bool {
        let moved = self.frames_moved_by_prescribed();
        (self.outputs.iter()).any(|o| moved[self.points[o.point.0].frame.0])
    }

    /// Look a parameter up by name.
    pub fn parameter(&self, name: &str) -> Option<ParameterId> {
        self.parameters
            .iter()
            .position(|p| p.name == name)
            .map(ParameterId)
    }

    /// The parameters' numeric values in order (the spec defaults).
    pub fn parameter_values(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value).collect()
    }
}

//! Kinematics of every frame and point of the tree, recursively from the world:
//! absolute position and rotation, the Jacobian columns `J_T = ∂v/∂ẏ^b`, `J_R = ∂ω/∂ẏ^b`
//! (only the columns that are not exactly zero are stored), velocities, and the *local*
//! accelerations `J̇_T ẏ^b`, `J̇_R ẏ^b` (the accelerations with `ÿ^b = 0`).
//!
//! A frame's origin is `r = r_p + R_p d(y)` and its rotation `R = R_p Q`, `Q = R_1(θ_1) R_2(θ_2) ⋯`
//! (see [`mbs_spec::model`]). With `w = Σ_k (R_1⋯R_{k−1} e_k) θ̇_k` the relative angular
//! velocity in parent axes:
//! - `J_T[:,i] = J_T,p[:,i] + J_R,p[:,i] × (R_p d) + R_p ∂d/∂y_i`
//! - `J_R[:,i] = J_R,p[:,i] + R_p ∂w/∂ẏ_i`
//! - `a = a_p + α_p × R_p d + ω_p × (ω_p × R_p d) + 2 ω_p × R_p ḋ + R_p d̈`
//! - `α = α_p + ω_p × R_p w + R_p ẇ`
//!
//! where `ḋ = Σ ∂d/∂y_i ẏ_i` and `d̈`, `ẇ` are the time derivatives through `y^b` only (the
//! `ÿ^b` parts are in `J ÿ^b`). Composing elementary axes this way is cheaper than
//! differentiating `R`, and it keeps the planar zeros exact.

use mbs_spec::{Frame, FrameId, Model, PointId};

use super::symbols::Symbols;
use super::vector::{self, Mat3, Vec3};
use crate::symbolic::{Arena, ExprId};

/// Sparse Jacobian columns: `columns[i]` is `None` where the column is exactly zero.
pub use super::columns::Columns;
use super::columns::union_of_coordinates;

/// Kinematics of a frame's origin and orientation.
#[derive(Clone, Debug)]
pub struct FrameKinematics {
    /// Origin in world coordinates (m).
    pub position: Vec3,
    /// `R`, frame axes to world axes.
    pub rotation: Mat3,
    /// Columns of `J_T` of the origin.
    pub translational: Columns,
    /// Columns of `J_R`.
    pub rotational: Columns,
    /// Origin velocity `J_T ẏ` (m/s).
    pub velocity: Vec3,
    /// Angular velocity `ω = J_R ẏ` (rad/s), world components.
    pub angular_velocity: Vec3,
    /// Local acceleration `J̇_T ẏ` of the origin (m/s²).
    pub acceleration: Vec3,
    /// Local angular acceleration `J̇_R ẏ` (rad/s²).
    pub angular_acceleration: Vec3,
    /// The planar angle: the sum of the y-rotation angles from the world to this frame, if
    /// every rotation on the way is about y.
    pub planar_angle: Option<ExprId>,
    /// `R_p d`: the origin relative to the parent's origin, world components (m); zero for
    /// the world.
    pub offset: Vec3,
    /// The coordinates that enter this frame's own joint (its translation or rotations), each
    /// with the joint's local columns about this frame's origin (world components), in
    /// coordinate order: the recursive derivation projects subtree wrenches onto these.
    pub joint_columns: Vec<JointColumn>,
}

/// One coordinate's column of a frame's own joint: the frame's motion relative to its parent
/// per unit `ẏ_i`, a rigid motion of the whole subtree about the frame's origin.
#[derive(Clone, Debug)]
pub struct JointColumn {
    /// The coordinate index `i`.
    pub coordinate: usize,
    /// `R_p ∂d/∂y_i`: velocity of the origin relative to the parent's (m/s per unit `ẏ_i`).
    pub translational: Vec3,
    /// `R_p ∂w/∂ẏ_i`: angular velocity relative to the parent (rad/s per unit `ẏ_i`).
    pub rotational: Vec3,
}

/// How velocities are composed along the tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocityForm {
    /// `v = J_T ẏ`, `ω = J_R ẏ` from the full Jacobian columns (a sum over every coordinate
    /// the frame moves with: quadratic in the depth of a chain).
    FromColumns,
    /// `ω = ω_p + R_p w`, `v = v_p + ω_p × R_p d + R_p ḋ`: one step per frame (linear).
    Recursive,
}

/// Kinematics of a point fixed to a frame.
#[derive(Clone, Debug)]
pub struct PointKinematics {
    /// The frame it is fixed to.
    pub frame: FrameId,
    /// World position (m).
    pub position: Vec3,
    /// Columns of `J_T`.
    pub translational: Columns,
    /// Velocity `J_T ẏ` (m/s).
    pub velocity: Vec3,
    /// Local acceleration `J̇_T ẏ` (m/s²).
    pub acceleration: Vec3,
}

/// The kinematics of the whole tree.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// One per [`Model::frames`] entry.
    pub frames: Vec<FrameKinematics>,
    /// One per [`Model::points`] entry.
    pub points: Vec<PointKinematics>,
}

impl Kinematics {
    /// Derive the kinematics of every frame and point of `model`.
    pub fn derive(
        arena: &mut Arena,
        symbols: &Symbols,
        model: &Model,
        velocities: VelocityForm,
    ) -> Self {
        let n = model.coordinates.len();
        let mut frames: Vec<FrameKinematics> = Vec::with_capacity(model.frames.len());
        for frame in &model.frames {
            let kin = match frame.parent {
                None => world(arena, n),
                Some(parent) => child(arena, symbols, &frames[parent.0], frame, velocities),
            };
            frames.push(kin);
        }
        let points = (0..model.points.len())
            .map(|i| {
                let point = &model.points[i];
                let offset = symbols.convert3(arena, &point.position);
                fixed_point(arena, &frames[point.frame.0], point.frame, &offset)
            })
            .collect();
        Kinematics { frames, points }
    }

    /// The kinematics of point `id`.
    pub fn point(&self, id: PointId) -> &PointKinematics {
        &self.points[id.0]
    }

    /// The kinematics of frame `id`.
    pub fn frame(&self, id: FrameId) -> &FrameKinematics {
        &self.frames[id.0]
    }
}

fn world(arena: &mut Arena, n: usize) -> FrameKinematics {
    let z = vector::zero(arena);
    FrameKinematics {
        position: z,
        rotation: vector::identity(arena),
        translational: Columns::new(n),
        rotational: Columns::new(n),
        velocity: z,
        angular_velocity: z,
        acceleration: z,
        angular_acceleration: z,
        planar_angle: Some(arena.zero()),
        offset: z,
        joint_columns: Vec::new(),
    }
}

/// `Σ_i column_i ẏ_i` over the non-zero columns.
fn velocity_of(arena: &mut Arena, symbols: &Symbols, columns: &Columns) -> Vec3 {
    let mut total = vector::zero(arena);
    for (i, column) in columns.entries() {
        let yd = arena.var(symbols.velocities[i]);
        let term = vector::scale(arena, yd, column);
        total = vector::vadd(arena, &total, &term);
    }
    total
}

/// `Σ_i ∂e/∂y_i ẏ_i` of each component (the time derivative through `y^b`).
fn time_derivative(arena: &mut Arena, symbols: &Symbols, v: &Vec3) -> Vec3 {
    // Only the coordinates `v` contains, in coordinate order (the same terms as all of
    // `coordinate_velocity_pairs`, without an O(n) pass per frame), then the prescribed
    // coordinates' rates (`eom::prescribed`; none in most models).
    let pairs = super::prescribed::kinematic_pairs(
        symbols,
        (coordinates_in(arena, symbols, v).into_iter())
            .map(|i| (symbols.coordinates[i], symbols.velocities[i]))
            .collect(),
    );
    v.map(|c| arena.time_derivative(c, &pairs))
}

/// `∂v/∂y_i` per coordinate, `None` where `v` does not depend on `y_i`. Only the coordinates
/// among the free symbols of `v` are differentiated, so a joint costs its own coordinates,
/// not all of the model's.
fn partials(arena: &mut Arena, symbols: &Symbols, v: &Vec3) -> Columns {
    let mut columns = Columns::new(symbols.coordinates.len());
    for i in coordinates_in(arena, symbols, v) {
        let y = symbols.coordinates[i];
        columns[i] = Some(v.map(|c| arena.diff(c, y)));
    }
    columns
}

/// The indices of the coordinates among the free symbols of `exprs`, sorted.
fn coordinates_in(arena: &mut Arena, symbols: &Symbols, exprs: &[ExprId]) -> Vec<usize> {
    arena.ensure_free_symbols(exprs);
    let arena = &*arena;
    let mut free: Vec<usize> = (exprs.iter())
        .flat_map(|&c| arena.known_free_symbols(c).iter().copied())
        .filter_map(|s| match symbols.role(s) {
            Some(super::symbols::Role::Coordinate(i)) => Some(i),
            _ => None,
        })
        .collect();
    free.sort_unstable();
    free.dedup();
    free
}

fn add_columns(arena: &mut Arena, a: &Option<Vec3>, b: Option<Vec3>) -> Option<Vec3> {
    match (a, b) {
        (None, b) => b,
        (Some(a), None) => Some(*a),
        (Some(a), Some(b)) => {
            let s = vector::vadd(arena, a, &b);
            (!vector::is_zero(arena, &s)).then_some(s)
        }
    }
}

fn child(
    arena: &mut Arena,
    symbols: &Symbols,
    parent: &FrameKinematics,
    frame: &Frame,
    velocities: VelocityForm,
) -> FrameKinematics {
    let two = arena.num(2.0);
    let rp = parent.rotation;
    let wp = parent.angular_velocity;

    // Translation d(y) in parent axes.
    let d = symbols.convert3(arena, &frame.translation);
    let d_world = vector::mat_vec(arena, &rp, &d);
    let d_partials = partials(arena, symbols, &d);
    let d_dot = velocity_of(arena, symbols, &d_partials);
    let d_dot = super::prescribed::add_rates(arena, symbols, &d, d_dot);
    let d_ddot = time_derivative(arena, symbols, &d_dot);
    let d_dot_world = vector::mat_vec(arena, &rp, &d_dot);
    let d_ddot_world = vector::mat_vec(arena, &rp, &d_ddot);

    // Rotations: accumulate Q and the relative angular-velocity columns ∂w/∂ẏ_i.
    let n = symbols.coordinates.len();
    let mut q = vector::identity(arena);
    let mut w_columns = Columns::new(n);
    let mut planar_angle = parent.planar_angle;
    let mut w_prescribed = None;
    for rotation in &frame.rotations {
        let axis_index = rotation.axis.index();
        let angle = symbols.convert(arena, &rotation.angle);
        let axis = [q[0][axis_index], q[1][axis_index], q[2][axis_index]];
        for i in coordinates_in(arena, symbols, &[angle]) {
            let y = symbols.coordinates[i];
            {
                let rate = arena.diff(angle, y);
                let column = vector::scale(arena, rate, &axis);
                w_columns[i] = add_columns(arena, &w_columns[i], Some(column));
            }
        }
        w_prescribed = super::prescribed::rotation_rate(arena, symbols, angle, &axis, w_prescribed);
        planar_angle = match (planar_angle, rotation.axis) {
            (Some(phi), mbs_spec::Axis::Y) => Some(vector::add(arena, phi, angle)),
            _ => None,
        };
        let elementary = vector::elementary_rotation(arena, axis_index, angle);
        q = vector::mat_mul(arena, &q, &elementary);
    }
    let w = velocity_of(arena, symbols, &w_columns);
    let w = super::prescribed::with_rate(arena, w, w_prescribed);
    let w_dot = time_derivative(arena, symbols, &w);
    let w_world = vector::mat_vec(arena, &rp, &w);
    let w_dot_world = vector::mat_vec(arena, &rp, &w_dot);

    // Jacobian columns, and the joint's own columns.
    // Over the coordinates with a column only (a frame's ancestry, not the whole model).
    let mut translational = Columns::new(n);
    let mut rotational = Columns::new(n);
    let moving = [
        &parent.translational,
        &parent.rotational,
        &d_partials,
        &w_columns,
    ];
    for i in union_of_coordinates(&moving) {
        let mut jt = parent.translational[i];
        if let Some(jr_p) = &parent.rotational[i] {
            let lever = vector::cross(arena, jr_p, &d_world);
            jt = add_columns(arena, &jt, Some(lever));
        }
        if let Some(dd) = &d_partials[i] {
            let rotated = vector::mat_vec(arena, &rp, dd);
            jt = add_columns(arena, &jt, Some(rotated));
        }
        if jt.is_some() {
            translational[i] = jt;
        }
        let mut jr = parent.rotational[i];
        if let Some(wc) = &w_columns[i] {
            let rotated = vector::mat_vec(arena, &rp, wc);
            jr = add_columns(arena, &jr, Some(rotated));
        }
        if jr.is_some() {
            rotational[i] = jr;
        }
    }

    // The joint's own columns, after the full ones: the same nodes, so the projection
    // form's node order (and emitted code) is unchanged.
    let mut joint_columns = Vec::new();
    for i in union_of_coordinates(&[&d_partials, &w_columns]) {
        {
            let zero = vector::zero(arena);
            let local_t = match &d_partials[i] {
                Some(dd) => vector::mat_vec(arena, &rp, dd),
                None => zero,
            };
            let local_r = match &w_columns[i] {
                Some(wc) => vector::mat_vec(arena, &rp, wc),
                None => zero,
            };
            if !vector::is_zero(arena, &local_t) || !vector::is_zero(arena, &local_r) {
                joint_columns.push(JointColumn {
                    coordinate: i,
                    translational: local_t,
                    rotational: local_r,
                });
            }
        }
    }

    // Local accelerations.
    let alpha_lever = vector::cross(arena, &parent.angular_acceleration, &d_world);
    let w_lever = vector::cross(arena, &wp, &d_world);
    let centripetal = vector::cross(arena, &wp, &w_lever);
    let coriolis_half = vector::cross(arena, &wp, &d_dot_world);
    let coriolis = vector::scale(arena, two, &coriolis_half);
    let mut acceleration = parent.acceleration;
    for term in [alpha_lever, centripetal, coriolis, d_ddot_world] {
        acceleration = vector::vadd(arena, &acceleration, &term);
    }
    let transport = vector::cross(arena, &wp, &w_world);
    let angular_acceleration = {
        let a = vector::vadd(arena, &parent.angular_acceleration, &transport);
        vector::vadd(arena, &a, &w_dot_world)
    };

    let (velocity, angular_velocity) = match velocities {
        VelocityForm::FromColumns => (
            velocity_of(arena, symbols, &translational),
            velocity_of(arena, symbols, &rotational),
        ),
        VelocityForm::Recursive => {
            let transport = vector::cross(arena, &wp, &d_world);
            let v = vector::vadd(arena, &parent.velocity, &transport);
            (
                vector::vadd(arena, &v, &d_dot_world),
                vector::vadd(arena, &wp, &w_world),
            )
        }
    };
    FrameKinematics {
        position: vector::vadd(arena, &parent.position, &d_world),
        rotation: vector::mat_mul(arena, &rp, &q),
        translational,
        rotational,
        velocity,
        angular_velocity,
        acceleration,
        angular_acceleration,
        planar_angle,
        offset: d_world,
        joint_columns,
    }
}

/// Kinematics of a point at `offset` (frame axes) from the origin of frame `frame_id`.
pub fn fixed_point(
    arena: &mut Arena,
    frame: &FrameKinematics,
    frame_id: FrameId,
    offset: &Vec3,
) -> PointKinematics {
    let s = vector::mat_vec(arena, &frame.rotation, offset);
    let mut translational = Columns::new(frame.translational.len());
    for i in union_of_coordinates(&[&frame.translational, &frame.rotational]) {
        let lever = frame.rotational[i].map(|jr| vector::cross(arena, &jr, &s));
        let column = add_columns(arena, &frame.translational[i], lever);
        if column.is_some() {
            translational[i] = column;
        }
    }
    let w_s = vector::cross(arena, &frame.angular_velocity, &s);
    let velocity = vector::vadd(arena, &frame.velocity, &w_s);
    let alpha_s = vector::cross(arena, &frame.angular_acceleration, &s);
    let centripetal = vector::cross(arena, &frame.angular_velocity, &w_s);
    let acceleration = {
        let a = vector::vadd(arena, &frame.acceleration, &alpha_s);
        vector::vadd(arena, &a, &centripetal)
    };
    PointKinematics {
        frame: frame_id,
        position: vector::vadd(arena, &frame.position, &s),
        translational,
        velocity,
        acceleration,
    }
}

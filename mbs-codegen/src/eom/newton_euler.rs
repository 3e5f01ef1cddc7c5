//! The recursive (Newton–Euler) form of the d'Alembert projection onto `y^b`: each body's
//! inertial wrench (into `k^b`) and its weight and the applied loads (into `q^b`) are summed
//! over subtrees in one backward pass over the frame tree, as wrenches about each frame's
//! origin, and every coordinate's generalized force is its joint columns applied to the
//! subtree wrench of the frame it enters:
//!
//! `Q_i = Σ_{frames a with y_i in their joint} ΔJ_T,a,i · F_a + ΔJ_R,a,i · N_a`
//!
//! where `F_a` is the resultant force of the subtree of `a` (N) and `N_a` its moment about
//! the origin of `a` (N m). This equals `Σ_b J_T,b,iᵀ F_b + J_R,b,iᵀ T_b` exactly, because a
//! body in the subtree of `a` moves with the joint of `a` as a rigid body about `a`'s origin:
//! `J_T,b = Σ_a ΔJ_T,a + ΔJ_R,a × (r_b − r_a)`, `J_R,b = Σ_a ΔJ_R,a` over its ancestors `a`.
//! The pass is one step per frame (a force sum and a moment shift `N_p += N + (r − r_p) × F`),
//! so `k^b` and `q^b` grow linearly with the number of bodies of a chain, where the
//! projection over full Jacobian columns ([`super::dynamics`]) grows quadratically.
//!
//! The mass matrix of this form is in [`super::composite_inertia`].

use mbs_spec::{Body, FrameId, Load, Model};

use super::Derivation;
use super::kinematics::{FrameKinematics, Kinematics};
use super::symbols::Symbols;
use super::vector::{self, Mat3, Vec3};
use crate::symbolic::{Arena, ExprId};

/// A force (N) and a moment (N m) about a frame's origin, world components.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Wrench {
    pub(crate) force: Vec3,
    pub(crate) moment: Vec3,
}

impl Wrench {
    pub(crate) fn zero(arena: &mut Arena) -> Self {
        let z = vector::zero(arena);
        Wrench {
            force: z,
            moment: z,
        }
    }

    /// `self + other` (both about the same point).
    pub(crate) fn plus(&self, arena: &mut Arena, other: &Wrench) -> Wrench {
        Wrench {
            force: vector::vadd(arena, &self.force, &other.force),
            moment: vector::vadd(arena, &self.moment, &other.moment),
        }
    }

    /// A force `force` applied at `lever` (m) from the reference point, as a wrench about it.
    pub(crate) fn force_at(arena: &mut Arena, lever: &Vec3, force: Vec3) -> Wrench {
        Wrench {
            force,
            moment: vector::cross(arena, lever, &force),
        }
    }

    /// The same wrench about a point `offset` (m) behind the current one
    /// (`r_new = r_old − offset`): the moment gains `offset × F`.
    pub(crate) fn shifted(&self, arena: &mut Arena, offset: &Vec3) -> Wrench {
        let lever = vector::cross(arena, offset, &self.force);
        Wrench {
            force: self.force,
            moment: vector::vadd(arena, &self.moment, &lever),
        }
    }

    /// The generalized force of this wrench on a coordinate whose joint columns are
    /// `(translational, rotational)` about the same point: `ΔJ_T · F + ΔJ_R · N`.
    pub(crate) fn power(
        &self,
        arena: &mut Arena,
        translational: &Vec3,
        rotational: &Vec3,
    ) -> ExprId {
        let f = vector::dot(arena, translational, &self.force);
        let n = vector::dot(arena, rotational, &self.moment);
        vector::add(arena, f, n)
    }
}

/// The symmetric world inertia tensor `R I Rᵀ` about a body's CoG (kg m²), computed from the
/// upper triangle only.
pub(crate) fn world_inertia(arena: &mut Arena, rotation: &Mat3, local: &Mat3) -> Mat3 {
    let ri = vector::mat_mul(arena, rotation, local);
    let mut world = [[arena.zero(); 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let entry = vector::dot_terms(arena, &ri[i], &rotation[j]);
            world[i][j] = entry;
            world[j][i] = entry;
        }
    }
    world
}

/// Mass (kg), CoG offset from the frame origin `R c` (m, world components) and world inertia
/// about the CoG (kg m²) of one body.
pub(crate) struct BodyInertia {
    pub(crate) mass: ExprId,
    pub(crate) cog_offset: Vec3,
    pub(crate) inertia: Mat3,
}

pub(crate) fn body_inertia(
    arena: &mut Arena,
    symbols: &Symbols,
    frame: &FrameKinematics,
    body: &Body,
) -> BodyInertia {
    let offset = symbols.convert3(arena, &body.cog);
    let cog_offset = vector::mat_vec(arena, &frame.rotation, &offset);
    let mass = symbols.convert(arena, &body.mass);
    let entries = [0, 1, 2, 3, 4, 5].map(|i| symbols.convert(arena, &body.inertia[i]));
    let local = vector::inertia_tensor(&entries);
    BodyInertia {
        mass,
        cog_offset,
        inertia: world_inertia(arena, &frame.rotation, &local),
    }
}

/// Sums per-frame wrenches (each about its own frame's origin) over subtrees, in place:
/// afterwards `wrenches[f]` is the wrench of everything in the subtree of `f` about `f`'s
/// origin. Frames come parent first in [`Model::frames`], so one reverse sweep suffices.
pub(crate) fn accumulate_subtrees(
    arena: &mut Arena,
    model: &Model,
    kinematics: &Kinematics,
    wrenches: &mut [Wrench],
) {
    for f in (1..model.frames.len()).rev() {
        let Some(parent) = model.frames[f].parent else {
            continue;
        };
        if parent.0 == 0 {
            // Nothing projects onto the world frame.
            continue;
        }
        let shifted = wrenches[f].shifted(arena, &kinematics.frames[f].offset);
        wrenches[parent.0] = wrenches[parent.0].plus(arena, &shifted);
    }
}

/// For every frame, the coordinates its motion depends on (those of its own and its
/// ancestors' joints), sorted.
pub(crate) fn moving_coordinates(model: &Model, kinematics: &Kinematics) -> Vec<Vec<usize>> {
    let mut moving: Vec<Vec<usize>> = Vec::with_capacity(model.frames.len());
    for (f, frame) in model.frames.iter().enumerate() {
        let mut set = frame.parent.map_or_else(Vec::new, |p| moving[p.0].clone());
        set.extend((kinematics.frames[f].joint_columns.iter()).map(|column| column.coordinate));
        set.sort_unstable();
        set.dedup();
        moving.push(set);
    }
    moving
}

impl Derivation<'_> {
    /// The recursive counterpart of [`Derivation::add_bodies`] and
    /// [`Derivation::add_loads`]: `k^b` from the bodies' inertial wrenches, `q^b` from their
    /// weights and the loads, `M^b` by composite inertias, and the gravitational energy.
    pub(super) fn add_bodies_and_loads_recursively(&mut self) {
        let model = self.model;
        let frames = model.frames.len();
        let arena = &mut self.arena;
        let kinematics = &self.kinematics;
        let gravity = self.symbols.convert3(arena, &model.gravity);
        let zero = Wrench::zero(arena);
        let mut inertial = vec![zero; frames];
        let mut applied = vec![zero; frames];
        let mut inertias = Vec::with_capacity(model.bodies.len());
        for body in &model.bodies {
            let frame = kinematics.frame(body.frame);
            let b = body_inertia(arena, &self.symbols, frame, body);
            let s = b.cog_offset;
            // Local acceleration of the CoG: a + α × s + ω × (ω × s).
            let alpha_s = vector::cross(arena, &frame.angular_acceleration, &s);
            let omega_s = vector::cross(arena, &frame.angular_velocity, &s);
            let centripetal = vector::cross(arena, &frame.angular_velocity, &omega_s);
            let a = vector::vadd(arena, &frame.acceleration, &alpha_s);
            let a_cog = vector::vadd(arena, &a, &centripetal);
            let force = vector::scale(arena, b.mass, &a_cog);
            let i_alpha = vector::mat_vec(arena, &b.inertia, &frame.angular_acceleration);
            let i_omega = vector::mat_vec(arena, &b.inertia, &frame.angular_velocity);
            let gyroscopic = vector::cross(arena, &frame.angular_velocity, &i_omega);
            let torque = vector::vadd(arena, &i_alpha, &gyroscopic);
            let mut wrench = Wrench::force_at(arena, &s, force);
            wrench.moment = vector::vadd(arena, &wrench.moment, &torque);
            let f = body.frame.0;
            inertial[f] = inertial[f].plus(arena, &wrench);

            let weight = vector::scale(arena, b.mass, &gravity);
            let wrench = Wrench::force_at(arena, &s, weight);
            applied[f] = applied[f].plus(arena, &wrench);
            let cog = vector::vadd(arena, &frame.position, &s);
            let height = vector::dot(arena, &weight, &cog);
            let energy = arena.neg(height);
            self.energy.push(energy);
            inertias.push(b);
        }
        for load in &model.loads {
            self.add_load_wrench(load, &mut applied);
        }
        let arena = &mut self.arena;
        let kinematics = &self.kinematics;
        accumulate_subtrees(arena, model, kinematics, &mut inertial);
        let arena = &mut self.arena;
        accumulate_subtrees(arena, model, &self.kinematics, &mut applied);
        for f in 1..frames {
            for column in &self.kinematics.frames[f].joint_columns {
                let arena = &mut self.arena;
                let i = column.coordinate;
                let k = inertial[f].power(arena, &column.translational, &column.rotational);
                self.k.push(arena, i, k);
                let q = applied[f].power(arena, &column.translational, &column.rotational);
                self.q.push(arena, i, q);
            }
        }
        self.credit_recursive_sources();
        self.add_composite_mass_matrix(&inertias);
    }

    /// Add `load` (and its reaction) to the own wrenches of the frames it acts on.
    fn add_load_wrench(&mut self, load: &Load, applied: &mut [Wrench]) {
        let arena = &mut self.arena;
        let kinematics = &self.kinematics;
        let model = self.model;
        let (components, axes) = match load {
            Load::Force {
                components, axes, ..
            }
            | Load::Torque {
                components, axes, ..
            } => (components, axes),
        };
        let local = self.symbols.convert3(arena, components);
        let world = vector::mat_vec(arena, &kinematics.frame(*axes).rotation, &local);
        let minus = vector::zero(arena);
        let opposite = vector::vsub(arena, &minus, &world);
        let mut add = |arena: &mut Arena, frame: FrameId, wrench: Wrench| {
            applied[frame.0] = applied[frame.0].plus(arena, &wrench);
        };
        match load {
            Load::Force {
                point, reaction, ..
            } => {
                let mut at = |arena: &mut Arena, p: mbs_spec::PointId, force: Vec3| {
                    let point = &model.points[p.0];
                    let frame = kinematics.frame(point.frame);
                    let offset = self.symbols.convert3(arena, &point.position);
                    let lever = vector::mat_vec(arena, &frame.rotation, &offset);
                    let wrench = Wrench::force_at(arena, &lever, force);
                    add(arena, point.frame, wrench);
                };
                at(arena, *point, world);
                if let Some(r) = reaction {
                    at(arena, *r, opposite);
                }
            }
            Load::Torque {
                frame, reaction, ..
            } => {
                let z = vector::zero(arena);
                add(
                    arena,
                    *frame,
                    Wrench {
                        force: z,
                        moment: world,
                    },
                );
                if let Some(r) = reaction {
                    add(
                        arena,
                        *r,
                        Wrench {
                            force: z,
                            moment: opposite,
                        },
                    );
                }
            }
        }
    }

    /// Credit the spec elements of the recursive form: each coordinate's `k^b` and `q^b`
    /// entries come from every body (and load) in the subtrees of the frames its joint
    /// moves, in the order of the projection form (bodies, then loads, in model order).
    fn credit_recursive_sources(&mut self) {
        let model = self.model;
        let moving = moving_coordinates(model, &self.kinematics);
        for body in &model.bodies {
            let source = format!("body `{}`", body.name);
            let gravity = format!("gravity on body `{}`", body.name);
            for &i in &moving[body.frame.0] {
                self.k.credit(i, &source);
                self.q.credit(i, &gravity);
            }
        }
        for load in &model.loads {
            let frame_of = |point: mbs_spec::PointId| model.points[point.0].frame;
            let (action, reaction) = match load {
                Load::Force {
                    point, reaction, ..
                } => (frame_of(*point), reaction.map(frame_of)),
                Load::Torque {
                    frame, reaction, ..
                } => (*frame, *reaction),
            };
            let source = format!("load `{}`", load.name());
            let reaction_source = format!("reaction of load `{}`", load.name());
            for &i in &moving[action.0] {
                self.q.credit(i, &source);
            }
            if let Some(r) = reaction {
                for &i in &moving[r.0] {
                    self.q.credit(i, &reaction_source);
                }
            }
        }
    }
}

//! Numeric kinematics over the frame tree, parents before children.
//!
//! For every frame `K` with parent `P`, translation `t` (parent axes) and elementary rotations
//! `R_1(φ_1) ⋯` (all jets from the kinematic tape), with `s = R_P t`:
//! - position `r_K = r_P + s`, rotation `R_K = R_P R_1(φ_1) ⋯`;
//! - translational Jacobian column `i`: `J_T,K,i = J_T,P,i + J_R,P,i × s + R_P ∂t/∂y_i`;
//! - rotational Jacobian: `J_R,K,i = J_R,P,i + Σ_m u_m ∂φ_m/∂y_i`, with `u_m` the world
//!   direction of the m-th rotation axis (the axis column of `R_P R_1 ⋯ R_{m−1}`);
//! - velocity-product terms (`J̇ ẏ`, the accelerations at `ÿ = 0`):
//!   `a_K = a_P + α_P × s + ω_P × (ω_P × s) + 2 ω_P × (R_P ṫ) + R_P ẗ`,
//!   `α_K = α_P + Σ_m (u_m φ̈_m + (ω_{<m} × u_m) φ̇_m)` where `ṫ`, `ẗ`, `φ̇`, `φ̈` are the jets'
//!   first and second directional derivatives along `ẏ` and `ω_{<m}` the angular velocity of
//!   the partial product before rotation `m`.
//!
//! A prescribed coordinate enters the kinematic tape as a leaf whose jet is its motion
//! (`y_p`, `ẏ_p`, `ÿ_p`, gradient zero): the jets are Taylor expansions along the motion, so
//! `d1` and `d2` above then hold the terms of `ẏ_p` and `ÿ_p` too, and everything below (the
//! velocities, `J̇ ẏ`, and through them `k^b`) carries them with no other change. The motions
//! come from the motion tape at `(t, u)`: jets along `t` where they are derived, values where
//! the spec gives the derivatives.
//!
//! Points fixed to a frame follow with `s = R_K p` and no joint terms. In the plane the
//! accumulated y-angle `φ_K` (the exact absolute angle) is kept as well.

use super::jet::Jets;
use super::plan::{MotionPlan, Plan};
use super::real::Real;
use super::spatial::{
    Mat3, Vec3, add, column, cross, elementary_rotation, identity, mat_mul, mat_vec, scale, zero3,
};

/// Position, velocity and velocity-product acceleration of a point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointMotion<S> {
    /// World position (m).
    pub position: Vec3<S>,
    /// World velocity `J_T ẏ` (m/s).
    pub velocity: Vec3<S>,
    /// `J̇_T ẏ` (m/s²).
    pub acceleration: Vec3<S>,
}

/// Preallocated kinematic state of every frame and point.
#[derive(Clone, Debug)]
pub(crate) struct Kinematics<S> {
    /// `f^b`.
    pub n: usize,
    /// Jets of the kinematic tape.
    pub jets: Jets<S>,
    /// Jets of the motion tape along `t` (no gradient).
    pub motion_jets: Jets<S>,
    /// Values of the motion tape (for the motions whose derivatives the spec gives).
    pub motion_values: Vec<S>,
    /// Frame origins (m).
    pub position: Vec<Vec3<S>>,
    /// Frame rotations (frame to world).
    pub rotation: Vec<Mat3<S>>,
    /// Frame origin velocities (m/s).
    pub velocity: Vec<Vec3<S>>,
    /// Frame angular velocities (rad/s).
    pub angular_velocity: Vec<Vec3<S>>,
    /// `J̇_T ẏ` of the frame origins (m/s²).
    pub acceleration: Vec<Vec3<S>>,
    /// `J̇_R ẏ` of the frames (rad/s²).
    pub angular_acceleration: Vec<Vec3<S>>,
    /// Planar: the accumulated y-rotation angle from the world (rad).
    pub angle: Vec<S>,
    /// Translational Jacobians, frame-major: column `i` of frame `k` at `k n + i`.
    pub translational: Vec<Vec3<S>>,
    /// Rotational Jacobians, same layout.
    pub rotational: Vec<Vec3<S>>,
    /// Point motions.
    pub points: Vec<PointMotion<S>>,
    /// Point translational Jacobians, point-major.
    pub point_translational: Vec<Vec3<S>>,
}

impl<S: Real> Kinematics<S> {
    /// Buffers for `plan`.
    pub fn new(plan: &Plan, n: usize) -> Self {
        let (frames, points) = (plan.frames.len(), plan.points.len());
        let still = PointMotion {
            position: zero3(),
            velocity: zero3(),
            acceleration: zero3(),
        };
        Kinematics {
            n,
            jets: Jets::new(plan.tapes.kinematics.len(), n).with_motions(plan.prescribed.len()),
            motion_jets: Jets::new(plan.tapes.motion.len(), 0),
            motion_values: vec![S::zero(); plan.tapes.motion.len()],
            position: vec![zero3(); frames],
            rotation: vec![identity(); frames],
            velocity: vec![zero3(); frames],
            angular_velocity: vec![zero3(); frames],
            acceleration: vec![zero3(); frames],
            angular_acceleration: vec![zero3(); frames],
            angle: vec![S::zero(); frames],
            translational: vec![zero3(); frames * n],
            rotational: vec![zero3(); frames * n],
            points: vec![still; points],
            point_translational: vec![zero3(); points * n],
        }
    }

    /// The prescribed motions `[y_p, ẏ_p, ÿ_p]` at time `t` and inputs `u`, into the
    /// kinematic jets' leaves (nothing to do without prescribed coordinates).
    pub fn prescribe(&mut self, plan: &Plan, folded: &[f64], t: S, u: &[S]) {
        if plan.prescribed.is_empty() {
            return;
        }
        let tape = &plan.tapes.motion;
        self.motion_jets.time = t;
        tape.evaluate_jets(folded, &[], &[], &mut self.motion_jets);
        let no_state: (&[S], &[S]) = (&[], &[]);
        tape.evaluate_values(folded, no_state, &[], u, t, &mut self.motion_values);
        for (motion, p) in self.jets.motion.iter_mut().zip(&plan.prescribed) {
            *motion = match *p {
                MotionPlan::Derived(k) => {
                    let j = &self.motion_jets;
                    [j.v[k], j.d1[k], j.d2[k]]
                }
                MotionPlan::Given(slots) => slots.map(|k| self.motion_values[k]),
            };
        }
    }

    /// Compute every frame and point at `(y^b, ẏ^b)` (and the motions last set by
    /// [`Self::prescribe`]).
    pub fn compute(&mut self, plan: &Plan, folded: &[f64], y: &[S], yd: &[S]) {
        plan.tapes
            .kinematics
            .evaluate_jets(folded, y, yd, &mut self.jets);
        let n = self.n;
        let two = S::constant(2.0);
        // The world (index 0) keeps its zero/identity initial state.
        for (k, frame) in plan.frames.iter().enumerate().skip(1) {
            let p = frame.parent;
            let jets = &self.jets;
            let rp = self.rotation[p];
            let (wp, alp) = (self.angular_velocity[p], self.angular_acceleration[p]);
            let take = |field: &[S]| frame.translation.map(|slot| field[slot]);
            let s = mat_vec(&rp, take(&jets.v));
            let s1 = mat_vec(&rp, take(&jets.d1));
            let s2 = mat_vec(&rp, take(&jets.d2));
            self.position[k] = add(self.position[p], s);
            self.velocity[k] = add(add(self.velocity[p], cross(wp, s)), s1);
            let centripetal = cross(wp, cross(wp, s));
            let coriolis = scale(two, cross(wp, s1));
            self.acceleration[k] = add(
                add(add(self.acceleration[p], cross(alp, s)), centripetal),
                add(coriolis, s2),
            );
            {
                let (parents, own) = self.translational.split_at_mut(k * n);
                let parent_rot = &self.rotational[p * n..(p + 1) * n];
                for i in 0..n {
                    let dt = frame.translation.map(|slot| jets.g[slot * n + i]);
                    own[i] = add(
                        add(parents[p * n + i], cross(parent_rot[i], s)),
                        mat_vec(&rp, dt),
                    );
                }
            }
            let (parents, own) = self.rotational.split_at_mut(k * n);
            own[..n].copy_from_slice(&parents[p * n..(p + 1) * n]);
            let (mut rot, mut w, mut al, mut angle) = (rp, wp, alp, self.angle[p]);
            for &(axis, slot) in &frame.rotations {
                let u = column(&rot, axis);
                let (phi1, phi2) = (jets.d1[slot], jets.d2[slot]);
                for (col, &g) in own[..n].iter_mut().zip(jets.gradient(slot)) {
                    *col = add(*col, scale(g, u));
                }
                al = add(al, add(scale(phi2, u), scale(phi1, cross(w, u))));
                w = add(w, scale(phi1, u));
                rot = mat_mul(&rot, &elementary_rotation(axis, jets.v[slot]));
                angle += jets.v[slot];
            }
            self.rotation[k] = rot;
            self.angular_velocity[k] = w;
            self.angular_acceleration[k] = al;
            self.angle[k] = angle;
        }
        for (j, point) in plan.points.iter().enumerate() {
            let local = point.position.map(|slot| S::constant(folded[slot]));
            let s = mat_vec(&self.rotation[point.frame], local);
            self.points[j] = self.attached(point.frame, s);
            let (frame, cols) = (
                point.frame,
                &mut self.point_translational[j * n..(j + 1) * n],
            );
            for (i, col) in cols.iter_mut().enumerate() {
                *col = add(
                    self.translational[frame * n + i],
                    cross(self.rotational[frame * n + i], s),
                );
            }
        }
    }

    /// Motion of the point at world offset `s` from the origin of `frame`, fixed to it.
    pub fn attached(&self, frame: usize, s: Vec3<S>) -> PointMotion<S> {
        let (w, al) = (
            self.angular_velocity[frame],
            self.angular_acceleration[frame],
        );
        PointMotion {
            position: add(self.position[frame], s),
            velocity: add(self.velocity[frame], cross(w, s)),
            acceleration: add(
                add(self.acceleration[frame], cross(al, s)),
                cross(w, cross(w, s)),
            ),
        }
    }

    /// Translational Jacobian column `i` of the point at world offset `s` from `frame`.
    pub fn attached_column(&self, frame: usize, s: Vec3<S>, i: usize) -> Vec3<S> {
        let n = self.n;
        add(
            self.translational[frame * n + i],
            cross(self.rotational[frame * n + i], s),
        )
    }

    /// Rotational Jacobian column `i` of `frame`.
    pub fn rotational_column(&self, frame: usize, i: usize) -> Vec3<S> {
        self.rotational[frame * self.n + i]
    }

    /// Translational Jacobian column `i` of point `j`.
    pub fn point_column(&self, j: usize, i: usize) -> Vec3<S> {
        self.point_translational[j * self.n + i]
    }
}

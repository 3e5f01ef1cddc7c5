//! Assembling the open-loop equations from the kinematics: `M^b`, `k^b`, `q^b`, the closing
//! conditions `c`, `C`, `γ`, the outputs and the potential energy.
//!
//! - Bodies: `M^b += J_Tᵀ m J_T + J_Rᵀ I J_R` (CoG Jacobian, `I = R I_body Rᵀ` in world axes),
//!   `k^b += J_Tᵀ m (J̇_T ẏ) + J_Rᵀ (I (J̇_R ẏ) + ω × I ω)`, `q^b += J_Tᵀ m g`.
//! - Couplings: for every deflection `δ` with stiffness `k` and damping `d`,
//!   `k^b += (∂δ/∂y)ᵀ (k δ + d δ̇)` with `δ̇ = (∂δ/∂y) ẏ`; potential `½ k δ²`.
//! - Loads: `q^b += J_T,Pᵀ F` (force at P), `J_R,Kᵀ T` (torque on K), minus the same at the
//!   reaction point or frame. The named kinematic quantities the load tape reads are computed
//!   first ([`Workspace::kinematic_quantities`]): a point's position and velocity from the
//!   kinematics; a deflection as the coupling defines it (`|d| − L` with rate `e·Δv`,
//!   `y_i − y_0` with rate `ẏ_i`, planar `φ_b − φ_a` with rate `ω_b,y − ω_a,y`), the velocities
//!   holding the prescribed motions' part.
//! - Closures: point `c = r_b − r_a`, `C = J_T,b − J_T,a`, `γ = J̇_T,b ẏ − J̇_T,a ẏ`; rotation in the
//!   plane `c = φ_b − φ_a` with the y-rows of `J_R` and `J̇_R ẏ`; in space
//!   `c = ½ vee(E − Eᵀ)`, `E = R_aᵀ R_b`, with `Ė = R_aᵀ w̃ R_b` (`w = ω_b − ω_a`) and, at `ÿ = 0`,
//!   `Ë = R_aᵀ (−ω̃_a w̃ + (α_b − α_a)~ + w̃ ω̃_b) R_b`.
//! - Point closure along the axes of frame `f` (`d = r_b − r_a`, `ω`, `α` of `f`):
//!   `c = R_fᵀ d`, column `i` of `C` is `R_fᵀ (ΔJ_T,i − J_R,f,i × d)` (as `∂R_f/∂y_i =
//!   (J_R,f,i)~ R_f`), and `γ = R_fᵀ (Δa − α × d − 2 ω × ḋ + ω × (ω × d))` with the local
//!   accelerations (the second time derivative of `R_fᵀ d` at `ÿ = 0`).
//! - Distance closure: `c = (d·d − L²) / (2L)`, `C = dᵀ ΔJ_T / L`, `γ = (ḋ·ḋ + d·Δa) / L`.

use mbs_spec::{Dimension, Quantity};

use super::kinematics::Kinematics;
use super::plan::{ClosurePlan, CouplingPlan, KinematicPlan, LoadPlan, Plan};
use super::real::Real;
use super::spatial::{
    Vec3, add, cross, dot, half_vee_antisymmetric, mat_add, mat_mul, mat_sub, mat_t_vec, mat_vec,
    scale, skew, sub, transpose, zero3,
};

/// Every buffer one evaluation needs, allocated once per model and number type.
#[derive(Clone, Debug)]
pub(crate) struct Workspace<S> {
    /// `f^b`.
    pub n: usize,
    /// `q`, the number of scalar closing conditions.
    pub m: usize,
    /// `y^b` (m, rad).
    pub y: Vec<S>,
    /// `ẏ^b`.
    pub yd: Vec<S>,
    /// `u`.
    pub u: Vec<S>,
    /// `t` (s): with `u`, what the prescribed motions are evaluated at.
    pub t: S,
    /// Frame and point kinematics.
    pub kin: Kinematics<S>,
    /// Load-tape values.
    pub loads: Vec<S>,
    /// The named kinematic quantities the load tape reads (`Plan::kinematic`).
    pub kinematic: Vec<S>,
    /// `M^b`, column-major.
    pub mass: Vec<S>,
    /// `k^b`.
    pub k: Vec<S>,
    /// `q^b`.
    pub q: Vec<S>,
    /// `c`.
    pub c: Vec<S>,
    /// `C`, column-major (q × f^b).
    pub cj: Vec<S>,
    /// `γ`.
    pub gamma: Vec<S>,
    /// Scratch: CoG Jacobian columns of one body.
    cog_columns: Vec<Vec3<S>>,
    /// Scratch: `I J_R` columns of one body.
    inertia_columns: Vec<Vec3<S>>,
    /// Scratch: the gradient of one scalar deflection.
    gradient: Vec<S>,
    /// Scratch: gradients of a 3-vector of deflections.
    vector_gradient: Vec<Vec3<S>>,
}

impl<S: Real> Workspace<S> {
    /// Buffers for `plan` with `n` coordinates, `m` constraints and `inputs` inputs.
    pub fn new(plan: &Plan, n: usize, m: usize, inputs: usize) -> Self {
        let zero = S::zero();
        Workspace {
            n,
            m,
            y: vec![zero; n],
            yd: vec![zero; n],
            u: vec![zero; inputs],
            t: zero,
            kin: Kinematics::new(plan, n),
            loads: vec![zero; plan.tapes.loads.len()],
            kinematic: vec![zero; plan.kinematic.len()],
            mass: vec![zero; n * n],
            k: vec![zero; n],
            q: vec![zero; n],
            c: vec![zero; m],
            cj: vec![zero; m * n],
            gamma: vec![zero; m],
            cog_columns: vec![zero3(); n],
            inertia_columns: vec![zero3(); n],
            gradient: vec![zero; n],
            vector_gradient: vec![zero3(); n],
        }
    }

    /// Kinematics at the stored `y`, `ẏ` (and `t`, `u` for the prescribed motions).
    pub fn kinematics(&mut self, plan: &Plan, folded: &[f64]) {
        self.kin.prescribe(plan, folded, self.t, &self.u);
        self.kin.compute(plan, folded, &self.y, &self.yd);
    }

    /// `M^b`, `k^b`, `q^b` at the stored state and time `t`; needs [`Self::kinematics`] first.
    pub fn dynamics(&mut self, plan: &Plan, folded: &[f64], t: S) {
        let n = self.n;
        let zero = S::zero();
        self.mass.fill(zero);
        self.k.fill(zero);
        self.q.fill(zero);
        let gravity = plan.gravity.map(|p| S::constant(folded[p]));
        for body in &plan.bodies {
            let f = body.frame;
            let rot = self.kin.rotation[f];
            let mass = S::constant(folded[body.mass]);
            let s = mat_vec(&rot, body.cog.map(|p| S::constant(folded[p])));
            let motion = self.kin.attached(f, s);
            let [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia.map(|p| S::constant(folded[p]));
            let inertia_body = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
            let inertia = mat_mul(&mat_mul(&rot, &inertia_body), &transpose(&rot));
            let (w, al) = (
                self.kin.angular_velocity[f],
                self.kin.angular_acceleration[f],
            );
            let rotational_force = add(mat_vec(&inertia, al), cross(w, mat_vec(&inertia, w)));
            let translational_force = scale(mass, motion.acceleration);
            let weight = scale(mass, gravity);
            for i in 0..n {
                self.cog_columns[i] = self.kin.attached_column(f, s, i);
                self.inertia_columns[i] = mat_vec(&inertia, self.kin.rotational_column(f, i));
            }
            for i in 0..n {
                let (jt, jr) = (self.cog_columns[i], self.kin.rotational_column(f, i));
                self.k[i] += dot(jt, translational_force) + dot(jr, rotational_force);
                self.q[i] += dot(jt, weight);
                for j in i..n {
                    let entry =
                        mass * dot(jt, self.cog_columns[j]) + dot(jr, self.inertia_columns[j]);
                    self.mass[j * n + i] += entry;
                    if j != i {
                        self.mass[i * n + j] += entry;
                    }
                }
            }
        }
        self.couplings(plan, folded, true);
        self.kinematic_quantities(plan, folded);
        plan.tapes.loads.evaluate_values(
            folded,
            (&self.y, &self.yd),
            &self.kinematic,
            &self.u,
            t,
            &mut self.loads,
        );
        for load in &plan.loads {
            match *load {
                LoadPlan::Force {
                    point,
                    components,
                    axes,
                    reaction,
                } => {
                    let force =
                        mat_vec(&self.kin.rotation[axes], components.map(|s| self.loads[s]));
                    for i in 0..n {
                        self.q[i] += dot(self.kin.point_column(point, i), force);
                        if let Some(r) = reaction {
                            self.q[i] -= dot(self.kin.point_column(r, i), force);
                        }
                    }
                }
                LoadPlan::Torque {
                    frame,
                    components,
                    axes,
                    reaction,
                } => {
                    let torque =
                        mat_vec(&self.kin.rotation[axes], components.map(|s| self.loads[s]));
                    for i in 0..n {
                        self.q[i] += dot(self.kin.rotational_column(frame, i), torque);
                        if let Some(r) = reaction {
                            self.q[i] -= dot(self.kin.rotational_column(r, i), torque);
                        }
                    }
                }
            }
        }
    }

    /// The named kinematic quantities the loads read, into `self.kinematic`; needs
    /// [`Self::kinematics`] first. Each is the coupling's deflection as [`Self::couplings`]
    /// computes it, or a point's position or velocity; with dual numbers their derivative
    /// parts come along.
    fn kinematic_quantities(&mut self, plan: &Plan, folded: &[f64]) {
        let kin = &self.kin;
        for (value, quantity) in self.kinematic.iter_mut().zip(&plan.kinematic) {
            *value = match *quantity {
                KinematicPlan::Position { point, axis } => kin.points[point].position[axis],
                KinematicPlan::Velocity { point, axis } => kin.points[point].velocity[axis],
                KinematicPlan::Deflection { coupling, rate } => match plan.couplings[coupling] {
                    CouplingPlan::PointToPoint {
                        a, b, free_length, ..
                    } => {
                        let d = sub(kin.points[b].position, kin.points[a].position);
                        let length = dot(d, d).sqrt();
                        if rate {
                            let relative = sub(kin.points[b].velocity, kin.points[a].velocity);
                            dot(d, relative) / length
                        } else {
                            length - S::constant(folded[free_length])
                        }
                    }
                    CouplingPlan::OnCoordinate {
                        coordinate,
                        free_value,
                        ..
                    } => {
                        if rate {
                            self.yd[coordinate]
                        } else {
                            self.y[coordinate] - S::constant(folded[free_value])
                        }
                    }
                    // Planar only (the plan rejects a spatial bushing's deflection).
                    CouplingPlan::Bushing { a, b, .. } => {
                        if rate {
                            kin.angular_velocity[b][1] - kin.angular_velocity[a][1]
                        } else {
                            kin.angle[b] - kin.angle[a]
                        }
                    }
                },
            };
        }
    }

    /// Add one deflection's spring-damper: its gradient is in `self.gradient`. Adds the
    /// generalized force to `k^b` when `forces`, returns the spring energy `½ k δ²` (J).
    fn spring(&mut self, delta: S, stiffness: f64, damping: f64, forces: bool) -> S {
        self.spring_at_rate(delta, None, stiffness, damping, forces)
    }

    /// [`Self::spring`] with the deflection rate `δ̇` given (`None`: `(∂δ/∂y) ẏ`).
    fn spring_at_rate(
        &mut self,
        delta: S,
        rate: Option<S>,
        stiffness: f64,
        damping: f64,
        forces: bool,
    ) -> S {
        let (k, d) = (S::constant(stiffness), S::constant(damping));
        if forces {
            let rate = rate.unwrap_or_else(|| {
                let mut rate = S::zero();
                for (g, &v) in self.gradient.iter().zip(&self.yd) {
                    rate += *g * v;
                }
                rate
            });
            let force = k * delta + d * rate;
            for (ki, &g) in self.k.iter_mut().zip(&self.gradient) {
                *ki += g * force;
            }
        }
        S::constant(0.5) * k * delta * delta
    }

    /// Every coupling: forces into `k^b` when `forces`; returns the total spring energy (J).
    pub fn couplings(&mut self, plan: &Plan, folded: &[f64], forces: bool) -> S {
        let n = self.n;
        let mut energy = S::zero();
        for coupling in &plan.couplings {
            match *coupling {
                CouplingPlan::PointToPoint {
                    a,
                    b,
                    stiffness,
                    damping,
                    free_length,
                } => {
                    let d = sub(self.kin.points[b].position, self.kin.points[a].position);
                    let length = dot(d, d).sqrt();
                    // Coincident end points have no direction. Where a free coordinate moves
                    // an end, `e` is 0/0 = NaN, so the force is NaN and the run stops with a
                    // named non-finite error, as the generated code does and SPEC.md says (a
                    // zero direction would be a silent value: a spring of free length L > 0
                    // pushes with k L there). Where none does (both ends on the world or on
                    // prescribed frames), the generalized force is 0 whatever the direction,
                    // as the generated code's structural zeros have it, and `e = 0` says so.
                    let acts = || {
                        (0..n).any(|i| {
                            let dj = sub(self.kin.point_column(b, i), self.kin.point_column(a, i));
                            dj.iter().any(|c| c.value() != 0.0)
                        })
                    };
                    let e = if length.value() == 0.0 && !acts() {
                        zero3()
                    } else {
                        scale(S::constant(1.0) / length, d)
                    };
                    for i in 0..n {
                        let dj = sub(self.kin.point_column(b, i), self.kin.point_column(a, i));
                        self.gradient[i] = dot(e, dj);
                    }
                    let delta = length - S::constant(folded[free_length]);
                    // With prescribed motion the rate is not `(∂δ/∂y) ẏ` alone: it is the
                    // relative velocity along the spring, which holds the terms of `ẏ_p`.
                    let rate = (!plan.prescribed.is_empty()).then(|| {
                        let relative =
                            sub(self.kin.points[b].velocity, self.kin.points[a].velocity);
                        dot(e, relative)
                    });
                    let (k, d) = (folded[stiffness], folded[damping]);
                    energy += self.spring_at_rate(delta, rate, k, d, forces);
                }
                CouplingPlan::OnCoordinate {
                    coordinate,
                    stiffness,
                    damping,
                    free_value,
                } => {
                    self.gradient.fill(S::zero());
                    self.gradient[coordinate] = S::constant(1.0);
                    let delta = self.y[coordinate] - S::constant(folded[free_value]);
                    energy += self.spring(delta, folded[stiffness], folded[damping], forces);
                }
                CouplingPlan::Bushing {
                    a,
                    b,
                    axes,
                    translational,
                    rotational,
                } => {
                    let rx = self.kin.rotation[axes];
                    let d = sub(self.kin.position[b], self.kin.position[a]);
                    let deflection = mat_t_vec(&rx, d);
                    for i in 0..n {
                        let dj = sub(
                            self.kin.attached_column(b, zero3(), i),
                            self.kin.attached_column(a, zero3(), i),
                        );
                        let turn = cross(self.kin.rotational_column(axes, i), d);
                        self.vector_gradient[i] = mat_t_vec(&rx, sub(dj, turn));
                    }
                    for &c in plan.dimension.components() {
                        let (k, dmp) = (folded[translational[c].0], folded[translational[c].1]);
                        if k == 0.0 && dmp == 0.0 {
                            continue;
                        }
                        for i in 0..n {
                            self.gradient[i] = self.vector_gradient[i][c];
                        }
                        energy += self.spring(deflection[c], k, dmp, forces);
                    }
                    energy += self.rotational_bushing(plan, folded, a, b, axes, rotational, forces);
                }
            }
        }
        energy
    }

    /// The rotational part of a bushing (see the `Coupling::Bushing` docs).
    #[allow(clippy::too_many_arguments)]
    fn rotational_bushing(
        &mut self,
        plan: &Plan,
        folded: &[f64],
        a: usize,
        b: usize,
        axes: usize,
        constants: [(usize, usize); 3],
        forces: bool,
    ) -> S {
        let n = self.n;
        let mut energy = S::zero();
        if plan.dimension == Dimension::Planar {
            let (k, d) = (folded[constants[1].0], folded[constants[1].1]);
            if k == 0.0 && d == 0.0 {
                return energy;
            }
            for i in 0..n {
                self.gradient[i] =
                    self.kin.rotational_column(b, i)[1] - self.kin.rotational_column(a, i)[1];
            }
            let delta = self.kin.angle[b] - self.kin.angle[a];
            return self.spring(delta, k, d, forces);
        }
        let rx = self.kin.rotation[axes];
        let rxt = transpose(&rx);
        let relative = mat_mul(&self.kin.rotation[b], &transpose(&self.kin.rotation[a]));
        let deflection = half_vee_antisymmetric(&mat_mul(&mat_mul(&rxt, &relative), &rx));
        for i in 0..n {
            let wa = skew(self.kin.rotational_column(a, i));
            let wb = skew(self.kin.rotational_column(b, i));
            let wx = skew(self.kin.rotational_column(axes, i));
            let d_relative = mat_sub(&mat_mul(&wb, &relative), &mat_mul(&relative, &wa));
            let d_axes = mat_sub(&mat_mul(&relative, &wx), &mat_mul(&wx, &relative));
            let inner = mat_add(&d_relative, &d_axes);
            self.vector_gradient[i] = half_vee_antisymmetric(&mat_mul(&mat_mul(&rxt, &inner), &rx));
        }
        for (c, &(k, d)) in constants.iter().enumerate() {
            let (k, d) = (folded[k], folded[d]);
            if k == 0.0 && d == 0.0 {
                continue;
            }
            for i in 0..n {
                self.gradient[i] = self.vector_gradient[i][c];
            }
            energy += self.spring(deflection[c], k, d, forces);
        }
        energy
    }

    /// `c`, `C`, `γ`; needs [`Self::kinematics`] first.
    pub fn constraints(&mut self, plan: &Plan, folded: &[f64]) {
        let (n, m) = (self.n, self.m);
        let kin = &self.kin;
        let mut row = 0;
        for closure in &plan.closures {
            match closure {
                ClosurePlan::Point { a, b } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    for &c in plan.dimension.components() {
                        self.c[row] = pb.position[c] - pa.position[c];
                        self.gamma[row] = pb.acceleration[c] - pa.acceleration[c];
                        for i in 0..n {
                            self.cj[i * m + row] =
                                kin.point_column(*b, i)[c] - kin.point_column(*a, i)[c];
                        }
                        row += 1;
                    }
                }
                ClosurePlan::PointAlong { a, b, frame, axes } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    let rf = kin.rotation[*frame];
                    let (w, al) = (
                        kin.angular_velocity[*frame],
                        kin.angular_acceleration[*frame],
                    );
                    let d = sub(pb.position, pa.position);
                    let d_rate = sub(pb.velocity, pa.velocity);
                    let value = mat_t_vec(&rf, d);
                    let second = add(
                        sub(
                            sub(sub(pb.acceleration, pa.acceleration), cross(al, d)),
                            scale(S::constant(2.0), cross(w, d_rate)),
                        ),
                        cross(w, cross(w, d)),
                    );
                    let gamma = mat_t_vec(&rf, second);
                    for (r, &axis) in axes.iter().enumerate() {
                        self.c[row + r] = value[axis];
                        self.gamma[row + r] = gamma[axis];
                    }
                    for i in 0..n {
                        let dj = sub(kin.point_column(*b, i), kin.point_column(*a, i));
                        let column =
                            mat_t_vec(&rf, sub(dj, cross(kin.rotational_column(*frame, i), d)));
                        for (r, &axis) in axes.iter().enumerate() {
                            self.cj[i * m + row + r] = column[axis];
                        }
                    }
                    row += axes.len();
                }
                ClosurePlan::Distance { a, b, length } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    let l = S::constant(folded[*length]);
                    let d = sub(pb.position, pa.position);
                    let d_rate = sub(pb.velocity, pa.velocity);
                    let local = sub(pb.acceleration, pa.acceleration);
                    self.c[row] = (dot(d, d) - l * l) / (S::constant(2.0) * l);
                    self.gamma[row] = (dot(d_rate, d_rate) + dot(d, local)) / l;
                    for i in 0..n {
                        let dj = sub(kin.point_column(*b, i), kin.point_column(*a, i));
                        self.cj[i * m + row] = dot(d, dj) / l;
                    }
                    row += 1;
                }
                ClosurePlan::Rotation { a, b, axes } if plan.dimension == Dimension::Planar => {
                    // Planar plans only admit y axes.
                    for _ in axes {
                        self.c[row] = kin.angle[*b] - kin.angle[*a];
                        self.gamma[row] =
                            kin.angular_acceleration[*b][1] - kin.angular_acceleration[*a][1];
                        for i in 0..n {
                            self.cj[i * m + row] =
                                kin.rotational_column(*b, i)[1] - kin.rotational_column(*a, i)[1];
                        }
                        row += 1;
                    }
                }
                ClosurePlan::Rotation { a, b, axes } => {
                    let (ra, rb) = (kin.rotation[*a], kin.rotation[*b]);
                    let rat = transpose(&ra);
                    let between = |x: &[[S; 3]; 3]| mat_mul(&mat_mul(&rat, x), &rb);
                    let value = half_vee_antisymmetric(&between(&super::spatial::identity()));
                    let (wa, wb) = (kin.angular_velocity[*a], kin.angular_velocity[*b]);
                    let w = skew(sub(wb, wa));
                    let al = skew(sub(
                        kin.angular_acceleration[*b],
                        kin.angular_acceleration[*a],
                    ));
                    let x = mat_add(
                        &mat_sub(&al, &mat_mul(&skew(wa), &w)),
                        &mat_mul(&w, &skew(wb)),
                    );
                    let gamma = half_vee_antisymmetric(&between(&x));
                    for (r, &axis) in axes.iter().enumerate() {
                        self.c[row + r] = value[axis];
                        self.gamma[row + r] = gamma[axis];
                    }
                    for i in 0..n {
                        let dw = sub(kin.rotational_column(*b, i), kin.rotational_column(*a, i));
                        let column = half_vee_antisymmetric(&between(&skew(dw)));
                        for (r, &axis) in axes.iter().enumerate() {
                            self.cj[i * m + row + r] = column[axis];
                        }
                    }
                    row += axes.len();
                }
            }
        }
    }

    /// `ċ = C ẏ^b + c_t` of every closure into `out` (q), from the velocities of the
    /// kinematics; at `ẏ^b = 0` this is `c_t = ∂c/∂t`, the closures' motion with the
    /// prescribed coordinates. Needs [`Self::kinematics`] first.
    ///
    /// Per closure: point `Δv`; along the axes of frame `f`, `d/dt (R_fᵀ d) = R_fᵀ (ḋ − ω × d)`;
    /// distance `d·ḋ / L`; rotation in the plane `ω_b,y − ω_a,y`; in space
    /// `½ vee(Ė − Ėᵀ)` with `Ė = R_aᵀ (ω_b − ω_a)~ R_b`.
    pub fn constraint_rates(&self, plan: &Plan, folded: &[f64], out: &mut [S]) {
        let kin = &self.kin;
        let mut row = 0;
        for closure in &plan.closures {
            match closure {
                ClosurePlan::Point { a, b } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    for &c in plan.dimension.components() {
                        out[row] = pb.velocity[c] - pa.velocity[c];
                        row += 1;
                    }
                }
                ClosurePlan::PointAlong { a, b, frame, axes } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    let d = sub(pb.position, pa.position);
                    let d_rate = sub(pb.velocity, pa.velocity);
                    let w = kin.angular_velocity[*frame];
                    let rate = mat_t_vec(&kin.rotation[*frame], sub(d_rate, cross(w, d)));
                    for (r, &axis) in axes.iter().enumerate() {
                        out[row + r] = rate[axis];
                    }
                    row += axes.len();
                }
                ClosurePlan::Distance { a, b, length } => {
                    let (pa, pb) = (&kin.points[*a], &kin.points[*b]);
                    let d = sub(pb.position, pa.position);
                    let d_rate = sub(pb.velocity, pa.velocity);
                    out[row] = dot(d, d_rate) / S::constant(folded[*length]);
                    row += 1;
                }
                ClosurePlan::Rotation { a, b, axes } if plan.dimension == Dimension::Planar => {
                    for _ in axes {
                        out[row] = kin.angular_velocity[*b][1] - kin.angular_velocity[*a][1];
                        row += 1;
                    }
                }
                ClosurePlan::Rotation { a, b, axes } => {
                    let w = sub(kin.angular_velocity[*b], kin.angular_velocity[*a]);
                    let e_rate = mat_mul(
                        &mat_mul(&transpose(&kin.rotation[*a]), &skew(w)),
                        &kin.rotation[*b],
                    );
                    let rate = half_vee_antisymmetric(&e_rate);
                    for (r, &axis) in axes.iter().enumerate() {
                        out[row + r] = rate[axis];
                    }
                    row += axes.len();
                }
            }
        }
    }

    /// Outputs given `ÿ^b`; needs [`Self::kinematics`] first.
    pub fn outputs(&self, plan: &Plan, ydd: &[S], out: &mut [S]) {
        let comps = plan.dimension.components();
        for (o, output) in plan.outputs.iter().enumerate() {
            let motion = &self.kin.points[output.point];
            let value = match output.quantity {
                Quantity::Position => motion.position,
                Quantity::Velocity => motion.velocity,
                Quantity::Acceleration => {
                    let mut a = motion.acceleration;
                    for (i, &q) in ydd.iter().enumerate() {
                        a = add(a, scale(q, self.kin.point_column(output.point, i)));
                    }
                    a
                }
            };
            for (j, &c) in comps.iter().enumerate() {
                out[o * comps.len() + j] = value[c];
            }
        }
    }

    /// Potential energy of gravity and springs (J); needs [`Self::kinematics`] first.
    pub fn potential_energy(&mut self, plan: &Plan, folded: &[f64]) -> S {
        let gravity = plan.gravity.map(|p| S::constant(folded[p]));
        let mut energy = S::zero();
        for body in &plan.bodies {
            let s = mat_vec(
                &self.kin.rotation[body.frame],
                body.cog.map(|p| S::constant(folded[p])),
            );
            let r = add(self.kin.position[body.frame], s);
            energy -= S::constant(folded[body.mass]) * dot(gravity, r);
        }
        energy + self.couplings(plan, folded, false)
    }
}

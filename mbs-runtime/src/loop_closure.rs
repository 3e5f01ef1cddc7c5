//! [`LoopClosure`]: what a closed-loop system needs from a coordinate-partitioning workspace,
//! so that [`crate::PartitionedSystem`] runs on the run-time-sized [`Partitioning`] (any
//! [`Multibody`], the generic solver included) or on the compile-time-sized
//! [`FixedPartitioning`] (generated models).

use crate::closed_loop::Partitioning;
use crate::error::{ClosureKind, RuntimeError};
use crate::fixed::{FixedMultibody, FixedPartitioning};
use crate::model::Multibody;

/// One closed-loop right-hand side in steps: close positions, close velocities, evaluate the
/// reduced equations, solve for the minimal accelerations.
pub trait LoopClosure<M: ?Sized> {
    /// `f`: minimal coordinates.
    fn minimal_coordinates(&self) -> usize;

    /// Indices into `y^b` of the minimal coordinates, in the order of `y`. Default: empty,
    /// meaning the model's own flags ([`Multibody::is_minimal`]).
    fn minimal_indices(&self) -> &[usize] {
        &[]
    }

    /// Solve `c(y^b) = 0` for the dependent coordinates at minimal coordinates `y`, time `t`
    /// (s) and inputs `u` (closures that a prescribed coordinate given by inputs moves are
    /// `c(y^b, u, t)`; the others do not read `u`), with the dependent velocities' part
    /// `x_t = −C_d⁻¹ c_t` of the closures' own motion.
    ///
    /// # Errors
    /// Newton failure, singular `C_d`, non-finite values, a wrong length of `u`.
    fn close_positions(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError>;

    /// Dependent velocities from `C ẏ^b = 0`.
    ///
    /// # Errors
    /// A wrong length of `yd`.
    fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError>;

    /// Evaluate the model at the closed state, inputs `u`, and form the reduced equations.
    ///
    /// # Errors
    /// Model errors, non-finite output.
    fn evaluate_reduced(&mut self, model: &M, t: f64, u: &[f64]) -> Result<(), RuntimeError>;

    /// Solve the reduced equations for `ÿ`.
    ///
    /// # Errors
    /// Singular reduced mass matrix, non-finite accelerations.
    fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError>;

    /// `y^b` at the last closure (m, rad).
    fn open_coordinates(&self) -> &[f64];

    /// `ẏ^b` at the last closure (m/s, rad/s).
    fn open_velocities(&self) -> &[f64];

    /// `ÿ^b` at the last solve (m/s², rad/s²).
    fn open_accelerations(&self) -> &[f64];

    /// Kinetic energy `½ ẏ^bᵀ M^b ẏ^b` (J) at the last evaluation.
    fn kinetic_energy(&self) -> f64;

    /// Replace the warm start of the dependent coordinates (the Newton start of the next
    /// [`LoopClosure::close_positions`]) by those of `yb` (all `f^b` open coordinates given;
    /// the minimal ones are ignored).
    ///
    /// # Errors
    /// A wrong length of `yb`.
    fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError>;

    /// Follow the assembly branch of the last successful closure from now on: a later closure
    /// that lands on another one (a mirrored dyad) is [`RuntimeError::ClosureBranchChanged`].
    /// [`crate::system::PartitionedSystem`] calls it at every accepted state, so a trial state
    /// of an integrator cannot switch assemblies; evaluations at unrelated states (tests,
    /// sweeps) are not held to one branch. Default: no guard.
    fn hold_branch(&mut self) {}

    /// Remember the last closure (at an accepted state) as the origin of the predictor of
    /// later closures, for a closure that keeps one ([`FixedPartitioning::anchor`]).
    /// [`crate::system::PartitionedSystem`] calls it at every checkpoint. Default: nothing.
    fn anchor(&mut self) {}

    /// Start the next closure from the origin [`LoopClosure::anchor`] remembered, returning
    /// whether there is one; `false` (the default) lets the caller set a warm start instead.
    fn start_from_anchor(&mut self) -> bool {
        false
    }

    /// Which kind of closure this is and the LU pivot ratio of its dependent block at the
    /// last closure ([`Partitioning::dependent_pivot_ratio`]), for the diagnosis of a run that
    /// stalled. Default: `None` (not known).
    fn partition_figure(&self) -> Option<(ClosureKind, f64)> {
        None
    }
}

impl<M: Multibody + ?Sized> LoopClosure<M> for Partitioning {
    fn minimal_coordinates(&self) -> usize {
        self.dimensions().minimal_coordinates
    }

    fn minimal_indices(&self) -> &[usize] {
        Partitioning::minimal_indices(self)
    }

    fn close_positions(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        Partitioning::close_positions_with_inputs(self, model, t, u, y)
    }

    fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        Partitioning::close_velocities(self, yd)
    }

    fn evaluate_reduced(&mut self, model: &M, t: f64, u: &[f64]) -> Result<(), RuntimeError> {
        Partitioning::evaluate_reduced(self, model, t, u)
    }

    fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        Partitioning::solve_accelerations(self, t, ydd)
    }

    fn open_coordinates(&self) -> &[f64] {
        Partitioning::open_coordinates(self)
    }

    fn open_velocities(&self) -> &[f64] {
        Partitioning::open_velocities(self)
    }

    fn open_accelerations(&self) -> &[f64] {
        Partitioning::open_accelerations(self)
    }

    fn kinetic_energy(&self) -> f64 {
        crate::system::kinetic_energy(
            &self.evaluation().mass_matrix,
            Partitioning::open_velocities(self),
        )
    }

    fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError> {
        Partitioning::set_warm_start(self, yb)
    }

    fn hold_branch(&mut self) {
        Partitioning::hold_branch(self);
    }

    fn partition_figure(&self) -> Option<(ClosureKind, f64)> {
        Some((ClosureKind::RunTimeSized, self.dependent_pivot_ratio()))
    }
}

impl<M, const N: usize, const F: usize, const Q: usize, const U: usize> LoopClosure<M>
    for FixedPartitioning<N, F, Q, U>
where
    M: FixedMultibody<N, Q, U>,
{
    fn minimal_coordinates(&self) -> usize {
        F
    }

    fn minimal_indices(&self) -> &[usize] {
        FixedPartitioning::minimal_indices(self)
    }

    fn close_positions(
        &mut self,
        model: &M,
        t: f64,
        u: &[f64],
        y: &[f64],
    ) -> Result<(), RuntimeError> {
        FixedPartitioning::close_positions_with_inputs(self, model, t, u, y)
    }

    fn close_velocities(&mut self, yd: &[f64]) -> Result<(), RuntimeError> {
        FixedPartitioning::close_velocities(self, yd)
    }

    fn evaluate_reduced(&mut self, model: &M, t: f64, u: &[f64]) -> Result<(), RuntimeError> {
        FixedPartitioning::evaluate_reduced(self, model, t, u)
    }

    fn solve_accelerations(&mut self, t: f64, ydd: &mut [f64]) -> Result<(), RuntimeError> {
        FixedPartitioning::solve_accelerations(self, t, ydd)
    }

    fn open_coordinates(&self) -> &[f64] {
        FixedPartitioning::open_coordinates(self)
    }

    fn open_velocities(&self) -> &[f64] {
        FixedPartitioning::open_velocities(self)
    }

    fn open_accelerations(&self) -> &[f64] {
        FixedPartitioning::open_accelerations(self)
    }

    fn kinetic_energy(&self) -> f64 {
        let mass = &self.evaluation().mass_matrix;
        let yd = FixedPartitioning::open_velocities(self);
        let mut e = 0.0;
        for (row, &ydi) in mass.iter().zip(yd) {
            e += ydi * row.iter().zip(yd).map(|(m, v)| m * v).sum::<f64>();
        }
        0.5 * e
    }

    fn set_warm_start(&mut self, yb: &[f64]) -> Result<(), RuntimeError> {
        let yb: &[f64; N] = yb.try_into().map_err(|_| RuntimeError::InvalidArgument {
            message: format!("yb has length {}, the model needs {N}", yb.len()),
        })?;
        FixedPartitioning::set_warm_start(self, yb);
        Ok(())
    }

    fn hold_branch(&mut self) {
        FixedPartitioning::hold_branch(self);
    }

    fn anchor(&mut self) {
        FixedPartitioning::anchor(self);
    }

    fn start_from_anchor(&mut self) -> bool {
        FixedPartitioning::start_from_anchor(self)
    }

    fn partition_figure(&self) -> Option<(ClosureKind, f64)> {
        Some((ClosureKind::FixedSize, self.dependent_pivot_ratio()))
    }
}

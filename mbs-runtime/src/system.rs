//! First-order systems `ẋ = f(t, x)` for the integrators, and the closed-loop mechanics in
//! minimal coordinates as one ([`PartitionedSystem`]).
//!
//! The state of a [`PartitionedSystem`] is `x = [y, ẏ, extra]`: the `f` minimal coordinates,
//! their velocities, and the extra states of its [`Excitation`]. Its loop closure is a
//! [`LoopClosure`]: the run-time-sized [`Partitioning`] by default, or a
//! [`crate::fixed::FixedPartitioning`] for a generated model ([`PartitionedSystem::with_closure`]).

use nalgebra::DMatrix;

use crate::closed_loop::{Partitioning, ensure_finite};
use crate::error::RuntimeError;
use crate::excitation::Excitation;
use crate::loop_closure::LoopClosure;
use crate::model::{Multibody, check_len};

/// The relative tolerance to which the inputs the loops were closed at must equal those at the
/// closed state, where the closures depend on the inputs ([`PartitionedSystem::close_state`]):
/// `|u_i − u_i'| ≤ tol · max(|u_i|, |u_i'|, 1)`. Commanded signals agree exactly; a fixed point
/// of inputs that feed dependent coordinates back settles to rounding.
pub const INPUT_FIXED_POINT_TOLERANCE: f64 = 1e-13;

/// The most closures per evaluation while the inputs settle ([`INPUT_FIXED_POINT_TOLERANCE`]).
pub const INPUT_FIXED_POINT_ITERATIONS: usize = 20;

/// A first-order ODE system with preallocated internals.
pub trait OdeSystem {
    /// Length of the state `x`.
    fn dimension(&self) -> usize;

    /// Write `ẋ = f(t, x)`.
    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError>;

    /// Project `x` back onto the system's invariant manifold (constraints), returning whether
    /// it changed. Integrators call it after every accepted step and on every output sample.
    /// Default: nothing to project.
    fn project(&mut self, _t: f64, _x: &mut [f64]) -> Result<bool, RuntimeError> {
        Ok(false)
    }

    /// Remember the system's internal iteration state at the last evaluation (a loop
    /// closure's dependent coordinates and velocities) as an accepted one. The adaptive
    /// integrators call it after every accepted step, with the accepted state evaluated last.
    /// A system with an inner iteration starts it from there for every later evaluation (see
    /// [`PartitionedSystem`]), so that `f(t, x)` is one function of `(t, x)` between
    /// checkpoints rather than of the order of the evaluations; that is what Newton's method
    /// of an implicit integrator and its difference Jacobian need. Default: nothing to remember.
    fn checkpoint(&mut self) {}

    /// Return to the state of the last [`OdeSystem::checkpoint`] (before another integrator
    /// continues a run whose trial states, rejected or failed, moved the warm start away from
    /// the solution). Default: nothing to restore.
    fn restore_checkpoint(&mut self) {}

    /// The error `error` that ended an integration, with what the system knows about its cause
    /// added (a loop closure's partition that degenerated on the way,
    /// [`RuntimeError::StalledAtDegeneratePartition`]). The adaptive integrators' driver
    /// ([`crate::integrate_sampled`]) calls it on every error it returns. Default: unchanged.
    fn explain_failure(&mut self, error: RuntimeError) -> RuntimeError {
        error
    }

    /// What state component `i` is, for error messages ("velocity of `beta_1`"). Default:
    /// "state component i".
    fn state_name(&self, i: usize) -> String {
        format!("state component {i}")
    }

    /// Write `∂f/∂x` into `jac` and return `true`, or return `false` (the default) to let the
    /// implicit integrator use finite differences.
    fn jacobian(
        &mut self,
        _t: f64,
        _x: &[f64],
        _jac: &mut DMatrix<f64>,
    ) -> Result<bool, RuntimeError> {
        Ok(false)
    }
}

/// Kinetic energy `½ ẏᵀ M ẏ` (J).
pub(crate) fn kinetic_energy(mass_matrix: &DMatrix<f64>, yd: &[f64]) -> f64 {
    let n = yd.len();
    let mut e = 0.0;
    for j in 0..n {
        for i in 0..n {
            e += yd[i] * mass_matrix[(i, j)] * yd[j];
        }
    }
    0.5 * e
}

/// The closed-loop model in minimal coordinates by coordinate partitioning, with its
/// excitation: `x = [y, ẏ, extra]`.
#[derive(Debug)]
pub struct PartitionedSystem<'a, M: Multibody + ?Sized, E: Excitation, C = Partitioning> {
    model: &'a M,
    excitation: E,
    closure: C,
    u: Vec<f64>,
    /// Whether the closures depend on the inputs ([`Multibody::closures_depend_on_inputs`]):
    /// then the inputs are evaluated before the loops are closed (see
    /// [`PartitionedSystem::close_state`]).
    input_driven: bool,
    /// The inputs at the closed state, to compare with those the loops were closed at.
    u_closed: Vec<f64>,
    scratch: Vec<f64>,
    /// The open coordinates at the last [`OdeSystem::checkpoint`] (empty before the first).
    checkpoint: Vec<f64>,
    /// The open velocities there (m/s, rad/s).
    checkpoint_velocities: Vec<f64>,
    /// Its time (s).
    checkpoint_time: f64,
    /// The time of the checkpoint before it (s), if any: with `checkpoint_time` it gives the
    /// last accepted step, which bounds the times an integrator's trials can reach.
    previous_checkpoint_time: Option<f64>,
    /// Time of the last successful closure (s).
    closed_time: f64,
    /// The warm start of the next closure: the checkpoint extrapolated to its time.
    anchored_start: Vec<f64>,
    /// The last right-hand side `(t, x, ẋ)`, while the closure still holds its state and no
    /// checkpoint came in between: evaluated again at the same `(t, x)` bit for bit, its
    /// mechanical part is returned as it is if the inputs there are still the same (see
    /// `derivative_by_index`). A checkpoint forgets it (see `checkpoint`).
    last_derivative: Option<f64>,
    /// Its `x`.
    last_x: Vec<f64>,
    /// Its `ẋ`.
    last_dx: Vec<f64>,
}

impl<'a, M: Multibody + ?Sized, E: Excitation> PartitionedSystem<'a, M, E> {
    /// Wrap `model` with `excitation`, closing the loops with a run-time-sized
    /// [`Partitioning`]; checks that the excitation's inputs fit.
    pub fn new(model: &'a M, excitation: E) -> Result<Self, RuntimeError> {
        let closure = Partitioning::new(model)?;
        Self::with_closure(model, excitation, closure)
    }
}

impl<'a, M: Multibody + ?Sized, E: Excitation, C: LoopClosure<M>> PartitionedSystem<'a, M, E, C> {
    /// Wrap `model` with `excitation`, closing the loops with `closure` (e.g. a
    /// [`crate::fixed::FixedPartitioning`] of the same model).
    pub fn with_closure(model: &'a M, excitation: E, closure: C) -> Result<Self, RuntimeError> {
        let dims = model.dimensions();
        if closure.minimal_coordinates() != dims.minimal_coordinates {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "the loop closure has {} minimal coordinates, the model {}",
                    closure.minimal_coordinates(),
                    dims.minimal_coordinates
                ),
            });
        }
        let n = 2 * dims.minimal_coordinates + excitation.extra_states();
        Ok(PartitionedSystem {
            model,
            excitation,
            closure,
            u: vec![0.0; dims.inputs],
            input_driven: model.closures_depend_on_inputs(),
            u_closed: vec![0.0; dims.inputs],
            scratch: vec![0.0; n],
            // Capacity for the open coordinates: a checkpoint allocates nothing in a step.
            checkpoint: Vec::with_capacity(dims.open_coordinates),
            checkpoint_velocities: Vec::with_capacity(dims.open_coordinates),
            checkpoint_time: 0.0,
            previous_checkpoint_time: None,
            closed_time: 0.0,
            anchored_start: vec![0.0; dims.open_coordinates],
            last_derivative: None,
            last_x: vec![0.0; n],
            last_dx: vec![0.0; n],
        })
    }

    /// The model.
    pub fn model(&self) -> &'a M {
        self.model
    }

    /// The excitation.
    pub fn excitation(&self) -> &E {
        &self.excitation
    }

    /// The closure workspace (open-loop state, `J`, reduced matrices of the last evaluation).
    pub fn closure(&self) -> &C {
        &self.closure
    }

    /// Mutable closure workspace (e.g. to set the warm start).
    pub fn closure_mut(&mut self) -> &mut C {
        self.last_derivative = None;
        &mut self.closure
    }

    /// Put `closure` in place of the current one (a new partition, [`crate::repartition`]) and
    /// return the old one. The checkpoint is dropped: it belongs to the old closure's warm
    /// start, and the state `x` changes meaning with the minimal coordinates. An error if the
    /// new closure has another number of minimal coordinates.
    pub fn replace_closure(&mut self, closure: C) -> Result<C, RuntimeError> {
        if closure.minimal_coordinates() != self.closure.minimal_coordinates() {
            return Err(RuntimeError::InvalidArgument {
                message: format!(
                    "the new loop closure has {} minimal coordinates, the old one {}",
                    closure.minimal_coordinates(),
                    self.closure.minimal_coordinates()
                ),
            });
        }
        self.checkpoint.clear();
        self.checkpoint_velocities.clear();
        self.previous_checkpoint_time = None;
        self.last_derivative = None;
        Ok(std::mem::replace(&mut self.closure, closure))
    }

    /// Close the loops at state `x` and time `t` and evaluate the inputs and the reduced
    /// equations there (no accelerations solved): afterwards [`PartitionedSystem::closure`]
    /// holds `y^b`, `ẏ^b` of that state. Errors by spec name.
    ///
    /// Where the closures depend on the inputs (a prescribed coordinate given by inputs moves
    /// a closure), the loops are closed at the inputs of the state: the excitation is asked
    /// first at the open coordinates of the last closure, the loops closed at its inputs, and
    /// the excitation asked again at the closed state, until both agree. Commanded signals
    /// (of `t` and filter states) agree at once, inputs of the minimal coordinates after one
    /// more closure; inputs that feed a dependent coordinate back are iterated to a fixed
    /// point (within [`INPUT_FIXED_POINT_TOLERANCE`] relative, at most
    /// [`INPUT_FIXED_POINT_ITERATIONS`] closures, else an error naming the algebraic loop).
    /// The state's inputs are then those at the closed state, as for other models.
    pub fn close_state(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        self.close_and_evaluate(t, x)
    }

    /// The inputs `u` of the last evaluation.
    pub fn inputs(&self) -> &[f64] {
        &self.u
    }

    /// Initial state `[y, ẏ, extra]` with the excitation's initial extra states.
    pub fn initial_state(&self, y: &[f64], yd: &[f64]) -> Result<Vec<f64>, RuntimeError> {
        let f = self.closure.minimal_coordinates();
        check_len("y", y, f)?;
        check_len("yd", yd, f)?;
        let mut x = vec![0.0; self.dimension()];
        x[..f].copy_from_slice(y);
        x[f..2 * f].copy_from_slice(yd);
        self.excitation.initial_extra_states(&mut x[2 * f..]);
        Ok(x)
    }

    fn minimal(&self) -> usize {
        self.closure.minimal_coordinates()
    }

    /// Close the loops at state `x` and evaluate the inputs and the reduced equations; errors
    /// name what they are about by the model's spec names ([`RuntimeError::named`]).
    fn close_and_evaluate(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        self.close_and_evaluate_by_index(t, x)
            .map_err(|e| e.named(self.model))
    }

    fn close_and_evaluate_by_index(&mut self, t: f64, x: &[f64]) -> Result<(), RuntimeError> {
        check_len("x", x, self.dimension())?;
        self.last_derivative = None;
        let f = self.minimal();
        // A closure that keeps its own origin at the checkpoint (the fixed-size one: a
        // predictor along X and the checkpoint's factors, `fixed::partitioning`) starts from it.
        if self.anchored(t) && !self.closure.start_from_anchor() {
            // Newton from the accepted state, moved along its velocity to t (a first-order
            // predictor that depends on t and the checkpoint only). Starting from the last
            // evaluation instead made the result depend on the evaluation order to the
            // iteration's stopping error: on the PTS with k_A = 1e12 N/m one ulp of a dependent
            // stroke is 1.1e-4 N, and Radau's Newton and difference Jacobian then saw noise of
            // 1.6e-6 m/s² (pts-model/tests/stiff_simulation.rs).
            let dt = t - self.checkpoint_time;
            for ((start, &y), &v) in self
                .anchored_start
                .iter_mut()
                .zip(&self.checkpoint)
                .zip(&self.checkpoint_velocities)
            {
                *start = y + v * dt;
            }
            // Same length by construction (the closure's own open coordinates).
            let _ = self.closure.set_warm_start(&self.anchored_start);
        }
        if self.input_driven {
            // The inputs the loops close at: asked at the last closure's state first.
            self.excitation.inputs(
                t,
                self.closure.open_coordinates(),
                self.closure.open_velocities(),
                &x[2 * f..],
                &mut self.u,
            );
            ensure_finite("inputs", &self.u, t)?;
        }
        let mut closures = 0;
        loop {
            self.closure
                .close_positions(self.model, t, &self.u, &x[..f])?;
            self.closure.close_velocities(&x[f..2 * f])?;
            closures += 1;
            self.excitation.inputs(
                t,
                self.closure.open_coordinates(),
                self.closure.open_velocities(),
                &x[2 * f..],
                &mut self.u_closed,
            );
            ensure_finite("inputs", &self.u_closed, t)?;
            let settled = !self.input_driven
                || self.u.iter().zip(&self.u_closed).all(|(a, b)| {
                    (a - b).abs() <= INPUT_FIXED_POINT_TOLERANCE * a.abs().max(b.abs()).max(1.0)
                });
            std::mem::swap(&mut self.u, &mut self.u_closed);
            if settled {
                break;
            }
            if closures >= INPUT_FIXED_POINT_ITERATIONS {
                return Err(RuntimeError::InvalidArgument {
                    message: format!(
                        "at t = {t} s the inputs that drive the closed loops did not settle in \
                         {closures} closures: they depend on the dependent coordinates the \
                         closure computes from them (an algebraic loop); drive the prescribed \
                         motion by commanded signals or the minimal coordinates"
                    ),
                });
            }
        }
        self.closed_time = t;
        self.closure.evaluate_reduced(self.model, t, &self.u)
    }

    /// Whether the closure at time `t` starts from the checkpoint: for the times an
    /// integrator's evaluations reach around it (dense output back to the previous checkpoint,
    /// trials up to 8 times the last step ahead, RADAU5's largest step growth; anything after
    /// the first checkpoint). Evaluations outside (samples of a finished run read again from
    /// its start, a state far ahead) start from the last evaluation, as without a checkpoint:
    /// the checkpoint moved along its velocity that far is no start for Newton.
    fn anchored(&self, t: f64) -> bool {
        if self.checkpoint.is_empty() {
            return false;
        }
        match self.previous_checkpoint_time {
            None => t >= self.checkpoint_time,
            Some(previous) => {
                let step = self.checkpoint_time - previous;
                t >= previous && t <= self.checkpoint_time + 8.0 * step
            }
        }
    }

    /// Total energy `½ ẏ^bᵀ M^b ẏ^b + V(y^b)` (J) at state `x`.
    pub fn energy(&mut self, t: f64, x: &[f64]) -> Result<f64, RuntimeError> {
        self.close_and_evaluate(t, x)?;
        let kinetic = self.closure.kinetic_energy();
        Ok(kinetic
            + self
                .model
                .potential_energy(self.closure.open_coordinates())?)
    }

    /// The model outputs at state `x` (writes `out`, one value per output component).
    pub fn outputs(&mut self, t: f64, x: &[f64], out: &mut [f64]) -> Result<(), RuntimeError> {
        let mut dx = std::mem::take(&mut self.scratch);
        let result = self.derivative(t, x, &mut dx);
        self.scratch = dx;
        result?;
        self.model.outputs_at(
            self.closure.open_coordinates(),
            self.closure.open_velocities(),
            self.closure.open_accelerations(),
            &self.u,
            t,
            out,
        )?;
        Ok(())
    }
}

impl<M: Multibody + ?Sized, E: Excitation, C: LoopClosure<M>> OdeSystem
    for PartitionedSystem<'_, M, E, C>
{
    fn dimension(&self) -> usize {
        2 * self.minimal() + self.excitation.extra_states()
    }

    /// `[y, ẏ, extra]`: "coordinate `x_c`", "velocity of `x_c`", "excitation state k".
    fn state_name(&self, i: usize) -> String {
        let f = self.minimal();
        // The closure's minimal coordinates (after a re-partition not the model's flags).
        let name = |k: usize| {
            let own = self.closure.minimal_indices();
            let index = if own.is_empty() {
                (0..self.model.dimensions().open_coordinates)
                    .filter(|&j| self.model.is_minimal(j))
                    .nth(k)
            } else {
                own.get(k).copied()
            };
            index.map_or("?", |j| self.model.coordinate_name(j))
        };
        if i < f {
            format!("coordinate `{}`", name(i))
        } else if i < 2 * f {
            format!("velocity of `{}`", name(i - f))
        } else {
            format!("excitation (filter) state {}", i - 2 * f)
        }
    }

    fn checkpoint(&mut self) {
        // The closures after a checkpoint start from it (its anchor), so a right-hand side
        // evaluated before it is not the one the same `(t, x)` gives after it: reusing it
        // would make `f(t, x)` two functions between checkpoints, which Radau's Newton and
        // difference Jacobian cannot have (pts-model/tests/stiff_simulation.rs).
        self.last_derivative = None;
        // An accepted state: its assembly branch is the one the trials must stay on.
        self.closure.hold_branch();
        self.closure.anchor();
        if !self.checkpoint.is_empty() && self.closed_time > self.checkpoint_time {
            self.previous_checkpoint_time = Some(self.checkpoint_time);
        }
        self.checkpoint.clear();
        self.checkpoint
            .extend_from_slice(self.closure.open_coordinates());
        self.checkpoint_velocities.clear();
        self.checkpoint_velocities
            .extend_from_slice(self.closure.open_velocities());
        self.checkpoint_time = self.closed_time;
    }

    /// A step size that collapsed (or a step budget spent, an implicit stage that did not
    /// converge, trials that kept jumping to another assembly branch) while the dependent block of the closure was ill-conditioned at the last
    /// closure (LU pivot ratio below [`crate::REPARTITION_THRESHOLD`]) is blamed on the
    /// partition, by name: near a dead centre of the chosen partition the reduced
    /// accelerations grow without bound, which is what forces the steps down.
    fn explain_failure(&mut self, error: RuntimeError) -> RuntimeError {
        let stalled = matches!(
            error,
            RuntimeError::StepSizeCollapsed { .. }
                | RuntimeError::ImplicitStepCollapsed { .. }
                | RuntimeError::StepSizeTooSmall { .. }
                | RuntimeError::TooManySteps { .. }
                | RuntimeError::ImplicitNotConverged { .. }
                // The last trial's failure when the step shrank to nothing: every smaller trial
                // closed the loops across the singular configuration ahead.
                | RuntimeError::ClosureBranchChanged { .. }
        );
        match self.closure.partition_figure() {
            Some((closure, ratio)) if stalled && !(ratio >= crate::REPARTITION_THRESHOLD) => {
                let model = self.model;
                let own = self.closure.minimal_indices();
                let minimal: Vec<usize> = if own.is_empty() {
                    (0..model.dimensions().open_coordinates)
                        .filter(|&j| model.is_minimal(j))
                        .collect()
                } else {
                    own.to_vec()
                };
                RuntimeError::StalledAtDegeneratePartition {
                    error: Box::new(error),
                    partition: crate::DegeneratePartition {
                        closure,
                        dependent: crate::names::ErrorNames::of(model)
                            .with_minimal(&minimal)
                            .dependent_coordinates(),
                        pivot_ratio: ratio,
                    },
                }
            }
            _ => error,
        }
    }

    fn restore_checkpoint(&mut self) {
        if !self.checkpoint.is_empty() {
            // The closure's dependent coordinates move to the checkpoint's.
            self.last_derivative = None;
            // Same length by construction (the closure's own open coordinates).
            let _ = self.closure.set_warm_start(&self.checkpoint);
        }
    }

    fn derivative(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        self.derivative_by_index(t, x, dx)
            .map_err(|e| e.named(self.model).with_state_name(|i| self.state_name(i)))
    }
}

impl<M: Multibody + ?Sized, E: Excitation, C: LoopClosure<M>> PartitionedSystem<'_, M, E, C> {
    /// [`OdeSystem::derivative`] with errors by index (named by the caller).
    fn derivative_by_index(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<(), RuntimeError> {
        check_len("dx", dx, self.dimension())?;
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
        };
        let f = self.minimal();
        let mut reused = false;
        if self.last_derivative.map(f64::to_bits) == Some(t.to_bits()) && same(x, &self.last_x) {
            // The same (t, x), but an excitation may have changed behind `&self` since (a
            // sampled controller's commands in a `Cell`, set between two integrations): the
            // inputs are asked again at the closed state, and the mechanical part is reused
            // only if they are bit for bit the same; the excitation's own derivatives are
            // always evaluated again (they may read such commands without passing them as u).
            self.excitation.inputs(
                t,
                self.closure.open_coordinates(),
                self.closure.open_velocities(),
                &x[2 * f..],
                &mut self.u_closed,
            );
            reused = same(&self.u_closed, &self.u);
        }
        if reused {
            dx[..2 * f].copy_from_slice(&self.last_dx[..2 * f]);
        } else {
            self.close_and_evaluate(t, x)?;
            dx[..f].copy_from_slice(&x[f..2 * f]);
            self.closure.solve_accelerations(t, &mut dx[f..2 * f])?;
        }
        self.excitation.extra_derivatives(
            t,
            self.closure.open_coordinates(),
            self.closure.open_velocities(),
            &x[2 * f..],
            &self.u,
            &mut dx[2 * f..],
        );
        ensure_finite("state derivative", dx, t)?;
        self.last_x.copy_from_slice(x);
        self.last_dx.copy_from_slice(dx);
        self.last_derivative = Some(t);
        Ok(())
    }
}

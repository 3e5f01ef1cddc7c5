//! Inputs and extra ODE states that run alongside the mechanics.
//!
//! An [`Excitation`] supplies the model's inputs `u(t, x)` and may carry its own states (a
//! disturbance filter, later actuator and controller states) with their derivatives. The
//! simulation state is `[mechanical states, extra states]`. [`Scenario`] is a ready-made
//! excitation: held inputs plus time signals, optionally shaped by [`LinearFilter`]s.
//!
//! ```
//! use mbs_runtime::{Excitation, LinearFilter, Scenario};
//! // The PTS disturbance torque: A·sin(2π t) through 517.8/(s+5)³ into input 3.
//! let filter = LinearFilter::from_transfer_function(&[517.8], &[1.0, 15.0, 75.0, 125.0])?;
//! let scenario = Scenario::new(vec![0.0; 4])
//!     .with_filtered_signal(3, filter, |t| 17084.0 * (2.0 * std::f64::consts::PI * t).sin())?;
//! assert_eq!(scenario.extra_states(), 3);
//! # Ok::<(), mbs_runtime::RuntimeError>(())
//! ```

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::RuntimeError;

/// Inputs and extra states of a simulation.
///
/// `y` and `yd` are always the *open-loop* coordinates and velocities `y^b`, `ẏ^b` (both
/// formulations have them), `extra` the excitation's own states.
pub trait Excitation {
    /// Number of extra ODE states.
    fn extra_states(&self) -> usize;

    /// Initial values of the extra states (default: zero).
    fn initial_extra_states(&self, extra: &mut [f64]) {
        extra.fill(0.0);
    }

    /// Write the model inputs `u` (N, N m, ...) at time `t` (s).
    fn inputs(&self, t: f64, y: &[f64], yd: &[f64], extra: &[f64], u: &mut [f64]);

    /// Write the derivatives of the extra states.
    fn extra_derivatives(
        &self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        extra: &[f64],
        u: &[f64],
        dx: &mut [f64],
    );
}

/// Inputs held constant, no extra states.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantInputs(pub Vec<f64>);

impl Excitation for ConstantInputs {
    fn extra_states(&self) -> usize {
        0
    }
    fn inputs(&self, _t: f64, _y: &[f64], _yd: &[f64], _extra: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&self.0);
    }
    fn extra_derivatives(
        &self,
        _t: f64,
        _y: &[f64],
        _yd: &[f64],
        _extra: &[f64],
        _u: &[f64],
        _dx: &mut [f64],
    ) {
    }
}

/// A single-input single-output linear filter `ẋ = A x + B w`, `v = C x + D w`, built from a
/// transfer function in controllable canonical form.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearFilter {
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
    d: f64,
}

impl LinearFilter {
    /// From `num(s)/den(s)`, coefficients in descending powers of `s` (`[1, 15, 75, 125]` is
    /// `s³ + 15 s² + 75 s + 125`). The filter must be proper (`deg num ≤ deg den`) with a
    /// non-zero leading denominator coefficient.
    pub fn from_transfer_function(
        numerator: &[f64],
        denominator: &[f64],
    ) -> Result<Self, RuntimeError> {
        let bad = |message: &str| RuntimeError::InvalidArgument {
            message: format!("transfer function: {message}"),
        };
        let lead = denominator
            .iter()
            .position(|&v| v != 0.0)
            .ok_or_else(|| bad("the denominator is zero"))?;
        let den = &denominator[lead..];
        let num_lead = numerator
            .iter()
            .position(|&v| v != 0.0)
            .unwrap_or(numerator.len());
        let num = &numerator[num_lead..];
        if num.len() > den.len() {
            return Err(bad("the numerator degree exceeds the denominator degree"));
        }
        if den.iter().chain(num).any(|v| !v.is_finite()) {
            return Err(bad("coefficients must be finite"));
        }
        let n = den.len() - 1;
        // a_k and b_k (k = 0..=n) of the monic denominator and the padded numerator.
        let a: Vec<f64> = den.iter().map(|v| v / den[0]).collect();
        let mut b = vec![0.0; n + 1 - num.len()];
        b.extend(num.iter().map(|v| v / den[0]));
        let mut am = DMatrix::zeros(n, n);
        for i in 0..n.saturating_sub(1) {
            am[(i, i + 1)] = 1.0;
        }
        let mut bm = DVector::zeros(n);
        let mut cm = DVector::zeros(n);
        if n > 0 {
            for i in 0..n {
                am[(n - 1, i)] = -a[n - i];
                cm[i] = b[n - i] - a[n - i] * b[0];
            }
            bm[n - 1] = 1.0;
        }
        Ok(LinearFilter {
            a: am,
            b: bm,
            c: cm,
            d: b[0],
        })
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    /// The state matrix `A`.
    pub fn state_matrix(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// State derivative `ẋ = A x + B w` for input value `w`.
    pub fn derivative(&self, x: &[f64], w: f64, dx: &mut [f64]) {
        for (i, dxi) in dx.iter_mut().enumerate().take(self.order()) {
            let mut s = self.b[i] * w;
            for (j, xj) in x.iter().enumerate().take(self.order()) {
                s += self.a[(i, j)] * xj;
            }
            *dxi = s;
        }
    }

    /// Output `v = C x + D w`.
    pub fn output(&self, x: &[f64], w: f64) -> f64 {
        self.c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>() + self.d * w
    }

    /// Frequency response `C (jω I − A)⁻¹ B + D` of the state-space form at `omega` (rad/s).
    pub fn frequency_response(&self, omega: f64) -> Result<Complex<f64>, RuntimeError> {
        let n = self.order();
        let sys = DMatrix::from_fn(n, n, |i, j| {
            let diag = if i == j {
                Complex::new(0.0, omega)
            } else {
                Complex::new(0.0, 0.0)
            };
            diag - Complex::new(self.a[(i, j)], 0.0)
        });
        let rhs = DVector::from_fn(n, |i, _| Complex::new(self.b[i], 0.0));
        let v = sys
            .lu()
            .solve(&rhs)
            .ok_or_else(|| RuntimeError::InvalidArgument {
                message: format!("the filter has a pole at j·{omega} rad/s"),
            })?;
        let cv: Complex<f64> = self.c.iter().zip(v.iter()).map(|(c, v)| v * *c).sum();
        Ok(cv + Complex::new(self.d, 0.0))
    }
}

/// A time signal `w(t)`.
pub type Signal = Box<dyn Fn(f64) -> f64 + Send + Sync>;

/// State feedback: adjusts `u` given `(t, y^b, ẏ^b, u)`.
pub type Feedback = Box<dyn Fn(f64, &[f64], &[f64], &mut [f64]) + Send + Sync>;

struct FilteredSignal {
    input: usize,
    offset: usize,
    filter: LinearFilter,
    signal: Signal,
}

/// Held inputs plus additive time signals, filtered signals and an optional state feedback.
pub struct Scenario {
    held: Vec<f64>,
    signals: Vec<(usize, Signal)>,
    filters: Vec<FilteredSignal>,
    feedback: Option<Feedback>,
    extra: usize,
}

impl std::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scenario")
            .field("held", &self.held)
            .field(
                "signal_inputs",
                &self.signals.iter().map(|s| s.0).collect::<Vec<_>>(),
            )
            .field(
                "filtered_inputs",
                &self.filters.iter().map(|s| s.input).collect::<Vec<_>>(),
            )
            .field("feedback", &self.feedback.is_some())
            .finish()
    }
}

impl Scenario {
    /// Inputs held at `held` (one value per model input).
    pub fn new(held: Vec<f64>) -> Self {
        Scenario {
            held,
            signals: Vec::new(),
            filters: Vec::new(),
            feedback: None,
            extra: 0,
        }
    }

    fn check_input(&self, input: usize) -> Result<(), RuntimeError> {
        if input < self.held.len() {
            Ok(())
        } else {
            Err(RuntimeError::InvalidArgument {
                message: format!(
                    "input index {input} out of range (the scenario has {} inputs)",
                    self.held.len()
                ),
            })
        }
    }

    /// Add `signal(t)` to input `input`.
    pub fn with_signal(
        mut self,
        input: usize,
        signal: impl Fn(f64) -> f64 + Send + Sync + 'static,
    ) -> Result<Self, RuntimeError> {
        self.check_input(input)?;
        self.signals.push((input, Box::new(signal)));
        Ok(self)
    }

    /// Add the output of `filter` driven by `signal(t)` to input `input`; the filter's states
    /// become extra states of the simulation (zero at the start).
    pub fn with_filtered_signal(
        mut self,
        input: usize,
        filter: LinearFilter,
        signal: impl Fn(f64) -> f64 + Send + Sync + 'static,
    ) -> Result<Self, RuntimeError> {
        self.check_input(input)?;
        let offset = self.extra;
        self.extra += filter.order();
        self.filters.push(FilteredSignal {
            input,
            offset,
            filter,
            signal: Box::new(signal),
        });
        Ok(self)
    }

    /// Apply `feedback(t, y^b, ẏ^b, u)` after the signals (e.g. a controller law).
    pub fn with_feedback(
        mut self,
        feedback: impl Fn(f64, &[f64], &[f64], &mut [f64]) + Send + Sync + 'static,
    ) -> Self {
        self.feedback = Some(Box::new(feedback));
        self
    }
}

impl Excitation for Scenario {
    fn extra_states(&self) -> usize {
        self.extra
    }

    fn inputs(&self, t: f64, y: &[f64], yd: &[f64], extra: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&self.held);
        for (input, signal) in &self.signals {
            u[*input] += signal(t);
        }
        for f in &self.filters {
            let x = &extra[f.offset..f.offset + f.filter.order()];
            u[f.input] += f.filter.output(x, (f.signal)(t));
        }
        if let Some(feedback) = &self.feedback {
            feedback(t, y, yd, u);
        }
    }

    fn extra_derivatives(
        &self,
        t: f64,
        _y: &[f64],
        _yd: &[f64],
        extra: &[f64],
        _u: &[f64],
        dx: &mut [f64],
    ) {
        for f in &self.filters {
            let range = f.offset..f.offset + f.filter.order();
            f.filter
                .derivative(&extra[range.clone()], (f.signal)(t), &mut dx[range]);
        }
    }
}

//! Evaluating the signals of a scenario (`mbs_spec::scenario`) and driving a model's inputs
//! with them: [`signal_value`] computes one signal at a time, [`SignalExcitation`] is the
//! [`Excitation`] that writes every input from its signal, with the transfer-function filters'
//! states as extra simulation states.
//!
//! ```
//! use mbs_spec::scenario::Signal;
//! use mbs_runtime::signals::signal_value;
//! let bump = Signal::Bump { start: 1.0, duration: 0.5, height: 2.0 };
//! assert_eq!(signal_value(&bump, 1.25), 2.0); // the top of the (1 − cos) bump
//! let delayed = Signal::Delay { delay: 1.0, before: 0.0, signal: Box::new(bump) };
//! assert_eq!(signal_value(&delayed, 2.25), 2.0);
//! ```

use std::f64::consts::PI;

use mbs_spec::scenario::{InputSignal, Signal};

use crate::error::RuntimeError;
use crate::excitation::{Excitation, LinearFilter};
use crate::model::Multibody;
use crate::names::input_index;

/// The value of `signal` at time `t` (s).
pub fn signal_value(signal: &Signal, t: f64) -> f64 {
    match signal {
        Signal::Constant(v) => *v,
        Signal::Step {
            time,
            before,
            value,
        } => {
            if t < *time {
                *before
            } else {
                *value
            }
        }
        Signal::Ramp {
            start,
            end,
            from,
            to,
        } => {
            if t <= *start {
                *from
            } else if t >= *end {
                *to
            } else {
                from + (to - from) * (t - start) / (end - start)
            }
        }
        Signal::Sine {
            amplitude,
            frequency_hz,
            phase,
            offset,
        } => offset + amplitude * (2.0 * PI * frequency_hz * t + phase).sin(),
        Signal::Bump {
            start,
            duration,
            height,
        } => {
            if t < *start || t > start + duration {
                0.0
            } else {
                0.5 * height * (1.0 - (2.0 * PI * (t - start) / duration).cos())
            }
        }
        Signal::Delay {
            delay,
            before,
            signal,
        } => {
            if t < *delay {
                *before
            } else {
                signal_value(signal, t - delay)
            }
        }
        Signal::Sum(terms) => terms.iter().map(|s| signal_value(s, t)).sum(),
        Signal::Table(points) => interpolate(points, t),
    }
}

/// Piecewise-linear interpolation of `points` (times strictly increasing, at least one),
/// held constant outside; binary search for the interval.
fn interpolate(points: &[(f64, f64)], t: f64) -> f64 {
    let (Some(&(t0, v0)), Some(&(t1, v1))) = (points.first(), points.last()) else {
        return 0.0;
    };
    if t <= t0 {
        return v0;
    }
    if t >= t1 {
        return v1;
    }
    // First point with time > t; t0 < t < t1 puts it in 1..len.
    let i = points.partition_point(|&(ti, _)| ti <= t);
    let ((ta, va), (tb, vb)) = (points[i - 1], points[i]);
    va + (vb - va) * (t - ta) / (tb - ta)
}

#[derive(Debug, Clone)]
struct Driven {
    input: usize,
    signal: Signal,
    /// The filter and the offset of its states among the extra states.
    filter: Option<(LinearFilter, usize)>,
}

/// The inputs of a model driven by scenario signals; inputs without a signal are zero.
/// Extra states: the states of the filters, in the order of the signals, zero at t = 0.
#[derive(Debug, Clone)]
pub struct SignalExcitation {
    inputs: usize,
    driven: Vec<Driven>,
    extra: usize,
}

impl SignalExcitation {
    /// The excitation of `signals` on `model`'s inputs (looked up by name; several signals
    /// on one input add up).
    pub fn new<M: Multibody + ?Sized>(
        model: &M,
        signals: &[InputSignal],
    ) -> Result<Self, RuntimeError> {
        let mut driven = Vec::new();
        let mut extra = 0;
        for s in signals {
            let input = input_index(model, &s.input)?;
            let filter = match &s.filter {
                Some(tf) => {
                    let filter =
                        LinearFilter::from_transfer_function(&tf.numerator, &tf.denominator)?;
                    let offset = extra;
                    extra += filter.order();
                    Some((filter, offset))
                }
                None => None,
            };
            driven.push(Driven {
                input,
                signal: s.signal.clone(),
                filter,
            });
        }
        Ok(SignalExcitation {
            inputs: model.dimensions().inputs,
            driven,
            extra,
        })
    }

    /// The inputs at time `t` for filter states `extra` (e.g. zero at the start).
    pub fn inputs_at(&self, t: f64, extra: &[f64], u: &mut [f64]) {
        u.fill(0.0);
        for d in &self.driven {
            let w = signal_value(&d.signal, t);
            u[d.input] += match &d.filter {
                Some((filter, offset)) => {
                    filter.output(&extra[*offset..offset + filter.order()], w)
                }
                None => w,
            };
        }
    }

    /// Number of model inputs.
    pub fn input_count(&self) -> usize {
        self.inputs
    }
}

impl Excitation for SignalExcitation {
    fn extra_states(&self) -> usize {
        self.extra
    }

    fn inputs(&self, t: f64, _y: &[f64], _yd: &[f64], extra: &[f64], u: &mut [f64]) {
        self.inputs_at(t, extra, u);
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
        for d in &self.driven {
            if let Some((filter, offset)) = &d.filter {
                let range = *offset..offset + filter.order();
                filter.derivative(
                    &extra[range.clone()],
                    signal_value(&d.signal, t),
                    &mut dx[range],
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_signal_matches_its_formula() {
        let step = Signal::Step {
            time: 1.0,
            before: -1.0,
            value: 3.0,
        };
        assert_eq!(
            (signal_value(&step, 0.999), signal_value(&step, 1.0)),
            (-1.0, 3.0)
        );
        let ramp = Signal::Ramp {
            start: 1.0,
            end: 3.0,
            from: 2.0,
            to: 6.0,
        };
        // Halfway up: 2 + (6 − 2)/2 = 4.
        assert_eq!(
            [0.0, 2.0, 5.0].map(|t| signal_value(&ramp, t)),
            [2.0, 4.0, 6.0]
        );
        let sine = Signal::Sine {
            amplitude: 2.0,
            frequency_hz: 0.25,
            phase: 0.0,
            offset: 1.0,
        };
        // 1 + 2 sin(π/2) = 3 at t = 1 s; sin(π) ≈ 1.2e-16, hence the tolerance.
        assert_eq!(signal_value(&sine, 1.0), 3.0);
        assert!((signal_value(&sine, 2.0) - 1.0).abs() < 1e-15);
        let bump = Signal::Bump {
            start: 1.0,
            duration: 2.0,
            height: 4.0,
        };
        // A quarter in: 2 (1 − cos(π/2)) = 2; zero outside.
        assert!((signal_value(&bump, 1.5) - 2.0).abs() < 1e-15);
        assert_eq!(
            (signal_value(&bump, 0.5), signal_value(&bump, 3.5)),
            (0.0, 0.0)
        );
        let table = Signal::Table(vec![(0.0, 0.0), (1.0, 10.0), (3.0, 0.0)]);
        assert_eq!(
            [-1.0, 0.5, 1.0, 2.0, 9.0].map(|t| signal_value(&table, t)),
            [0.0, 5.0, 10.0, 5.0, 0.0]
        );
        let sum = Signal::Sum(vec![Signal::Constant(1.5), table.clone()]);
        assert_eq!(signal_value(&sum, 0.5), 6.5);
        let delay = Signal::Delay {
            delay: 2.0,
            before: 7.0,
            signal: Box::new(table),
        };
        assert_eq!(
            (signal_value(&delay, 1.0), signal_value(&delay, 2.5)),
            (7.0, 5.0)
        );
    }
}

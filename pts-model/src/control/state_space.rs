//! Discrete-time linear systems `ξ_{k+1} = A ξ_k + B y_k`, `u_k = C ξ_k + D y_k`: the form
//! every controller takes, so that the simulation, the closed-loop poles and the margins use
//! one law.
//!
//! # Command limits (anti-windup)
//! [`DiscreteLti::update_limited`] clamps `u_k` to the limits the actuators will clamp it to
//! anyway (so the plant sees the same), and a law with a saturation gain `E` also corrects its
//! state by what the clamp took away: `ξ_{k+1} = A ξ_k + B y_k + E (sat(u_k) − u_k)`. For an
//! observer-based law with `E = [Γ; 0]` this makes the observer propagate the command the
//! actuators really follow instead of the one it asked for; inside the limits it is the
//! linear law exactly (the closed-loop poles and the margins are those of `A, B, C, D`).
//!
//! # Headroom governor
//! A law with a [`HeadroomGovernor`] also leaks some of its states when its commands come near
//! the limits over a window ([`super::headroom`]); away from the limits it is `A, B, C, D`
//! exactly.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::headroom::HeadroomGovernor;

/// A discrete-time linear system with its state, sample period `period_s` (s).
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteLti {
    /// `A`.
    pub a: DMatrix<f64>,
    /// `B`.
    pub b: DMatrix<f64>,
    /// `C`.
    pub c: DMatrix<f64>,
    /// `D`.
    pub d: DMatrix<f64>,
    /// Sample period (s).
    pub period_s: f64,
    /// Saturation gain `E` (state units per N of clamped command), if the law has one.
    pub saturation_gain: Option<DMatrix<f64>>,
    /// Leak of some states near the command limits, if any ([`super::headroom`]).
    pub headroom: Option<HeadroomGovernor>,
    state: DVector<f64>,
}

/// The matrices as nested rows, for JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LtiJson {
    /// `A` by rows.
    pub a: Vec<Vec<f64>>,
    /// `B` by rows.
    pub b: Vec<Vec<f64>>,
    /// `C` by rows.
    pub c: Vec<Vec<f64>>,
    /// `D` by rows.
    pub d: Vec<Vec<f64>>,
    /// Sample period (s).
    pub period_s: f64,
    /// Saturation gain `E` by rows, if any (module docs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e: Option<Vec<Vec<f64>>>,
    /// The headroom governor's settings, if any ([`super::headroom`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub headroom: Option<HeadroomGovernor>,
}

/// Rows of `m`.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

impl DiscreteLti {
    /// From its matrices (dimensions checked by the caller's construction).
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        period_s: f64,
    ) -> Self {
        let n = a.nrows();
        DiscreteLti {
            a,
            b,
            c,
            d,
            period_s,
            saturation_gain: None,
            headroom: None,
            state: DVector::zeros(n),
        }
    }

    /// The same law with saturation gain `e` (rows: states, columns: outputs).
    pub fn with_saturation_gain(mut self, e: DMatrix<f64>) -> Self {
        self.saturation_gain = Some(e);
        self
    }

    /// The same law with a headroom governor ([`super::headroom`]).
    pub fn with_headroom(mut self, governor: HeadroomGovernor) -> Self {
        self.headroom = Some(governor);
        self
    }

    /// The current state `ξ_k` (the law's own units).
    pub fn state(&self) -> &[f64] {
        self.state.as_slice()
    }

    /// Set the state to zero.
    pub fn reset(&mut self) {
        self.state.fill(0.0);
        if let Some(g) = &mut self.headroom {
            g.reset();
        }
    }

    /// One sample: output `u_k` for input `y_k`, then advance the state.
    pub fn update(&mut self, y: &[f64]) -> Vec<f64> {
        let y = DVector::from_column_slice(y);
        let u = &self.c * &self.state + &self.d * &y;
        self.state = &self.a * &self.state + &self.b * &y;
        u.iter().copied().collect()
    }

    /// One sample with the output clamped to `[lower, upper]` (per output) and, with a
    /// saturation gain, the state corrected by what the clamp took away (module docs).
    pub fn update_limited(&mut self, y: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
        let y = DVector::from_column_slice(y);
        let u = &self.c * &self.state + &self.d * &y;
        let limited = DVector::from_fn(u.len(), |i, _| u[i].max(lower[i]).min(upper[i]));
        let mut next = &self.a * &self.state + &self.b * &y;
        if let Some(e) = &self.saturation_gain {
            next += e * (&limited - &u);
        }
        if let Some(g) = &mut self.headroom {
            let states = g.states.clone();
            if states.end <= next.len() {
                g.govern(u.as_slice(), lower, upper, &mut next.as_mut_slice()[states]);
            }
        }
        self.state = next;
        limited.iter().copied().collect()
    }

    /// The matrices for JSON.
    pub fn to_json(&self) -> LtiJson {
        LtiJson {
            a: rows(&self.a),
            b: rows(&self.b),
            c: rows(&self.c),
            d: rows(&self.d),
            period_s: self.period_s,
            e: self.saturation_gain.as_ref().map(rows),
            headroom: self.headroom.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_accumulator_sums_its_inputs() {
        // ξ_{k+1} = ξ_k + y_k, u_k = ξ_k + y_k: u is the running sum including y_k.
        let one = DMatrix::from_element(1, 1, 1.0);
        let mut s = DiscreteLti::new(one.clone(), one.clone(), one.clone(), one, 1e-3);
        let out: Vec<f64> = [1.0, 2.0, 3.0].iter().map(|&y| s.update(&[y])[0]).collect();
        assert_eq!(out, [1.0, 3.0, 6.0]);
        s.reset();
        assert_eq!(s.update(&[5.0]), [5.0]);
    }

    #[test]
    fn a_limited_accumulator_stops_winding_up_with_a_saturation_gain() {
        // ξ_{k+1} = ξ_k + y_k, u_k = ξ_k, limits ±2.5. Without E the state keeps summing
        // (1, 2, 3, 4 → u 0, 1, 2, 2.5 clamped, state 10); with E = 1 it is pulled back to
        // the clamped output: the next state is sat(u) + y.
        let one = DMatrix::from_element(1, 1, 1.0);
        let zero = DMatrix::zeros(1, 1);
        let plain = DiscreteLti::new(one.clone(), one.clone(), one.clone(), zero, 1e-3);
        let mut windup = plain.clone();
        let mut guarded = plain.with_saturation_gain(one);
        let run = |law: &mut DiscreteLti| -> Vec<f64> {
            [1.0, 2.0, 3.0, 4.0, -4.0]
                .iter()
                .map(|&y| law.update_limited(&[y], &[-2.5], &[2.5])[0])
                .collect()
        };
        assert_eq!(run(&mut windup), [0.0, 1.0, 2.5, 2.5, 2.5]);
        assert_eq!(run(&mut guarded), [0.0, 1.0, 2.5, 2.5, 2.5]);
        // After the −4: unguarded state 10 − 4 = 6, guarded 2.5 + 4 = 6.5 then 2.5 − 4 = −1.5.
        assert_eq!(windup.update_limited(&[0.0], &[-2.5], &[2.5]), [2.5]);
        assert_eq!(guarded.update_limited(&[0.0], &[-2.5], &[2.5]), [-1.5]);
    }
}

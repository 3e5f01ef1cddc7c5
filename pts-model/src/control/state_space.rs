//! Discrete-time linear systems `ξ_{k+1} = A ξ_k + B y_k`, `u_k = C ξ_k + D y_k`: the form
//! every controller takes, so that the simulation, the closed-loop poles and the margins use
//! one law.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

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
            state: DVector::zeros(n),
        }
    }

    /// Set the state to zero.
    pub fn reset(&mut self) {
        self.state.fill(0.0);
    }

    /// One sample: output `u_k` for input `y_k`, then advance the state.
    pub fn update(&mut self, y: &[f64]) -> Vec<f64> {
        let y = DVector::from_column_slice(y);
        let u = &self.c * &self.state + &self.d * &y;
        self.state = &self.a * &self.state + &self.b * &y;
        u.iter().copied().collect()
    }

    /// The matrices for JSON.
    pub fn to_json(&self) -> LtiJson {
        LtiJson {
            a: rows(&self.a),
            b: rows(&self.b),
            c: rows(&self.c),
            d: rows(&self.d),
            period_s: self.period_s,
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
}

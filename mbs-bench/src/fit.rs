//! Growth exponents: least-squares straight lines through `(ln N, ln value)`.

/// A power law `value ≈ coefficient · N^exponent` fitted on log–log axes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct PowerLaw {
    /// The slope on log–log axes.
    pub exponent: f64,
    /// `exp(intercept)`, in the unit of the values.
    pub coefficient: f64,
    /// Coefficient of determination of the log–log fit.
    pub r_squared: f64,
    /// Number of points used.
    pub points: usize,
}

/// Fit `value = c · n^p` by least squares on `(ln n, ln value)`, skipping non-positive or
/// non-finite values. `None` with fewer than two usable points or a single distinct `n`.
pub fn power_law(points: &[(f64, f64)]) -> Option<PowerLaw> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(n, v)| *n > 0.0 && *v > 0.0 && n.is_finite() && v.is_finite())
        .map(|(n, v)| (n.ln(), v.ln()))
        .collect();
    let k = logs.len() as f64;
    if logs.len() < 2 {
        return None;
    }
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / k;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / k;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let syy: f64 = logs.iter().map(|p| (p.1 - mean_y).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let exponent = sxy / sxx;
    let intercept = mean_y - exponent * mean_x;
    let residual: f64 = logs
        .iter()
        .map(|p| (p.1 - intercept - exponent * p.0).powi(2))
        .sum();
    let r_squared = if syy > 0.0 { 1.0 - residual / syy } else { 1.0 };
    Some(PowerLaw {
        exponent,
        coefficient: intercept.exp(),
        r_squared,
        points: logs.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_power_law() {
        let points: Vec<(f64, f64)> = [1.0, 2.0, 5.0, 10.0, 50.0]
            .iter()
            .map(|&n: &f64| (n, 3.0 * n.powf(2.5)))
            .collect();
        let fit = power_law(&points).unwrap();
        assert!((fit.exponent - 2.5).abs() < 1e-12);
        assert!((fit.coefficient - 3.0).abs() < 1e-10);
        assert!((fit.r_squared - 1.0).abs() < 1e-12);
        assert_eq!(fit.points, 5);
    }

    #[test]
    fn hand_computed_noisy_fit_and_degenerate_inputs() {
        // ln-points (0, 0), (ln 2, ln 2 + 0.1), (ln 4, ln 4): slope by hand
        // = Σ(x−x̄)(y−ȳ)/Σ(x−x̄)² with x = (0, a, 2a), y = (0, a + 0.1, 2a), a = ln 2:
        // x̄ = a, ȳ = a + 0.1/3, Sxy = (−a)(−a − 0.1/3) + 0 + a(a − 0.1/3) = 2a², Sxx = 2a²,
        // so the slope is exactly 1.
        let fit = power_law(&[(1.0, 1.0), (2.0, 2.0 * 0.1f64.exp()), (4.0, 4.0)]).unwrap();
        assert!((fit.exponent - 1.0).abs() < 1e-12);
        assert!(fit.r_squared < 1.0);
        assert!(power_law(&[(1.0, 1.0)]).is_none());
        assert!(power_law(&[(2.0, 1.0), (2.0, 3.0)]).is_none());
        assert!(power_law(&[(1.0, 0.0), (2.0, -1.0), (3.0, 5.0)]).is_none());
    }
}

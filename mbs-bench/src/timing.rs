//! Side-by-side timing: two (or more) candidates run in alternating batches, many times, and
//! each is summarised by the median time per call, so that drifts of the machine (other
//! processes, frequency changes) hit every candidate alike.

use std::time::{Duration, Instant};

/// A benchmark candidate: one call evaluates state `i` (modulo the number of states) and
/// returns a checksum (which keeps the work observable and must be finite).
pub type Candidate<'a> = Box<dyn FnMut(usize) -> f64 + 'a>;

/// The median of `values` (NaN for none).
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    if sorted.len() % 2 == 1 {
        sorted[mid]
    } else {
        0.5 * (sorted[mid - 1] + sorted[mid])
    }
}

/// Time one batch of `calls` calls; returns nanoseconds per call and whether every checksum
/// was finite.
fn batch(candidate: &mut Candidate<'_>, start: usize, calls: usize) -> (f64, bool) {
    let mut finite = true;
    let t0 = Instant::now();
    for i in start..start + calls {
        finite &= std::hint::black_box(candidate(i)).is_finite();
    }
    (t0.elapsed().as_nanos() as f64 / calls as f64, finite)
}

/// How many calls make a batch of about `target` (at least one).
pub fn calibrate(candidate: &mut Candidate<'_>, target: Duration) -> usize {
    let mut calls = 1usize;
    loop {
        let t0 = Instant::now();
        for i in 0..calls {
            std::hint::black_box(candidate(i));
        }
        let elapsed = t0.elapsed();
        if elapsed >= target / 4 || calls >= 1 << 30 {
            let per_call = elapsed.as_secs_f64() / calls as f64;
            return ((target.as_secs_f64() / per_call.max(1e-12)) as usize).max(1);
        }
        calls *= 4;
    }
}

/// Why a timing failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TimingError {
    /// A candidate produced a non-finite checksum (an evaluation failed).
    #[error("benchmark candidate `{0}` produced a non-finite result")]
    NonFinite(String),
}

/// Run `candidates` (name, candidate) in `rounds` alternating rounds, each a batch of about
/// `batch_time`, after one warm-up batch each. Returns the median ns per call of each.
pub fn interleaved(
    candidates: &mut [(&str, Candidate<'_>)],
    rounds: usize,
    batch_time: Duration,
) -> Result<Vec<f64>, TimingError> {
    let sizes: Vec<usize> = candidates
        .iter_mut()
        .map(|(_, c)| calibrate(c, batch_time))
        .collect();
    let mut samples = vec![Vec::with_capacity(rounds); candidates.len()];
    for round in 0..=rounds {
        for (k, (name, candidate)) in candidates.iter_mut().enumerate() {
            let (ns, finite) = batch(candidate, round, sizes[k]);
            if !finite {
                return Err(TimingError::NonFinite((*name).to_owned()));
            }
            if round > 0 {
                samples[k].push(ns);
            }
        }
    }
    Ok(samples.iter().map(|s| median(s)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn interleaved_reports_every_candidate_and_rejects_non_finite() {
        let mut calls = [0usize; 2];
        {
            let (a, b) = calls.split_at_mut(1);
            let mut candidates: Vec<(&str, Candidate<'_>)> = vec![
                (
                    "a",
                    Box::new(|i| {
                        a[0] += 1;
                        i as f64
                    }),
                ),
                (
                    "b",
                    Box::new(|i| {
                        b[0] += 1;
                        (i as f64).sqrt()
                    }),
                ),
            ];
            let medians = interleaved(&mut candidates, 3, Duration::from_micros(50)).unwrap();
            assert_eq!(medians.len(), 2);
            assert!(medians.iter().all(|m| m.is_finite() && *m >= 0.0));
        }
        assert!(calls[0] > 0 && calls[1] > 0);
        let mut bad: Vec<(&str, Candidate<'_>)> = vec![("nan", Box::new(|_| f64::NAN))];
        assert_eq!(
            interleaved(&mut bad, 2, Duration::from_micros(10)),
            Err(TimingError::NonFinite("nan".to_owned()))
        );
    }
}

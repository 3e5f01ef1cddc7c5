//! `pts work-precision`: the work–precision diagram of [`crate::work_precision`], with its
//! CSV, figures and manifest in `--out`.

use std::io::Write;

use serde::Serialize;

use super::{print_stdout, to_json};
use crate::cli::WorkPrecisionArgs;
use crate::error::PtsError;
use crate::results::ResultDir;
use crate::solver::{apply_settings, generated_model};
use crate::work_precision::{WorkPrecision, measure, write_figure};

/// What the manifest records.
#[derive(Serialize)]
struct Record<'a> {
    settings: &'a [(String, f64)],
    result: &'a WorkPrecision,
}

/// The relative tolerances `10^-k` from `loosest` down to `tightest` (both rounded to
/// decades).
fn ladder(loosest: f64, tightest: f64) -> Result<Vec<f64>, PtsError> {
    if !(loosest > 0.0 && tightest > 0.0 && tightest <= loosest && loosest < 1.0) {
        return Err(PtsError::Usage(format!(
            "--loosest and --tightest must satisfy 0 < tightest ≤ loosest < 1 (got {loosest:e}, \
             {tightest:e})"
        )));
    }
    if tightest < 1e-13 {
        return Err(PtsError::Usage(format!(
            "--tightest {tightest:e} is below the reference tolerance 1e-13"
        )));
    }
    let (from, to) = (
        -loosest.log10().round() as i32,
        -tightest.log10().round() as i32,
    );
    Ok((from..=to).map(|k| 10f64.powi(-k)).collect())
}

/// Run the ladder, write the files, print the table (or JSON).
pub fn run(args: &WorkPrecisionArgs) -> Result<(), PtsError> {
    if !(args.t_end > 0.0 && args.t_end.is_finite()) {
        return Err(PtsError::Usage(format!(
            "--t-end must be a positive number of seconds (got {})",
            args.t_end
        )));
    }
    let tolerances = ladder(args.loosest, args.tightest)?;
    let mut model = generated_model();
    apply_settings(&mut model, &args.set)?;
    let mut results = ResultDir::prepare(&args.out)?;
    let result = measure(&model, args.t_end, &tolerances, |label| {
        // Progress on standard error (ignored if it cannot be written).
        let _ = writeln!(std::io::stderr(), "work-precision: {label}");
    })?;
    let csv = result.csv();
    results.write_with("work_precision.csv", |w| w.write_all(csv.as_bytes()))?;
    write_figure(&result.curves(), &mut results, "work_precision")?;
    results.finish(
        std::env::args().collect(),
        Record {
            settings: &args.set,
            result: &result,
        },
    )?;
    if args.json {
        print_stdout(&to_json(&result))
    } else {
        print_stdout(&result.table())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ladder_covers_the_decades_and_rejects_nonsense() {
        let l = ladder(1e-4, 1e-6).unwrap();
        assert_eq!(l.len(), 3);
        for (got, want) in l.iter().zip([1e-4, 1e-5, 1e-6]) {
            assert!((got / want - 1.0).abs() < 1e-15);
        }
        assert!(ladder(1e-6, 1e-4).is_err());
        assert!(ladder(0.0, 1e-4).is_err());
        assert!(ladder(1e-4, 1e-14).is_err());
    }
}

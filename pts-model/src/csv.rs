//! The scenario's time series as CSV: one header line, one row per output sample, SI units.
//!
//! Written by hand rather than with the `csv` crate: every field is a number (no quoting or
//! escaping can arise), each in the shortest representation that parses back to the same
//! value ([`mbs_runtime::csv::push_number`], as `mbs simulate` writes its CSV), so the file is
//! exact and deterministic: plain for moderate magnitudes (`0.125`), with an exponent for the
//! small ones (`5.2e-8`; the columns span 1e-29 to 1e4).

use std::io::Write;

use mbs_runtime::csv::push_number;

use crate::simulation::Sample;

/// The open-loop coordinates in the column order of the CSV.
pub const COORDINATE_COLUMNS: [&str; 10] = [
    "x_b", "z_b", "beta_b", "x_c", "z_c", "beta_c", "l_1", "beta_1", "l_2", "beta_2",
];

/// The header of `pts2d_scenario.csv`.
pub const HEADER: &str =
    "t,x_b,z_b,beta_b,x_c,z_c,beta_c,l_1,beta_1,l_2,beta_2,T_d,F_dx,a_x,a_z,abs_acc_mg";

/// Write `samples` to `writer`; `coordinate_names` are the model's names of `y^b`, used to put
/// the coordinates in the CSV's column order.
pub fn write_samples<W: Write + ?Sized>(
    writer: &mut W,
    samples: &[Sample],
    coordinate_names: &[&str],
) -> Result<(), std::io::Error> {
    let columns: Vec<usize> = COORDINATE_COLUMNS
        .iter()
        .map(|name| {
            coordinate_names
                .iter()
                .position(|c| c == name)
                .ok_or_else(|| {
                    std::io::Error::new(
                        std::io::ErrorKind::InvalidInput,
                        format!("the model has no coordinate `{name}`"),
                    )
                })
        })
        .collect::<Result<_, _>>()?;
    writeln!(writer, "{HEADER}")?;
    let mut line = String::new();
    for s in samples {
        line.clear();
        push_number(&mut line, s.t);
        let rest = columns.iter().map(|&i| s.coordinates[i]).chain([
            s.disturbance_torque,
            s.disturbance_force,
            s.cabin_acceleration[0],
            s.cabin_acceleration[1],
            s.abs_acc_mg(),
        ]);
        for v in rest {
            line.push(',');
            push_number(&mut line, v);
        }
        line.push('\n');
        writer.write_all(line.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_follow_the_header_in_column_order() {
        // A model whose coordinates come in another order than the CSV's.
        let mut names: Vec<&str> = COORDINATE_COLUMNS.to_vec();
        names.reverse();
        let sample = Sample {
            t: 0.5,
            coordinates: (0..10).map(f64::from).collect(),
            velocities: vec![0.0; 10],
            disturbance_torque: -2.5,
            disturbance_force: 1e-300,
            cabin_acceleration: [0.03, -0.04],
            closing_residual: 0.0,
            velocity_residual: 0.0,
        };
        let mut out = Vec::new();
        write_samples(&mut out, &[sample], &names).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(HEADER));
        let row: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(row.len(), HEADER.split(',').count());
        assert_eq!(row[0], 0.5);
        // x_b is the last coordinate of the reversed model: value 9; beta_2 the first: 0.
        assert_eq!(row[1], 9.0);
        assert_eq!(row[10], 0.0);
        assert_eq!(&row[11..15], &[-2.5, 1e-300, 0.03, -0.04]);
        // |a| = 0.05 m/s² = 0.05 / 9.81e-3 mg.
        assert!((row[15] - 0.05 / 9.81e-3).abs() < 1e-12);
        assert!(lines.next().is_none());
    }

    #[test]
    fn missing_coordinate_is_an_error() {
        let err = write_samples(&mut Vec::new(), &[], &["x_b"]).unwrap_err();
        assert!(err.to_string().contains("z_b"));
    }
}

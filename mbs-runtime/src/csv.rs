//! A [`Run`] as CSV, for any model: one header row of `name [unit]` columns — time, the
//! minimal coordinates, their velocities (`name_dot`), the inputs and the output components —
//! then one row per sample, every number in Rust's shortest round-trip form (reading it back
//! gives the same `f64`), with an exponent outside `1e-4 ≤ |v| < 1e15`.
//!
//! Written by hand rather than with the `csv` crate: the cells are plain numbers and names
//! (identifiers, no quoting needed) and the header needs the model's names and units.

use std::io::Write;

use crate::model::Multibody;
use crate::names::{Units, minimal_names};
use crate::run::Run;

/// The header cells of [`write_csv`]: `t [s]`, `y_i [m|rad]`, `y_i_dot [m/s|rad/s]`,
/// `u_j [N|N m|-]`, `output_k [m|m/s|m/s^2]`.
pub fn csv_header<M: Multibody + ?Sized>(model: &M, units: &Units) -> Vec<String> {
    let n = model.dimensions().open_coordinates;
    let minimal: Vec<usize> = (0..n).filter(|&i| model.is_minimal(i)).collect();
    let unit = |i: usize| units.coordinates.get(i).copied().unwrap_or("-");
    let mut header = vec!["t [s]".to_owned()];
    let names = minimal_names(model);
    for (name, &i) in names.iter().zip(&minimal) {
        header.push(format!("{name} [{}]", unit(i)));
    }
    for (name, &i) in names.iter().zip(&minimal) {
        header.push(format!("{name}_dot [{}]", Units::velocity(unit(i))));
    }
    for j in 0..model.dimensions().inputs {
        let u = units.inputs.get(j).copied().unwrap_or("-");
        header.push(format!("{} [{u}]", model.input_name(j)));
    }
    for k in 0..model.dimensions().outputs {
        let u = units.outputs.get(k).copied().unwrap_or("-");
        header.push(format!("{} [{u}]", model.output_name(k)));
    }
    header
}

/// Write `run` of `model` as CSV (header from [`csv_header`]) to `out`.
pub fn write_csv<M: Multibody + ?Sized, W: Write>(
    model: &M,
    units: &Units,
    run: &Run,
    out: &mut W,
) -> std::io::Result<()> {
    writeln!(out, "{}", csv_header(model, units).join(","))?;
    let mut line = String::new();
    for i in 0..run.len() {
        line.clear();
        let f = run.minimal;
        let cells = std::iter::once(run.times[i])
            .chain(run.coordinates[i * f..(i + 1) * f].iter().copied())
            .chain(run.velocities[i * f..(i + 1) * f].iter().copied())
            .chain(
                run.inputs[i * run.input_count..(i + 1) * run.input_count]
                    .iter()
                    .copied(),
            )
            .chain(
                run.outputs[i * run.output_count..(i + 1) * run.output_count]
                    .iter()
                    .copied(),
            );
        for (k, v) in cells.enumerate() {
            if k > 0 {
                line.push(',');
            }
            push_number(&mut line, v);
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// `v` in the shortest form that reads back as the same `f64` (`zmij`'s Schubfach, which
/// the CSV writers use for its speed: ~50 ns a number against ~200 ns for `{:e}`, measured on
/// 160 000 numbers): plain for moderate magnitudes (`0.125`, `70.22483945208023`), with an
/// exponent otherwise (`-2.2737367544323206e-15`, `3e+20`); `NaN`, `inf`, `-inf` as Rust
/// writes them.
pub fn push_number(line: &mut String, v: f64) {
    if v.is_finite() {
        line.push_str(zmij::Buffer::new().format_finite(v));
    } else {
        use std::fmt::Write as _;
        let _ = write!(line, "{v}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        for v in [
            0.0,
            -2.2737367544323206e-15,
            0.1,
            1e-4,
            123456.789,
            3e20,
            -7.5,
            5e-324,
            f64::MAX,
            -0.0,
            70.22483945208023,
        ] {
            let mut s = String::new();
            push_number(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        let mut s = String::new();
        push_number(&mut s, -2.2737367544323206e-15);
        assert_eq!(s, "-2.2737367544323206e-15");
        for (v, text) in [
            (0.125, "0.125"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            let mut s = String::new();
            push_number(&mut s, v);
            assert_eq!(s, text);
        }
        let mut s = String::new();
        push_number(&mut s, -0.0);
        assert!(s.parse::<f64>().unwrap().is_sign_negative(), "{s}");
    }
}

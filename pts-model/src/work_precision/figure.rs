//! The work–precision diagram: error against wall time, both axes logarithmic, one curve per
//! integrator and formulation, as PNG and SVG (each through [`ResultDir::write`]: complete or
//! absent).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::PtsError;
use crate::plot::PlotError;
use crate::results::ResultDir;

/// The colours of the curves, in order.
const COLOURS: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    RGBColor(200, 120, 0),
    RGBColor(120, 0, 160),
    RGBColor(0, 150, 160),
];

/// Write `<stem>.png` and `<stem>.svg` with `curves` (`(label, [(wall s, error)])`).
///
/// # Errors
/// [`PtsError::Plot`] if drawing fails or nothing is plottable, [`PtsError::Io`] on writing.
pub fn write(
    curves: &[(String, Vec<(f64, f64)>)],
    results: &mut ResultDir,
    stem: &str,
) -> Result<[PathBuf; 2], PtsError> {
    crate::plot::register_font()?;
    if curves.iter().all(|(_, points)| points.is_empty()) {
        return Err(PlotError::Empty.into());
    }
    let size = (1200, 800);
    let png_name = format!("{stem}.png");
    let svg_name = format!("{stem}.svg");
    let png = results.write(&png_name, |path| {
        Ok(draw(
            &BitMapBackend::new(path, size).into_drawing_area(),
            curves,
            path,
        )?)
    })?;
    let svg = results.write(&svg_name, |path| {
        Ok(draw(
            &SVGBackend::new(path, size).into_drawing_area(),
            curves,
            path,
        )?)
    })?;
    Ok([png, svg])
}

/// `[10^floor(log10 lo), 10^ceil(log10 hi)]` of the positive values.
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (1.0, 10.0);
    }
    let (lo, hi) = (
        10f64.powf(lo.log10().floor()),
        10f64.powf(hi.log10().ceil()),
    );
    if lo == hi { (lo, 10.0 * hi) } else { (lo, hi) }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[(String, Vec<(f64, f64)>)],
    path: &Path,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let all = || curves.iter().flat_map(|(_, points)| points.iter());
    let (x_lo, x_hi) = decades(all().map(|p| p.0));
    let (y_lo, y_hi) = decades(all().map(|p| p.1));
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(root)
        .caption(
            "Work–precision, chapter-5 scenario (error of y^b at the end)",
            ("sans-serif", 26),
        )
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d((x_lo..x_hi).log_scale(), (y_lo..y_hi).log_scale())
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("wall time [s]")
        .y_desc("max |y^b − y^b_ref| [m or rad]")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| fail(&e))?;
    for ((label, points), colour) in curves.iter().zip(COLOURS.iter().cycle()) {
        if points.is_empty() {
            continue;
        }
        let style = colour.stroke_width(2);
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(|e| fail(&e))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|e| fail(&e))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_round_outwards() {
        let (lo, hi) = decades([0.003, 0.2].into_iter());
        assert!(
            (lo / 1e-3 - 1.0).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert_eq!(decades([0.0, f64::NAN].into_iter()), (1.0, 10.0));
        assert_eq!(decades([1.0].into_iter()), (1.0, 10.0));
    }
}

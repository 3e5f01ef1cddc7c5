//! The passive-vs-active figure: `|a|` of the cabin CoG (mg) for both runs and the 10 mg line
//! on one plot, as PNG and SVG. Each file is drawn under a temporary name and renamed, so a
//! figure is complete or absent.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::PtsError;
use crate::plot::PlotError;
use crate::summary::COMFORT_LIMIT_MG;

/// Write `<stem>.png` and `<stem>.svg` into `dir` with the series `(label, (t [s], |a| [mg]))`.
pub fn write_comparison(
    dir: &Path,
    stem: &str,
    series: &[(&str, &[(f64, f64)])],
) -> Result<Vec<PathBuf>, PtsError> {
    crate::plot::register_font()?;
    let mut written = Vec::new();
    for ext in ["png", "svg"] {
        let path = dir.join(format!("{stem}.{ext}"));
        // The PNG encoder picks its format from the extension, so the extension stays last.
        let tmp = dir.join(format!(".{stem}.tmp.{ext}"));
        let size = (1200, 700);
        let result = if ext == "png" {
            draw(
                &BitMapBackend::new(&tmp, size).into_drawing_area(),
                series,
                &tmp,
            )
        } else {
            draw(
                &SVGBackend::new(&tmp, size).into_drawing_area(),
                series,
                &tmp,
            )
        };
        if let Err(e) = result {
            let _ = std::fs::remove_file(&tmp);
            return Err(e.into());
        }
        std::fs::rename(&tmp, &path).map_err(|e| PtsError::io(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[(&str, &[(f64, f64)])],
    path: &Path,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let all = || series.iter().flat_map(|s| s.1.iter());
    let t_max = all().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let y_max = all()
        .map(|s| s.1)
        .filter(|v| v.is_finite())
        .fold(COMFORT_LIMIT_MG, f64::max);
    if !t_max.is_finite() || t_max <= 0.0 {
        return Err(PlotError::Empty);
    }
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(root)
        .caption("Cabin CoG |a|: passive vs active", ("sans-serif", 28))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(0.0..t_max, 0.0..(1.05 * y_max))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc("|a| [mg]")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| fail(&e))?;
    let colours = [BLUE, GREEN, MAGENTA, CYAN];
    for (i, (label, samples)) in series.iter().enumerate() {
        let colour = colours[i % colours.len()];
        chart
            .draw_series(LineSeries::new(
                samples.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(|e| fail(&e))?
            .label(*label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    chart
        .draw_series(LineSeries::new(
            [(0.0, COMFORT_LIMIT_MG), (t_max, COMFORT_LIMIT_MG)],
            RED.stroke_width(2),
        ))
        .map_err(|e| fail(&e))?
        .label("10 mg comfort limit")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 18))
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

//! Time-series figures (PNG and SVG) for the paper's Figs. 5 and 6.
//!
//! Text is drawn with DejaVu Sans shipped in `assets/` (licence beside it) through plotters'
//! `ab_glyph` backend, so plotting needs no system font libraries.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::PtsError;
use crate::results::ResultDir;

/// Errors from drawing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The bundled font could not be registered.
    #[error("cannot register the bundled font")]
    Font,
    /// The drawing backend failed (I/O or encoding).
    #[error("cannot draw `{path}`: {message}")]
    Draw {
        /// The file being written.
        path: String,
        /// The backend's message.
        message: String,
    },
    /// Nothing to plot.
    #[error("no samples to plot")]
    Empty,
}

/// One line on a figure.
#[derive(Clone, Debug)]
pub struct Figure<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the horizontal axis, with unit.
    pub x_label: &'a str,
    /// Label of the vertical axis, with unit.
    pub y_label: &'a str,
    /// `(x, y)` samples.
    pub samples: &'a [(f64, f64)],
    /// Legend text of the samples.
    pub series_label: &'a str,
    /// An optional horizontal limit line `(y, legend text)`.
    pub limit: Option<(f64, &'a str)>,
}

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

pub(crate) fn register_font() -> Result<(), PlotError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| PlotError::Font)
}

/// Write `figure` as `<stem>.png` (1200×700) and `<stem>.svg` into `results` (each under a
/// temporary name, renamed when complete); returns both paths.
///
/// # Errors
/// [`PtsError::Plot`] if drawing fails, [`PtsError::Io`] if a file cannot be written.
pub fn write_png_and_svg(
    figure: &Figure<'_>,
    results: &mut ResultDir,
    stem: &str,
) -> Result<[std::path::PathBuf; 2], PtsError> {
    register_font()?;
    if figure.samples.is_empty() {
        return Err(PlotError::Empty.into());
    }
    let size = (1200, 700);
    let png_name = format!("{stem}.png");
    let svg_name = format!("{stem}.svg");
    // The temporary name keeps the extension, from which plotters picks the PNG encoder.
    let png = results.write(&png_name, |path| {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        Ok(draw(figure, &root, &results_name(path, &png_name))?)
    })?;
    let svg = results.write(&svg_name, |path| {
        let root = SVGBackend::new(path, size).into_drawing_area();
        Ok(draw(figure, &root, &results_name(path, &svg_name))?)
    })?;
    Ok([png, svg])
}

/// The final path of a file being written at the temporary `path` (for error messages).
fn results_name(path: &Path, name: &str) -> std::path::PathBuf {
    path.with_file_name(name)
}

fn draw<DB: DrawingBackend>(
    figure: &Figure<'_>,
    root: &DrawingArea<DB, Shift>,
    path: &Path,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let (x_min, x_max) = range(figure.samples.iter().map(|s| s.0)).ok_or(PlotError::Empty)?;
    let (mut y_min, mut y_max) =
        range(figure.samples.iter().map(|s| s.1)).ok_or(PlotError::Empty)?;
    if let Some((limit, _)) = figure.limit {
        y_min = y_min.min(limit);
        y_max = y_max.max(limit);
    }
    let pad = 0.05 * (y_max - y_min).max(f64::EPSILON);
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(root)
        .caption(figure.title, ("sans-serif", 28))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(x_min..x_max, (y_min - pad)..(y_max + pad))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc(figure.x_label)
        .y_desc(figure.y_label)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| fail(&e))?;
    chart
        .draw_series(LineSeries::new(
            figure.samples.iter().copied(),
            BLUE.stroke_width(2),
        ))
        .map_err(|e| fail(&e))?
        .label(figure.series_label)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    if let Some((limit, label)) = figure.limit {
        chart
            .draw_series(LineSeries::new(
                [(x_min, limit), (x_max, limit)],
                RED.stroke_width(2),
            ))
            .map_err(|e| fail(&e))?
            .label(label)
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    }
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

/// `(min, max)` of finite values, widened if they are all equal; `None` if there are none.
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        None
    } else if lo == hi {
        Some((lo - 1.0, hi + 1.0))
    } else {
        Some((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_valid_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("pts-plot-{}", std::process::id()));
        let mut results = ResultDir::prepare(&dir).unwrap();
        let samples: Vec<(f64, f64)> = (0..200)
            .map(|i| {
                let t = f64::from(i) * 0.01;
                (t, (2.0 * std::f64::consts::PI * t).sin())
            })
            .collect();
        let figure = Figure {
            title: "test",
            x_label: "t [s]",
            y_label: "y [1]",
            samples: &samples,
            series_label: "sin",
            limit: Some((0.5, "limit")),
        };
        let [png, svg] = write_png_and_svg(&figure, &mut results, "fig").unwrap();
        let png = std::fs::read(png).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(svg).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("t [s]"));
    }

    #[test]
    fn empty_is_an_error() {
        let figure = Figure {
            title: "x",
            x_label: "x",
            y_label: "y",
            samples: &[],
            series_label: "s",
            limit: None,
        };
        let dir = std::env::temp_dir().join(format!("pts-plot-empty-{}", std::process::id()));
        let mut results = ResultDir::prepare(&dir).unwrap();
        let err = write_png_and_svg(&figure, &mut results, "never").unwrap_err();
        assert!(matches!(err, PtsError::Plot(PlotError::Empty)), "{err}");
        // Nothing was written, not even a temporary file.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    }

    #[test]
    fn range_widens_constant_series() {
        assert_eq!(range([2.0, 2.0].into_iter()), Some((1.0, 3.0)));
        assert_eq!(range([f64::NAN].into_iter()), None);
        assert_eq!(
            range([1.0, -3.0, f64::INFINITY].into_iter()),
            Some((-3.0, 1.0))
        );
    }
}

//! Time-series figures (PNG and SVG) of a multibody run: one figure with a line per series
//! (e.g. the components of one output of `mbs simulate`), for any model.
//!
//! Text is drawn with DejaVu Sans shipped in `assets/` (licence beside it) through plotters'
//! `ab_glyph` backend, so plotting needs no system font libraries. Each file is drawn under a
//! hidden temporary name in the same directory and renamed when complete, so a figure is
//! complete or absent.
//!
//! # Example
//! ```
//! use mbs_plot::{Figure, write_png_and_svg};
//! let dir = std::env::temp_dir().join(format!("mbs-plot-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let samples: Vec<(f64, f64)> = (0..100).map(|i| (0.01 * i as f64, (0.1 * i as f64).sin())).collect();
//! let figure = Figure {
//!     title: "bump: wheel_travel",
//!     y_label: "wheel_travel [m]",
//!     series: vec![("z".into(), samples)],
//! };
//! let [png, svg] = write_png_and_svg(&figure, &dir, "wheel_travel")?;
//! assert!(png.is_file() && svg.is_file());
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The bundled font could not be registered.
    #[error("cannot register the bundled font")]
    Font,
    /// Nothing finite to plot, or the drawing backend failed.
    #[error("cannot draw `{path}`: {message}")]
    Draw {
        /// The figure being written.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The finished file could not be moved into place.
    #[error("cannot write `{path}`: {source}")]
    Io {
        /// The figure being written.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// The hidden temporary name of `path` in its directory: `.STEM.tmp-PID.EXT` (the extension
/// stays last: plotters picks the PNG encoder from it).
fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "figure".into(), |n| n.to_string_lossy().into_owned());
    let (stem, ext) = match name.rsplit_once('.') {
        Some((stem, ext)) => (stem.to_owned(), format!(".{ext}")),
        None => (name.clone(), String::new()),
    };
    path.with_file_name(format!(".{stem}.tmp-{}{ext}", std::process::id()))
}

/// One figure: a title, axis labels with units, and named series.
#[derive(Clone, Debug)]
pub struct Figure<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the vertical axis, with unit.
    pub y_label: &'a str,
    /// `(legend, samples (t, value))` per line.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const COLOURS: [RGBColor; 3] = [BLUE, RED, RGBColor(0, 140, 0)];

/// Write `figure` as `<stem>.png` (1200×700) and `<stem>.svg` into the existing directory
/// `dir`; returns both paths.
///
/// # Errors
/// [`PlotError::Font`], [`PlotError::Draw`] (no finite samples, or the backend failed; the
/// temporary file is removed), [`PlotError::Io`] (the rename failed).
pub fn write_png_and_svg(
    figure: &Figure<'_>,
    dir: &Path,
    stem: &str,
) -> Result<[PathBuf; 2], PlotError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| PlotError::Font)?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let size = (1200, 700);
    for path in [&png, &svg] {
        let temporary = temporary_path(path);
        let drawn = if path == &png {
            let root = BitMapBackend::new(&temporary, size).into_drawing_area();
            draw(figure, &root)
        } else {
            let root = SVGBackend::new(&temporary, size).into_drawing_area();
            draw(figure, &root)
        };
        if let Err(message) = drawn {
            std::fs::remove_file(&temporary).ok();
            return Err(PlotError::Draw {
                path: path.clone(),
                message,
            });
        }
        std::fs::rename(&temporary, path).map_err(|source| {
            std::fs::remove_file(&temporary).ok();
            PlotError::Io {
                path: path.clone(),
                source,
            }
        })?;
    }
    Ok([png, svg])
}

fn draw<DB: DrawingBackend>(
    figure: &Figure<'_>,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let fail = |e: &dyn std::fmt::Display| e.to_string();
    let all = || figure.series.iter().flat_map(|(_, s)| s.iter());
    let (x_min, x_max) = range(all().map(|s| s.0)).ok_or("no samples to plot")?;
    let (y_min, y_max) = range(all().map(|s| s.1)).ok_or("no finite samples to plot")?;
    let pad = 0.05 * (y_max - y_min);
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(root)
        .caption(figure.title, ("sans-serif", 28))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(100)
        .build_cartesian_2d(x_min..x_max, (y_min - pad)..(y_max + pad))
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(figure.y_label)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| fail(&e))?;
    for (k, (label, samples)) in figure.series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                samples.iter().copied().filter(|s| s.1.is_finite()),
                colour.stroke_width(2),
            ))
            .map_err(|e| fail(&e))?
            .label(label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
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
        let w = lo.abs().max(1.0) * 1e-3;
        Some((lo - w, hi + w))
    } else {
        Some((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_valid_png_and_svg_and_leaves_no_temporary_files() {
        let dir = std::env::temp_dir().join(format!("mbs-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let sine: Vec<(f64, f64)> = (0..100)
            .map(|i| (f64::from(i) * 0.01, (f64::from(i) * 0.1).sin()))
            .collect();
        let figure = Figure {
            title: "test",
            y_label: "p [m]",
            series: vec![("p_x".into(), sine.clone()), ("p_z".into(), sine)],
        };
        let [png, svg] = write_png_and_svg(&figure, &dir, "fig").unwrap();
        assert_eq!(&std::fs::read(png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(svg).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("p_z"));
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn nothing_finite_to_plot_is_an_error_and_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("mbs-plot-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let figure = Figure {
            title: "empty",
            y_label: "p [m]",
            series: vec![("p".into(), vec![(0.0, f64::NAN), (1.0, f64::NAN)])],
        };
        let err = write_png_and_svg(&figure, &dir, "fig").unwrap_err();
        assert!(err.to_string().contains("no finite samples"), "{err}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).ok();
    }
}

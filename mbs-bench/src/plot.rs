//! The log–log figure of the scaling report: codegen time and evaluation time (generated,
//! generic, Pinocchio, MuJoCo) against N, one colour per family, one line style per
//! implementation. Bitmap output with the font shipped
//! in `pts-model/assets` (plotters' `ab_glyph` backend, no system font libraries).

use std::path::Path;

use plotters::prelude::*;

use crate::scaling::{Row, ScalingReport};

/// Why the plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The font could not be registered.
    #[error("cannot register the font")]
    Font,
    /// Drawing or encoding failed.
    #[error("drawing `{path}`: {message}")]
    Draw {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Nothing to plot.
    #[error("no measured points to plot")]
    Empty,
}

const FONT: &[u8] = include_bytes!("../../pts-model/assets/DejaVuSans.ttf");
const COLORS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

/// How a series is drawn: solid, or dashed with (dash, gap) pixels.
type Stroke = Option<(u32, u32)>;

type Series = (String, RGBColor, Stroke, Vec<(f64, f64)>);

fn series(
    report: &ScalingReport,
    value: &dyn Fn(&Row) -> Option<f64>,
    dashed: Stroke,
    label: &str,
) -> Vec<Series> {
    let mut out = Vec::new();
    for (k, family) in crate::family::Family::ALL.iter().enumerate() {
        let points: Vec<(f64, f64)> = report
            .rows
            .iter()
            .filter(|r| r.family == family.name())
            .filter_map(|r| value(r).filter(|v| *v > 0.0).map(|v| (r.links as f64, v)))
            .collect();
        if !points.is_empty() {
            out.push((
                format!("{} {label}", family.name()),
                COLORS[k],
                dashed,
                points,
            ));
        }
    }
    out
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    all: &[Series],
) -> Result<(), String> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for (_, _, _, points) in all {
        for &(_, v) in points {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return Err("empty panel".to_owned());
    }
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((0.8f64..70.0).log_scale(), (lo / 2.0..hi * 2.0).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("N (links or loops)")
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    for (name, color, dashed, points) in all {
        let style = ShapeStyle::from(color).stroke_width(2);
        let drawn = if let Some((dash, gap)) = *dashed {
            chart.draw_series(DashedLineSeries::new(
                points.iter().copied(),
                dash,
                gap,
                style,
            ))
        } else {
            chart.draw_series(LineSeries::new(points.iter().copied(), style))
        };
        drawn
            .map_err(|e| e.to_string())?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draw the two panels (codegen time in s; evaluation time in ns, solid = generated,
/// long dashes = generic, short dashes = Pinocchio, dots = MuJoCo) into a PNG at `path`.
pub fn plot_scaling(report: &ScalingReport, path: &Path) -> Result<(), PlotError> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| PlotError::Font)?;
    let codegen = series(report, &|r| r.codegen_s, None, "codegen");
    let mut eval = series(report, &|r| r.eval_ns_generated, None, "generated");
    eval.extend(series(
        report,
        &|r| r.eval_ns_generic,
        Some((10, 5)),
        "generic",
    ));
    eval.extend(series(
        report,
        &|r| r.eval_ns_pinocchio,
        Some((5, 4)),
        "Pinocchio",
    ));
    eval.extend(series(
        report,
        &|r| r.eval_ns_mujoco,
        Some((2, 4)),
        "MuJoCo",
    ));
    if codegen.is_empty() && eval.is_empty() {
        return Err(PlotError::Empty);
    }
    let name = path.display().to_string();
    let draw = |message: String| PlotError::Draw {
        path: name.clone(),
        message,
    };
    let root = BitMapBackend::new(path, (1400, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw(e.to_string()))?;
    let (left, right) = root.split_horizontally(700);
    panel(&left, "Code generation time", "seconds", &codegen).map_err(draw)?;
    panel(
        &right,
        "Evaluation of M, k, q, c, C, γ",
        "ns per call",
        &eval,
    )
    .map_err(draw)?;
    root.present().map_err(|e| draw(e.to_string()))?;
    Ok(())
}

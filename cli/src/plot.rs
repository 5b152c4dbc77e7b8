//! SVG figures: value against β from a sweep, the belief along an episode, a histogram of
//! returns.

pub use plotters::prelude::SeriesLabelPosition;
use plotters::prelude::*;

use crate::spec::CliError;

/// One line of a figure: its label and its points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's text.
    pub label: String,
    /// `(x, y)` points in order.
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed (a second model beside the first).
    pub dashed: bool,
    /// Its colour's index in the palette (series that share it belong together).
    pub color: usize,
}

/// The most bins a histogram takes (a size from input, checked before allocating).
pub const MAX_BINS: usize = 10_000;

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn draw_err(e: impl std::fmt::Display) -> CliError {
    CliError::internal(format!("drawing the figure failed: {e}"))
}

/// An 800 × 520 white SVG canvas writing to `path`.
fn canvas(path: &str) -> Result<DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, CliError> {
    let root = SVGBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    Ok(root)
}

/// The chart of every figure: a title and x and y ranges on `root`.
type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<Chart<'a, 'b>, CliError> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)
}

/// A line chart in SVG: `series` over x, with tick labels `x_labels` at their x positions
/// when given, each series in its own colour and style; the legend sits at `legend`.
///
/// # Errors
/// An internal error if drawing fails; an input error for no points.
#[allow(clippy::too_many_arguments)]
pub fn lines(
    path: &str,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    x_labels: Option<&[(f64, String)]>,
    y_range: Option<(f64, f64)>,
    legend: SeriesLabelPosition,
) -> Result<(), CliError> {
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied()).collect();
    if all.is_empty() {
        return Err(CliError::input("nothing to plot: no points"));
    }
    let (x0, x1) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = y_range.unwrap_or_else(|| {
        let (a, b) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let pad = ((b - a) * 0.05).max(1e-3);
        (a - pad, b + pad)
    });
    // Categorical x (tick labels given): half a category on each side.
    let pad_x = if x_labels.is_some() { 0.5 } else { ((x1 - x0) * 0.05).max(0.05) };
    let root = canvas(path)?;
    let mut chart = chart(&root, title, (x0 - pad_x)..(x1 + pad_x), y0..y1)?;
    let labels = x_labels.map(<[_]>::to_vec);
    let formatter = move |x: &f64| match &labels {
        Some(l) => l.iter().find(|(v, _)| (v - x).abs() < 1e-9).map(|(_, s)| s.clone()).unwrap_or_default(),
        None => format!("{x}"),
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc).y_desc(y_desc).x_label_formatter(&formatter);
    if let Some(l) = x_labels {
        mesh.x_labels(2 * l.len() + 2);
    }
    mesh.draw().map_err(draw_err)?;
    for s in series {
        let color = COLORS[s.color % COLORS.len()];
        let style = ShapeStyle { color: color.to_rgba(), filled: true, stroke_width: 2 };
        if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (6, 0)], style)
                        + PathElement::new([(14, 0), (20, 0)], style)
                        + TriangleMarker::new((10, 0), 4, style)
                });
            chart.draw_series(s.points.iter().map(|&p| TriangleMarker::new(p, 5, style))).map_err(draw_err)?;
        } else {
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (20, 0)], style)
                        + Circle::new((10, 0), 3, style)
                });
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, style))).map_err(draw_err)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(legend)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)?;
    Ok(())
}

/// A histogram of `values` in `bins` equal bins, in SVG.
///
/// # Errors
/// An input error for no values, or bins outside `1..=`[`MAX_BINS`]; an internal error if
/// drawing fails.
pub fn histogram(path: &str, title: &str, x_desc: &str, values: &[f64], bins: usize) -> Result<(), CliError> {
    if values.is_empty() || !(1..=MAX_BINS).contains(&bins) {
        return Err(CliError::input(format!(
            "nothing to plot: {} values in {bins} bins (1 to {MAX_BINS})",
            values.len()
        )));
    }
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0u64; bins];
    for &v in values {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1) as f64 * 1.1;
    let root = canvas(path)?;
    let mut chart = chart(&root, title, lo..hi, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("episodes")
        .y_label_formatter(&|y: &f64| format!("{y:.0}"))
        .draw()
        .map_err(draw_err)?;
    let style = ShapeStyle { color: COLORS[0].to_rgba(), filled: true, stroke_width: 1 };
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let x = lo + k as f64 * width;
            Rectangle::new([(x, 0.0), (x + width * 0.95, c as f64)], style)
        }))
        .map_err(draw_err)?
        .label(format!("{} episodes", values.len()))
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], style));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperMiddle)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)?;
    Ok(())
}

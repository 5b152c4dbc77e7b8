//! SVG figures: value against β from a sweep, the belief along an episode, a histogram of
//! returns.

use std::collections::{BTreeMap, HashSet};

use cirl::game::{CompiledGame, TabularGame, Views};
use cirl::spec::solve::{self as run, Beta, ModelKind};
use plotters::coord::ranged1d::AsRangedCoord;
use plotters::prelude::*;

use crate::spec::CliError;
use crate::sweep::{KEYS, Row, RowFormat, detect};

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

/// The drawing area of a figure.
type Root<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// An 800 × 520 white SVG canvas writing to `path`.
fn canvas(path: &str) -> Result<Root<'_>, CliError> {
    let root = SVGBackend::new(path, (800, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    Ok(root)
}

/// The chart of every figure: an x axis `X` and a linear y axis on a figure's root.
type Chart<'a, 'b, X> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>;

/// The chart of every figure: a title and x and y ranges on `root`.
fn chart<'a, 'b, X: AsRangedCoord<Value = f64>>(
    root: &'a Root<'b>,
    title: &str,
    x: X,
    y: std::ops::Range<f64>,
) -> Result<Chart<'a, 'b, X::CoordDescType>, CliError> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x, y)
        .map_err(draw_err)
}

/// An x axis with ticks, labels and grid lines at given points only.
struct Ticks {
    axis: plotters::coord::types::RangedCoordf64,
    points: Vec<f64>,
}

impl Ranged for Ticks {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;
    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.axis.map(value, limit)
    }
    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() { Vec::new() } else { self.points.clone() }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.axis.range()
    }
}

/// Draws the legend at `position` and writes the SVG.
fn finish<'a, 'b: 'a, X: Ranged<ValueType = f64>>(
    chart: &mut Chart<'a, 'b, X>,
    root: &Root<'b>,
    legend: SeriesLabelPosition,
) -> Result<(), CliError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(legend)
        .draw()
        .map_err(draw_err)?;
    root.present().map_err(draw_err)
}

/// A line chart in SVG: `series` over x, with a tick and a light grid line at each of
/// `x_labels` (and only there), each series in its own colour. Solid series are drawn
/// wide and pale under the dashed ones, with filled circles; dashed ones thin, with
/// hollow triangles, so that lines and points that coincide stay distinguishable. A
/// `break_at` x draws a dotted vertical line there (the gap before an end point such as
/// the rational human). The legend sits at `legend`.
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
    x_labels: &[(f64, String)],
    y_range: Option<(f64, f64)>,
    break_at: Option<f64>,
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
    let pad = ((x1 - x0) * 0.06).max(0.25);
    let ticks: Vec<f64> = x_labels.iter().map(|(x, _)| *x).collect();
    let root = canvas(path)?;
    let mut chart = chart(&root, title, Ticks { axis: ((x0 - pad)..(x1 + pad)).into(), points: ticks }, y0..y1)?;
    let formatter =
        |x: &f64| x_labels.iter().find(|(v, _)| (v - x).abs() < 1e-9).map(|(_, s)| s.clone()).unwrap_or_default();
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&formatter)
        .y_labels(6)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(draw_err)?;
    if let Some(x) = break_at {
        chart.draw_series(DashedLineSeries::new([(x, y0), (x, y1)], 2, 4, BLACK.mix(0.35).into())).map_err(draw_err)?;
    }
    // Solid series first, so that a dashed one on top of it stays visible.
    let mut order: Vec<&Series> = series.iter().collect();
    order.sort_by_key(|s| s.dashed);
    for s in order {
        let color = COLORS[s.color % COLORS.len()];
        if s.dashed {
            let style = color.stroke_width(2);
            chart
                .draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (6, 0)], style)
                        + PathElement::new([(14, 0), (20, 0)], style)
                        + TriangleMarker::new((10, 0), 5, style)
                });
        } else {
            let wide = color.mix(0.45).filled().stroke_width(5);
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), wide))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| {
                    let dot = Circle::new((10, 0), 3, color.filled());
                    EmptyElement::at((x, y)) + PathElement::new([(0, 0), (20, 0)], wide) + dot
                });
        }
    }
    // The markers after every line: large triangles, then small circles on top of them, so
    // that a point both kinds of series share shows both.
    for s in series.iter().filter(|s| s.dashed) {
        let style = COLORS[s.color % COLORS.len()].filled();
        chart.draw_series(s.points.iter().map(|&p| TriangleMarker::new(p, 8, style))).map_err(draw_err)?;
    }
    for s in series.iter().filter(|s| !s.dashed) {
        let dot = COLORS[s.color % COLORS.len()].filled();
        chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 5, WHITE.filled()))).map_err(draw_err)?;
        chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 4, dot))).map_err(draw_err)?;
    }
    finish(&mut chart, &root, legend)
}

/// Points by category in SVG: one column of `categories` on the x axis, each series'
/// `(category index, y)` points side by side in it, unjoined (circles for solid series,
/// triangles for dashed ones).
///
/// # Errors
/// An input error for no points; an internal error if drawing fails.
pub fn dots(
    path: &str,
    title: &str,
    y_desc: &str,
    categories: &[String],
    series: &[Series],
    legend: SeriesLabelPosition,
) -> Result<(), CliError> {
    let ys: Vec<f64> = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).collect();
    if ys.is_empty() || categories.is_empty() {
        return Err(CliError::input("nothing to plot: no points"));
    }
    let (y0, y1) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
    let pad = ((y1 - y0) * 0.08).max(0.02);
    let ticks: Vec<f64> = (0..categories.len()).map(|i| i as f64).collect();
    let root = canvas(path)?;
    let x = Ticks { axis: (-0.6..categories.len() as f64 - 0.4).into(), points: ticks };
    let mut chart = chart(&root, title, x, (y0 - pad)..(y1 + pad))?;
    let name = |x: &f64| categories.get(x.round() as usize).cloned().unwrap_or_default();
    chart
        .configure_mesh()
        .y_desc(y_desc)
        .x_label_formatter(&name)
        .y_labels(6)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(draw_err)?;
    let n = series.len().max(1) as f64;
    for (k, s) in series.iter().enumerate() {
        let style = COLORS[s.color % COLORS.len()].filled();
        let offset = (k as f64 - (n - 1.0) / 2.0) * 0.5 / n;
        let points = s.points.iter().map(move |&(x, y)| (x + offset, y));
        if s.dashed {
            chart
                .draw_series(points.map(move |p| TriangleMarker::new(p, 7, style)))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, style));
        } else {
            chart
                .draw_series(points.map(move |p| Circle::new(p, 6, style)))
                .map_err(draw_err)?
                .label(&s.label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, style));
        }
    }
    finish(&mut chart, &root, legend)
}

/// A histogram of `values` in `bins` equal bins, in SVG.
///
/// # Errors
/// An input error for no values, or bins outside `1..=`[`MAX_BINS`]; an internal error if
/// drawing fails.
pub fn histogram(path: &str, title: &str, x_desc: &str, values: &[f64], bins: usize) -> Result<(), CliError> {
    if values.is_empty() || !(1..=MAX_BINS).contains(&bins) {
        let n = values.len();
        return Err(CliError::input(format!("nothing to plot: {n} values in {bins} bins (1 to {MAX_BINS})")));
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
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(draw_err)?;
    let style = COLORS[0].filled();
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &c)| {
            let x = lo + k as f64 * width;
            Rectangle::new([(x, 0.0), (x + width * 0.95, c as f64)], style)
        }))
        .map_err(draw_err)?
        .label(format!("{} episodes", values.len()))
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], style));
    finish(&mut chart, &root, SeriesLabelPosition::UpperMiddle)
}

/// An input file's text, or an input error naming it: a regular file of at most
/// [`MAX_FILE_BYTES`](cirl::spec::file::MAX_FILE_BYTES) bytes (a FIFO or a device is
/// refused, not waited on).
fn read(path: &str) -> Result<String, CliError> {
    cirl::spec::file::read_text(path, cirl::spec::file::MAX_FILE_BYTES).map_err(|e| CliError::file(path, e))
}

/// Value against β from a sweep's output file (CSV or JSON lines), one line per human
/// model (and solver, prior and any other setting in which the lines differ): Table 1 as
/// a figure.
///
/// # Errors
/// An input error for a file that cannot be read or whose rows are not a sweep's; as
/// [`lines`].
pub fn value_vs_beta(sweep: &str, out: &str, title: &str) -> Result<(), CliError> {
    let text = read(sweep)?;
    // A skipped cell has no value to draw.
    let rows: Vec<Row> =
        crate::sweep::rows(sweep, &text, detect(&text))?.into_iter().filter(|r| r.expected.is_some()).collect();
    let beta = |r: &Row| r.spec.get("beta").unwrap_or_default().to_string();
    // x: log10 β for the finite βs, and `rational` as an end point past a marked gap.
    let mut finite: Vec<f64> = rows.iter().filter_map(|r| beta(r).parse::<f64>().ok()).collect();
    finite.sort_by(f64::total_cmp);
    finite.dedup();
    let (lo, hi) = (finite.first().map_or(0.0, |b| b.log10()), finite.last().map_or(0.0, |b| b.log10()));
    let gap = ((hi - lo) * 0.3).max(0.5);
    let rational_x = hi + gap;
    let x_of = |b: &str| b.parse::<f64>().map_or(rational_x, f64::log10);
    let mut labels: Vec<(f64, String)> = finite.iter().map(|b| (b.log10(), format!("{b}"))).collect();
    let rational = rows.iter().any(|r| beta(r).parse::<f64>().is_err());
    if rational {
        labels.push((rational_x, "rational".to_string()));
    }
    // The settings that tell the lines apart: human, solver and prior first, as 0.2 did.
    let mut names = vec!["human", "solver", "prior"];
    names.extend(KEYS.iter().map(|k| k.name).filter(|n| !["human", "solver", "prior", "beta"].contains(n)));
    // Each line's settings but β, in the order of `names`, and its points.
    let mut groups: BTreeMap<Vec<String>, Vec<(f64, f64)>> = BTreeMap::new();
    for r in &rows {
        let key = names.iter().map(|n| r.spec.get(n).unwrap_or_default().to_string()).collect();
        groups.entry(key).or_default().push((x_of(&beta(r)), r.expected.unwrap_or(f64::NAN)));
    }
    // A setting is shown where the lines differ in it, not where some rows lack it.
    let several: Vec<bool> = (0..names.len())
        .map(|i| groups.keys().map(|k| &k[i]).filter(|v| !v.is_empty()).collect::<HashSet<_>>().len() > 1)
        .collect();
    let series: Vec<Series> = groups
        .into_iter()
        .enumerate()
        .map(|(color, (key, mut points))| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let human = key[0].as_str();
            let mut label = match human {
                "pedagogic" => "pedagogic (CIRL)".to_string(),
                "literal" => "literal, time-indexed (IRL)".to_string(),
                "irl" => "authors' IRL baseline".to_string(),
                h => h.to_string(),
            };
            for (i, name) in names.iter().enumerate().skip(1).filter(|&(i, _)| several[i] && !key[i].is_empty()) {
                let name = if *name == "solver" { String::new() } else { name.replace('_', " ") + " " };
                label += &format!(", {name}{}", key[i]);
            }
            Series { label, points, dashed: human != "pedagogic", color }
        })
        .collect();
    let break_at = (rational && !finite.is_empty()).then_some(hi + gap / 2.0);
    let x_desc = "β (log scale)";
    lines(out, title, x_desc, "expected value", &series, &labels, None, break_at, SeriesLabelPosition::LowerRight)
}

/// The robot's belief in each objective along the most likely episode of `objective`,
/// pedagogic (solid) against literal (dashed), both at `beta` (the paper's Figure 1
/// scenario). Returns each model's final belief in `objective`, in words.
///
/// # Errors
/// An input error for an objective the game does not have; the solver's errors; as
/// [`lines`].
pub fn belief(game: &CompiledGame<TabularGame>, objective: &str, beta: &Beta, out: &str) -> Result<String, CliError> {
    let theta = objective.to_string();
    let Some(truth) = game.objective_id(&theta) else {
        let names = game.objectives();
        return Err(CliError::input(format!("unknown objective {objective:?}: expected one of {names:?}")));
    };
    let (mut series, mut summary) = (Vec::new(), Vec::new());
    for (m, kind) in [ModelKind::Pedagogic, ModelKind::Literal].into_iter().enumerate() {
        let sol = run::tree(game, run::human(kind, beta, 0.95)?)?;
        let ep = cirl::eval::most_likely_episode(game, &sol, &theta)?;
        let beliefs: Vec<&Vec<(String, f64)>> = ep.steps.iter().map(|s| &s.belief).chain([&ep.final_belief]).collect();
        for (o, name) in game.objectives().iter().enumerate() {
            let points = beliefs.iter().enumerate().map(|(t, b)| (t as f64, b[o].1)).collect();
            series.push(Series { label: format!("{kind}: P({name})"), points, dashed: m == 1, color: o });
        }
        summary.push(format!("{kind}: final P({objective}) = {:.3}", ep.final_belief[truth.index()].1));
    }
    let turns = series.iter().map(|s| s.points.len()).max().unwrap_or(1);
    let labels: Vec<(f64, String)> = (0..turns).map(|t| (t as f64, format!("{t}"))).collect();
    let title = format!("Belief along the most likely episode, she wants {objective} (β = {beta})");
    let (y_range, legend) = (Some((0.0, 1.0)), SeriesLabelPosition::MiddleRight);
    lines(out, &title, "turn", "P(objective)", &series, &labels, y_range, None, legend)?;
    Ok(summary.join("; "))
}

/// The returns in `cirl simulate` output (CSV or JSON lines), and who played, in words
/// (`literal (β = 5) against the pedagogic human (β = 5)`) when every row says the same.
///
/// # Errors
/// An input error for a file that cannot be read, a row that cannot be parsed or has no
/// return.
pub fn returns(path: &str) -> Result<(Vec<f64>, Option<String>), CliError> {
    let text = read(path)?;
    let bad = |e: &dyn std::fmt::Display| CliError::file(path, e);
    let mut who: Vec<Option<Vec<String>>> = Vec::new();
    let keys = ["robot", "robot_beta", "human", "beta"];
    let values = if detect(&text) == RowFormat::Jsonl {
        text.lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).map_err(|e| bad(&e))?;
                // A given human's β is null.
                who.push(keys.iter().map(|k| Some(v.get(k)?.as_str().unwrap_or_default().to_string())).collect());
                v.get("return").and_then(serde_json::Value::as_f64).ok_or_else(|| bad(&"a row has no return"))
            })
            .collect::<Result<Vec<f64>, CliError>>()?
    } else {
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let headers = r.headers().map_err(|e| bad(&e))?.clone();
        let col = |name: &str| headers.iter().position(|h| h == name);
        let ret = col("return").ok_or_else(|| bad(&"no \"return\" column"))?;
        let who_cols: Option<Vec<usize>> = keys.iter().map(|k| col(k)).collect();
        r.records()
            .map(|rec| {
                let rec = rec.map_err(|e| bad(&e))?;
                who.push(who_cols.as_ref().and_then(|cs| cs.iter().map(|&c| rec.get(c).map(str::to_string)).collect()));
                Ok(cirl::spec::game::float(rec.get(ret).unwrap_or_default(), "return")?)
            })
            .collect::<Result<Vec<f64>, CliError>>()?
    };
    let same = who.first().cloned().flatten().filter(|w| who.iter().all(|x| x.as_ref() == Some(w)));
    // A given human has no β: an empty field.
    let with_beta =
        |who: &str, beta: &str| if beta.is_empty() { who.to_string() } else { format!("{who} (β = {beta})") };
    let words = same.map(|w| format!("{} against the {} human", with_beta(&w[0], &w[1]), with_beta(&w[2], &w[3])));
    Ok((values, words))
}

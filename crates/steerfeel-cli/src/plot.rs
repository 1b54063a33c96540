//! Drawing of [`Figure`]s with plotters, as SVG text or PNG bytes rendered in memory and written
//! atomically, using the DejaVu Sans font compiled into the binary (no system font needed).

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{anyhow, Context, Result};
use image::ImageEncoder as _;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle, RGBColor};

use crate::figures::{Figure, Panel, Role, XAxis};
use crate::output::Transaction;
use crate::BadInput;

/// The bundled font (see `assets/DejaVu-LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Image width [px]: readable at A4 width.
pub const WIDTH: u32 = 1600;
/// Height of a one-panel figure [px].
pub const HEIGHT: u32 = 1000;
/// Height of each panel of a multi-panel figure [px].
const PANEL_HEIGHT: u32 = 420;
const TITLE_PX: u32 = 40;
const LABEL_PX: u32 = 28;
const AXIS_DESC_PX: u32 = 32;
const LEGEND_PX: u32 = 28;

/// Registers the bundled font once; later calls return the first outcome.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).map_err(|_| "invalid font".to_string()))
        .clone()
        .map_err(|e| anyhow!("the bundled DejaVu Sans font: {e}"))
}

/// The pixel size of `fig`.
pub fn size(fig: &Figure) -> (u32, u32) {
    match fig.panels.len() {
        0 | 1 => (WIDTH, HEIGHT),
        n => (WIDTH, 120 + PANEL_HEIGHT * n as u32),
    }
}

/// The paper's colours where it names them (EPS reference green, members magenta, red, blue),
/// then more distinct ones.
const MEMBER_COLOURS: [RGBColor; 8] = [
    RGBColor(200, 0, 200),
    RGBColor(220, 20, 20),
    RGBColor(20, 60, 220),
    RGBColor(230, 130, 0),
    RGBColor(0, 160, 170),
    RGBColor(130, 80, 30),
    RGBColor(120, 40, 180),
    RGBColor(100, 100, 100),
];
const REFERENCE: RGBColor = RGBColor(0, 150, 0);

enum Look {
    Line(RGBColor, u32),
    Dashed(RGBColor, u32),
    LineWithMarkers(RGBColor, u32),
    BrokenLineWithMarkers(RGBColor, u32),
    Markers(RGBColor, u32),
    BigMarker(RGBColor, u32),
    Dots(RGBColor, u32),
    Whiskers(RGBColor, u32),
}

fn look(role: Role) -> Look {
    match role {
        Role::Reference => Look::Line(REFERENCE, 5),
        Role::Member(n) => Look::Line(MEMBER_COLOURS[n % MEMBER_COLOURS.len()], 4),
        Role::Best => Look::Dashed(BLACK, 3),
        Role::Error => Look::Line(RGBColor(20, 60, 220), 4),
        Role::Family => Look::LineWithMarkers(RGBColor(20, 60, 220), 4),
        Role::Paper => Look::Markers(RGBColor(220, 20, 20), 11),
        Role::RefinedMinimum => Look::BigMarker(BLACK, 16),
        Role::Points(n) => Look::Dots(MEMBER_COLOURS[n % MEMBER_COLOURS.len()], 10),
        Role::Interval(n) => Look::Whiskers(MEMBER_COLOURS[n % MEMBER_COLOURS.len()], 3),
        Role::Curve(n) => Look::BrokenLineWithMarkers(MEMBER_COLOURS[n % MEMBER_COLOURS.len()], 3),
        Role::Unstable => Look::Markers(BLACK, 13),
    }
}

/// `(min, max)` of the finite values, widened by 5 % (or by 1 when flat).
fn range<'a>(values: impl Iterator<Item = &'a f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if from_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(1.0) {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * span;
    (if from_zero && lo == 0.0 { 0.0 } else { lo - pad }, hi + pad)
}

type DrawResult<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Where a legend covers the fewest data points: the legend box is taken as the right or left
/// 45 % of the width and a height growing with the number of entries.
fn legend_position(panel: &Panel, xs: &[Vec<f64>], (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
    let height = (0.06 + 0.065 * panel.series.len() as f64).min(0.6);
    let candidates = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let covered = |right: bool, upper: bool| {
        panel
            .series
            .iter()
            .zip(xs)
            .flat_map(|(s, x)| x.iter().zip(&s.y))
            .filter(|(&x, &y)| {
                let fx = (x - x0) / (x1 - x0);
                let fy = (y - y0) / (y1 - y0);
                let in_x = if right { fx >= 0.55 } else { fx <= 0.45 };
                let in_y = if upper { fy >= 1.0 - height } else { fy <= height };
                in_x && in_y
            })
            .count()
    };
    // The first candidate wins ties, so an empty upper right is preferred.
    candidates
        .into_iter()
        .min_by_key(|&(_, right, upper)| covered(right, upper))
        .map_or(SeriesLabelPosition::UpperRight, |(p, _, _)| p)
}

/// A tick label without trailing zeros (`2500`, `0.5`, `0.12`).
fn tick(v: &f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 {
        "0".to_string()
    } else {
        format!("{r}")
    }
}

/// `v` with `digits` significant digits, without trailing zeros (`0.354`, `1.41`, `4`).
fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return tick(&v);
    }
    let decimals = (digits - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The tick label of `v` on `axis` (in plotting coordinates: log2 of the value on a log axis).
fn x_tick(axis: &XAxis, v: f64) -> String {
    match axis {
        XAxis::Linear => tick(&v),
        XAxis::Log2 => significant(v.exp2(), 3),
        XAxis::Categories(names) => {
            let i = v.round();
            match names.get(i.max(0.0) as usize) {
                Some(name) if (v - i).abs() < 1e-6 && i >= 0.0 => name.clone(),
                _ => String::new(),
            }
        }
    }
}

/// Draws one panel; `x_label` is `None` on panels above the bottom one (they share its x axis).
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_label: Option<&str>,
    axis: &XAxis,
    panel: &Panel,
) -> DrawResult<DB> {
    // Each series' abscissae in plotting coordinates (log2 of the values on a log axis).
    let xs: Vec<Vec<f64>> = panel
        .series
        .iter()
        .map(|s| match axis {
            XAxis::Log2 => s.x.iter().map(|x| x.log2()).collect(),
            _ => s.x.clone(),
        })
        .collect();
    let sampled = *axis == XAxis::Linear && panel.series.iter().all(|s| s.x.len() > 2);
    let (x0, x1) = if let XAxis::Categories(names) = axis {
        (-0.5, names.len() as f64 - 0.5)
    } else if sampled {
        // Sampled curves (time axes): from 0 (or the first sample) to the last sample, unpadded.
        let finite = || xs.iter().flatten().copied().filter(|x| x.is_finite());
        let first = finite().fold(f64::INFINITY, f64::min).min(0.0);
        let last = finite().fold(f64::NEG_INFINITY, f64::max);
        if last > first {
            (first, last)
        } else {
            range(xs.iter().flatten(), false)
        }
    } else {
        // Markers: padded so none is cut at the edge.
        range(xs.iter().flatten(), false)
    };
    let x_labels = match axis {
        XAxis::Categories(names) => names.len() + 1,
        _ => 10,
    };
    let x_format = |v: &f64| x_tick(axis, *v);
    let (y0, y1) = range(panel.series.iter().flat_map(|s| &s.y), panel.y_from_zero);
    let mut chart = ChartBuilder::on(area)
        .margin(20)
        .margin_right(50)
        .x_label_area_size(if x_label.is_some() { 100 } else { 50 })
        .y_label_area_size(150)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label.unwrap_or(""))
        .y_desc(&panel.y_label)
        .label_style((FAMILY, LABEL_PX))
        .axis_desc_style((FAMILY, AXIS_DESC_PX))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .x_labels(x_labels)
        .y_labels(8)
        .x_label_formatter(&x_format)
        .y_label_formatter(&tick)
        .draw()?;
    for (s, x) in panel.series.iter().zip(&xs) {
        let points = || {
            x.iter()
                .copied()
                .zip(s.y.iter().copied())
                .filter(|(x, y)| x.is_finite() && y.is_finite())
        };
        match look(s.role) {
            Look::Line(c, w) => {
                chart
                    .draw_series(LineSeries::new(points(), c.stroke_width(w)))?
                    .label(&s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 50, y)], c.stroke_width(w)));
            }
            Look::Dashed(c, w) => {
                chart
                    .draw_series(DashedLineSeries::new(points(), 14, 10, c.stroke_width(w)))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (18, 0)], c.stroke_width(w))
                            + PathElement::new(vec![(30, 0), (48, 0)], c.stroke_width(w))
                    });
            }
            Look::LineWithMarkers(c, w) => {
                chart.draw_series(LineSeries::new(points(), c.stroke_width(w)))?;
                chart
                    .draw_series(points().map(|p| Circle::new(p, 2 * w, c.filled())))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (50, 0)], c.stroke_width(w))
                            + Circle::new((25, 0), 2 * w, c.filled())
                    });
            }
            Look::BrokenLineWithMarkers(c, w) => {
                // One line per run of finite points: a missing value breaks the line.
                let pairs: Vec<(f64, f64)> = x.iter().copied().zip(s.y.iter().copied()).collect();
                for run in pairs.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
                    chart.draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(w)))?;
                }
                chart
                    .draw_series(points().map(|p| Circle::new(p, 2 * w, c.filled())))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (50, 0)], c.stroke_width(w))
                            + Circle::new((25, 0), 2 * w, c.filled())
                    });
            }
            Look::Markers(c, r) => {
                let r = r as i32;
                chart
                    .draw_series(points().map(|(x, y)| {
                        EmptyElement::at((x, y)) + Rectangle::new([(-r, -r), (r, r)], c.stroke_width(3))
                    }))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        EmptyElement::at((x + 25, y)) + Rectangle::new([(-r, -r), (r, r)], c.stroke_width(3))
                    });
            }
            Look::BigMarker(c, r) => {
                chart
                    .draw_series(points().map(|p| Circle::new(p, r, c.filled())))?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 25, y), r, c.filled()));
            }
            Look::Dots(c, r) => {
                chart
                    .draw_series(points().map(|p| Circle::new(p, r, c.filled())))?
                    .label(&s.label)
                    .legend(move |(x, y)| Circle::new((x + 25, y), r, c.filled()));
            }
            Look::Whiskers(c, w) => {
                let ends: Vec<(f64, f64)> = x.iter().copied().zip(s.y.iter().copied()).collect();
                let pairs = ends
                    .chunks_exact(2)
                    .filter(|p| p.iter().all(|(x, y)| x.is_finite() && y.is_finite()));
                for p in pairs {
                    chart.draw_series(std::iter::once(PathElement::new(vec![p[0], p[1]], c.stroke_width(w))))?;
                    chart.draw_series(p.iter().map(|&end| {
                        EmptyElement::at(end) + PathElement::new(vec![(-10, 0), (10, 0)], c.stroke_width(w))
                    }))?;
                }
            }
        }
    }
    let labelled = |s: &&crate::figures::Series| !matches!(s.role, Role::Interval(_));
    if panel.series.iter().filter(labelled).all(|s| s.label.is_empty()) {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(legend_position(panel, &xs, (x0, x1), (y0, y1)))
        .margin(24)
        .legend_area_size(70)
        .border_style(BLACK.mix(0.6))
        .background_style(WHITE.mix(0.9))
        .label_font((FAMILY, LEGEND_PX))
        .draw()?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root.margin(18, 0, 0, 0).titled(&fig.title, (FAMILY, TITLE_PX))?;
    let areas = body.split_evenly((fig.panels.len().max(1), 1));
    let last = fig.panels.len().saturating_sub(1);
    for (i, (area, panel)) in areas.iter().zip(&fig.panels).enumerate() {
        draw_panel(area, (i == last).then_some(fig.x_label.as_str()), &fig.x_axis, panel)?;
    }
    root.present()
}

/// `fig` as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String> {
    ensure_font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size(fig)).into_drawing_area();
        draw(root, fig).map_err(|e| anyhow!("drawing {} as SVG: {e}", fig.stem))?;
    }
    Ok(text)
}

/// `fig` as PNG bytes.
pub fn render_png(fig: &Figure) -> Result<Vec<u8>> {
    ensure_font()?;
    let (w, h) = size(fig);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(root, fig).map_err(|e| anyhow!("drawing {} as PNG: {e}", fig.stem))?;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .with_context(|| format!("encoding {} as PNG", fig.stem))?;
    Ok(png)
}

/// An image format, from a file name's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl Format {
    /// The format `path` names by its extension (`.svg` or `.png`, any case).
    pub fn of(path: &Path) -> Result<Self> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(BadInput(format!("{}: the plot file must end in .png or .svg", path.display())).into()),
        }
    }
}

/// `fig` drawn in the format `path` names (its extension), as the file's bytes.
pub fn render_for(fig: &Figure, path: &Path) -> Result<Vec<u8>> {
    match Format::of(path)? {
        Format::Svg => Ok(render_svg(fig)?.into_bytes()),
        Format::Png => render_png(fig),
    }
}

/// Draws `fig` as `DIR/STEM.svg` and `DIR/STEM.png` into the output transaction `tx` (`dir` a
/// folder of its plan); returns the SVG text (for the report).
pub fn stage_figure(fig: &Figure, dir: &Path, tx: &mut Transaction) -> Result<String> {
    let svg = render_svg(fig)?;
    tx.write(&dir.join(format!("{}.svg", fig.stem)), svg.as_bytes())?;
    tx.write(&dir.join(format!("{}.png", fig.stem)), &render_png(fig)?)?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_category_ticks_show_values_and_names() {
        assert_eq!(x_tick(&XAxis::Log2, -2.0), "0.25");
        assert_eq!(x_tick(&XAxis::Log2, -1.5), "0.354");
        assert_eq!(x_tick(&XAxis::Log2, 0.5), "1.41");
        assert_eq!(x_tick(&XAxis::Log2, 2.0), "4");
        let names = XAxis::Categories(vec!["J_em".into(), "c_em".into()]);
        assert_eq!(x_tick(&names, 1.0), "c_em");
        assert_eq!(x_tick(&names, 0.5), "");
        assert_eq!(x_tick(&names, 2.0), "");
        assert_eq!(x_tick(&names, -1.0), "");
        assert_eq!(x_tick(&XAxis::Linear, 0.5), "0.5");
    }
}

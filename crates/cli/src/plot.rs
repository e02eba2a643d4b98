//! Plots as files a person can open and a journal can print: every figure is written as SVG and
//! PNG. Text is drawn with the DejaVu Sans font shipped in `assets/fonts` (registered once
//! through `ab_glyph`), so plotting works on a machine without system fonts or fontconfig.
//!
//! A [`Figure`] is a grid of [`Panel`]s with **one legend** for the whole figure, drawn in a strip
//! below the panels (outside the data). Figures are sized for print at 300 dpi: one journal
//! column ([`Width::OneColumn`], 3.5 in = 1050 px) or two ([`Width::TwoColumn`], 7 in = 2100 px),
//! with text at 7.5-9 pt at that size. Legend swatches are drawn with the same code as the
//! series (same colour, dash pattern, width and marker). Tick labels are the shortest decimal of
//! the value (never `-0`), and panels that show a path in a plane have truly equal scales.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; a failure would be a build defect, and text would be missing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Pixels per typographic point at 300 dpi.
const PX_PER_PT: f64 = 300.0 / 72.0;

/// A length in points as pixels at 300 dpi.
fn pt(points: f64) -> u32 {
    (points * PX_PER_PT).round() as u32
}

/// Font sizes [pt].
const TITLE_PT: f64 = 8.5;
const LABEL_PT: f64 = 8.0;
const TICK_PT: f64 = 7.5;
const LEGEND_PT: f64 = 8.0;
/// Line width of a data series [pt].
const LINE_PT: f64 = 1.1;
/// Line width of limits, bands' edges and the end-of-plan line [pt].
const THIN_PT: f64 = 0.8;

/// Printed width of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Width {
    /// One journal column: 3.5 in (1050 px at 300 dpi).
    OneColumn,
    /// Two journal columns: 7 in (2100 px at 300 dpi).
    TwoColumn,
}

impl Width {
    /// The width in pixels at 300 dpi.
    pub fn pixels(self) -> u32 {
        match self {
            Width::OneColumn => 1050,
            Width::TwoColumn => 2100,
        }
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// Solid line.
    Solid,
    /// Dashed line (long dashes).
    Dashed,
    /// Dotted line (short dashes).
    Dotted,
}

/// A marker shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Filled circle.
    Circle,
    /// Filled triangle.
    Triangle,
    /// Cross (x).
    Cross,
}

/// Colours: index 0 is black (the planned reference), then a colour-blind-safe palette
/// (Okabe-Ito), then grey.
const PALETTE: [RGBColor; 9] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(150, 195, 228),
];

/// Palette index of the planned reference (black).
pub const REFERENCE: usize = 0;
/// Palette index of grey (limits, auxiliary lines).
pub const GREY: usize = 7;
/// Palette index of a pale blue (a noisy signal drawn underneath the others).
pub const PALE_BLUE: usize = 8;

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// One series of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label (series with the same label share one legend entry).
    pub label: String,
    /// Points `(x, y)`; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Colour index into the palette ([`REFERENCE`] is black).
    pub color: usize,
    /// Line style.
    pub style: Style,
}

/// A shaded band between two curves sampled at the same `x` (e.g. a bound that depends on time).
#[derive(Clone, Debug)]
pub struct Band {
    /// Legend label.
    pub label: String,
    /// `(x, lower, upper)`.
    pub points: Vec<(f64, f64, f64)>,
    /// Colour index into the palette.
    pub color: usize,
}

/// A horizontal reference line (e.g. a limit), grey and dashed.
#[derive(Clone, Debug)]
pub struct HLine {
    /// Legend label.
    pub label: String,
    /// Value.
    pub y: f64,
}

/// A vertical reference line (e.g. the end of the plan), grey and dotted.
#[derive(Clone, Debug)]
pub struct VLine {
    /// Legend label.
    pub label: String,
    /// Value.
    pub x: f64,
}

/// A single marked point (start, end, a way point).
#[derive(Clone, Debug)]
pub struct Marker {
    /// Legend label.
    pub label: String,
    /// Where.
    pub at: (f64, f64),
    /// Shape.
    pub shape: Shape,
    /// Colour index into the palette.
    pub color: usize,
}

/// One panel of a figure. Drawing order: bands, horizontal and vertical lines, series in the
/// order given (put the planned reference last so it lies on top), markers.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Panel title (empty for none).
    pub title: String,
    /// X axis label, with units in brackets.
    pub x_label: String,
    /// Y axis label, with units in brackets.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// Shaded bands.
    pub bands: Vec<Band>,
    /// Horizontal reference lines.
    pub hlines: Vec<HLine>,
    /// Vertical reference lines.
    pub vlines: Vec<VLine>,
    /// Marked points.
    pub markers: Vec<Marker>,
    /// Equal scales on both axes (for paths in a plane).
    pub equal_axes: bool,
}

/// A figure: panels in a grid (row-major) and one legend below them.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The panels.
    pub panels: Vec<Panel>,
    /// Number of grid columns.
    pub columns: usize,
    /// Printed width.
    pub width: Width,
    /// Height of one panel as a fraction of its width.
    pub panel_aspect: f64,
}

/// The shortest decimal of a tick value (up to 6 decimals), never `-0`.
pub fn tick_label(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

/// The kind of legend swatch.
#[derive(Clone, Debug, PartialEq)]
enum Swatch {
    Line(usize, Style),
    Band(usize),
    HLine,
    VLine,
    Marker(usize, Shape),
}

fn legend_entries(panels: &[Panel]) -> Vec<(String, Swatch)> {
    let mut out: Vec<(String, Swatch)> = Vec::new();
    let mut add = |label: &str, s: Swatch| {
        if !label.is_empty() && !out.iter().any(|(l, _)| l == label) {
            out.push((label.to_string(), s));
        }
    };
    for p in panels {
        // Legend order: series (reference first), markers, bands, reference lines.
        let mut series: Vec<&Series> = p.series.iter().collect();
        series.sort_by_key(|s| usize::from(s.color != REFERENCE));
        for s in series {
            add(&s.label, Swatch::Line(s.color, s.style));
        }
        for m in &p.markers {
            add(&m.label, Swatch::Marker(m.color, m.shape));
        }
        for b in &p.bands {
            add(&b.label, Swatch::Band(b.color));
        }
        for h in &p.hlines {
            add(&h.label, Swatch::HLine);
        }
        for v in &p.vlines {
            add(&v.label, Swatch::VLine);
        }
    }
    out
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plot: {e:?}")
}

fn line_style(c: usize, width_pt: f64) -> ShapeStyle {
    color(c).stroke_width(pt(width_pt).max(1))
}

/// Dash and gap lengths [px] of a style.
fn dashes(style: Style) -> (i32, i32) {
    match style {
        Style::Dotted => (pt(1.2) as i32, pt(1.8) as i32),
        _ => (pt(4.5) as i32, pt(2.5) as i32),
    }
}

fn draw_shape<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    shape: Shape,
    c: usize,
    size: i32,
) -> anyhow::Result<()> {
    let col = color(c);
    match shape {
        Shape::Circle => area
            .draw(&Circle::new(at, size, col.filled()))
            .map_err(plot_err),
        Shape::Triangle => area
            .draw(&TriangleMarker::new(at, size + 2, col.filled()))
            .map_err(plot_err),
        Shape::Cross => area
            .draw(&Cross::new(at, size, col.stroke_width(pt(1.0))))
            .map_err(plot_err),
    }
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    len: i32,
    s: &Swatch,
) -> anyhow::Result<()> {
    let grey = GREY;
    match *s {
        Swatch::Line(c, Style::Solid) => area
            .draw(&PathElement::new(
                vec![(x, y), (x + len, y)],
                line_style(c, LINE_PT),
            ))
            .map_err(plot_err),
        Swatch::Line(c, st @ (Style::Dashed | Style::Dotted)) => {
            let (d, g) = dashes(st);
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + len, y)],
                d,
                g,
                line_style(c, LINE_PT),
            ))
            .map_err(plot_err)
        }
        Swatch::Band(c) => {
            let h = pt(2.5) as i32;
            area.draw(&Rectangle::new(
                [(x, y - h), (x + len, y + h)],
                color(c).mix(0.18).filled(),
            ))
            .map_err(plot_err)
        }
        Swatch::HLine => {
            let (d, g) = dashes(Style::Dashed);
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + len, y)],
                d,
                g,
                line_style(grey, THIN_PT),
            ))
            .map_err(plot_err)
        }
        Swatch::VLine => {
            let (d, g) = dashes(Style::Dotted);
            area.draw(&DashedPathElement::new(
                vec![(x, y), (x + len, y)],
                d,
                g,
                line_style(grey, LINE_PT),
            ))
            .map_err(plot_err)
        }
        Swatch::Marker(c, shape) => draw_shape(area, (x + len / 2, y), shape, c, pt(2.0) as i32),
    }
}

/// The legend's layout: entries per row and its height [px].
fn legend_layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
    width: u32,
) -> anyhow::Result<(usize, u32)> {
    if entries.is_empty() {
        return Ok((1, 0));
    }
    let font: TextStyle<'_> = ("sans-serif", pt(LEGEND_PT)).into_font().into();
    let mut widest = 0;
    for (l, _) in entries {
        widest = widest.max(root.estimate_text_size(l, &font).map_err(plot_err)?.0);
    }
    let item = pt(14.0) + pt(3.0) + widest + pt(8.0);
    let per_row = ((width.saturating_sub(pt(8.0))) / item).clamp(1, entries.len() as u32) as usize;
    let rows = entries.len().div_ceil(per_row) as u32;
    Ok((per_row, rows * pt(LEGEND_PT * 1.55) + pt(6.0)))
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
    per_row: usize,
) -> anyhow::Result<()> {
    if entries.is_empty() {
        return Ok(());
    }
    let (w, _) = area.dim_in_pixel();
    let font = ("sans-serif", pt(LEGEND_PT))
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let col_w = (w.saturating_sub(pt(8.0))) as i32 / per_row as i32;
    let row_h = pt(LEGEND_PT * 1.55) as i32;
    let swatch = pt(14.0) as i32;
    for (k, (label, s)) in entries.iter().enumerate() {
        let x = pt(4.0) as i32 + (k % per_row) as i32 * col_w;
        let y = pt(3.0) as i32 + (k / per_row) as i32 * row_h + row_h / 2;
        draw_swatch(area, (x, y), swatch, s)?;
        area.draw(&Text::new(
            label.clone(),
            (x + swatch + pt(3.0) as i32, y),
            font.clone(),
        ))
        .map_err(plot_err)?;
    }
    Ok(())
}

fn data_bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    let mut add = |a: f64, b: f64| {
        if a.is_finite() && b.is_finite() {
            x = (x.0.min(a), x.1.max(a));
            y = (y.0.min(b), y.1.max(b));
        }
    };
    for s in &panel.series {
        for &(a, b) in &s.points {
            add(a, b);
        }
    }
    for b in &panel.bands {
        for &(a, lo, hi) in &b.points {
            add(a, lo);
            add(a, hi);
        }
    }
    for m in &panel.markers {
        add(m.at.0, m.at.1);
    }
    for h in &panel.hlines {
        if h.y.is_finite() {
            y = (y.0.min(h.y), y.1.max(h.y));
        }
    }
    for v in &panel.vlines {
        if v.x.is_finite() {
            x = (x.0.min(v.x), x.1.max(v.x));
        }
    }
    let pad = |r: (f64, f64), f: f64| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let w = (r.1 - r.0).max(1e-6 * r.0.abs().max(r.1.abs())).max(1e-9);
        (r.0 - f * w, r.1 + f * w)
    };
    (pad(x, 0.02), pad(y, 0.06))
}

/// Widen one of the ranges so that a data unit has the same length in pixels on both axes.
fn equalize(x: (f64, f64), y: (f64, f64), (pw, ph): (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (pw, ph) = (f64::from(pw.max(1)), f64::from(ph.max(1)));
    let sx = (x.1 - x.0) / pw;
    let sy = (y.1 - y.0) / ph;
    let s = sx.max(sy);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    (
        (cx - 0.5 * s * pw, cx + 0.5 * s * pw),
        (cy - 0.5 * s * ph, cy + 0.5 * s * ph),
    )
}

/// Where a panel sits in its figure's grid: whether it carries the axis titles (the bottom row
/// carries the x title and the left column the y title when all panels share them) and whether
/// solid lines are drawn segment by segment (bitmaps: plotters joins thick polylines with
/// unlimited miters, which draws spikes at the sharp corners of noisy signals).
#[derive(Clone, Copy, Debug)]
struct Place {
    x_desc: bool,
    y_desc: bool,
    segments: bool,
}

/// Height of an x axis title (and width of a y axis title) [px].
fn desc_px() -> u32 {
    pt(LABEL_PT * 1.45)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    place: Place,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let area = if panel.title.is_empty() {
        area.clone()
    } else {
        area.titled(&panel.title, ("sans-serif", pt(TITLE_PT)))
            .map_err(plot_err)?
    };
    let (mut xr, mut yr) = data_bounds(panel);
    let x_area = pt(TICK_PT * 1.5) + if place.x_desc { desc_px() } else { 0 };
    let y_area = pt(TICK_PT * 3.3) + if place.y_desc { desc_px() } else { 0 };
    fn builder<'a, 'b, DB: DrawingBackend>(
        a: &'a DrawingArea<DB, Shift>,
        x_area: u32,
        y_area: u32,
    ) -> ChartBuilder<'a, 'b, DB> {
        let mut b = ChartBuilder::on(a);
        b.margin_top(pt(3.0))
            .margin_right(pt(6.0))
            .margin_left(pt(1.0))
            .x_label_area_size(x_area)
            .y_label_area_size(y_area);
        b
    }
    if panel.equal_axes {
        let probe = builder(&area, x_area, y_area)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(plot_err)?;
        (xr, yr) = equalize(xr, yr, probe.plotting_area().dim_in_pixel());
    }
    let mut chart = builder(&area, x_area, y_area)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(plot_err)?;
    let fmt = |v: &f64| tick_label(*v);
    chart
        .configure_mesh()
        .x_desc(if place.x_desc {
            panel.x_label.as_str()
        } else {
            ""
        })
        .y_desc(if place.y_desc {
            panel.y_label.as_str()
        } else {
            ""
        })
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style(("sans-serif", pt(TICK_PT)))
        .axis_desc_style(("sans-serif", pt(LABEL_PT)))
        .bold_line_style(RGBColor(228, 228, 228).stroke_width(1))
        .light_line_style(WHITE.mix(0.0))
        .axis_style(BLACK.stroke_width(pt(0.6)))
        .set_all_tick_mark_size(pt(1.5))
        .draw()
        .map_err(plot_err)?;
    for b in &panel.bands {
        let mut poly: Vec<(f64, f64)> = b
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| (p.0, p.1))
            .collect();
        poly.extend(
            b.points
                .iter()
                .rev()
                .filter(|p| p.0.is_finite() && p.2.is_finite())
                .map(|p| (p.0, p.2)),
        );
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly,
                color(b.color).mix(0.18).filled(),
            )))
            .map_err(plot_err)?;
    }
    let (d, g) = dashes(Style::Dashed);
    for h in &panel.hlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(xr.0, h.y), (xr.1, h.y)],
                d,
                g,
                line_style(GREY, THIN_PT),
            ))
            .map_err(plot_err)?;
    }
    let (dd, dg) = dashes(Style::Dotted);
    for v in &panel.vlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(v.x, yr.0), (v.x, yr.1)],
                dd,
                dg,
                line_style(GREY, LINE_PT),
            ))
            .map_err(plot_err)?;
    }
    for s in &panel.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        let st = line_style(s.color, LINE_PT);
        match s.style {
            Style::Solid if place.segments => {
                chart
                    .draw_series(
                        pts.windows(2)
                            .map(|w| PathElement::new(vec![w[0], w[1]], st)),
                    )
                    .map_err(plot_err)?;
            }
            Style::Solid => {
                chart
                    .draw_series(LineSeries::new(pts, st))
                    .map_err(plot_err)?;
            }
            Style::Dashed | Style::Dotted => {
                let (d, g) = dashes(s.style);
                chart
                    .draw_series(DashedLineSeries::new(pts, d, g, st))
                    .map_err(plot_err)?;
            }
        }
    }
    for m in &panel.markers {
        if !(m.at.0.is_finite() && m.at.1.is_finite()) {
            continue;
        }
        let c = color(m.color);
        let size = pt(2.2) as i32;
        match m.shape {
            Shape::Circle => chart
                .draw_series(std::iter::once(Circle::new(m.at, size, c.filled())))
                .map(|_| ()),
            Shape::Triangle => chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    m.at,
                    size + 2,
                    c.filled(),
                )))
                .map(|_| ()),
            Shape::Cross => chart
                .draw_series(std::iter::once(Cross::new(
                    m.at,
                    size,
                    c.stroke_width(pt(1.0)),
                )))
                .map(|_| ()),
        }
        .map_err(plot_err)?;
    }
    Ok(())
}

/// The figure's grid: the panels' rows and columns, and the extra height of the bottom row and
/// width of the left column for shared axis titles (0 when the panels' titles differ).
struct Grid {
    rows: usize,
    cols: usize,
    shared_x: bool,
    shared_y: bool,
}

impl Grid {
    fn of(fig: &Figure) -> Grid {
        let cols = fig.columns.max(1).min(fig.panels.len().max(1));
        let rows = fig.panels.len().div_ceil(cols).max(1);
        let same = |f: fn(&Panel) -> &str| fig.panels.windows(2).all(|w| f(&w[0]) == f(&w[1]));
        Grid {
            rows,
            cols,
            shared_x: same(|p| p.x_label.as_str()),
            shared_y: same(|p| p.y_label.as_str()),
        }
    }

    fn extra_height(&self) -> u32 {
        if self.shared_x { desc_px() } else { 0 }
    }
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    segments: bool,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_err)?;
    let (w, h) = root.dim_in_pixel();
    let entries = legend_entries(&fig.panels);
    let (per_row, legend_h) = legend_layout(&root, &entries, w)?;
    let (grid_area, legend) = root.split_vertically(h.saturating_sub(legend_h));
    let g = Grid::of(fig);
    let (gw, gh) = grid_area.dim_in_pixel();
    // Equal data areas: the bottom row is taller and the left column wider by the axis titles.
    let ex = if g.shared_y { desc_px() } else { 0 };
    let ey = g.extra_height();
    let cw = (gw.saturating_sub(ex)) as f64 / g.cols as f64;
    let rh = (gh.saturating_sub(ey)) as f64 / g.rows as f64;
    let xs: Vec<i32> = (1..g.cols)
        .map(|c| (ex as f64 + cw * c as f64).round() as i32)
        .collect();
    let ys: Vec<i32> = (1..g.rows)
        .map(|r| (rh * r as f64).round() as i32)
        .collect();
    let areas = grid_area.split_by_breakpoints(xs, ys);
    let n = fig.panels.len();
    for (k, (a, p)) in areas.iter().zip(&fig.panels).enumerate() {
        let col = k % g.cols;
        let place = Place {
            // The bottom panel of each column carries the x title (all panels do when they differ).
            x_desc: !g.shared_x || k + g.cols >= n,
            y_desc: !g.shared_y || col == 0,
            segments,
        };
        draw_panel(a, p, place)?;
    }
    draw_legend(&legend, &entries, per_row)?;
    root.present().map_err(plot_err)?;
    Ok(())
}

/// The figure's size in pixels: the width of its [`Width`], the panels' rows at `panel_aspect`,
/// and the legend strip.
fn figure_size(fig: &Figure) -> anyhow::Result<(u32, u32)> {
    let w = fig.width.pixels();
    let g = Grid::of(fig);
    let panel_h = (f64::from(w) / g.cols as f64 * fig.panel_aspect).round() as u32;
    let rows = g.rows as u32;
    // The legend's height needs text measurement: measure on a throwaway SVG.
    let mut scratch = String::new();
    let legend_h = {
        let root = SVGBackend::with_string(&mut scratch, (w, 100)).into_drawing_area();
        legend_layout(&root, &legend_entries(&fig.panels), w)?.1
    };
    Ok((w, rows * panel_h + g.extra_height() + legend_h))
}

/// Write `bytes` to `path` atomically (temporary file in the same directory, then renamed).
fn write_bytes(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    softplan_sim::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// Write a figure as `<stem>.svg` and `<stem>.png`. The SVG is drawn in memory and written
/// atomically; the PNG is drawn to a temporary file beside it and renamed (removed on error),
/// so no half-written plot is left behind. Returns both paths.
pub fn write_figure(stem: &Path, fig: &Figure) -> anyhow::Result<[PathBuf; 2]> {
    register_font();
    let (w, h) = figure_size(fig)?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        draw_figure(root, fig, false).with_context(|| format!("drawing {}", svg.display()))?;
    }
    let tmp_png = stem.with_extension("tmp.png");
    let drawn = draw_figure(
        BitMapBackend::new(&tmp_png, (w, h)).into_drawing_area(),
        fig,
        true,
    );
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp_png);
        return Err(e.context(format!("drawing {}", png.display())));
    }
    write_bytes(&svg, text.as_bytes())?;
    std::fs::rename(&tmp_png, &png).with_context(|| format!("writing {}", png.display()))?;
    Ok([svg, png])
}

/// A horizontal bar chart of labelled values, written as `<stem>.svg` and `<stem>.png`.
pub fn write_bar_chart(
    stem: &Path,
    title: &str,
    value_label: &str,
    bars: &[(String, f64)],
) -> anyhow::Result<[PathBuf; 2]> {
    register_font();
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        title: &str,
        value_label: &str,
        bars: &[(String, f64)],
    ) -> anyhow::Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(plot_err)?;
        let vmax = bars
            .iter()
            .map(|b| b.1)
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max)
            .max(1e-12)
            * 1.15;
        let n = bars.len().max(1);
        let labels: Vec<String> = bars.iter().map(|b| b.0.clone()).collect();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(150)
            .build_cartesian_2d(0.0..vmax, 0.0..n as f64)
            .map_err(plot_err)?;
        let xfmt = |v: &f64| tick_label(*v);
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(n * 2 + 1)
            .y_label_formatter(&|y| {
                let k = y - 0.5;
                let i = k.round();
                if (k - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_label_formatter(&xfmt)
            .x_desc(value_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, b)| {
                let v = if b.1.is_finite() { b.1 } else { 0.0 };
                Rectangle::new(
                    [(0.0, i as f64 + 0.15), (v, i as f64 + 0.85)],
                    color(i + 1).filled(),
                )
            }))
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
        Ok(())
    }
    let h = 90 + 50 * bars.len() as u32;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let mut text = String::new();
    draw(
        SVGBackend::with_string(&mut text, (900, h)).into_drawing_area(),
        title,
        value_label,
        bars,
    )?;
    let tmp_png = stem.with_extension("tmp.png");
    if let Err(e) = draw(
        BitMapBackend::new(&tmp_png, (900, h)).into_drawing_area(),
        title,
        value_label,
        bars,
    ) {
        let _ = std::fs::remove_file(&tmp_png);
        return Err(e);
    }
    write_bytes(&svg, text.as_bytes())?;
    std::fs::rename(&tmp_png, &png).with_context(|| format!("writing {}", png.display()))?;
    Ok([svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_and_never_negative_zero() {
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(-1e-12), "0");
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(tick_label(-0.25), "-0.25");
        assert_eq!(tick_label(2000.0), "2000");
    }

    #[test]
    fn equal_axes_give_equal_pixels_per_unit() {
        let (x, y) = equalize((0.0, 1.0), (0.0, 1.0), (400, 200));
        assert!(((x.1 - x.0) / 400.0 - (y.1 - y.0) / 200.0).abs() < 1e-12);
        assert!(x.1 - x.0 >= 1.0 && y.1 - y.0 >= 1.0);
    }

    #[test]
    fn one_legend_entry_per_label_reference_first() {
        let s = |label: &str, c| Series {
            label: label.into(),
            points: vec![(0.0, 0.0)],
            color: c,
            style: Style::Solid,
        };
        let p = Panel {
            series: vec![s("tracked", 1), s("planned", REFERENCE)],
            ..Panel::default()
        };
        let e = legend_entries(&[p.clone(), p]);
        let labels: Vec<&str> = e.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(labels, ["planned", "tracked"]);
    }

    #[test]
    fn writes_svg_and_png_with_text() {
        let dir = std::env::temp_dir().join(format!("softplan-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let panel = Panel {
            title: "x against time".into(),
            x_label: "t [s]".into(),
            y_label: "x [m]".into(),
            series: vec![Series {
                label: "planned".into(),
                points: (0..50)
                    .map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin()))
                    .collect(),
                color: REFERENCE,
                style: Style::Dashed,
            }],
            hlines: vec![HLine {
                label: "limit".into(),
                y: 0.9,
            }],
            vlines: vec![VLine {
                label: "end of plan".into(),
                x: 4.0,
            }],
            markers: vec![Marker {
                label: "start".into(),
                at: (0.0, 0.0),
                shape: Shape::Circle,
                color: REFERENCE,
            }],
            ..Panel::default()
        };
        let fig = Figure {
            panels: vec![panel.clone(), panel],
            columns: 1,
            width: Width::OneColumn,
            panel_aspect: 0.5,
        };
        let [svg, png] = write_figure(&dir.join("fig"), &fig).unwrap();
        let s = std::fs::read_to_string(&svg).unwrap();
        assert!(s.contains("<svg") && s.contains("planned") && s.contains("end of plan"));
        let p = std::fs::read(&png).unwrap();
        assert_eq!(&p[1..4], b"PNG");
        assert!(!dir.join("fig.tmp.png").exists());
        let [bs, _] = write_bar_chart(
            &dir.join("bars"),
            "t",
            "s",
            &[("a".into(), 1.0), ("b".into(), 2.0)],
        )
        .unwrap();
        assert!(std::fs::read_to_string(bs).unwrap().contains("<svg"));
        std::fs::remove_dir_all(&dir).ok();
    }
}

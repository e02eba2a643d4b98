//! Drawing panels and laying a figure out: data bounds, equal scales, the grid of panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::*;
use super::legend::*;
use super::style::*;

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
pub(super) fn equalize(
    x: (f64, f64),
    y: (f64, f64),
    (pw, ph): (u32, u32),
) -> ((f64, f64), (f64, f64)) {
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
pub(super) struct Place {
    x_desc: bool,
    y_desc: bool,
    segments: bool,
}

/// Height of an x axis title (and width of a y axis title) [px].
pub(super) fn desc_px() -> u32 {
    pt(LABEL_PT * 1.45)
}

pub(super) fn draw_panel<DB: DrawingBackend>(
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
        // A little room above the title: plotters places its glyphs flush with the area's top,
        // which clips their ascenders in the figure's first row.
        area.margin(pt(TITLE_PT * 0.4), 0, 0, 0)
            .titled(&panel.title, ("sans-serif", pt(TITLE_PT)))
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
pub(super) struct Grid {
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

pub(super) fn draw_figure<DB: DrawingBackend>(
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
pub(super) fn figure_size(fig: &Figure) -> anyhow::Result<(u32, u32)> {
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

//! The one legend of a figure: its entries and swatches drawn with the same code as the series.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::figure::*;
use super::style::*;

/// The kind of legend swatch.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Swatch {
    Line(usize, Style),
    Band(usize),
    HLine,
    VLine,
    Marker(usize, Shape),
}

pub(super) fn legend_entries(panels: &[Panel]) -> Vec<(String, Swatch)> {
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

pub(super) fn draw_shape<DB: DrawingBackend>(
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

pub(super) fn draw_swatch<DB: DrawingBackend>(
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
pub(super) fn legend_layout<DB: DrawingBackend>(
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

pub(super) fn draw_legend<DB: DrawingBackend>(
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

//! Plots as files a person can open: every chart is written as SVG and PNG. Text is drawn with the
//! DejaVu Sans font shipped in `assets/fonts` (registered once through `ab_glyph`), so plotting
//! works on a machine without system fonts or fontconfig.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; a failure would be a build defect, and text would be missing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Line style of a series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Solid line.
    Solid,
    /// Dashed line.
    Dashed,
    /// Points only.
    Points,
}

/// One series of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Colour index into the palette.
    pub color: usize,
    /// Line style.
    pub style: Style,
}

/// A horizontal reference line (e.g. a limit).
#[derive(Clone, Debug)]
pub struct HLine {
    /// Label.
    pub label: String,
    /// Value.
    pub y: f64,
}

/// One panel of a figure.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// Horizontal reference lines.
    pub hlines: Vec<HLine>,
    /// Mark the first point of series 0 with a dot and its last with a triangle.
    pub start_end_markers: bool,
    /// Equal axis scales (for paths in a plane).
    pub equal_axes: bool,
    /// Put the legend in the lower right instead of the upper right.
    pub legend_lower_right: bool,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &panel.series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    for h in &panel.hlines {
        y = (y.0.min(h.y), y.1.max(h.y));
    }
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let w = (r.1 - r.0).max(1e-9);
        (r.0 - 0.05 * w, r.1 + 0.05 * w)
    };
    let (mut x, mut y) = (pad(x), pad(y));
    if panel.equal_axes {
        let wx = x.1 - x.0;
        let wy = y.1 - y.0;
        let w = wx.max(wy);
        let cx = 0.5 * (x.0 + x.1);
        let cy = 0.5 * (y.0 + y.1);
        x = (cx - w / 2.0, cx + w / 2.0);
        y = (cy - w / 2.0, cy + w / 2.0);
    }
    (x, y)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow!("plot: {e}"))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| anyhow!("plot: {e}"))?;
    for h in &panel.hlines {
        let c = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(x0, h.y), (x1, h.y)],
                6,
                4,
                c.stroke_width(1),
            ))
            .map_err(|e| anyhow!("plot: {e}"))?
            .label(h.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(90, 90, 90))
            });
    }
    for s in &panel.series {
        let c = color(s.color);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect();
        let anno = match s.style {
            Style::Solid => chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| anyhow!("plot: {e}"))?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                .map_err(|e| anyhow!("plot: {e}"))?,
            Style::Points => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, c.filled())))
                .map_err(|e| anyhow!("plot: {e}"))?,
        };
        anno.label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    if panel.start_end_markers
        && let Some(s) = panel.series.first()
        && let (Some(&a), Some(&b)) = (s.points.first(), s.points.last())
    {
        chart
            .draw_series(std::iter::once(Circle::new(a, 6, BLACK.filled())))
            .map_err(|e| anyhow!("plot: {e}"))?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 9, y), 4, BLACK.filled()));
        chart
            .draw_series(std::iter::once(TriangleMarker::new(b, 8, BLACK.filled())))
            .map_err(|e| anyhow!("plot: {e}"))?
            .label("end")
            .legend(|(x, y)| TriangleMarker::new((x + 9, y), 5, BLACK.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(if panel.legend_lower_right {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        })
        .draw()
        .map_err(|e| anyhow!("plot: {e}"))?;
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| anyhow!("plot: {e}"))?;
    Ok(())
}

/// Write a figure of vertically stacked panels as `<stem>.svg` and `<stem>.png` (each written to a
/// temporary file first and renamed, so no half-written plot is left behind). Returns both paths.
pub fn write_figure(
    stem: &Path,
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> anyhow::Result<[PathBuf; 2]> {
    register_font();
    let height = panel_height * panels.len().max(1) as u32;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let tmp_svg = stem.with_extension("svg.tmp");
    let tmp_png = stem.with_extension("tmp.png");
    {
        let root = SVGBackend::new(&tmp_svg, (width, height)).into_drawing_area();
        draw_figure(root, panels).with_context(|| format!("drawing {}", svg.display()))?;
    }
    {
        let root = BitMapBackend::new(&tmp_png, (width, height)).into_drawing_area();
        draw_figure(root, panels).with_context(|| format!("drawing {}", png.display()))?;
    }
    std::fs::rename(&tmp_svg, &svg).with_context(|| format!("writing {}", svg.display()))?;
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
        root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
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
            .map_err(|e| anyhow!("plot: {e}"))?;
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
            .x_desc(value_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| anyhow!("plot: {e}"))?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, b)| {
                let v = if b.1.is_finite() { b.1 } else { 0.0 };
                Rectangle::new(
                    [(0.0, i as f64 + 0.15), (v, i as f64 + 0.85)],
                    color(i).filled(),
                )
            }))
            .map_err(|e| anyhow!("plot: {e}"))?;
        root.present().map_err(|e| anyhow!("plot: {e}"))?;
        Ok(())
    }
    let h = 90 + 50 * bars.len() as u32;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let tmp_svg = stem.with_extension("svg.tmp");
    let tmp_png = stem.with_extension("tmp.png");
    draw(
        SVGBackend::new(&tmp_svg, (900, h)).into_drawing_area(),
        title,
        value_label,
        bars,
    )?;
    draw(
        BitMapBackend::new(&tmp_png, (900, h)).into_drawing_area(),
        title,
        value_label,
        bars,
    )?;
    std::fs::rename(&tmp_svg, &svg)?;
    std::fs::rename(&tmp_png, &png)?;
    Ok([svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;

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
                color: 0,
                style: Style::Solid,
            }],
            hlines: vec![HLine {
                label: "limit".into(),
                y: 0.9,
            }],
            start_end_markers: true,
            equal_axes: false,
            legend_lower_right: false,
        };
        let [svg, png] = write_figure(&dir.join("fig"), &[panel.clone(), panel], 800, 300).unwrap();
        let s = std::fs::read_to_string(&svg).unwrap();
        assert!(s.contains("<svg") && s.contains("planned"));
        let p = std::fs::read(&png).unwrap();
        assert_eq!(&p[1..4], b"PNG");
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

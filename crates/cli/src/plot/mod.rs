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

mod bar;
mod figure;
mod legend;
mod panel;
mod style;

use std::path::{Path, PathBuf};

use anyhow::Context;
use plotters::prelude::*;

pub use bar::write_bar_chart;
pub use figure::*;
use panel::*;
use style::*;
pub use style::{GREY, PALE_BLUE, REFERENCE};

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
    let tmp_png = softplan_files::TempFile::beside(&png);
    let drawn = draw_figure(
        BitMapBackend::new(tmp_png.path(), (w, h)).into_drawing_area(),
        fig,
        true,
    );
    if let Err(e) = drawn {
        return Err(e.context(format!("drawing {}", png.display())));
    }
    write_bytes(&svg, text.as_bytes())?;
    tmp_png
        .commit()
        .with_context(|| format!("writing {}", png.display()))?;
    Ok([svg, png])
}

#[cfg(test)]
mod tests {
    use super::legend::legend_entries;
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
        let litter: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp."))
            .collect();
        assert!(litter.is_empty(), "{litter:?}");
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

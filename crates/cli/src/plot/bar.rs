//! The bar chart of `softplan compare`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::style::*;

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
    let tmp_png = softplan_files::TempFile::beside(&png);
    // On error the temporary file is removed when `tmp_png` drops.
    draw(
        BitMapBackend::new(tmp_png.path(), (900, h)).into_drawing_area(),
        title,
        value_label,
        bars,
    )?;
    write_bytes(&svg, text.as_bytes())?;
    tmp_png
        .commit()
        .with_context(|| format!("writing {}", png.display()))?;
    Ok([svg, png])
}

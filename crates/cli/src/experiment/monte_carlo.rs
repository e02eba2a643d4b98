//! The figure of the Monte-Carlo study (`softplan experiment ... --seeds N`; the study itself is
//! `softplan_experiment`'s): each controller's distribution of the per-run median and maximum tip
//! errors over the draws.

use std::path::{Path, PathBuf};

use softplan_experiment::{DrawErrors, MonteCarlo};

use crate::plot::{Figure, HLine, Panel, Series, Style, Width, write_figure};

/// The figure: for each controller the empirical distribution (fraction of draws at or below)
/// of the per-run median and of the per-run maximum tip error, the 95 % level marked; written as
/// `<dir>/monte_carlo.{png,svg}`.
pub fn write_figure_of(dir: &Path, mc: &MonteCarlo) -> anyhow::Result<[PathBuf; 2]> {
    let cdf = |v: Vec<f64>| -> Vec<(f64, f64)> {
        let mut s = v;
        s.sort_by(f64::total_cmp);
        let n = s.len() as f64;
        // The empirical distribution as a staircase from 0 to 1: up by 1/n at each draw.
        let mut pts = Vec::with_capacity(2 * s.len());
        for (i, &x) in s.iter().enumerate() {
            pts.push((x * 1e3, i as f64 / n));
            pts.push((x * 1e3, (i + 1) as f64 / n));
        }
        pts
    };
    let panel = |title: &str, pick: fn(&DrawErrors) -> f64| Panel {
        title: title.into(),
        x_label: "tip error [mm]".into(),
        y_label: "fraction of draws".into(),
        series: mc
            .controllers
            .iter()
            .enumerate()
            .map(|(i, c)| Series {
                label: c.controller.clone(),
                points: cdf(c.draws.iter().map(pick).collect()),
                color: i,
                style: Style::Solid,
            })
            .collect(),
        hlines: vec![HLine {
            label: "95th percentile".into(),
            y: 0.95,
        }],
        ..Panel::default()
    };
    let fig = Figure {
        panels: vec![
            panel("per-run median", |d| d.median_m),
            panel("per-run maximum", |d| d.max_m),
        ],
        columns: 2,
        width: Width::TwoColumn,
        panel_aspect: 0.75,
    };
    write_figure(&dir.join("monte_carlo"), &fig)
}

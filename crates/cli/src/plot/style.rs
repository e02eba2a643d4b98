//! Print sizes, fonts, the palette, line styles and tick labels shared by every figure, and the
//! atomic write of a figure's bytes.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, anyhow};
use plotters::prelude::*;

use super::figure::Style;

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(super) fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in; a failure would be a build defect, and text would be missing.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Pixels per typographic point at 300 dpi.
pub(super) const PX_PER_PT: f64 = 300.0 / 72.0;

/// A length in points as pixels at 300 dpi.
pub(super) fn pt(points: f64) -> u32 {
    (points * PX_PER_PT).round() as u32
}

/// Font sizes [pt].
pub(super) const TITLE_PT: f64 = 8.5;
pub(super) const LABEL_PT: f64 = 8.0;
pub(super) const TICK_PT: f64 = 7.5;
pub(super) const LEGEND_PT: f64 = 8.0;
/// Line width of a data series [pt].
pub(super) const LINE_PT: f64 = 1.1;
/// Line width of limits, bands' edges and the end-of-plan line [pt].
pub(super) const THIN_PT: f64 = 0.8;

/// Colours: index 0 is black (the planned reference), then a colour-blind-safe palette
/// (Okabe-Ito), then grey.
pub(super) const PALETTE: [RGBColor; 9] = [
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

pub(super) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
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

pub(super) fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("plot: {e:?}")
}

pub(super) fn line_style(c: usize, width_pt: f64) -> ShapeStyle {
    color(c).stroke_width(pt(width_pt).max(1))
}

/// Dash and gap lengths [px] of a style.
pub(super) fn dashes(style: Style) -> (i32, i32) {
    match style {
        Style::Dotted => (pt(1.2) as i32, pt(1.8) as i32),
        _ => (pt(4.5) as i32, pt(2.5) as i32),
    }
}

/// Write `bytes` to `path` atomically (temporary file in the same directory, then renamed).
pub(super) fn write_bytes(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    softplan_files::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
}

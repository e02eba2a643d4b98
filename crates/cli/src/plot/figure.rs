//! What a figure is made of: panels of series, bands, limits, markers; its printed width.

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

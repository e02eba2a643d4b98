//! The figures of a plan, a simulation or an experiment: the tip against time with the tracking
//! error (the paper's Figs. 4 / 6), the path in the xy plane (Figs. 5 / 7), the chamber pressures
//! (planned, commanded, measured) against their limits, and the planned pressure rates inside the
//! bound the planner enforced. Each figure is written for one journal column (`<stem>.svg/png`)
//! and for two (`<stem>_wide.svg/png`).
//!
//! [`FigureData`] is what the figures are drawn from; `softplan experiment` fills it from its
//! runs, `softplan plot DIR` from the files of a plan, simulation or experiment directory.

use std::path::{Path, PathBuf};

use softplan_model::Chamber;
use softplan_planner::{RateLimit, Trajectory};
use softplan_sim::SimulationResult;

use crate::plot::{
    Band, Figure, GREY, HLine, Marker, PALE_BLUE, Panel, REFERENCE, Series, Shape, Style, VLine,
    Width, write_figure,
};

/// One simulated run drawn against the plan.
pub struct Tracked<'a> {
    /// Legend label, e.g. `tracked, nominal`.
    pub label: String,
    /// The run.
    pub result: &'a SimulationResult,
}

/// Everything the figures are drawn from. Any part may be missing: a plan directory has no runs,
/// a simulation directory no plan.
pub struct FigureData<'a> {
    /// The planned trajectory.
    pub plan: Option<&'a Trajectory>,
    /// The tracked runs of the plan (colours in this order).
    pub runs: Vec<Tracked<'a>>,
    /// The step-input baseline, compared with the plan.
    pub step: Option<&'a SimulationResult>,
    /// The task's targets (the goal, or the way points) [m].
    pub targets: &'a [[f64; 3]],
    /// The robot's chambers (names, limits, time constants), in the trajectory's order.
    pub chambers: &'a [Chamber],
}

impl FigureData<'_> {
    /// The reference tip path: the plan's, else the first run's recorded reference.
    fn reference_tip(&self) -> Vec<(f64, [f64; 3])> {
        if let Some(p) = self.plan {
            return p.t.iter().copied().zip(p.tip.iter().copied()).collect();
        }
        self.runs
            .first()
            .map(|r| {
                let s = &r.result.series;
                s.t.iter()
                    .enumerate()
                    .map(|(i, &t)| (t, s.reference_tip.row3(i)))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// When the reference ends [s].
    fn reference_end(&self) -> Option<f64> {
        if let Some(p) = self.plan {
            return Some(p.duration());
        }
        self.runs
            .first()
            .and_then(|r| r.result.statistics.reference_span.as_ref().map(|s| s.t_end))
    }

    /// The run whose pressures are shown: the hardware-like one when there is one (where the
    /// commanded and measured pressures differ from the plan), else the first.
    fn pressure_run(&self) -> Option<&Tracked<'_>> {
        self.runs
            .iter()
            .find(|r| r.label.contains("hardware"))
            .or(self.runs.first())
    }
}

/// `joint0.+u` as a person writes it: `joint 0, chamber +u`.
pub fn chamber_label(name: &str) -> String {
    match name.split_once('.') {
        Some((joint, chamber)) => {
            let joint = match joint.strip_prefix("joint") {
                Some(n) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => {
                    format!("joint {n}")
                }
                _ => joint.to_string(),
            };
            format!("{joint}, chamber {chamber}")
        }
        None => format!("chamber {name}"),
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn end_line(d: &FigureData<'_>) -> Vec<VLine> {
    d.reference_end()
        .map(|x| VLine {
            label: if d.plan.is_some() {
                "end of plan".into()
            } else {
                "end of reference".into()
            },
            x,
        })
        .into_iter()
        .collect()
}

/// The tip's x, y, z against time and the tip error `|e|` against time.
fn tip_vs_time(d: &FigureData<'_>) -> Vec<Panel> {
    let reference = d.reference_tip();
    let ref_label = if d.plan.is_some() {
        "planned reference"
    } else {
        "reference"
    };
    let mut panels = Vec::new();
    for (axis, an) in AXES.iter().enumerate() {
        let mut series = Vec::new();
        for (k, r) in d.runs.iter().enumerate() {
            let s = &r.result.series;
            series.push(Series {
                label: r.label.clone(),
                points: s
                    .t
                    .iter()
                    .enumerate()
                    .map(|(i, &t)| (t, s.tip.row(i)[axis]))
                    .collect(),
                color: k + 1,
                style: Style::Solid,
            });
        }
        if let Some(step) = d.step {
            let s = &step.series;
            series.push(Series {
                label: "step input".into(),
                points: s
                    .t
                    .iter()
                    .enumerate()
                    .map(|(i, &t)| (t, s.tip.row(i)[axis]))
                    .collect(),
                color: 5,
                style: Style::Dotted,
            });
        }
        series.push(Series {
            label: ref_label.into(),
            points: reference.iter().map(|(t, p)| (*t, p[axis])).collect(),
            color: REFERENCE,
            style: Style::Dashed,
        });
        panels.push(Panel {
            x_label: "t [s]".into(),
            y_label: format!("{an} [m]"),
            series,
            vlines: end_line(d),
            ..Panel::default()
        });
    }
    // The tracking error of each run against its reference, and of the step against the plan.
    let mut err = Vec::new();
    for (k, r) in d.runs.iter().enumerate() {
        let s = &r.result.series;
        err.push(Series {
            label: r.label.clone(),
            points: (0..s.t.len())
                .map(|i| (s.t[i], dist(s.tip.row3(i), s.reference_tip.row3(i))))
                .collect(),
            color: k + 1,
            style: Style::Solid,
        });
    }
    if let (Some(step), Some(first)) = (d.step, d.runs.first()) {
        let (a, b) = (&step.series, &first.result.series);
        err.push(Series {
            label: "step input".into(),
            points: (0..a.t.len().min(b.t.len()))
                .take_while(|&i| (a.t[i] - b.t[i]).abs() < 1e-9)
                .map(|i| (a.t[i], dist(a.tip.row3(i), b.reference_tip.row3(i))))
                .collect(),
            color: 5,
            style: Style::Dotted,
        });
    }
    if !err.is_empty() {
        panels.push(Panel {
            x_label: "t [s]".into(),
            y_label: "|e| [m]".into(),
            series: err,
            vlines: end_line(d),
            ..Panel::default()
        });
    }
    panels
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The path in the xy plane, start and end of the reference marked, targets as crosses.
fn path_xy(d: &FigureData<'_>) -> Panel {
    let reference = d.reference_tip();
    let mut series = Vec::new();
    for (k, r) in d.runs.iter().enumerate() {
        let s = &r.result.series;
        series.push(Series {
            label: r.label.clone(),
            points: (0..s.t.len())
                .map(|i| (s.tip.row(i)[0], s.tip.row(i)[1]))
                .collect(),
            color: k + 1,
            style: Style::Solid,
        });
    }
    if let Some(step) = d.step {
        let s = &step.series;
        series.push(Series {
            label: "step input".into(),
            points: (0..s.t.len())
                .map(|i| (s.tip.row(i)[0], s.tip.row(i)[1]))
                .collect(),
            color: 5,
            style: Style::Dotted,
        });
    }
    series.push(Series {
        label: if d.plan.is_some() {
            "planned reference".into()
        } else {
            "reference".into()
        },
        points: reference.iter().map(|(_, p)| (p[0], p[1])).collect(),
        color: REFERENCE,
        style: Style::Dashed,
    });
    let mut markers: Vec<Marker> = d
        .targets
        .iter()
        .map(|p| Marker {
            label: if d.targets.len() > 1 {
                "way points".into()
            } else {
                "goal".into()
            },
            at: (p[0], p[1]),
            shape: Shape::Cross,
            color: GREY,
        })
        .collect();
    if let (Some(a), Some(b)) = (reference.first(), reference.last()) {
        markers.push(Marker {
            label: "start".into(),
            at: (a.1[0], a.1[1]),
            shape: Shape::Circle,
            color: REFERENCE,
        });
        markers.push(Marker {
            label: "end".into(),
            at: (b.1[0], b.1[1]),
            shape: Shape::Triangle,
            color: REFERENCE,
        });
    }
    Panel {
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series,
        markers,
        equal_axes: true,
        ..Panel::default()
    }
}

fn limits(c: &Chamber) -> Vec<HLine> {
    vec![
        HLine {
            label: "pressure limits".into(),
            y: c.p_max / 1e3,
        },
        HLine {
            label: "pressure limits".into(),
            y: c.p_min / 1e3,
        },
    ]
}

/// One panel per chamber: planned, commanded (sent to the pressure loop) and measured pressures.
fn pressures(d: &FigureData<'_>) -> Vec<Panel> {
    let run = d.pressure_run();
    let mut panels = Vec::new();
    for (ci, c) in d.chambers.iter().enumerate() {
        let mut series = Vec::new();
        if let Some(r) = run {
            let s = &r.result.series;
            // `tracked, hardware-like` -> `commanded, hardware-like`; a lone run: `commanded`.
            let which = r
                .label
                .strip_prefix("tracked, ")
                .map(|w| format!(", {w}"))
                .unwrap_or_default();
            for (label, rows, color) in [
                (
                    format!("commanded{which}"),
                    &s.reference_pressures,
                    PALE_BLUE,
                ),
                (format!("measured{which}"), &s.pressures, 2),
            ] {
                series.push(Series {
                    label,
                    points: (0..s.t.len())
                        .map(|i| (s.t[i], rows.row(i)[ci] / 1e3))
                        .collect(),
                    color,
                    style: Style::Solid,
                });
            }
        }
        if let Some(p) = d.plan {
            series.push(Series {
                label: "planned".into(),
                points: p
                    .t
                    .iter()
                    .zip(&p.pressures)
                    .map(|(&t, row)| (t, row[ci] / 1e3))
                    .collect(),
                color: REFERENCE,
                style: Style::Dashed,
            });
        }
        panels.push(Panel {
            title: chamber_label(&c.name),
            x_label: "t [s]".into(),
            y_label: "p [kPa]".into(),
            series,
            hlines: limits(c),
            vlines: end_line(d),
            ..Panel::default()
        });
    }
    panels
}

/// One panel per chamber: the planned pressure rate inside the bound the planner enforced (the
/// lag bound `(p_min - p)/tau_p <= p_dot <= (p_max - p)/tau_p` at the planned pressure, or the
/// constant box). `None` without a plan.
fn pressure_rates(d: &FigureData<'_>) -> Option<Vec<Panel>> {
    let plan = d.plan?;
    let rate_limit = plan
        .summary
        .as_ref()
        .map(|s| s.rate_limit)
        .unwrap_or_default();
    let mut panels = Vec::new();
    for (ci, c) in d.chambers.iter().enumerate() {
        let (bands, hlines) = match rate_limit {
            RateLimit::Lag => (
                vec![Band {
                    label: "bound: p_min ≤ p + τ_p ṗ ≤ p_max".into(),
                    points: plan
                        .t
                        .iter()
                        .zip(&plan.pressures)
                        .map(|(&t, p)| {
                            (
                                t,
                                (c.p_min - p[ci]) / c.tau_p / 1e3,
                                (c.p_max - p[ci]) / c.tau_p / 1e3,
                            )
                        })
                        .collect(),
                    color: GREY,
                }],
                Vec::new(),
            ),
            RateLimit::ConstantBox { rate_pa_s } => {
                let r = rate_pa_s.unwrap_or(c.default_box_rate()) / 1e3;
                (
                    Vec::new(),
                    vec![
                        HLine {
                            label: "bound: |ṗ| ≤ constant".into(),
                            y: r,
                        },
                        HLine {
                            label: "bound: |ṗ| ≤ constant".into(),
                            y: -r,
                        },
                    ],
                )
            }
        };
        panels.push(Panel {
            title: chamber_label(&c.name),
            x_label: "t [s]".into(),
            y_label: "ṗ [kPa/s]".into(),
            series: vec![Series {
                label: "planned ṗ".into(),
                points: plan
                    .t
                    .iter()
                    .zip(&plan.p_dot)
                    .map(|(&t, p)| (t, p[ci] / 1e3))
                    .collect(),
                color: REFERENCE,
                style: Style::Solid,
            }],
            bands,
            hlines,
            ..Panel::default()
        });
    }
    Some(panels)
}

/// Write both widths of one figure (`<stem>` and `<stem>_wide`); returns the four files.
fn both_widths(
    dir: &Path,
    stem: &str,
    panels: Vec<Panel>,
    (cols_one, aspect_one): (usize, f64),
    (cols_two, aspect_two): (usize, f64),
) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut fig = Figure {
        panels,
        columns: cols_one,
        width: Width::OneColumn,
        panel_aspect: aspect_one,
    };
    files.extend(write_figure(&dir.join(stem), &fig)?);
    fig.columns = cols_two;
    fig.width = Width::TwoColumn;
    fig.panel_aspect = aspect_two;
    files.extend(write_figure(&dir.join(format!("{stem}_wide")), &fig)?);
    Ok(files)
}

/// Write every figure the data allows into `dir` (each as SVG and PNG, in one- and two-column
/// widths); returns the files written.
pub fn write_plots(dir: &Path, d: &FigureData<'_>) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let tip = tip_vs_time(d);
    let n = tip.len();
    files.extend(both_widths(
        dir,
        "tip_vs_time",
        tip,
        (1, 0.34),
        (if n > 3 { 2 } else { 3 }, if n > 3 { 0.3 } else { 0.6 }),
    )?);
    files.extend(both_widths(
        dir,
        "path_xy",
        vec![path_xy(d)],
        (1, 0.85),
        (1, 0.5),
    )?);
    let per_joint = chambers_per_joint(d.chambers);
    if !d.chambers.is_empty() {
        files.extend(both_widths(
            dir,
            "pressures",
            pressures(d),
            (2, 0.5),
            (per_joint, 0.5),
        )?);
    }
    if let Some(panels) = pressure_rates(d)
        && !panels.is_empty()
    {
        files.extend(both_widths(
            dir,
            "pressure_rates",
            panels,
            (2, 0.5),
            (per_joint, 0.5),
        )?);
    }
    Ok(files)
}

/// The number of chambers of the first joint (the columns of the two-column pressure figures).
fn chambers_per_joint(chambers: &[Chamber]) -> usize {
    let first = chambers.first().map(|c| c.coord);
    chambers
        .iter()
        .filter(|c| Some(c.coord) == first)
        .count()
        .clamp(1, 4)
}

#[cfg(test)]
mod tests {
    use super::chamber_label;

    #[test]
    fn chambers_are_labelled_as_a_person_writes_them() {
        assert_eq!(chamber_label("joint0.+u"), "joint 0, chamber +u");
        assert_eq!(chamber_label("joint12.-v"), "joint 12, chamber -v");
        assert_eq!(chamber_label("base.a"), "base, chamber a");
        assert_eq!(chamber_label("c1"), "chamber c1");
    }
}

//! The experiment's figures: the tip against time (Figs. 4 / 6), the path in the xy plane
//! (Figs. 5 / 7), and the planned pressures and pressure rates with their limits.

use std::path::{Path, PathBuf};

use anyhow::Context;
use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::SimulationResult;

use super::runs::Executed;
use crate::plot::{HLine, Panel, Series, Style, write_figure};

/// Write the figures into `dir` (each as SVG and PNG); returns the files written.
pub fn write_plots(
    dir: &Path,
    name: &str,
    traj: &Trajectory,
    executed: &Executed,
    arm: &dyn RobotModel,
    waypoints: &[[f64; 3]],
    paper_duration: f64,
) -> anyhow::Result<Vec<PathBuf>> {
    let (runs, step) = (&executed.runs, &executed.step);
    let mut files = Vec::new();
    let series_of = |r: &SimulationResult, axis: usize| -> Vec<(f64, f64)> {
        r.series
            .t
            .iter()
            .zip(r.series.tip.iter())
            .map(|(&t, p)| (t, p[axis]))
            .collect()
    };
    // Figs. 4 / 6: x, y, z against time.
    let mut panels = Vec::new();
    for (axis, an) in ["x", "y", "z"].iter().enumerate() {
        let planned: Vec<(f64, f64)> = traj
            .t
            .iter()
            .zip(&traj.tip)
            .map(|(&t, p)| (t, p[axis]))
            .collect();
        panels.push(Panel {
            title: format!(
                "{name}: tip {an} against time (planned {:.2} s; paper {:.1} s)",
                traj.duration(),
                paper_duration
            ),
            x_label: "t [s]".into(),
            y_label: format!("{an} [m]"),
            series: vec![
                Series {
                    label: "planned reference".into(),
                    points: planned,
                    color: 0,
                    style: Style::Dashed,
                },
                Series {
                    label: "tracked, nominal".into(),
                    points: series_of(&runs[0].result, axis),
                    color: 1,
                    style: Style::Solid,
                },
                Series {
                    label: "tracked, hardware-like".into(),
                    points: series_of(&runs[1].result, axis),
                    color: 2,
                    style: Style::Solid,
                },
                Series {
                    label: "step input".into(),
                    points: series_of(step, axis),
                    color: 3,
                    style: Style::Solid,
                },
            ],
            ..Panel::default()
        });
    }
    files.extend(write_figure(&dir.join("tip_vs_time"), &panels, 1000, 320)?);
    // Figs. 5 / 7: the path in the xy plane.
    let xy = |r: &SimulationResult| -> Vec<(f64, f64)> {
        r.series.tip.iter().map(|p| (p[0], p[1])).collect()
    };
    let planned_xy: Vec<(f64, f64)> = traj.tip.iter().map(|p| (p[0], p[1])).collect();
    let panel = Panel {
        title: format!("{name}: path in the xy plane (dot: start, triangle: end)"),
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series: vec![
            Series {
                label: "planned reference".into(),
                points: planned_xy,
                color: 0,
                style: Style::Dashed,
            },
            Series {
                label: "tracked, nominal".into(),
                points: xy(&runs[0].result),
                color: 1,
                style: Style::Solid,
            },
            Series {
                label: "tracked, hardware-like".into(),
                points: xy(&runs[1].result),
                color: 2,
                style: Style::Solid,
            },
            Series {
                label: "step input".into(),
                points: xy(step),
                color: 3,
                style: Style::Solid,
            },
            Series {
                label: "way points".into(),
                points: waypoints.iter().map(|p| (p[0], p[1])).collect(),
                color: 4,
                style: Style::Points,
            },
        ],
        start_end_markers: true,
        equal_axes: true,
        legend_lower_right: true,
        ..Panel::default()
    };
    files.extend(write_figure(&dir.join("path_xy"), &[panel], 800, 760)?);
    // Pressures and p_dot against time, with the limits.
    let act = arm
        .actuation()
        .context("the robot has no pressure actuation")?;
    let chambers = act.chambers();
    let p_max = chambers
        .iter()
        .map(|c| c.p_max)
        .fold(f64::NEG_INFINITY, f64::max);
    let p_min = chambers
        .iter()
        .map(|c| c.p_min)
        .fold(f64::INFINITY, f64::min);
    let mut pp = Vec::new();
    let mut pd = Vec::new();
    for j in 0..3 {
        let mut sp = Vec::new();
        let mut sd = Vec::new();
        for (ci, c) in chambers.iter().enumerate() {
            if c.coord / 2 != j {
                continue;
            }
            sp.push(Series {
                label: c.name.clone(),
                points: traj
                    .t
                    .iter()
                    .zip(&traj.pressures)
                    .map(|(&t, p)| (t, p[ci] / 1e3))
                    .collect(),
                color: ci % 4,
                style: Style::Solid,
            });
            sd.push(Series {
                label: c.name.clone(),
                points: traj
                    .t
                    .iter()
                    .zip(&traj.p_dot)
                    .map(|(&t, p)| (t, p[ci] / 1e3))
                    .collect(),
                color: ci % 4,
                style: Style::Solid,
            });
        }
        pp.push(Panel {
            title: format!("joint {j}: planned chamber pressures"),
            x_label: "t [s]".into(),
            y_label: "p [kPa]".into(),
            series: sp,
            hlines: vec![
                HLine {
                    label: "p_max".into(),
                    y: p_max / 1e3,
                },
                HLine {
                    label: "p_min".into(),
                    y: p_min / 1e3,
                },
            ],
            ..Panel::default()
        });
        let tau_p = chambers
            .iter()
            .filter(|c| c.coord / 2 == j)
            .map(|c| c.tau_p)
            .fold(f64::INFINITY, f64::min);
        pd.push(Panel {
            title: format!("joint {j}: planned pressure rates (lag bound |p_dot| <= (p_max - p_min)/tau_p envelope)"),
            x_label: "t [s]".into(),
            y_label: "p_dot [kPa/s]".into(),
            series: sd,
            hlines: vec![
                HLine { label: "envelope".into(), y: (p_max - p_min) / tau_p / 1e3 },
                HLine { label: "-envelope".into(), y: -(p_max - p_min) / tau_p / 1e3 },
            ],
            ..Panel::default()
        });
    }
    files.extend(write_figure(&dir.join("pressures"), &pp, 1000, 300)?);
    files.extend(write_figure(&dir.join("pressure_rates"), &pd, 1000, 300)?);
    Ok(files)
}

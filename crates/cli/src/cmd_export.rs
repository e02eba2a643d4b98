//! `softplan export`: a plan (its trajectory JSON) or a simulation (`simulation.json`) as a
//! rosbag2 MCAP bag, a JointTrajectory YAML message or FollowJointTrajectory goal, or an NPZ
//! archive (docs/interop.md).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use softplan_interop::{BagContents, JointSeries, NpzWriter, PressureSeries, Time};
use softplan_planner::Trajectory;
use softplan_sim::SimulationResult;

use crate::{files, output, robot};

/// What `softplan export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// A rosbag2 bag (a directory: metadata.yaml and one MCAP file, CDR messages).
    Rosbag,
    /// One trajectory_msgs/msg/JointTrajectory as YAML (`ros2 topic pub`).
    Yaml,
    /// A control_msgs/action/FollowJointTrajectory goal as YAML (`ros2 action send_goal`).
    GoalYaml,
    /// numpy's NPZ: one array per field, units in the names.
    Npz,
}

/// Arguments of `softplan export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A plan directory (its trajectory.json), a simulation directory (its simulation.json), or
    /// one of those files (any trajectory JSON the planner writes).
    pub input: PathBuf,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Output path (a directory for `rosbag`); default in the input's directory: `rosbag/`,
    /// `joint_trajectory.yaml`, `follow_joint_trajectory_goal.yaml`, `trajectory.npz` or
    /// `simulation.npz`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Resample the plan's joint trajectory at this rate [Hz] (quintic Hermite, as
    /// `softplan plan` resamples); default: the planner's knots.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Rate of the pressure references of a plan's bag [Hz] (one message per control tick).
    #[arg(long, default_value_t = 200.0)]
    pub control_rate_hz: f64,
    /// Bag time of t = 0 [ns since the Unix epoch]; the JointTrajectory's header.stamp.
    #[arg(long, default_value_t = 0)]
    pub start_time_ns: u64,
    /// `header.frame_id` of the JointTrajectory / JointState messages.
    #[arg(long, default_value = "")]
    pub frame_id: String,
    /// Robot description of the plan (default: the shipped robots/bellows_arm.toml); used to
    /// resample, and must be the robot the plan was made for.
    #[arg(long)]
    pub robot: Option<PathBuf>,
}

enum Input {
    Plan(Box<Trajectory>),
    Simulation(Box<SimulationResult>),
}

fn load_input(path: &Path) -> anyhow::Result<(Input, PathBuf, PathBuf)> {
    let (file, dir) = if path.is_dir() {
        let plan = path.join("trajectory.json");
        let sim = path.join("simulation.json");
        if plan.is_file() {
            (plan, path.to_path_buf())
        } else if sim.is_file() {
            (sim, path.to_path_buf())
        } else {
            bail!(
                "{}: neither trajectory.json (a plan) nor simulation.json (a simulation) is in this directory",
                path.display()
            );
        }
    } else {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        (path.to_path_buf(), dir)
    };
    let text =
        std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", file.display()))?;
    let input = if value.get("schema_version").is_some() {
        Input::Plan(Box::new(Trajectory::from_json_str(
            &text,
            &file.display().to_string(),
        )?))
    } else if value.get("series").is_some() && value.get("settings").is_some() {
        Input::Simulation(Box::new(serde_json::from_value(value).with_context(
            || format!("parsing the simulation result {}", file.display()),
        )?))
    } else {
        bail!(
            "{}: not a planner trajectory (no `schema_version`) nor a simulation result (no `series` and `settings`)",
            file.display()
        );
    };
    Ok((input, file, dir))
}

fn rows(r: &softplan_sim::Rows) -> Vec<Vec<f64>> {
    r.iter().map(<[f64]>::to_vec).collect()
}

/// Run `softplan export`.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let (input, file, dir) = load_input(&a.input)?;
    match input {
        Input::Plan(traj) => export_plan(&a, &traj, &file, &dir),
        Input::Simulation(sim) => export_simulation(&a, &sim, &file, &dir),
    }
}

fn metadata(kind: &str, source: &Path, robot: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert(
        "writer".to_string(),
        concat!("softplan ", env!("CARGO_PKG_VERSION")).to_string(),
    );
    m.insert("kind".to_string(), kind.to_string());
    m.insert("source".to_string(), source.display().to_string());
    m.insert("robot".to_string(), robot.to_string());
    m
}

fn export_plan(a: &ExportArgs, knots: &Trajectory, file: &Path, dir: &Path) -> anyhow::Result<()> {
    let model = robot::load(a.robot.as_deref(), None)?;
    if knots.robot != model.name() {
        bail!(
            "{} was planned for robot `{}`, not `{}` (give its description with --robot)",
            file.display(),
            knots.robot,
            model.name()
        );
    }
    let resampled;
    let traj = match a.rate_hz {
        Some(r) => {
            resampled = knots.resample(model.as_ref(), r)?;
            &resampled
        }
        None => knots,
    };
    let series = JointSeries {
        names: &traj.coordinates,
        t: &traj.t,
        q: &traj.q,
        qd: Some(&traj.qd),
        qdd: Some(&traj.qdd),
    };
    let stamp = Time::from_nanos(i64::try_from(a.start_time_ns).unwrap_or(i64::MAX))?;
    let (out, what) = match a.format {
        ExportFormat::Rosbag => {
            let control = knots.resample(model.as_ref(), a.control_rate_hz)?;
            let mut meta = metadata("plan", file, &traj.robot);
            if let Some(s) = &traj.summary {
                meta.insert("rate_limit".into(), serde_json::to_string(&s.rate_limit)?);
            }
            meta.insert("control_rate_hz".into(), a.control_rate_hz.to_string());
            meta.insert(
                "trajectory_sampling".into(),
                match a.rate_hz {
                    Some(r) => format!("resampled at {r} Hz"),
                    None => "knots".into(),
                },
            );
            let out = a.out.clone().unwrap_or_else(|| dir.join("rosbag"));
            softplan_interop::write_bag(
                &out,
                &BagContents {
                    start_ns: a.start_time_ns,
                    frame_id: a.frame_id.clone(),
                    trajectory: Some(series),
                    pressure_reference: Some(PressureSeries {
                        chambers: &control.chambers,
                        t: &control.t,
                        p: &control.pressures,
                    }),
                    metadata: meta,
                    ..BagContents::default()
                },
            )?;
            (
                out,
                format!(
                    "rosbag2 bag: {} {} (1 message, {} points), {} {} ({} messages at {} Hz)",
                    softplan_interop::TOPIC_JOINT_TRAJECTORY,
                    softplan_interop::MessageType::JointTrajectory.name(),
                    traj.len(),
                    softplan_interop::TOPIC_PRESSURE_REFERENCE,
                    softplan_interop::MessageType::Float64MultiArray.name(),
                    control.len(),
                    a.control_rate_hz
                ),
            )
        }
        ExportFormat::Yaml | ExportFormat::GoalYaml => {
            let m = softplan_interop::joint_trajectory_message(&series, stamp, &a.frame_id)?;
            let (name, text, what) = if a.format == ExportFormat::Yaml {
                (
                    "joint_trajectory.yaml",
                    softplan_interop::joint_trajectory_yaml(&m),
                    "trajectory_msgs/msg/JointTrajectory",
                )
            } else {
                (
                    "follow_joint_trajectory_goal.yaml",
                    softplan_interop::follow_joint_trajectory_goal_yaml(&m),
                    "control_msgs/action/FollowJointTrajectory goal",
                )
            };
            let out = a.out.clone().unwrap_or_else(|| dir.join(name));
            files::write_text(&out, &text)?;
            (out, format!("{what} YAML ({} points)", m.points.len()))
        }
        ExportFormat::Npz => {
            let mut z = NpzWriter::new();
            let n = traj.len();
            let (nq, nc) = (traj.coordinates.len(), traj.chambers.len());
            let flat = |r: &[Vec<f64>]| r.concat();
            z.add_f64("t_s", &[n], &traj.t)?;
            z.add_f64("q_rad", &[n, nq], &flat(&traj.q))?;
            z.add_f64("qd_rad_s", &[n, nq], &flat(&traj.qd))?;
            z.add_f64("qdd_rad_s2", &[n, nq], &flat(&traj.qdd))?;
            z.add_f64("pressure_pa", &[n, nc], &flat(&traj.pressures))?;
            z.add_f64("p_dot_pa_s", &[n, nc], &flat(&traj.p_dot))?;
            let tip: Vec<f64> = traj.tip.iter().flatten().copied().collect();
            z.add_f64("tip_m", &[n, 3], &tip)?;
            z.add_strings("coordinates", &traj.coordinates)?;
            z.add_strings("chambers", &traj.chambers)?;
            let out = a.out.clone().unwrap_or_else(|| dir.join("trajectory.npz"));
            z.write(&out)?;
            (out, format!("NPZ ({n} samples, 9 arrays)"))
        }
    };
    output::line(format!("wrote {} ({what})", out.display()))
}

fn export_simulation(
    a: &ExportArgs,
    sim: &SimulationResult,
    file: &Path,
    dir: &Path,
) -> anyhow::Result<()> {
    if a.rate_hz.is_some() {
        bail!("--rate-hz resamples a plan; a simulation is exported at its recorded samples");
    }
    let s = &sim.series;
    let (q, qd) = (rows(&s.q), rows(&s.qd));
    let (p, p_ref) = (rows(&s.pressures), rows(&s.reference_pressures));
    let (out, what) = match a.format {
        ExportFormat::Rosbag => {
            let out = a.out.clone().unwrap_or_else(|| dir.join("rosbag"));
            let mut meta = metadata("simulation", file, &sim.robot);
            meta.insert("valve_model".into(), sim.valve_model.clone());
            softplan_interop::write_bag(
                &out,
                &BagContents {
                    start_ns: a.start_time_ns,
                    frame_id: a.frame_id.clone(),
                    joint_states: Some(JointSeries {
                        names: &sim.coordinates,
                        t: &s.t,
                        q: &q,
                        qd: Some(&qd),
                        qdd: None,
                    }),
                    pressure_reference: Some(PressureSeries {
                        chambers: &sim.chambers,
                        t: &s.t,
                        p: &p_ref,
                    }),
                    chamber_pressure: Some(PressureSeries {
                        chambers: &sim.chambers,
                        t: &s.t,
                        p: &p,
                    }),
                    metadata: meta,
                    ..BagContents::default()
                },
            )?;
            (
                out,
                format!(
                    "rosbag2 bag: {} sensor_msgs/msg/JointState, {} and {} std_msgs/msg/Float64MultiArray, {} messages each",
                    softplan_interop::TOPIC_JOINT_STATES,
                    softplan_interop::TOPIC_PRESSURE_REFERENCE,
                    softplan_interop::TOPIC_CHAMBER_PRESSURE,
                    s.len()
                ),
            )
        }
        ExportFormat::Yaml | ExportFormat::GoalYaml => bail!(
            "{}: a simulation has no planned JointTrajectory; export the plan it ran (or --format rosbag / npz)",
            file.display()
        ),
        ExportFormat::Npz => {
            let mut z = NpzWriter::new();
            let n = s.len();
            let (nq, nc) = (sim.coordinates.len(), sim.chambers.len());
            let cmd = match sim.command_kind {
                softplan_sim::CommandKind::PressureCommand => "valve_command_pa",
                softplan_sim::CommandKind::PwmDuty => "valve_command_duty",
            };
            let flat = |r: &softplan_sim::Rows| rows(r).concat();
            z.add_f64("t_s", &[n], &s.t)?;
            z.add_f64("q_rad", &[n, nq], &flat(&s.q))?;
            z.add_f64("qd_rad_s", &[n, nq], &flat(&s.qd))?;
            z.add_f64("reference_q_rad", &[n, nq], &flat(&s.reference_q))?;
            z.add_f64("pressure_pa", &[n, nc], &flat(&s.pressures))?;
            z.add_f64(
                "reference_pressure_pa",
                &[n, nc],
                &flat(&s.reference_pressures),
            )?;
            z.add_f64(cmd, &[n, nc], &flat(&s.valve_commands))?;
            z.add_f64("tip_m", &[n, 3], &flat(&s.tip))?;
            z.add_f64("reference_tip_m", &[n, 3], &flat(&s.reference_tip))?;
            z.add_strings("coordinates", &sim.coordinates)?;
            z.add_strings("chambers", &sim.chambers)?;
            let out = a.out.clone().unwrap_or_else(|| dir.join("simulation.npz"));
            z.write(&out)?;
            (out, format!("NPZ ({n} samples, 11 arrays)"))
        }
    };
    output::line(format!("wrote {} ({what})", out.display()))
}

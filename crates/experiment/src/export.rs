//! Exports: a plan (its trajectory) or a simulation result mapped onto the formats other tools
//! read, through `softplan-interop`: a rosbag2 MCAP bag, a JointTrajectory YAML message or
//! FollowJointTrajectory goal, or an NPZ archive (docs/interop.md). A new format is one
//! [`ExportFormat`] variant and its two mappings here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;
use softplan_interop::{BagContents, JointSeries, MessageType, NpzWriter, PressureSeries, Time};
use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::{CommandKind, Rows, SimulationResult};

use crate::error::{ExperimentError, to_json};
use crate::layout::{SIMULATION_JSON, TRAJECTORY_JSON, write_text};

/// What an export writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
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

impl ExportFormat {
    /// Every format, by its name.
    pub const ALL: [(&'static str, ExportFormat); 4] = [
        ("rosbag", ExportFormat::Rosbag),
        ("yaml", ExportFormat::Yaml),
        ("goal-yaml", ExportFormat::GoalYaml),
        ("npz", ExportFormat::Npz),
    ];

    /// Its name (`rosbag`, `yaml`, `goal-yaml`, `npz`).
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map_or("?", |(n, _)| n)
    }

    /// The file (or bag directory) an export of `source` writes by default, beside its input.
    pub fn default_name(self, source: &ExportSource) -> &'static str {
        match (self, source) {
            (ExportFormat::Rosbag, _) => "rosbag",
            (ExportFormat::Yaml, _) => "joint_trajectory.yaml",
            (ExportFormat::GoalYaml, _) => "follow_joint_trajectory_goal.yaml",
            (ExportFormat::Npz, ExportSource::Plan(_)) => "trajectory.npz",
            (ExportFormat::Npz, ExportSource::Simulation(_)) => "simulation.npz",
        }
    }
}

impl std::str::FromStr for ExportFormat {
    type Err = ExperimentError;
    fn from_str(s: &str) -> Result<Self, ExperimentError> {
        Self::ALL
            .iter()
            .find(|(n, _)| *n == s)
            .map(|(_, f)| *f)
            .ok_or_else(|| {
                ExperimentError::invalid(
                    "format",
                    s,
                    "must be `rosbag`, `yaml`, `goal-yaml` or `npz`",
                )
            })
    }
}

impl std::fmt::Display for ExportFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What is exported.
#[derive(Clone, Debug)]
pub enum ExportSource {
    /// A plan: the planner's trajectory (its knots).
    Plan(Box<Trajectory>),
    /// A simulation: its recorded samples.
    Simulation(Box<SimulationResult>),
}

/// An export's input as read from disk: the source, the file it came from and the directory
/// its default outputs go to.
#[derive(Clone, Debug)]
pub struct ExportInput {
    /// What was read.
    pub source: ExportSource,
    /// The file.
    pub file: PathBuf,
    /// The directory of default outputs (the input directory, or the file's).
    pub dir: PathBuf,
}

/// Read an export's input: a plan directory (its `trajectory.json`), a simulation directory (its
/// `simulation.json`), or one of those files (any trajectory JSON the planner writes).
pub fn read_export_input(path: &Path) -> Result<ExportInput, ExperimentError> {
    let (file, dir) = if path.is_dir() {
        let plan = path.join(TRAJECTORY_JSON);
        let sim = path.join(SIMULATION_JSON);
        if plan.is_file() {
            (plan, path.to_path_buf())
        } else if sim.is_file() {
            (sim, path.to_path_buf())
        } else {
            return Err(ExperimentError::bad_input(
                path,
                "neither trajectory.json (a plan) nor simulation.json (a simulation) is in this directory",
            ));
        }
    } else {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        (path.to_path_buf(), dir)
    };
    let text = std::fs::read_to_string(&file).map_err(|source| ExperimentError::Read {
        path: file.clone(),
        source,
    })?;
    Ok(ExportInput {
        source: parse_export_source(&text, &file)?,
        file,
        dir,
    })
}

/// Parse a planner trajectory (it has a `schema_version`) or a simulation result (it has
/// `series` and `settings`) from JSON text; `file` names it in errors.
pub fn parse_export_source(text: &str, file: &Path) -> Result<ExportSource, ExperimentError> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| ExperimentError::bad_input(file, format!("not JSON: {e}")))?;
    if value.get("schema_version").is_some() {
        Ok(ExportSource::Plan(Box::new(Trajectory::from_json_str(
            text,
            &file.display().to_string(),
        )?)))
    } else if value.get("series").is_some() && value.get("settings").is_some() {
        let r: SimulationResult = serde_json::from_value(value).map_err(|e| {
            ExperimentError::bad_input(file, format!("parsing the simulation result: {e}"))
        })?;
        Ok(ExportSource::Simulation(Box::new(r)))
    } else {
        Err(ExperimentError::bad_input(
            file,
            "not a planner trajectory (no `schema_version`) nor a simulation result (no `series` and `settings`)",
        ))
    }
}

/// How an export samples and stamps its messages.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportOptions {
    /// Resample a plan's joint trajectory at this rate \[Hz\] (quintic Hermite); `None`: the
    /// planner's knots. A simulation is exported at its recorded samples.
    pub rate_hz: Option<f64>,
    /// Rate of the pressure references of a plan's bag \[Hz\] (one message per control tick).
    pub control_rate_hz: f64,
    /// Bag time of `t = 0` \[ns since the Unix epoch\]; the JointTrajectory's `header.stamp`.
    pub start_time_ns: u64,
    /// `header.frame_id` of the JointTrajectory / JointState messages.
    pub frame_id: String,
    /// What the export came from, recorded in a bag's metadata (`source`).
    pub source: String,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            rate_hz: None,
            control_rate_hz: 200.0,
            start_time_ns: 0,
            frame_id: String::new(),
            source: String::new(),
        }
    }
}

/// What an export wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Exported {
    /// The file or bag directory.
    pub path: PathBuf,
    /// What it holds (`rosbag2 bag: /joint_trajectory ...`).
    pub description: String,
}

/// Export `source` as `format` to `out`. A plan needs the robot `model` it was planned for (it
/// is resampled with it); a simulation needs none.
pub fn export(
    source: &ExportSource,
    format: ExportFormat,
    out: &Path,
    options: &ExportOptions,
    model: Option<&dyn RobotModel>,
) -> Result<Exported, ExperimentError> {
    let description = match (source, model) {
        (ExportSource::Plan(traj), Some(model)) => export_plan(model, traj, format, out, options)?,
        (ExportSource::Plan(_), None) => {
            return Err(ExperimentError::bad_input(
                &options.source,
                "a plan is exported with the robot model it was planned for: give it",
            ));
        }
        (ExportSource::Simulation(sim), _) => export_simulation(sim, format, out, options)?,
    };
    Ok(Exported {
        path: out.to_path_buf(),
        description,
    })
}

fn metadata(kind: &str, source: &str, robot: &str) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert(
        "writer".to_string(),
        concat!("softplan ", env!("CARGO_PKG_VERSION")).to_string(),
    );
    m.insert("kind".to_string(), kind.to_string());
    m.insert("source".to_string(), source.to_string());
    m.insert("robot".to_string(), robot.to_string());
    m
}

fn export_plan(
    model: &dyn RobotModel,
    knots: &Trajectory,
    format: ExportFormat,
    out: &Path,
    o: &ExportOptions,
) -> Result<String, ExperimentError> {
    if knots.robot != model.name() {
        return Err(ExperimentError::bad_input(
            &o.source,
            format!(
                "was planned for robot `{}`, not `{}` (give its description with --robot)",
                knots.robot,
                model.name()
            ),
        ));
    }
    let resampled;
    let traj = match o.rate_hz {
        Some(r) => {
            resampled = knots.resample(model, r)?;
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
    let stamp = Time::from_nanos(i64::try_from(o.start_time_ns).unwrap_or(i64::MAX))?;
    match format {
        ExportFormat::Rosbag => plan_bag(model, knots, traj, series, out, o),
        ExportFormat::Yaml | ExportFormat::GoalYaml => {
            let m = softplan_interop::joint_trajectory_message(&series, stamp, &o.frame_id)?;
            let (text, what) = if format == ExportFormat::Yaml {
                (
                    softplan_interop::joint_trajectory_yaml(&m),
                    "trajectory_msgs/msg/JointTrajectory",
                )
            } else {
                (
                    softplan_interop::follow_joint_trajectory_goal_yaml(&m),
                    "control_msgs/action/FollowJointTrajectory goal",
                )
            };
            write_text(out, &text)?;
            Ok(format!("{what} YAML ({} points)", m.points.len()))
        }
        ExportFormat::Npz => plan_npz(traj, out),
    }
}

/// A plan's bag: its joint trajectory (knots or resampled) as one JointTrajectory message and
/// the pressure references at the control rate, one message per tick.
fn plan_bag(
    model: &dyn RobotModel,
    knots: &Trajectory,
    traj: &Trajectory,
    series: JointSeries<'_>,
    out: &Path,
    o: &ExportOptions,
) -> Result<String, ExperimentError> {
    let control = knots.resample(model, o.control_rate_hz)?;
    let mut meta = metadata("plan", &o.source, &traj.robot);
    if let Some(s) = &traj.summary {
        meta.insert("rate_limit".into(), to_json(&s.rate_limit, "rate_limit")?);
    }
    meta.insert("control_rate_hz".into(), o.control_rate_hz.to_string());
    meta.insert(
        "trajectory_sampling".into(),
        match o.rate_hz {
            Some(r) => format!("resampled at {r} Hz"),
            None => "knots".into(),
        },
    );
    softplan_interop::write_bag(
        out,
        &BagContents {
            start_ns: o.start_time_ns,
            frame_id: o.frame_id.clone(),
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
    Ok(format!(
        "rosbag2 bag: {} {} (1 message, {} points), {} {} ({} messages at {} Hz)",
        softplan_interop::TOPIC_JOINT_TRAJECTORY,
        MessageType::JointTrajectory.name(),
        traj.len(),
        softplan_interop::TOPIC_PRESSURE_REFERENCE,
        MessageType::Float64MultiArray.name(),
        control.len(),
        o.control_rate_hz
    ))
}

/// A plan's arrays as NPZ: times, angles and derivatives, pressures and rates, tips, names.
fn plan_npz(traj: &Trajectory, out: &Path) -> Result<String, ExperimentError> {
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
    z.write(out)?;
    Ok(format!("NPZ ({n} samples, 9 arrays)"))
}

fn rows(r: &Rows) -> Vec<Vec<f64>> {
    r.iter().map(<[f64]>::to_vec).collect()
}

fn export_simulation(
    sim: &SimulationResult,
    format: ExportFormat,
    out: &Path,
    o: &ExportOptions,
) -> Result<String, ExperimentError> {
    if o.rate_hz.is_some() {
        return Err(ExperimentError::invalid(
            "rate_hz",
            o.rate_hz.unwrap_or_default(),
            "resamples a plan; a simulation is exported at its recorded samples",
        ));
    }
    let s = &sim.series;
    match format {
        ExportFormat::Rosbag => {
            let (q, qd) = (rows(&s.q), rows(&s.qd));
            let (p, p_ref) = (rows(&s.pressures), rows(&s.reference_pressures));
            let mut meta = metadata("simulation", &o.source, &sim.robot);
            meta.insert("valve_model".into(), sim.valve_model.clone());
            softplan_interop::write_bag(
                out,
                &BagContents {
                    start_ns: o.start_time_ns,
                    frame_id: o.frame_id.clone(),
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
            Ok(format!(
                "rosbag2 bag: {} sensor_msgs/msg/JointState, {} and {} std_msgs/msg/Float64MultiArray, {} messages each",
                softplan_interop::TOPIC_JOINT_STATES,
                softplan_interop::TOPIC_PRESSURE_REFERENCE,
                softplan_interop::TOPIC_CHAMBER_PRESSURE,
                s.len()
            ))
        }
        ExportFormat::Yaml | ExportFormat::GoalYaml => Err(ExperimentError::bad_input(
            &o.source,
            "a simulation has no planned JointTrajectory; export the plan it ran (or --format rosbag / npz)",
        )),
        ExportFormat::Npz => {
            let mut z = NpzWriter::new();
            let n = s.len();
            let (nq, nc) = (sim.coordinates.len(), sim.chambers.len());
            let cmd = match sim.command_kind {
                CommandKind::PressureCommand => "valve_command_pa",
                CommandKind::PwmDuty => "valve_command_duty",
            };
            let flat = |r: &Rows| rows(r).concat();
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
            z.write(out)?;
            Ok(format!("NPZ ({n} samples, 11 arrays)"))
        }
    }
}

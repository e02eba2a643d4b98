//! What `softplan view` reads: a robot file, or a directory that `softplan plan`, `simulate` or
//! `experiment` wrote, told apart by the files in it; and the scene of each. Data files are read
//! with the planner's and the simulator's own readers, and checked against the robot given
//! (name, coordinates, chambers).

use std::path::{Path, PathBuf};

use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::SimulationResult;

use crate::camera::CameraSpec;
use crate::error::ViewError;
use crate::motion::Motion;
use crate::scene::{Scene, SceneBuilder, ViewSettings};

/// The file of an experiment's targets (goal or way points), as `softplan experiment` writes it.
pub const TARGETS_FILE: &str = "targets.json";

/// The runs of an experiment directory that come first, in this order; any other
/// sub-directory holding a `simulation.json` follows in name order.
const RUN_ORDER: [&str; 7] = [
    "nominal",
    "hardware_like",
    "mpc_nominal",
    "mpc_hardware_like",
    "nominal_pid_only",
    "hardware_like_pid_only",
    "step_baseline",
];

/// What a path holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Input {
    /// A robot description (`.toml` soft arm or `.urdf` rigid chain).
    Robot(PathBuf),
    /// `softplan plan --out DIR`: `trajectory.json` (or `trajectory.csv`).
    Plan(PathBuf),
    /// `softplan simulate --out DIR`: `simulation.json`.
    Simulation(PathBuf),
    /// `softplan experiment --out DIR`: `trajectory.json` and sub-directories with
    /// `simulation.json` (nominal, hardware-like, `mpc_*`, ...).
    Experiment(PathBuf),
}

fn runs_in(dir: &Path) -> Result<Vec<(String, PathBuf)>, ViewError> {
    let mut found = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| ViewError::io("list", dir, e))?;
    for e in entries {
        let e = e.map_err(|e| ViewError::io("list", dir, e))?;
        let p = e.path().join("simulation.json");
        if p.is_file() {
            found.push((e.file_name().to_string_lossy().into_owned(), p));
        }
    }
    found.sort_by_key(|(name, _)| {
        (
            RUN_ORDER
                .iter()
                .position(|r| r == name)
                .unwrap_or(RUN_ORDER.len()),
            name.clone(),
        )
    });
    Ok(found)
}

impl Input {
    /// Tell what `path` is.
    pub fn classify(path: &Path) -> Result<Input, ViewError> {
        if path.is_file() {
            let ext = path.extension().map(|e| e.to_ascii_lowercase());
            return match ext.as_ref().and_then(|e| e.to_str()) {
                Some("toml" | "urdf") => Ok(Input::Robot(path.to_path_buf())),
                _ => Err(ViewError::NotAnInput {
                    path: path.to_path_buf(),
                    reason: "is a file but not a robot description (.toml or .urdf); give a robot file or a directory written by `softplan plan`, `simulate` or `experiment`".into(),
                }),
            };
        }
        if !path.is_dir() {
            return Err(ViewError::NotAnInput {
                path: path.to_path_buf(),
                reason: "does not exist".into(),
            });
        }
        let plan = path.join("trajectory.json").is_file();
        if plan && !runs_in(path)?.is_empty() {
            return Ok(Input::Experiment(path.to_path_buf()));
        }
        if path.join("simulation.json").is_file() {
            return Ok(Input::Simulation(path.to_path_buf()));
        }
        if plan || path.join("trajectory.csv").is_file() {
            return Ok(Input::Plan(path.to_path_buf()));
        }
        Err(ViewError::NotAnInput {
            path: path.to_path_buf(),
            reason: "holds none of trajectory.json, trajectory.csv, simulation.json (the files `softplan plan`, `simulate` or `experiment` write)".into(),
        })
    }

    /// The path.
    pub fn path(&self) -> &Path {
        match self {
            Input::Robot(p) | Input::Plan(p) | Input::Simulation(p) | Input::Experiment(p) => p,
        }
    }

    /// `robot`, `plan`, `simulation` or `experiment`.
    pub fn kind(&self) -> &'static str {
        match self {
            Input::Robot(_) => "robot",
            Input::Plan(_) => "plan",
            Input::Simulation(_) => "simulation",
            Input::Experiment(_) => "experiment",
        }
    }

    /// The scene of this input for `model` (for a robot file, the model loaded from it) at
    /// `q` (robot files only; default: zeros, the straight arm); `description` is the robot
    /// file's description when there is one (radii and names for the drawing).
    pub fn scene(
        &self,
        model: &dyn RobotModel,
        description: Option<&softplan_model::RobotDescription>,
        q: Option<&[f64]>,
        settings: &ViewSettings,
        camera: CameraSpec,
    ) -> Result<Scene, ViewError> {
        if q.is_some() && !matches!(self, Input::Robot(_)) {
            return Err(ViewError::setting(
                "q",
                "given",
                format!(
                    "a configuration is shown for a robot file only; {} is a {} directory",
                    self.path().display(),
                    self.kind()
                ),
            ));
        }
        let source = format!("{} ({})", self.path().display(), self.kind());
        let title = format!("softplan view of {}", model.name());
        let b = SceneBuilder::new(model, settings.clone(), title, source)
            .camera(camera)
            .description(description.cloned());
        let b = match self {
            Input::Robot(_) => {
                let zeros = vec![0.0; model.nq()];
                let q = q.unwrap_or(&zeros);
                let label = if q.iter().all(|x| *x == 0.0) {
                    "at rest, q = 0".to_string()
                } else {
                    format!("q = {}", softplan_model::serde_util::numbers(q))
                };
                let b = b.arm(label, Motion::at_rest(model, q)?);
                if model.actuation().is_some() {
                    b.note("Chamber colours: the static pressures that hold this configuration.")
                } else {
                    b
                }
            }
            Input::Plan(dir) => {
                let plan = read_plan(dir, model)?;
                let targets = read_targets(dir, Some(&plan))?;
                b.arm("plan", Motion::from_plan(model, &plan, settings.rate_hz)?)
                    .targets(targets)
            }
            Input::Simulation(dir) => {
                let path = dir.join("simulation.json");
                let r = read_simulation(&path, model)?;
                let s = &r.series;
                b.ghost(
                    "reference",
                    Motion::from_rows(&s.t, &s.reference_q, &s.reference_pressures),
                )
                .arm("simulation", Motion::from_rows(&s.t, &s.q, &s.pressures))
                .targets(read_targets(dir, None)?)
                .note(recorded_note(&r))
            }
            Input::Experiment(dir) => {
                let plan = read_plan(dir, model)?;
                let targets = read_targets(dir, Some(&plan))?;
                let mut b = b
                    .ghost("plan", Motion::from_plan(model, &plan, settings.rate_hz)?)
                    .targets(targets);
                let mut note = None;
                for (name, path) in runs_in(dir)? {
                    let r = read_simulation(&path, model)?;
                    note.get_or_insert_with(|| recorded_note(&r));
                    let s = &r.series;
                    b = b.arm(name, Motion::from_rows(&s.t, &s.q, &s.pressures));
                }
                match note {
                    Some(n) => b.note(n),
                    None => b,
                }
            }
        };
        b.note(match self {
            Input::Robot(_) | Input::Plan(_) => "",
            _ => "Tip error: the distance of the shown arm's tip to the ghost's tip at the same time.",
        })
        .build()
    }
}

fn recorded_note(r: &SimulationResult) -> String {
    let t = &r.series.t;
    let rate = if t.len() > 1 {
        (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]).max(1e-12)
    } else {
        0.0
    };
    format!(
        "Runs recorded at {rate:.0} Hz; arms drawn with the robot file's geometry at the recorded joint angles."
    )
}

/// Read a plan directory's trajectory (`trajectory.json`, else `trajectory.csv`) and check it
/// was made for `model`.
pub fn read_plan(dir: &Path, model: &dyn RobotModel) -> Result<Trajectory, ViewError> {
    let json = dir.join("trajectory.json");
    let (traj, path) = if json.is_file() {
        (Trajectory::read_json(&json)?, json)
    } else {
        let csv = dir.join("trajectory.csv");
        (
            softplan_planner::read_trajectory(&csv, None, model)?.trajectory,
            csv,
        )
    };
    if traj.robot != model.name() {
        return Err(ViewError::RobotMismatch {
            path,
            recorded: traj.robot,
            given: model.name().to_string(),
        });
    }
    Ok(traj)
}

/// Read a `simulation.json` and check it was made for `model`.
pub fn read_simulation(path: &Path, model: &dyn RobotModel) -> Result<SimulationResult, ViewError> {
    let text = std::fs::read_to_string(path).map_err(|e| ViewError::io("read", path, e))?;
    let r: SimulationResult = serde_json::from_str(&text).map_err(|e| ViewError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if r.robot != model.name() {
        return Err(ViewError::RobotMismatch {
            path: path.to_path_buf(),
            recorded: r.robot,
            given: model.name().to_string(),
        });
    }
    let nc = model.actuation().map_or(0, |a| a.num_chambers());
    for (what, width, expected) in [
        ("q", r.series.q.width(), model.nq()),
        ("pressures", r.series.pressures.width(), nc),
        ("reference_q", r.series.reference_q.width(), model.nq()),
    ] {
        if !r.series.is_empty() && width != expected {
            return Err(ViewError::Width {
                path: path.to_path_buf(),
                what,
                expected,
                got: width,
                robot: model.name().to_string(),
            });
        }
    }
    Ok(r)
}

/// The targets of a directory: its `targets.json` (`{"targets": [[x, y, z], ..]}`), else the
/// plan's goal.
pub fn read_targets(dir: &Path, plan: Option<&Trajectory>) -> Result<Vec<[f64; 3]>, ViewError> {
    let path = dir.join(TARGETS_FILE);
    if path.is_file() {
        #[derive(serde::Deserialize)]
        struct Targets {
            #[serde(deserialize_with = "softplan_model::serde_util::vec_of_arrays")]
            targets: Vec<[f64; 3]>,
        }
        let text = std::fs::read_to_string(&path).map_err(|e| ViewError::io("read", &path, e))?;
        let t: Targets = serde_json::from_str(&text).map_err(|e| ViewError::Parse {
            path: path.clone(),
            message: format!("{e} (expected {{\"targets\": [[x, y, z], ..]}})"),
        })?;
        if t.targets.iter().flatten().any(|x| !x.is_finite()) {
            return Err(ViewError::Parse {
                path,
                message: "a target is not finite".into(),
            });
        }
        return Ok(t.targets);
    }
    Ok(plan
        .and_then(|p| p.summary.as_ref())
        .map(|s| vec![s.goal])
        .unwrap_or_default())
}

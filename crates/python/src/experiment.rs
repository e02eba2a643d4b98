//! The experiment library (`softplan-experiment`): the controller registry, simulations under a
//! controller chosen by name, the paper's experiments end to end, the solver comparison, the
//! planner-to-simulator bridge, trajectory inputs (bags included), exports and the output files.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use serde::Deserialize;
use serde_json::json;
use softplan_experiment::{
    Aim, ClosedLoopSpec, Controller, ControllerOptions, ExperimentSpec, ExportFormat,
    ExportOptions, InputFormat, MonteCarloSpec, Which, layout,
};
use softplan_mpc::MpcSettings;
use softplan_planner::{TaskFile, Trajectory};
use softplan_sim::{Reference, SimulationResult, SimulationSettings};

use crate::convert::{from_json, to_py};
use crate::errors;
use crate::robot::Robot;

fn trajectory(py: Python<'_>, json: &str) -> PyResult<Trajectory> {
    Trajectory::from_json_str(json, "<trajectory>").map_err(|e| errors::plan(py, e))
}

fn controller(py: Python<'_>, name: &str, mpc_settings_json: &str) -> PyResult<Controller> {
    let mpc: MpcSettings = from_json(py, mpc_settings_json, "mpc settings", "SimulationError")?;
    Controller::new(name, ControllerOptions { mpc }).map_err(|e| errors::experiment(py, e))
}

/// Every controller of the registry: `name`, `aliases`, `summary`, `needs_target`.
#[pyfunction]
pub fn controllers(py: Python<'_>) -> PyResult<PyObject> {
    let list: Vec<_> = softplan_experiment::controllers().collect();
    to_py(py, &list)
}

/// The simulator's controller settings (rates, joint and pressure PID, feedforward) of runs
/// with the registry's controller `name`, as a dict.
#[pyfunction]
pub fn controller_settings(py: Python<'_>, name: &str) -> PyResult<PyObject> {
    to_py(py, &controller(py, name, "{}")?.settings())
}

/// The simulator's reference of a planned trajectory (the planner's JSON), as a dict.
#[pyfunction]
pub fn reference_of(py: Python<'_>, trajectory_json: &str) -> PyResult<PyObject> {
    to_py(
        py,
        &softplan_experiment::reference(&trajectory(py, trajectory_json)?),
    )
}

/// Run the closed loop: `reference_json` is the simulator's `Reference`, `settings_json` the
/// `SimulationSettings` (omitted fields default), `controller` a registry name. A controller
/// that needs a target tracks `trajectory_json` (the planner's JSON) or steers to `goal`.
/// Returns the whole `SimulationResult`. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (robot, reference_json, settings_json, controller="pid", trajectory_json=None, goal=None, mpc_settings_json="{}"))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    robot: &Robot,
    reference_json: &str,
    settings_json: &str,
    controller: &str,
    trajectory_json: Option<&str>,
    goal: Option<Vec<[f64; 3]>>,
    mpc_settings_json: &str,
) -> PyResult<PyObject> {
    let reference: Reference = from_json(py, reference_json, "reference", "SimulationError")?;
    let settings = SimulationSettings::from_json_str(settings_json, "<simulation settings>")
        .map_err(|e| errors::sim(py, e))?;
    let chosen = self::controller(py, controller, mpc_settings_json)?;
    let plan = trajectory_json.map(|t| trajectory(py, t)).transpose()?;
    let model = Arc::clone(&robot.model);
    let result = py
        .allow_threads(move || {
            let aim = match (&plan, &goal) {
                (_, Some(points)) => Aim::Goal(points),
                (Some(t), None) => Aim::Track(t),
                (None, None) => Aim::Reference,
            };
            chosen.simulate(&model, &reference, &settings, &aim)
        })
        .map_err(|e| errors::experiment(py, e))?;
    to_py(py, &result)
}

/// What `experiment()` runs (the arguments of `softplan experiment`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// `line` or `circle`; else `task`.
    which: Option<String>,
    /// A task file (dict).
    task: Option<TaskFile>,
    solver: Option<String>,
    #[serde(default)]
    quick: bool,
    #[serde(default = "one")]
    seed: u64,
    /// `pid` (the default rows only) or `mpc` (also the replanner's rows).
    #[serde(default = "pid")]
    controller: String,
    #[serde(default)]
    mpc_settings: Option<serde_json::Value>,
    #[serde(default)]
    mpc_goal: bool,
    seeds: Option<usize>,
}

fn one() -> u64 {
    1
}

fn pid() -> String {
    "pid".into()
}

fn spec_of(py: Python<'_>, s: Spec) -> PyResult<ExperimentSpec> {
    let e = |e| errors::experiment(py, e);
    let mut spec = match (s.which.as_deref(), s.task) {
        (Some("line"), _) => ExperimentSpec::paper(Which::Line).map_err(e)?,
        (Some("circle"), _) => ExperimentSpec::paper(Which::Circle).map_err(e)?,
        (None, Some(task)) => ExperimentSpec::task(task),
        (w, _) => {
            return Err(errors::raise(
                py,
                "TaskError",
                &format!(
                    "unknown experiment `{}` (known: line, circle, or a Task)",
                    w.unwrap_or("")
                ),
                &[
                    ("field", Some("which".into())),
                    ("value", w.map(String::from)),
                ],
                "UnknownPreset",
            ));
        }
    };
    spec.solver = s.solver;
    spec.quick = s.quick;
    spec.seed = s.seed;
    let mpc_json = s
        .mpc_settings
        .map_or_else(|| "{}".to_string(), |v| v.to_string());
    let chosen = controller(py, &s.controller, &mpc_json)?;
    if chosen.info().needs_target {
        spec.closed_loop = Some(ClosedLoopSpec {
            controller: chosen,
            goal: s.mpc_goal,
        });
    }
    spec.monte_carlo = s
        .seeds
        .map(|n| MonteCarloSpec::of_experiment(n, spec.closed_loop.as_ref()));
    Ok(spec)
}

/// Run an experiment (`spec_json`: `which` or `task`, `solver`, `quick`, `seed`, `controller`,
/// `mpc_settings`, `mpc_goal`, `seeds`) as `softplan experiment` does. Returns `statistics`
/// (the JSON of `softplan experiment --json`), `planned` (`outcome`, `trajectory`), `targets`,
/// `executed` (the four runs and the step baseline), `closed_loop`, `baseline`. Releases the GIL.
#[pyfunction]
pub fn experiment(py: Python<'_>, robot: &Robot, spec_json: &str) -> PyResult<PyObject> {
    let spec = spec_of(py, from_json(py, spec_json, "experiment", "TaskError")?)?;
    let model = Arc::clone(&robot.model);
    let e = py
        .allow_threads(move || softplan_experiment::run(&model, &spec, &()))
        .map_err(|e| errors::experiment(py, e))?;
    to_py(py, &e)
}

/// Every backend (or those named) on one identical planning problem (a task-file dict), as
/// `softplan compare --json`: `problem`, `entries`, `timing`. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (robot, task_json, solvers=None, simulate=true))]
pub fn compare(
    py: Python<'_>,
    robot: &Robot,
    task_json: &str,
    solvers: Option<Vec<String>>,
    simulate: bool,
) -> PyResult<PyObject> {
    let task: TaskFile = from_json(py, task_json, "task", "TaskError")?;
    let model = Arc::clone(&robot.model);
    let c = py
        .allow_threads(move || {
            softplan_experiment::compare(&model, &task, solvers.as_deref(), simulate, &())
        })
        .map_err(|e| errors::experiment(py, e))?;
    to_py(py, &c)
}

/// Read a joint trajectory for `robot` as `softplan check` reads it: the planner's JSON, plain
/// JSON, CSV or a rosbag2 bag (a directory or `.mcap`; `topic` picks one). Returns
/// `{"trajectory", "format", "qd", "qdd", "ignored", "rate_limit"}`. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (robot, path, format=None, topic=None))]
pub fn read_trajectory(
    py: Python<'_>,
    robot: &Robot,
    path: PathBuf,
    format: Option<&str>,
    topic: Option<String>,
) -> PyResult<PyObject> {
    let format: Option<InputFormat> = format
        .map(str::parse)
        .transpose()
        .map_err(|e| errors::experiment(py, e))?;
    let model = Arc::clone(&robot.model);
    let input = py
        .allow_threads(move || {
            softplan_experiment::read_trajectory(&path, format, topic.as_deref(), model.as_ref())
        })
        .map_err(|e| errors::experiment(py, e))?;
    to_py(
        py,
        &json!({
            "trajectory": input.trajectory,
            "format": input.format,
            "qd": format!("{:?}", input.qd),
            "qdd": format!("{:?}", input.qdd),
            "ignored": input.ignored,
            "rate_limit": input.rate_limit,
        }),
    )
}

/// Export a plan (the planner's trajectory JSON) or a simulation result (its JSON) as `format`
/// (`rosbag`, `yaml`, `goal-yaml`, `npz`) to `path`, as `softplan export` does. A plan needs
/// its `robot`. Returns `{"path", "description"}`. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (source_json, format, path, robot=None, rate_hz=None, control_rate_hz=200.0, start_time_ns=0, frame_id="", source="<python>"))]
#[allow(clippy::too_many_arguments)]
pub fn export(
    py: Python<'_>,
    source_json: &str,
    format: &str,
    path: PathBuf,
    robot: Option<&Robot>,
    rate_hz: Option<f64>,
    control_rate_hz: f64,
    start_time_ns: u64,
    frame_id: &str,
    source: &str,
) -> PyResult<PyObject> {
    let e = |e| errors::experiment(py, e);
    let format: ExportFormat = format.parse().map_err(e)?;
    let what = softplan_experiment::parse_export_source(source_json, std::path::Path::new(source))
        .map_err(e)?;
    let options = ExportOptions {
        rate_hz,
        control_rate_hz,
        start_time_ns,
        frame_id: frame_id.to_string(),
        source: source.to_string(),
    };
    let model = robot.map(|r| Arc::clone(&r.model));
    let done = py
        .allow_threads(move || {
            softplan_experiment::export(&what, format, &path, &options, model.as_deref())
        })
        .map_err(e)?;
    to_py(py, &done)
}

/// Write a result's `simulation.json`, `statistics.json`, `statistics.csv` and `timeseries.csv`
/// into `dir` (as `softplan simulate` does); returns the paths.
#[pyfunction]
pub fn write_simulation_files(
    py: Python<'_>,
    result_json: &str,
    dir: PathBuf,
) -> PyResult<Vec<String>> {
    let r: SimulationResult = from_json(py, result_json, "simulation result", "SimulationError")?;
    let files = py
        .allow_threads(move || layout::write_simulation(&dir, &r))
        .map_err(|e| errors::experiment(py, e))?;
    Ok(files.iter().map(|p| p.display().to_string()).collect())
}

/// Write `text` to `path` atomically (the workspace's one file writer).
#[pyfunction]
pub fn write_text(py: Python<'_>, path: PathBuf, text: &str) -> PyResult<()> {
    layout::write_text(&path, text).map_err(|e| errors::experiment(py, e))
}

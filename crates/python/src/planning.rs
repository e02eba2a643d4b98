//! Tasks, the receding-horizon planner, trajectories, the feasibility checker, the solver
//! registry.

use std::sync::Arc;

use pyo3::prelude::*;
use serde_json::json;
use softplan_optim::Control;
use softplan_planner::{CheckSettings, Planner, StepRecord, TaskFile, Trajectory};

use crate::convert::{from_json, to_py};
use crate::errors;
use crate::robot::Robot;

fn task_file(py: Python<'_>, task_json: &str) -> PyResult<TaskFile> {
    from_json(py, task_json, "task", "TaskError")
}

fn trajectory(py: Python<'_>, json: &str) -> PyResult<Trajectory> {
    Trajectory::from_json_str(json, "<trajectory>").map_err(|e| errors::plan(py, e))
}

/// The names of the built-in task presets.
#[pyfunction]
pub fn task_presets() -> Vec<String> {
    softplan_planner::PRESETS
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// A built-in preset as a task-file dict.
#[pyfunction]
pub fn task_preset(py: Python<'_>, name: &str) -> PyResult<PyObject> {
    let f = softplan_planner::preset(name).map_err(|e| errors::plan(py, e))?;
    to_py(py, &f)
}

/// A task file from TOML text (as `softplan plan --task` reads it), as a dict.
#[pyfunction]
#[pyo3(signature = (text, source_name="<string>"))]
pub fn task_from_toml(py: Python<'_>, text: &str, source_name: &str) -> PyResult<PyObject> {
    let f = TaskFile::from_toml_str(text, source_name).map_err(|e| errors::plan(py, e))?;
    to_py(py, &f)
}

/// A task file (JSON of the dict) as TOML text.
#[pyfunction]
pub fn task_to_toml(py: Python<'_>, task_json: &str) -> PyResult<String> {
    task_file(py, task_json)?
        .to_toml()
        .map_err(|e| errors::plan(py, e))
}

/// Resolve a task for a robot: the start state (q, qd, p, tip) and the targets; raises for a bad
/// task, bad settings or an infeasible start.
#[pyfunction]
pub fn task_resolve(py: Python<'_>, robot: &Robot, task_json: &str) -> PyResult<PyObject> {
    let f = task_file(py, task_json)?;
    let m = robot.model.as_ref();
    let (start, task, _) = f.resolve(m).map_err(|e| errors::plan(py, e))?;
    let violations = start.violations(m);
    if !violations.is_empty() {
        return Err(errors::plan(
            py,
            softplan_planner::PlanError::InfeasibleStart { violations },
        ));
    }
    let targets: Vec<[f64; 3]> = match &task {
        softplan_planner::Task::Goal { goal } => vec![*goal],
        softplan_planner::Task::Waypoints(w) => w.points.clone(),
    };
    let kind = match task {
        softplan_planner::Task::Goal { .. } => "goal",
        softplan_planner::Task::Waypoints(_) => "waypoints",
    };
    to_py(
        py,
        &json!({"start": start, "targets": targets, "kind": kind}),
    )
}

/// Plan a task file (JSON) for `robot`, calling `observer(record: dict)` after each accepted
/// step (a falsy return other than None stops the plan; an exception stops it and is raised).
/// Returns `{"outcome": .., "trajectory": ..}` in the library's serde form. Releases the GIL
/// while solving (the observer takes it back for its call).
#[pyfunction]
#[pyo3(signature = (robot, task_json, observer=None))]
pub fn plan(
    py: Python<'_>,
    robot: &Robot,
    task_json: &str,
    observer: Option<PyObject>,
) -> PyResult<PyObject> {
    let f = task_file(py, task_json)?;
    let model = Arc::clone(&robot.model);
    let mut raised: Option<PyErr> = None;
    let result = py.allow_threads(|| {
        let m = model.as_ref();
        let (start, task, settings) = f.resolve(m)?;
        let planner = Planner::new(m, settings)?;
        // Every step takes the GIL back briefly: for the observer, and to let Ctrl-C stop a plan.
        let mut obs = |r: &StepRecord<'_>| -> Control {
            Python::with_gil(|py| {
                if let Err(e) = py.check_signals() {
                    raised = Some(e);
                    return Control::Stop;
                }
                let Some(cb) = &observer else {
                    return Control::Continue;
                };
                let record = json!({
                    "step": r.step,
                    "t_s": r.t_s,
                    "tip": r.tip,
                    "distance_m": r.distance_m,
                    "target": r.target.0,
                    "targets": r.target.1,
                    "max_steps": r.max_steps,
                    "iterations": r.report.iterations,
                    "cost": r.report.cost,
                    "status": r.report.status.to_string(),
                });
                let call = to_py(py, &record).and_then(|d| cb.call1(py, (d,)));
                match call {
                    Ok(v) if v.is_none(py) => Control::Continue,
                    Ok(v) => match v.is_truthy(py) {
                        Ok(true) => Control::Continue,
                        Ok(false) => Control::Stop,
                        Err(e) => {
                            raised = Some(e);
                            Control::Stop
                        }
                    },
                    Err(e) => {
                        raised = Some(e);
                        Control::Stop
                    }
                }
            })
        };
        planner.plan(&start, &task, Some(&mut obs))
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let p = result.map_err(|e| errors::plan(py, e))?;
    to_py(
        py,
        &json!({"outcome": p.outcome, "trajectory": p.trajectory}),
    )
}

/// The feasibility checker on a trajectory (the planner's JSON) with the checker settings
/// (JSON of `CheckSettings`, omitted fields default). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (robot, trajectory_json, settings_json="{}"))]
pub fn trajectory_check(
    py: Python<'_>,
    robot: &Robot,
    trajectory_json: &str,
    settings_json: &str,
) -> PyResult<PyObject> {
    let traj = trajectory(py, trajectory_json)?;
    let settings: CheckSettings = from_json(py, settings_json, "check settings", "TaskError")?;
    let model = Arc::clone(&robot.model);
    let report = py
        .allow_threads(move || traj.check(model.as_ref(), &settings))
        .map_err(|e| errors::plan(py, e))?;
    to_py(py, &report)
}

/// A trajectory resampled at `rate_hz` (cubic spline through the knots, pressures recomputed
/// from the model). Releases the GIL.
#[pyfunction]
pub fn trajectory_resample(
    py: Python<'_>,
    robot: &Robot,
    trajectory_json: &str,
    rate_hz: f64,
) -> PyResult<PyObject> {
    let traj = trajectory(py, trajectory_json)?;
    let model = Arc::clone(&robot.model);
    let fine = py
        .allow_threads(move || traj.resample(model.as_ref(), rate_hz))
        .map_err(|e| errors::plan(py, e))?;
    to_py(py, &fine)
}

/// Parse the planner's trajectory JSON text (schema checked) into its dict.
#[pyfunction]
#[pyo3(signature = (text, source_name="<string>"))]
pub fn trajectory_from_json(py: Python<'_>, text: &str, source_name: &str) -> PyResult<PyObject> {
    let t = Trajectory::from_json_str(text, source_name).map_err(|e| errors::plan(py, e))?;
    to_py(py, &t)
}

/// The trajectory as the planner's CSV text.
#[pyfunction]
pub fn trajectory_to_csv(py: Python<'_>, trajectory_json: &str) -> PyResult<String> {
    Ok(trajectory(py, trajectory_json)?.to_csv())
}

/// Every optimizer backend in the registry (name, summary, capabilities, whether built).
#[pyfunction]
pub fn solvers(py: Python<'_>) -> PyResult<PyObject> {
    to_py(py, &softplan_optim::backends())
}

/// The planner's default backend name.
#[pyfunction]
pub fn default_solver() -> String {
    softplan_planner::default_solver().to_string()
}

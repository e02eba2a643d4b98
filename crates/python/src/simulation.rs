//! The closed-loop simulator: settings and presets, runs, error statistics.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use softplan_sim::{
    ControllerSettings, ErrorTable, IntegratorSettings, PlantSettings, Reference, Simulation,
    SimulationResult, SimulationSettings, ValveSettings,
};

use crate::convert::{from_json, to_py};
use crate::errors;
use crate::robot::Robot;

/// The default simulation settings as a dict.
#[pyfunction]
pub fn simulation_settings(py: Python<'_>) -> PyResult<PyObject> {
    to_py(py, &SimulationSettings::default())
}

/// One preset of the simulator's settings as a dict: `kind` is `plant` (`nominal`,
/// `hardware-like`, `hardware-like-severe`), `controller` (`default`, `paper-pid`,
/// `feedforward-uncompensated`), `valve` (`lag`, `orifice`, `orifice-averaged`) or
/// `integrator` (`rk4`, `rk4-fine`, `fast`).
#[pyfunction]
pub fn simulation_preset(py: Python<'_>, kind: &str, name: &str) -> PyResult<PyObject> {
    let e = |e| errors::sim(py, e);
    match kind {
        "plant" => to_py(py, &PlantSettings::preset(name).map_err(e)?),
        "controller" => to_py(py, &ControllerSettings::preset(name).map_err(e)?),
        "valve" => to_py(py, &ValveSettings::preset(name).map_err(e)?),
        "integrator" => to_py(py, &IntegratorSettings::preset(name).map_err(e)?),
        _ => Err(errors::raise(
            py,
            "SimulationError",
            &format!(
                "unknown settings kind `{kind}` (known: plant, controller, valve, integrator)"
            ),
            &[("field", Some("kind".into())), ("value", Some(kind.into()))],
            "UnknownPreset",
        )),
    }
}

/// Run the closed loop: `reference_json` is the simulator's `Reference` (`{"kind":
/// "trajectory", "t": .., "q": .., "qd": .., ...}` or `{"kind": "step", "from": .., "to": ..}`),
/// `settings_json` the `SimulationSettings` (omitted fields default). Returns the whole
/// `SimulationResult`. Releases the GIL.
#[pyfunction]
pub fn simulate(
    py: Python<'_>,
    robot: &Robot,
    reference_json: &str,
    settings_json: &str,
) -> PyResult<PyObject> {
    let reference: Reference = from_json(py, reference_json, "reference", "SimulationError")?;
    let settings = SimulationSettings::from_json_str(settings_json, "<simulation settings>")
        .map_err(|e| errors::sim(py, e))?;
    let model = Arc::clone(&robot.model);
    let result = py
        .allow_threads(move || Simulation::new(model, &reference, &settings)?.run())
        .map_err(|e| errors::sim(py, e))?;
    to_py(py, &result)
}

/// Tip error statistics (mean, median, max per axis and total) of executed against reference
/// tips at times `t`.
#[pyfunction]
pub fn error_table(
    py: Python<'_>,
    t: Vec<f64>,
    executed: Vec<[f64; 3]>,
    reference: Vec<[f64; 3]>,
) -> PyResult<PyObject> {
    to_py(py, &ErrorTable::from_tips(&t, &executed, &reference))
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
        .allow_threads(move || r.write_files(&dir))
        .map_err(|e| errors::sim(py, e))?;
    Ok(files.iter().map(|p| p.display().to_string()).collect())
}

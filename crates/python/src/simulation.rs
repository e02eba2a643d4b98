//! The closed-loop simulator's settings and presets, and its error statistics (runs are
//! `experiment::simulate`, under a controller chosen by name).

use pyo3::prelude::*;
use softplan_sim::{
    ControllerSettings, ErrorTable, IntegratorSettings, PlantSettings, SimulationSettings,
    ValveSettings,
};

use crate::convert::to_py;
use crate::errors;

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

//! `softplan._native`: the thin PyO3 layer under the `softplan` Python package.
//!
//! Every function here is one library call (the experiment orchestration is
//! `softplan-experiment`'s, shared with the CLI): arguments arrive as Python numbers, lists and JSON
//! text (the library's own serde formats: task files, settings, trajectories), results leave as
//! Python objects built from the library's serde output (`json.loads`), and the pure-Python
//! package (`python/softplan`) turns them into numpy arrays and small classes. Long calls (plan,
//! simulate, check, resample, IK) release the GIL. Errors become the exceptions of
//! `softplan.errors`, carrying the Rust error's message and its `field`, `value` and `file`.

mod convert;
mod errors;
mod experiment;
mod planning;
mod robot;
mod simulation;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::Robot>()?;
    m.add_function(wrap_pyfunction!(planning::task_presets, m)?)?;
    m.add_function(wrap_pyfunction!(planning::task_preset, m)?)?;
    m.add_function(wrap_pyfunction!(planning::task_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(planning::task_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(planning::task_resolve, m)?)?;
    m.add_function(wrap_pyfunction!(planning::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planning::trajectory_check, m)?)?;
    m.add_function(wrap_pyfunction!(planning::trajectory_resample, m)?)?;
    m.add_function(wrap_pyfunction!(planning::trajectory_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(planning::trajectory_to_csv, m)?)?;
    m.add_function(wrap_pyfunction!(planning::solvers, m)?)?;
    m.add_function(wrap_pyfunction!(planning::default_solver, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::simulation_settings, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::simulation_preset, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::error_table, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::controller_settings, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::reference_of, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::experiment, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::compare, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::read_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::export, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::write_simulation_files, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::write_text, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

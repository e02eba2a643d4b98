//! The library's error enums as the exceptions of `softplan.errors` (defined in Python, so that
//! they carry docstrings and multiple bases): each keeps the Rust error's message (`str(e)`), its
//! variant name (`.kind`), and where the Rust error has them `.field`, `.value` and `.file`.

use pyo3::prelude::*;
use softplan_experiment::ExperimentError;
use softplan_files::FileError;
use softplan_interop::InteropError;
use softplan_model::ModelError;
use softplan_mpc::MpcError;
use softplan_optim::OptimError;
use softplan_planner::PlanError;
use softplan_sim::SimError;

type Attrs<'a> = &'a [(&'static str, Option<String>)];

/// An exception of class `class` (a name in `softplan.errors`) with `message` and attributes.
pub fn raise(py: Python<'_>, class: &str, message: &str, attrs: Attrs<'_>, kind: &str) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("softplan.errors")?.getattr(class)?;
        let exc = cls.call1((message,))?;
        exc.setattr("kind", kind)?;
        for (name, value) in attrs {
            exc.setattr(*name, value.clone())?;
        }
        Ok(PyErr::from_value(exc))
    };
    build().unwrap_or_else(|e| e)
}

/// A failure of the binding itself (should not happen): `SoftplanError`.
pub fn internal(py: Python<'_>, message: &str) -> PyErr {
    raise(py, "SoftplanError", message, &[], "Internal")
}

fn s(x: impl ToString) -> Option<String> {
    Some(x.to_string())
}

/// A model error.
pub fn model(py: Python<'_>, e: ModelError) -> PyErr {
    let msg = e.to_string();
    match &e {
        ModelError::DimensionMismatch { what, got, .. } => raise(
            py,
            "InvalidInputError",
            &msg,
            &[("field", s(what)), ("value", s(got))],
            "DimensionMismatch",
        ),
        ModelError::NonFinite {
            what, index, value, ..
        } => raise(
            py,
            "InvalidInputError",
            &msg,
            &[
                ("field", s(format!("{what}[{index}]"))),
                ("value", s(value)),
            ],
            "NonFinite",
        ),
        ModelError::Io { path, .. } => raise(
            py,
            "RobotFileError",
            &msg,
            &[("file", s(path.display()))],
            "Io",
        ),
        ModelError::Parse { source_name, .. } => raise(
            py,
            "RobotFileError",
            &msg,
            &[("file", s(source_name))],
            "Parse",
        ),
        ModelError::InvalidParameter {
            source_name,
            field,
            value,
            ..
        } => raise(
            py,
            "RobotFileError",
            &msg,
            &[
                ("file", s(source_name)),
                ("field", s(field)),
                ("value", s(value)),
            ],
            "InvalidParameter",
        ),
        ModelError::Unsupported { source_name, .. } => raise(
            py,
            "RobotFileError",
            &msg,
            &[("file", s(source_name))],
            "Unsupported",
        ),
        ModelError::UnknownFormat {
            source_name,
            extension,
            ..
        } => raise(
            py,
            "RobotFileError",
            &msg,
            &[("file", s(source_name)), ("value", extension.clone())],
            "UnknownFormat",
        ),
        ModelError::TipNotApplicable {
            source_name, tip, ..
        } => raise(
            py,
            "RobotFileError",
            &msg,
            &[("file", s(source_name)), ("value", s(tip))],
            "TipNotApplicable",
        ),
        ModelError::NotPressureActuated { robot } => raise(
            py,
            "RobotError",
            &msg,
            &[("value", s(robot))],
            "NotPressureActuated",
        ),
        ModelError::NotPositiveDefinite { .. } => {
            raise(py, "RobotError", &msg, &[], "NotPositiveDefinite")
        }
        ModelError::NoFactorization => raise(py, "RobotError", &msg, &[], "NoFactorization"),
        _ => raise(py, "RobotError", &msg, &[], "Other"),
    }
}

/// An optimizer-layer error: `SolverError`.
pub fn optim(py: Python<'_>, e: OptimError) -> PyErr {
    let msg = e.to_string();
    let (kind, attrs): (&str, Vec<(&'static str, Option<String>)>) = match &e {
        OptimError::UnknownBackend { name, .. } => (
            "UnknownBackend",
            vec![("field", s("solver")), ("value", s(name))],
        ),
        OptimError::BackendNotBuilt { name, .. } => (
            "BackendNotBuilt",
            vec![("field", s("solver")), ("value", s(name))],
        ),
        OptimError::InvalidSetting { field, .. } => ("InvalidSetting", vec![("field", s(field))]),
        _ => ("Other", vec![]),
    };
    raise(py, "SolverError", &msg, &attrs, kind)
}

/// A planner error.
pub fn plan(py: Python<'_>, e: PlanError) -> PyErr {
    let msg = e.to_string();
    let task = |kind: &str, attrs: Attrs<'_>| raise(py, "TaskError", &msg, attrs, kind);
    let traj = |kind: &str, attrs: Attrs<'_>| raise(py, "TrajectoryError", &msg, attrs, kind);
    match e {
        PlanError::Model(m) => model(py, m),
        PlanError::Optim(o) => optim(py, o),
        PlanError::InvalidSetting { field, value, .. } => task(
            "InvalidSetting",
            &[
                ("field", s(format!("planner.{field}"))),
                ("value", s(value)),
            ],
        ),
        PlanError::InvalidTask { field, value, .. } => {
            task("InvalidTask", &[("field", s(field)), ("value", s(value))])
        }
        PlanError::OutsideWorkspace { field, point, .. } => task(
            "OutsideWorkspace",
            &[("field", s(field)), ("value", s(format!("{point:?}")))],
        ),
        PlanError::NoStaticConfiguration { position, .. } => task(
            "NoStaticConfiguration",
            &[("value", s(format!("{position:?}")))],
        ),
        PlanError::UnknownPreset { name, .. } => task(
            "UnknownPreset",
            &[("field", s("preset")), ("value", s(name))],
        ),
        PlanError::Parse { source_name, .. } => task("Parse", &[("file", s(source_name))]),
        PlanError::Io { path, .. } => task("Io", &[("file", s(path.display()))]),
        PlanError::EqualityUnsupported { solver, .. } => raise(
            py,
            "SolverError",
            &msg,
            &[("field", s("planner.solver")), ("value", s(solver))],
            "EqualityUnsupported",
        ),
        PlanError::InfeasibleStart { violations } => {
            let err = raise(py, "InfeasibleStartError", &msg, &[], "InfeasibleStart");
            if let Ok(v) = crate::convert::to_py(py, &violations) {
                let _ = err.value(py).setattr("violations", v);
            }
            err
        }
        PlanError::EmptyTrajectory => traj("EmptyTrajectory", &[]),
        PlanError::UnsupportedSchema {
            source_name, found, ..
        } => traj(
            "UnsupportedSchema",
            &[
                ("file", s(source_name)),
                ("field", s("schema_version")),
                ("value", s(found)),
            ],
        ),
        PlanError::BadTrajectory {
            source_name,
            field,
            value,
            ..
        } => traj(
            "BadTrajectory",
            &[
                ("file", s(source_name)),
                ("field", s(field)),
                ("value", s(value)),
            ],
        ),
        PlanError::RobotMismatch {
            source_name,
            what,
            in_file,
            ..
        } => traj(
            "RobotMismatch",
            &[
                ("file", s(source_name)),
                ("field", s(what)),
                ("value", s(in_file)),
            ],
        ),
        _ => raise(py, "SoftplanError", &msg, &[], "Other"),
    }
}

/// A simulator error: `SimulationError`.
pub fn sim(py: Python<'_>, e: SimError) -> PyErr {
    let msg = e.to_string();
    let (kind, attrs): (&str, Vec<(&'static str, Option<String>)>) = match &e {
        SimError::InvalidSetting { field, value, .. } => (
            "InvalidSetting",
            vec![("field", s(field)), ("value", s(value))],
        ),
        SimError::DimensionMismatch { what, got, .. } => (
            "DimensionMismatch",
            vec![("field", s(what)), ("value", s(got))],
        ),
        SimError::InvalidReference { .. } => ("InvalidReference", vec![]),
        SimError::UnsupportedModel { robot, .. } => ("UnsupportedModel", vec![("value", s(robot))]),
        SimError::UnknownPreset { kind, name, .. } => (
            "UnknownPreset",
            vec![("field", s(kind)), ("value", s(name))],
        ),
        SimError::Model { .. } => ("Model", vec![]),
        SimError::ModelAtStep { .. } => ("ModelAtStep", vec![]),
        SimError::NonFinite {
            quantity,
            index,
            value,
            ..
        } => (
            "NonFinite",
            vec![
                ("field", s(format!("{quantity}[{index}]"))),
                ("value", s(value)),
            ],
        ),
        SimError::Diverged {
            quantity,
            index,
            value,
            ..
        } => (
            "Diverged",
            vec![
                ("field", s(format!("{quantity}[{index}]"))),
                ("value", s(value)),
            ],
        ),
        SimError::Io { path, .. } => ("Io", vec![("file", s(path.display()))]),
        SimError::Parse { source_name, .. } => ("Parse", vec![("file", s(source_name))]),
        _ => ("Other", vec![]),
    };
    raise(py, "SimulationError", &msg, &attrs, kind)
}

/// A replanner error: its settings are the controller's (`SimulationError`).
pub fn mpc(py: Python<'_>, e: MpcError) -> PyErr {
    let msg = e.to_string();
    match e {
        MpcError::InvalidSetting { field, value, .. } => raise(
            py,
            "SimulationError",
            &msg,
            &[("field", s(field)), ("value", s(value))],
            "InvalidSetting",
        ),
        MpcError::UnsupportedModel { robot, .. } => raise(
            py,
            "RobotError",
            &msg,
            &[("value", s(robot))],
            "UnsupportedModel",
        ),
        MpcError::Plan(p) => plan(py, p),
        MpcError::Optim(o) => optim(py, o),
        _ => raise(py, "SimulationError", &msg, &[], "Mpc"),
    }
}

/// A bag, YAML or NPZ error: a file that is not what was asked (`TrajectoryError`), a value that
/// cannot be written (`InvalidInputError`).
pub fn interop(py: Python<'_>, e: InteropError) -> PyErr {
    let msg = e.to_string();
    match e {
        InteropError::BadValue { field, value, .. } => raise(
            py,
            "InvalidInputError",
            &msg,
            &[("field", s(field)), ("value", s(value))],
            "BadValue",
        ),
        InteropError::Io { path, .. } => raise(
            py,
            "TrajectoryError",
            &msg,
            &[("file", s(path.display()))],
            "Io",
        ),
        InteropError::Bag { path, .. } => raise(
            py,
            "TrajectoryError",
            &msg,
            &[("file", s(path.display()))],
            "Bag",
        ),
        InteropError::Mcap { path, .. } => raise(
            py,
            "TrajectoryError",
            &msg,
            &[("file", s(path.display()))],
            "Mcap",
        ),
        InteropError::Refused { path, .. } => raise(
            py,
            "SoftplanError",
            &msg,
            &[("file", s(path.display()))],
            "Refused",
        ),
        InteropError::File(f) => file(py, f),
        _ => raise(py, "TrajectoryError", &msg, &[], "Interop"),
    }
}

/// A file-system error (writing atomically, an output directory in use): `SoftplanError`.
pub fn file(py: Python<'_>, e: FileError) -> PyErr {
    let msg = e.to_string();
    match e {
        FileError::Io { path, .. } => raise(
            py,
            "SoftplanError",
            &msg,
            &[("file", s(path.display()))],
            "Io",
        ),
        FileError::Locked { dir, .. } => raise(
            py,
            "SoftplanError",
            &msg,
            &[("file", s(dir.display()))],
            "Locked",
        ),
        _ => raise(py, "SoftplanError", &msg, &[], "File"),
    }
}

/// The error under every stage context.
fn root(e: ExperimentError) -> ExperimentError {
    match e {
        ExperimentError::Stage { source, .. } => root(*source),
        e => e,
    }
}

/// An experiment-library error: the exception of the library error under it (its class, kind
/// and attributes), with the whole message, stage included.
pub fn experiment(py: Python<'_>, e: ExperimentError) -> PyErr {
    let msg = e.to_string();
    let err = match root(e) {
        ExperimentError::Model(m) => model(py, *m),
        ExperimentError::Plan(p) => plan(py, *p),
        ExperimentError::Sim(x) => sim(py, *x),
        ExperimentError::Mpc(m) => mpc(py, *m),
        ExperimentError::Optim(o) => optim(py, *o),
        ExperimentError::Interop(i) => interop(py, *i),
        ExperimentError::File(f) => file(py, *f),
        ExperimentError::UnknownController { name, .. } => raise(
            py,
            "SimulationError",
            &msg,
            &[("field", s("controller")), ("value", s(name))],
            "UnknownController",
        ),
        ExperimentError::ControllerNeeds { controller, .. } => raise(
            py,
            "SimulationError",
            &msg,
            &[("field", s("controller")), ("value", s(controller))],
            "ControllerNeeds",
        ),
        ExperimentError::InvalidSetting { field, value, .. } => raise(
            py,
            "InvalidInputError",
            &msg,
            &[("field", s(field)), ("value", s(value))],
            "InvalidSetting",
        ),
        ExperimentError::BadInput { path, .. } => raise(
            py,
            "TrajectoryError",
            &msg,
            &[("file", s(path.display()))],
            "BadInput",
        ),
        ExperimentError::Read { path, .. } => raise(
            py,
            "SoftplanError",
            &msg,
            &[("file", s(path.display()))],
            "Io",
        ),
        ExperimentError::NonFiniteOutput { path, field } => raise(
            py,
            "SimulationError",
            &msg,
            &[("file", s(path.display())), ("field", s(field))],
            "NonFiniteOutput",
        ),
        _ => raise(py, "SoftplanError", &msg, &[], "Other"),
    };
    // The message with its stage (`simulating the ... plan: ...`).
    let _ = err.value(py).setattr("args", (msg,));
    err
}

//! The one error type of the crate: the library errors it passes on, each with the stage it
//! happened in, and its own (unknown controller, bad input files, refused output).

use std::path::PathBuf;

use softplan_files::FileError;
use softplan_interop::InteropError;
use softplan_model::ModelError;
use softplan_mpc::MpcError;
use softplan_optim::OptimError;
use softplan_planner::PlanError;
use softplan_sim::SimError;

/// What can go wrong running an experiment, a comparison or an export.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// The robot model refused something.
    #[error(transparent)]
    Model(Box<ModelError>),
    /// The planner refused a task, a setting or a trajectory.
    #[error(transparent)]
    Plan(Box<PlanError>),
    /// The simulator refused a setting or a reference, or a run failed.
    #[error(transparent)]
    Sim(Box<SimError>),
    /// The closed-loop replanner refused its settings or the robot.
    #[error(transparent)]
    Mpc(Box<MpcError>),
    /// The optimizer registry refused a backend name or its settings.
    #[error(transparent)]
    Optim(Box<OptimError>),
    /// Reading or writing a bag, YAML or NPZ file failed.
    #[error(transparent)]
    Interop(Box<InteropError>),
    /// Writing a file atomically or locking an output directory failed.
    #[error(transparent)]
    File(Box<FileError>),
    /// One of the above, with the stage it happened in (`simulating hardware-like plant, PID +
    /// feedforward`, `reading the mpc settings FILE`, ...).
    #[error("{context}: {source}")]
    Stage {
        /// What was being done.
        context: String,
        /// What went wrong.
        #[source]
        source: Box<ExperimentError>,
    },
    /// No controller of the registry has this name.
    #[error("unknown controller `{name}` (known: {known})")]
    UnknownController {
        /// The name asked for.
        name: String,
        /// The registry's names.
        known: String,
    },
    /// A controller cannot run with what it was given (the replanner without a plan or goal).
    #[error("controller `{controller}` {needs}")]
    ControllerNeeds {
        /// The controller's name.
        controller: String,
        /// What it needs.
        needs: String,
    },
    /// A setting of an experiment, comparison or export is out of range.
    #[error("invalid setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// The setting.
        field: String,
        /// The offending value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// An input file is not what the command reads (names the file and what was wrong).
    #[error("{path}: {message}", path = path.display())]
    BadInput {
        /// The file or directory.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// A file could not be read.
    #[error("reading {path}: {source}", path = path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// Output holding a non-finite number is refused (nothing is written).
    #[error("refusing to write {path}: non-finite value in {field}", path = path.display())]
    NonFiniteOutput {
        /// The file or directory that was not written.
        path: PathBuf,
        /// The field holding the value.
        field: String,
    },
    /// A value could not be serialized as JSON.
    #[error("serializing {what}: {message}")]
    Serialize {
        /// What was serialized.
        what: String,
        /// The serializer's message.
        message: String,
    },
}

/// The library errors are boxed: an `ExperimentError` stays small on every `Result` path.
macro_rules! boxed_from {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        $(impl From<$ty> for ExperimentError {
            fn from(e: $ty) -> Self {
                ExperimentError::$variant(Box::new(e))
            }
        })*
    };
}

boxed_from!(
    Model(ModelError),
    Plan(PlanError),
    Sim(SimError),
    Mpc(MpcError),
    Optim(OptimError),
    Interop(InteropError),
    File(FileError),
);

impl ExperimentError {
    /// `source` with the stage it happened in.
    pub fn in_stage(context: impl Into<String>, source: impl Into<ExperimentError>) -> Self {
        ExperimentError::Stage {
            context: context.into(),
            source: Box::new(source.into()),
        }
    }

    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        ExperimentError::InvalidSetting {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    pub(crate) fn bad_input(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        ExperimentError::BadInput {
            path: path.into(),
            message: message.into(),
        }
    }

    /// The innermost error: the library error under every stage context.
    pub fn root(&self) -> &ExperimentError {
        match self {
            ExperimentError::Stage { source, .. } => source.root(),
            e => e,
        }
    }
}

/// Pretty JSON of a value, or a typed error naming `what`.
pub(crate) fn to_json<T: serde::Serialize + ?Sized>(
    value: &T,
    what: &str,
) -> Result<String, ExperimentError> {
    serde_json::to_string_pretty(value).map_err(|e| ExperimentError::Serialize {
        what: what.into(),
        message: e.to_string(),
    })
}

/// `.stage(|| "...")` on any result whose error converts into [`ExperimentError`].
pub(crate) trait Stage<T> {
    fn stage<C: Into<String>>(self, context: impl FnOnce() -> C) -> Result<T, ExperimentError>;
}

impl<T, E: Into<ExperimentError>> Stage<T> for Result<T, E> {
    fn stage<C: Into<String>>(self, context: impl FnOnce() -> C) -> Result<T, ExperimentError> {
        self.map_err(|e| ExperimentError::in_stage(context(), e))
    }
}

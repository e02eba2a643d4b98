//! The one error type of the view crate: bad input (a file, a field, a value), bad settings, a
//! drawing backend that failed, or a browser that could not be run.

use std::path::PathBuf;

use softplan_model::ModelError;
use softplan_planner::PlanError;

/// Everything that can go wrong building, writing or rendering a view.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewError {
    /// The robot model rejected an evaluation (a configuration of the wrong length, ...).
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// The planner rejected a trajectory (reading or resampling it).
    #[error("trajectory: {0}")]
    Plan(#[from] PlanError),
    /// A file or directory could not be read or written.
    #[error("cannot {action} {path}: {source}", path = path.display())]
    Io {
        /// What was being done (`read`, `write`, `list`).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A file could not be written (the workspace's atomic writer, `softplan-files`).
    #[error(transparent)]
    File(#[from] softplan_files::FileError),
    /// A file's content is not what its name promises.
    #[error("{path}: {message}", path = path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the field where known.
        message: String,
    },
    /// A path is neither a robot file nor a directory `softplan plan`, `simulate` or
    /// `experiment` writes.
    #[error("{path}: {reason}", path = path.display())]
    NotAnInput {
        /// The path given.
        path: PathBuf,
        /// What it holds and what was expected.
        reason: String,
    },
    /// Data recorded for one robot was given another.
    #[error(
        "{path} was made with robot `{recorded}`, but the robot given is `{given}`; pass the robot file it was made with",
        path = path.display()
    )]
    RobotMismatch {
        /// The file holding the data.
        path: PathBuf,
        /// The robot name in the file.
        recorded: String,
        /// The name of the robot model given.
        given: String,
    },
    /// Recorded rows of the wrong width for the robot (coordinates or chambers).
    #[error("{path}: {what} has {got} columns, robot `{robot}` has {expected}", path = path.display())]
    Width {
        /// The file holding the data.
        path: PathBuf,
        /// Which rows (`q`, `pressures`).
        what: &'static str,
        /// The robot's count.
        expected: usize,
        /// The file's count.
        got: usize,
        /// The robot's name.
        robot: String,
    },
    /// A setting is out of its range.
    #[error("setting `{field}` = {value}: {reason}")]
    Setting {
        /// The setting's name (`rate_hz`, `camera`, `t`).
        field: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// The still-image backend failed.
    #[error("drawing {path}: {message}", path = path.display())]
    Draw {
        /// The image being drawn.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// No Chromium was found (`chromium`, `chromium-browser`, `google-chrome` on `PATH`, or
    /// `SOFTPLAN_CHROMIUM`).
    #[error(
        "no Chromium found: install it (Debian: apt-get install chromium) or set SOFTPLAN_CHROMIUM to its path"
    )]
    NoBrowser,
    /// The browser ran but did not produce what was asked.
    #[error("headless Chromium ({program}): {message}")]
    Browser {
        /// The browser program.
        program: String,
        /// What went wrong, with the browser's own output where it helps.
        message: String,
    },
}

impl ViewError {
    pub(crate) fn setting(
        field: &'static str,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        ViewError::Setting {
            field,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
    pub(crate) fn io(action: &'static str, path: &std::path::Path, source: std::io::Error) -> Self {
        ViewError::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }
}

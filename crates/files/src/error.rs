//! The one error type of the crate.

use std::path::PathBuf;

/// A file-system operation that failed, naming the path it was done on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    /// An operating-system call failed.
    #[error("{action} {path}: {source}", path = path.display())]
    Io {
        /// What was being done (`writing`, `renaming a temporary file over`, ...).
        action: &'static str,
        /// The destination (or the directory) it was done for.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The output directory is held by another live run.
    #[error(
        "output directory {dir} is in use by another softplan run (process {holder}; lock file {lock}); wait for it to finish or choose another output directory",
        dir = dir.display(),
        holder = holder.map_or("unknown".to_string(), |p| p.to_string()),
        lock = lock.display()
    )]
    Locked {
        /// The directory.
        dir: PathBuf,
        /// The process id in the lock file, when it holds one.
        holder: Option<u32>,
        /// The lock file.
        lock: PathBuf,
    },
}

impl FileError {
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| FileError::Io {
            action,
            path,
            source,
        }
    }
}

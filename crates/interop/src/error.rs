//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong reading or writing an interop file. Each variant names the file
/// (or the message, topic or field) and what was wrong with it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InteropError {
    /// Reading or writing a file or directory failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done (`reading`, `creating`, ...).
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library refused a file or a record.
    #[error("{path}: MCAP: {message}")]
    Mcap {
        /// The `.mcap` file.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
    /// A CDR payload is malformed (truncated, a bad header, a string without its NUL, ...).
    #[error("{context}: CDR payload byte {offset}: {message}")]
    Cdr {
        /// Which message (topic and index) or buffer.
        context: String,
        /// Offset in the payload after the 4-byte encapsulation header.
        offset: usize,
        /// What was wrong.
        message: String,
    },
    /// A bag lacks what was asked of it (no such topic, a topic of another type, a joint missing
    /// from a message, ...).
    #[error("{path}: {message}")]
    Bag {
        /// The bag directory or `.mcap` file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// A value handed to an exporter cannot be written (a non-finite number, a time that does
    /// not fit a ROS time, rows of the wrong width, ...).
    #[error("{field}: {value} {reason}")]
    BadValue {
        /// The field, with its sample index where there is one (`t[3]`, `q[2][1]`).
        field: String,
        /// The offending value.
        value: String,
        /// Why it cannot be written.
        reason: String,
    },
    /// Writing a file or a bag directory atomically failed (`softplan-files`).
    #[error(transparent)]
    File(#[from] softplan_files::FileError),
    /// The destination exists and is not something this crate wrote (refused, not replaced).
    #[error("{path}: {reason}")]
    Refused {
        /// The destination.
        path: PathBuf,
        /// Why it is not replaced.
        reason: String,
    },
}

impl InteropError {
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        InteropError::Io {
            action,
            path: path.into(),
            source,
        }
    }

    pub(crate) fn bad(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        InteropError::BadValue {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

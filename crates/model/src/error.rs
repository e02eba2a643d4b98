//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in `softplan-model`: bad input (dimensions, descriptions) and
/// numerical failures. Descriptions errors name the source (file path or `<string>`), the field,
/// and the offending value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A vector had the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A value given to an algorithm was not finite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The mass matrix (or another matrix to factor) was not positive definite.
    #[error("matrix not positive definite: pivot {index} is {pivot}")]
    NotPositiveDefinite {
        /// Pivot index.
        index: usize,
        /// Pivot value.
        pivot: f64,
    },
    /// A description file could not be read.
    #[error("cannot read {path}", path = path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A description could not be parsed (syntax, missing or unknown keys, wrong types).
    #[error("{source_name}: {message}")]
    Parse {
        /// File path or `<string>`.
        source_name: String,
        /// The parser's message, with the line and key.
        message: String,
    },
    /// A description parsed but a value is invalid.
    #[error("{source_name}: field `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// File path or `<string>`.
        source_name: String,
        /// Dotted path of the field, e.g. `segment[2].mass`.
        field: String,
        /// The offending value, as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A URDF feature that is not supported (e.g. a floating or planar joint).
    #[error("{source_name}: {what}")]
    Unsupported {
        /// File path or `<string>`.
        source_name: String,
        /// What is unsupported, naming the element.
        what: String,
    },
    /// A file extension (or format name) that names no robot description format of
    /// `softplan_model::ROBOT_FORMATS`.
    #[error(
        "{source_name}: unknown robot description format {given} (expected {known})",
        given = shown_extension(extension.as_deref())
    )]
    UnknownFormat {
        /// The file path or `<string>`.
        source_name: String,
        /// The extension or format name given (`None`: the path has no extension).
        extension: Option<String>,
        /// The known formats, e.g. `.toml (soft arm) or .urdf (rigid chain)`.
        known: String,
    },
    /// A tip link was chosen for a description format whose descriptions fix their own tip (a
    /// soft arm's tip is its tool point after the last segment).
    #[error(
        "{source_name}: tip link `{tip}` was given, but a {format} description has no tip link to choose (its tip is fixed by the description)"
    )]
    TipNotApplicable {
        /// The file path or `<string>`.
        source_name: String,
        /// The tip link asked for.
        tip: String,
        /// The format, e.g. `soft arm (.toml)`.
        format: String,
    },
    /// A `Data` used with a model other than the one it was created for (Pinocchio's
    /// `checkData`): its scratch is sized and laid out for another chain.
    #[error(
        "the data was created for another model ({}): create it with this model's create_data()",
        data_mismatch(*model_nq, *model_frames, *data_nq, *data_frames)
    )]
    DataMismatch {
        /// The model's number of coordinates.
        model_nq: usize,
        /// The model's number of chain frames.
        model_frames: usize,
        /// The coordinates of the model the data was created for.
        data_nq: usize,
        /// The chain frames of the model the data was created for.
        data_frames: usize,
    },
    /// `solve_mass` was called on a `Data` that holds no mass-matrix factorization (no
    /// `forward_dynamics` call yet, or the last one failed).
    #[error("no mass-matrix factorization is held: call forward_dynamics first")]
    NoFactorization,
    /// An operation needs pressure actuation, which this model does not have.
    #[error("robot `{robot}` has no pressure actuation")]
    NotPressureActuated {
        /// The robot's name.
        robot: String,
    },
}

/// How the sizes of a [`ModelError::DataMismatch`] differ.
fn data_mismatch(
    model_nq: usize,
    model_frames: usize,
    data_nq: usize,
    data_frames: usize,
) -> String {
    if (model_nq, model_frames) == (data_nq, data_frames) {
        format!("the same {model_nq} coordinates and {model_frames} chain frames, but other joints")
    } else {
        format!(
            "it has {data_nq} coordinates and {data_frames} chain frames, this model {model_nq} and {model_frames}"
        )
    }
}

/// `` `.sdf` `` or `(no file extension)` for [`ModelError::UnknownFormat`].
fn shown_extension(extension: Option<&str>) -> String {
    match extension {
        Some(e) => format!("`.{}`", e.strip_prefix('.').unwrap_or(e)),
        None => "(no file extension)".into(),
    }
}

impl From<softplan_dense::NotPositiveDefinite> for ModelError {
    fn from(e: softplan_dense::NotPositiveDefinite) -> Self {
        ModelError::NotPositiveDefinite {
            index: e.index,
            pivot: e.pivot,
        }
    }
}

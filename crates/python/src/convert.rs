//! Python <-> serde: results leave as `json.loads` of the library's serde output, structured
//! arguments arrive as JSON text in the library's own formats.

use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors;

/// A serde value as a Python object (dicts, lists, floats, ints, strings, None).
pub fn to_py<T: Serialize + ?Sized>(py: Python<'_>, value: &T) -> PyResult<PyObject> {
    let text = serde_json::to_string(value)
        .map_err(|e| errors::internal(py, &format!("serializing a result: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// Parse JSON text into a library type; `what` names it in the error (a `class` exception of
/// `softplan.errors`, with the serde message naming the field).
pub fn from_json<T: DeserializeOwned>(
    py: Python<'_>,
    text: &str,
    what: &str,
    class: &str,
) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| {
        errors::raise(
            py,
            class,
            &format!("{what}: {e}"),
            &[("file", Some(format!("<{what}>")))],
            "Parse",
        )
    })
}

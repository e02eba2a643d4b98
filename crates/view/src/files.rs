//! Writing files atomically: a named temporary file in the destination's directory, written,
//! synced and renamed over the destination (removed on any error).

use std::io::Write;
use std::path::Path;

use crate::error::ViewError;

/// Write `bytes` to `path` atomically, creating its directory if missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ViewError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| ViewError::io("create directory", dir, e))?;
    let mut tmp =
        tempfile::NamedTempFile::new_in(dir).map_err(|e| ViewError::io("write", path, e))?;
    tmp.write_all(bytes)
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(|e| ViewError::io("write", path, e))?;
    tmp.persist(path)
        .map_err(|e| ViewError::io("write", path, e.error))?;
    Ok(())
}

//! Writing files: the workspace's one atomic writer (`softplan-files`: a temporary file beside
//! the destination, synced, renamed over it, the directory synced; the umask's mode), after
//! creating the destination's directory.

use std::path::Path;

use crate::error::ViewError;

/// Write `bytes` to `path` atomically, creating its directory if missing.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ViewError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| ViewError::io("create directory", dir, e))?;
    Ok(softplan_files::write_atomic(path, bytes)?)
}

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
        .and_then(|()| readable(tmp.as_file()))
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(|e| ViewError::io("write", path, e))?;
    tmp.persist(path)
        .map_err(|e| ViewError::io("write", path, e.error))?;
    Ok(())
}

/// A temporary file is created private (0600); what we write is read by others as any file
/// (0644, as `File::create` under the usual umask).
#[cfg(unix)]
fn readable(f: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    f.set_permissions(std::fs::Permissions::from_mode(0o644))
}
#[cfg(not(unix))]
fn readable(_: &std::fs::File) -> std::io::Result<()> {
    Ok(())
}

//! The atomic file writer: a temporary file beside the destination, written, synced, renamed over
//! the destination, and the directory synced.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::FileError;

/// The directory a destination lives in (`.` for a bare file name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A name beside `dest` that no other writer uses: `.<stem>.<pid>.<n>.tmp<suffix>`, `n` counting
/// the calls of this process. `keep_extension` keeps the destination's extension at the end, for
/// writers that choose a format by it.
pub(crate) fn temporary_name(dest: &Path, keep_extension: bool) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let pid = std::process::id();
    let name = if keep_extension {
        let stem = dest
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let ext = dest
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bin".into());
        format!(".{stem}.{pid}.{n}.tmp.{ext}")
    } else {
        let name = dest
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        format!(".{name}.{pid}.{n}.tmp")
    };
    dest.with_file_name(name)
}

/// Make a rename in `dir` durable. Directories cannot be opened as files on Windows; there the
/// rename is left to the file system.
pub(crate) fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// A temporary file beside a destination, for a writer that takes a path: write
/// [`TempFile::path`], then [`TempFile::commit`] syncs it, renames it over the destination and
/// syncs the directory. Dropped without a commit (an error on the way), the temporary file is
/// removed. Nothing is created until the writer creates the file.
#[derive(Debug)]
pub struct TempFile {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl TempFile {
    /// Reserve a temporary path beside `dest` that keeps its extension
    /// (`.<stem>.<pid>.<n>.tmp.<ext>`).
    pub fn beside(dest: &Path) -> TempFile {
        TempFile {
            tmp: temporary_name(dest, true),
            dest: dest.to_path_buf(),
            committed: false,
        }
    }

    /// The temporary path to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The destination.
    pub fn destination(&self) -> &Path {
        &self.dest
    }

    /// Sync the written temporary file, rename it over the destination and sync the directory.
    /// On an error the temporary file is removed and the error names the destination.
    pub fn commit(mut self) -> Result<(), FileError> {
        let dest = self.dest.clone();
        std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(FileError::io("syncing the temporary file of", &dest))?;
        std::fs::rename(&self.tmp, &dest)
            .map_err(FileError::io("renaming a temporary file over", &dest))?;
        self.committed = true;
        sync_dir(parent_of(&dest)).map_err(FileError::io("syncing the directory of", &dest))
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `path` atomically: a new temporary file beside it (created with the mode
/// the umask gives, `0644` under `022`), written, synced, renamed over `path`, then the directory
/// synced. On any error the temporary file is removed and the error names `path`; the
/// directory must exist.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let (tmp, mut file) = loop {
        let name = temporary_name(path, false);
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&name)
        {
            Ok(f) => {
                let tmp = TempFile {
                    tmp: name,
                    dest: path.to_path_buf(),
                    committed: false,
                };
                break (tmp, f);
            }
            // A name left by a killed process that had our pid (not ours to remove): the next.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(FileError::io("creating a temporary file for", path)(e)),
        }
    };
    file.write_all(bytes)
        .map_err(FileError::io("writing", path))?;
    file.sync_all().map_err(FileError::io("syncing", path))?;
    drop(file);
    tmp.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_unique_and_keep_the_extension_when_asked() {
        let a = temporary_name(Path::new("d/fig.png"), true);
        let b = temporary_name(Path::new("d/fig.png"), true);
        assert_ne!(a, b);
        let s = a.file_name().unwrap().to_string_lossy().into_owned();
        assert!(s.starts_with(".fig.") && s.ends_with(".tmp.png"), "{s}");
        assert_eq!(a.parent(), Some(Path::new("d")));
        let c = temporary_name(Path::new("x.json"), false);
        let s = c.file_name().unwrap().to_string_lossy().into_owned();
        assert!(s.starts_with(".x.json.") && s.ends_with(".tmp"), "{s}");
    }
}

//! A run's hold on its output directory.

use std::path::{Path, PathBuf};

use crate::error::FileError;

/// Name of the lock file a run holds in its output directory.
pub const LOCK_FILE: &str = ".softplan.lock";

/// A run's hold on its output directory: the file [`LOCK_FILE`] created with `create_new`,
/// holding the process id, removed when dropped (on success and on every error path). A second
/// run into the same directory fails with [`FileError::Locked`], naming the directory and the
/// holder. A lock left by a killed run (its process no longer exists; checked on Linux through
/// `/proc`) is stale and replaced.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl OutputLock {
    /// Create `dir` (and its parents) and lock it.
    pub fn acquire(dir: &Path) -> Result<Self, FileError> {
        std::fs::create_dir_all(dir).map_err(FileError::io("creating output directory", dir))?;
        let path = dir.join(LOCK_FILE);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    writeln!(f, "{}", std::process::id())
                        .map_err(FileError::io("writing", &path))?;
                    return Ok(OutputLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let holder: Option<u32> = text.trim().parse().ok();
                    if holder.is_none_or(process_alive) {
                        return Err(FileError::Locked {
                            dir: dir.to_path_buf(),
                            holder,
                            lock: path,
                        });
                    }
                    // Stale: its process is gone.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(FileError::io("creating lock file", &path)(e)),
            }
        }
        Err(FileError::Locked {
            dir: dir.to_path_buf(),
            holder: None,
            lock: path,
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` exists (Linux: `/proc/<pid>`; elsewhere assumed alive).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

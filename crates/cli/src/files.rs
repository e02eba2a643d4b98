//! Writing the text files a command produces.

use std::path::Path;

use anyhow::Context;

/// Write a text file atomically (a temporary file beside it, then renamed over it; see
/// [`softplan_sim::write_atomic`]).
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    softplan_sim::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// A temporary path beside `path`, unique to this process and call
/// (`.<name>.<pid>.<n>.tmp.<ext>`, keeping the extension so encoders that pick the format by it
/// still work), removed when dropped unless [`TempBeside::persist`] renamed it over `path`.
pub struct TempBeside {
    tmp: std::path::PathBuf,
    keep: bool,
}

impl TempBeside {
    /// Reserve the temporary name for `path` (nothing is created).
    pub fn new(path: &Path) -> Self {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let name = path
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_else(|| "tmp".into());
        let tmp = path.with_file_name(format!(".{name}.{}.{n}.tmp.{ext}", std::process::id()));
        TempBeside { tmp, keep: false }
    }
    /// The temporary path to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }
    /// Rename the temporary file over `path`.
    pub fn persist(mut self, path: &Path) -> anyhow::Result<()> {
        std::fs::rename(&self.tmp, path).with_context(|| format!("writing {}", path.display()))?;
        self.keep = true;
        Ok(())
    }
}

impl Drop for TempBeside {
    fn drop(&mut self) {
        if !self.keep {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// `name` as one safe path component for a default output directory: every character other than
/// ASCII letters, digits, `-` and `_` becomes `_` (so `/`, `..`, `\` and drive letters cannot
/// leave `out/`), and an empty result becomes `unnamed`.
pub fn safe_component(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "unnamed".into() } else { s }
}

/// Name of the lock file a run holds in its output directory.
pub const LOCK_FILE: &str = ".softplan.lock";

/// A run's hold on its output directory: the file [`LOCK_FILE`] created with `create_new`,
/// holding the process id, removed when dropped (on success and on every error path). A second
/// run into the same directory fails with a message naming the directory and the holder. A lock
/// left by a killed run (its process no longer exists; checked on Linux through `/proc`) is stale
/// and replaced.
pub struct OutputLock {
    path: std::path::PathBuf,
}

impl OutputLock {
    /// Create `dir` (and its parents) and lock it.
    pub fn acquire(dir: &Path) -> anyhow::Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating output directory {}", dir.display()))?;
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
                        .with_context(|| format!("writing {}", path.display()))?;
                    return Ok(OutputLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid: Option<u32> = text.trim().parse().ok();
                    let alive = match pid {
                        Some(p) => process_alive(p),
                        None => true,
                    };
                    if alive {
                        anyhow::bail!(
                            "output directory {} is in use by another softplan run (process {}; lock file {}); wait for it to finish or choose another --out",
                            dir.display(),
                            pid.map_or("unknown".into(), |p| p.to_string()),
                            path.display()
                        );
                    }
                    // Stale: its process is gone.
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(e)
                        .with_context(|| format!("creating lock file {}", path.display()));
                }
            }
        }
        anyhow::bail!("could not lock output directory {}", dir.display())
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

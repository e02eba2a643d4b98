//! The directory variant of the atomic writer (a rosbag2 bag is a directory).

use std::path::{Path, PathBuf};

use crate::atomic::{parent_of, sync_dir, temporary_name};
use crate::error::FileError;

/// A temporary directory beside a destination directory: fill [`TempDir::path`], then
/// [`TempDir::commit`] syncs its files, moves an existing destination aside, renames the new
/// directory into place, removes the old one and syncs the parent. On every error path, and
/// when dropped without a commit, the temporary directory is removed (and an old destination
/// that was moved aside is put back). The directory gets the mode the umask gives (`0755` under
/// `022`).
#[derive(Debug)]
pub struct TempDir {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl TempDir {
    /// Create the parent directories of `dest` and a new temporary directory beside it
    /// (`.<name>.<pid>.<n>.tmp`).
    pub fn beside(dest: &Path) -> Result<TempDir, FileError> {
        let parent = parent_of(dest);
        std::fs::create_dir_all(parent).map_err(FileError::io("creating", parent))?;
        loop {
            let tmp = temporary_name(dest, false);
            match std::fs::create_dir(&tmp) {
                Ok(()) => {
                    return Ok(TempDir {
                        tmp,
                        dest: dest.to_path_buf(),
                        committed: false,
                    });
                }
                // Left by a killed process that had our pid (not ours to remove): the next name.
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(FileError::io("creating a temporary directory for", dest)(e));
                }
            }
        }
    }

    /// The temporary directory to fill.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// The destination.
    pub fn destination(&self) -> &Path {
        &self.dest
    }

    /// Sync the files directly inside, then put the directory in place of the destination (an
    /// existing destination, file or directory, is replaced: the caller decides beforehand what
    /// it may replace). Returns the destination.
    pub fn commit(mut self) -> Result<PathBuf, FileError> {
        let dest = self.dest.clone();
        let entries =
            std::fs::read_dir(&self.tmp).map_err(FileError::io("listing the new", &dest))?;
        for e in entries {
            let p = e.map_err(FileError::io("listing the new", &dest))?.path();
            if p.is_file() {
                std::fs::File::open(&p)
                    .and_then(|f| f.sync_all())
                    .map_err(FileError::io("syncing", &p))?;
            }
        }
        sync_dir(&self.tmp).map_err(FileError::io("syncing the new", &dest))?;
        let mut old = None;
        if std::fs::symlink_metadata(&dest).is_ok() {
            let aside = self.tmp.with_extension("old");
            std::fs::rename(&dest, &aside).map_err(FileError::io("moving aside", &dest))?;
            old = Some(aside);
        }
        if let Err(e) = std::fs::rename(&self.tmp, &dest) {
            if let Some(o) = &old {
                let _ = std::fs::rename(o, &dest);
            }
            return Err(FileError::io("moving the new directory to", &dest)(e));
        }
        self.committed = true;
        if let Some(o) = old {
            let removed = if o.is_dir() {
                std::fs::remove_dir_all(&o)
            } else {
                std::fs::remove_file(&o)
            };
            removed.map_err(FileError::io("removing the replaced", &o))?;
        }
        sync_dir(parent_of(&dest)).map_err(FileError::io("syncing the directory of", &dest))?;
        Ok(dest)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

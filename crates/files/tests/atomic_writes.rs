//! The atomic writers: what is left on disk after a success and after every kind of failure, and
//! the modes files and directories get.

use std::path::{Path, PathBuf};

use softplan_files::{FileError, OutputLock, TempDir, TempFile, write_atomic};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_rewritten_file_is_the_only_entry() {
    let d = scratch("rewrite");
    let p = d.join("a.json");
    write_atomic(&p, b"first").unwrap();
    write_atomic(&p, b"second").unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "second");
    assert_eq!(entries(&d), ["a.json"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_failed_write_leaves_no_temporary_file_and_names_the_path() {
    let d = scratch("fail");
    // The destination is a non-empty directory: the rename fails after the temporary file was
    // written.
    let taken = d.join("taken");
    std::fs::create_dir(&taken).unwrap();
    std::fs::write(taken.join("inner"), b"keep").unwrap();
    let e = write_atomic(&taken, b"x").unwrap_err();
    assert!(matches!(e, FileError::Io { .. }), "{e:?}");
    assert!(e.to_string().contains(&taken.display().to_string()), "{e}");
    assert_eq!(entries(&d), ["taken"]);
    assert_eq!(entries(&taken), ["inner"]);
    // A missing directory: nothing is created anywhere.
    let missing = d.join("missing").join("a.txt");
    let e = write_atomic(&missing, b"x").unwrap_err();
    assert!(
        e.to_string().contains(&missing.display().to_string()),
        "{e}"
    );
    assert_eq!(entries(&d), ["taken"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_temporary_file_is_committed_or_removed() {
    let d = scratch("tempfile");
    let dest = d.join("fig.png");
    let t = TempFile::beside(&dest);
    assert!(t.path().to_string_lossy().ends_with(".tmp.png"));
    std::fs::write(t.path(), b"png").unwrap();
    drop(t);
    assert!(entries(&d).is_empty(), "{:?}", entries(&d));
    let t = TempFile::beside(&dest);
    std::fs::write(t.path(), b"png").unwrap();
    t.commit().unwrap();
    assert_eq!(entries(&d), ["fig.png"]);
    // Committing what the writer never created fails, naming the destination.
    let e = TempFile::beside(&d.join("never.png")).commit().unwrap_err();
    assert!(e.to_string().contains("never.png"), "{e}");
    assert_eq!(entries(&d), ["fig.png"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_directory_is_committed_over_the_old_one_or_leaves_nothing_behind() {
    let d = scratch("dir");
    let dest = d.join("bag");
    // Dropped on an error path before its commit: nothing is left.
    let t = TempDir::beside(&dest).unwrap();
    std::fs::write(t.path().join("metadata.yaml"), b"half").unwrap();
    drop(t);
    assert!(entries(&d).is_empty(), "{:?}", entries(&d));
    // Committed: in place; committed again: replaces the old one, whose files are gone.
    let t = TempDir::beside(&dest).unwrap();
    std::fs::write(t.path().join("old.mcap"), b"1").unwrap();
    assert_eq!(t.commit().unwrap(), dest);
    let t = TempDir::beside(&dest).unwrap();
    std::fs::write(t.path().join("new.mcap"), b"2").unwrap();
    t.commit().unwrap();
    assert_eq!(entries(&d), ["bag"]);
    assert_eq!(entries(&dest), ["new.mcap"]);
    // A commit that fails (the new directory vanished): the old one is put back, nothing else
    // is left.
    let t = TempDir::beside(&dest).unwrap();
    std::fs::remove_dir(t.path()).unwrap();
    let e = t.commit().unwrap_err();
    assert!(e.to_string().contains(&dest.display().to_string()), "{e}");
    assert_eq!(entries(&d), ["bag"]);
    assert_eq!(entries(&dest), ["new.mcap"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_output_directory_is_locked_until_released() {
    let d = scratch("lock");
    let out = d.join("out");
    let held = OutputLock::acquire(&out).unwrap();
    match OutputLock::acquire(&out) {
        Err(FileError::Locked { holder, .. }) => assert_eq!(holder, Some(std::process::id())),
        other => panic!("expected Locked, got {other:?}"),
    }
    drop(held);
    assert!(entries(&out).is_empty());
    // A lock of a process that no longer exists is stale and replaced.
    std::fs::write(out.join(softplan_files::LOCK_FILE), "4000000000\n").unwrap();
    let again = OutputLock::acquire(&out).unwrap();
    drop(again);
    assert!(entries(&out).is_empty());
    std::fs::remove_dir_all(&d).unwrap();
}

/// Under umask 022 a written file is 0644 and a bag directory 0755 (readable by colleagues;
/// `tempfile` made them 0600 and 0700). The umask is the process's, so the check runs in a child
/// process started by `sh` with `umask 022`.
#[cfg(unix)]
#[test]
fn files_get_the_mode_of_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    const CHILD: &str = "SOFTPLAN_FILES_UMASK_022";
    if std::env::var_os(CHILD).is_none() {
        let exe = std::env::current_exe().unwrap();
        let status = std::process::Command::new("sh")
            .arg("-c")
            .arg("umask 022 && exec \"$0\" \"$@\"")
            .arg(exe)
            .args([
                "files_get_the_mode_of_the_umask",
                "--exact",
                "--test-threads=1",
            ])
            .env(CHILD, "1")
            .status()
            .unwrap();
        assert!(status.success(), "the check under umask 022 failed");
        return;
    }
    let d = scratch("umask");
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    let f = d.join("statistics.json");
    write_atomic(&f, b"{}").unwrap();
    assert_eq!(mode(&f), 0o644, "file mode {:o}", mode(&f));
    let bag = d.join("rosbag");
    let t = TempDir::beside(&bag).unwrap();
    std::fs::write(t.path().join("metadata.yaml"), b"x").unwrap();
    t.commit().unwrap();
    assert_eq!(mode(&bag), 0o755, "directory mode {:o}", mode(&bag));
    assert_eq!(mode(&bag.join("metadata.yaml")), 0o644);
    std::fs::remove_dir_all(&d).unwrap();
}

//! Every command the README, the docs and the example files show is run to its outcome: the
//! `softplan ...` / `cargo run --release -- ...` lines of the fenced shell / text code blocks of
//! `README.md` and `docs/*.md`, and the `#   cargo run --release -- ...` lines at the top of the
//! task files under `examples/`. Each must exit 0. Templates (with placeholders such as `DIR`,
//! `FILE` or `[--option]`) are not commands and are skipped; NLopt commands run only when the
//! binary is built with the `nlopt` feature. Commands run from the repository root in document
//! order (later commands read what earlier ones wrote under `out/`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The softplan arguments of a documented line, if it is a runnable command.
fn command_of(line: &str) -> Option<Vec<String>> {
    let line = line.trim().trim_start_matches('#').trim();
    // Drop a trailing comment.
    let line = match line.find(" #") {
        Some(i) => line[..i].trim_end(),
        None => line,
    };
    let rest = if let Some(r) = line.strip_prefix("cargo run --release -- ") {
        r
    } else if let Some(r) = line.strip_prefix("cargo run --release --features nlopt -- ") {
        if !cfg!(feature = "nlopt") {
            return None;
        }
        r
    } else {
        line.strip_prefix("softplan ")?
    };
    let template = ["[", "DIR", "FILE", "my_", "<", "...", " | ", "NAME"];
    if template.iter().any(|t| rest.contains(t)) {
        return None;
    }
    Some(rest.split_whitespace().map(str::to_string).collect())
}

/// Documented commands of one Markdown file: lines of fenced blocks that are not code of
/// another language (`sh`, `bash`, `text`, `console` or no info string).
fn markdown_commands(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in text.lines() {
        let t = line.trim_start();
        if let Some(info) = t.strip_prefix("```") {
            in_sh = !in_sh && matches!(info.trim(), "" | "sh" | "bash" | "text" | "console");
            continue;
        }
        if in_sh && let Some(c) = command_of(line) {
            out.push(c);
        }
    }
    out
}

/// Documented commands of the task files: their `#   cargo run --release -- ...` header lines.
fn example_commands(dir: &Path, out: &mut Vec<(PathBuf, Vec<String>)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            example_commands(&p, out);
        } else if p.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&p).unwrap();
            for line in text.lines().take_while(|l| l.starts_with('#')) {
                if let Some(c) = command_of(line) {
                    out.push((p.clone(), c));
                }
            }
        }
    }
}

#[test]
fn every_documented_command_runs() {
    let root = root();
    let mut commands: Vec<(PathBuf, Vec<String>)> = Vec::new();
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    for p in std::iter::once(root.join("README.md")).chain(docs) {
        for c in markdown_commands(&p) {
            commands.push((p.clone(), c));
        }
    }
    example_commands(&root.join("examples"), &mut commands);
    let mut seen = std::collections::HashSet::new();
    commands.retain(|(_, c)| seen.insert(c.clone()));
    assert!(
        commands.len() >= 10,
        "only {} commands found",
        commands.len()
    );
    for (file, args) in &commands {
        let out = Command::new(env!("CARGO_BIN_EXE_softplan"))
            .args(args)
            .current_dir(&root)
            .output()
            .expect("run softplan");
        assert!(
            out.status.success(),
            "{}: `softplan {}` failed:\n{}",
            file.display(),
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn templates_are_not_commands() {
    assert!(command_of("softplan plan --preset paper-line [--solver sqp]").is_none());
    assert!(command_of("softplan plan --task my_task.toml").is_none());
    assert_eq!(
        command_of("cargo run --release -- model info   # the arm").unwrap(),
        ["model", "info"]
    );
    assert!(command_of("cargo test --workspace").is_none());
}

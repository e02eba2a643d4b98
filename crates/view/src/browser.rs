//! Headless Chromium, to see the page as a person's browser shows it: a screenshot of the page
//! at a time and camera given in its URL fragment, or the page's DOM after it ran (its status
//! element says whether it rendered and which errors it met). Used by the browser test and by
//! `softplan view --screenshot`; the library starts the browser and returns what it made, and
//! prints nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::error::ViewError;

/// How long one browser run may take before it is stopped.
pub const TIMEOUT: Duration = Duration::from_secs(120);

/// A Chromium program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chromium {
    program: PathBuf,
}

/// What the page's status element says after it ran.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PageStatus {
    /// `rendered`, `failed` or `loading` (the script did not finish).
    pub state: String,
    /// Errors the page met, `|`-separated (empty when none).
    pub errors: String,
    /// The time sample shown.
    pub sample: Option<usize>,
}

fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// A `file://` URL of `page` (made absolute) with `fragment`.
pub fn file_url(page: &Path, fragment: &str) -> Result<String, ViewError> {
    let abs = std::fs::canonicalize(page).map_err(|e| ViewError::io("read", page, e))?;
    let mut url = String::from("file://");
    for c in abs.to_string_lossy().chars() {
        match c {
            ' ' => url.push_str("%20"),
            '#' => url.push_str("%23"),
            '?' => url.push_str("%3F"),
            '%' => url.push_str("%25"),
            c => url.push(c),
        }
    }
    if !fragment.is_empty() {
        url.push('#');
        url.push_str(fragment);
    }
    Ok(url)
}

impl Chromium {
    /// The browser named by `SOFTPLAN_CHROMIUM`, else the first of `chromium`,
    /// `chromium-browser`, `google-chrome`, `google-chrome-stable` on `PATH`.
    pub fn find() -> Option<Chromium> {
        if let Some(p) = std::env::var_os("SOFTPLAN_CHROMIUM") {
            let p = PathBuf::from(p);
            return p.is_file().then_some(Chromium { program: p });
        }
        [
            "chromium",
            "chromium-browser",
            "google-chrome",
            "google-chrome-stable",
        ]
        .iter()
        .find_map(|n| on_path(n))
        .map(|program| Chromium { program })
    }

    /// The program.
    pub fn program(&self) -> &Path {
        &self.program
    }

    fn err(&self, message: impl Into<String>) -> ViewError {
        ViewError::Browser {
            program: self.program.display().to_string(),
            message: message.into(),
        }
    }

    /// Run headless with a fresh profile: a `width` x `height` window at device scale 1, WebGL
    /// through SwiftShader (no GPU needed), no network services; `extra` adds the action.
    /// Returns stdout and stderr.
    fn run(
        &self,
        url: &str,
        size: (u32, u32),
        extra: &[String],
    ) -> Result<(String, String), ViewError> {
        let profile =
            tempfile::tempdir().map_err(|e| self.err(format!("temporary profile: {e}")))?;
        let out_path = profile.path().join("stdout.txt");
        let err_path = profile.path().join("stderr.txt");
        let open = |p: &Path| {
            std::fs::File::create(p).map_err(|e| self.err(format!("{}: {e}", p.display())))
        };
        let mut args: Vec<String> = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--force-color-profile=srgb",
            "--run-all-compositor-stages-before-draw",
            "--enable-logging=stderr",
        ]
        .map(String::from)
        .to_vec();
        args.push(format!(
            "--user-data-dir={}",
            profile.path().join("profile").display()
        ));
        args.push(format!("--window-size={},{}", size.0, size.1));
        args.extend_from_slice(extra);
        args.push(url.to_string());
        let mut child = Command::new(&self.program)
            .args(&args)
            .stdin(Stdio::null())
            .stdout(open(&out_path)?)
            .stderr(open(&err_path)?)
            .spawn()
            .map_err(|e| self.err(format!("cannot start: {e}")))?;
        let start = Instant::now();
        let status = loop {
            match child.try_wait() {
                Ok(Some(s)) => break s,
                Ok(None) if start.elapsed() > TIMEOUT => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(self.err(format!(
                        "still running after {} s: stopped",
                        TIMEOUT.as_secs()
                    )));
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(50)),
                Err(e) => return Err(self.err(format!("waiting: {e}"))),
            }
        };
        let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
        let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
        if !status.success() {
            return Err(self.err(format!("exited with {status}: {}", tail(&stderr))));
        }
        Ok((stdout, stderr))
    }

    /// A PNG screenshot of `page` with `fragment` (e.g. `t=2&camera=-45,30,2.5&ui=none`) in a
    /// `width` x `height` window, to `png`. Returns the browser's log (stderr).
    pub fn screenshot(
        &self,
        page: &Path,
        fragment: &str,
        size: (u32, u32),
        png: &Path,
    ) -> Result<String, ViewError> {
        let url = file_url(page, fragment)?;
        let target = if png.is_absolute() {
            png.to_path_buf()
        } else {
            std::env::current_dir()
                .map_err(|e| ViewError::io("write", png, e))?
                .join(png)
        };
        if let Some(d) = target.parent() {
            std::fs::create_dir_all(d).map_err(|e| ViewError::io("create directory", d, e))?;
        }
        let _ = std::fs::remove_file(&target);
        let (_, log) = self.run(&url, size, &[format!("--screenshot={}", target.display())])?;
        if !target.is_file() {
            return Err(self.err(format!(
                "wrote no screenshot {}: {}",
                target.display(),
                tail(&log)
            )));
        }
        Ok(log)
    }

    /// The DOM of `page` with `fragment` after its scripts ran, and the browser's log. With
    /// `virtual_time_ms`, the page first runs that long in virtual time (timers and animation
    /// frames as fast as they compute; for a page that plays, a budget of at least 1 ms: a
    /// budget of 0 never ends).
    pub fn dump_dom(
        &self,
        page: &Path,
        fragment: &str,
        size: (u32, u32),
        virtual_time_ms: Option<u32>,
    ) -> Result<(String, String), ViewError> {
        let url = file_url(page, fragment)?;
        let mut extra = vec!["--dump-dom".to_string()];
        if let Some(ms) = virtual_time_ms {
            extra.push(format!("--virtual-time-budget={}", ms.max(1)));
        }
        self.run(&url, size, &extra)
    }
}

fn tail(s: &str) -> String {
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(8)..].join("\n")
}

fn attribute(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let i = tag.find(&key)? + key.len();
    let j = tag[i..].find('"')?;
    Some(
        tag[i..i + j]
            .replace("&quot;", "\"")
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&amp;", "&"),
    )
}

impl PageStatus {
    /// Read the status element (`<div id="status" ...>`) of a dumped DOM; `None` without one.
    pub fn from_dom(dom: &str) -> Option<PageStatus> {
        let i = dom.find("id=\"status\"")?;
        let start = dom[..i].rfind('<')?;
        let end = i + dom[i..].find('>')?;
        let tag = &dom[start..end];
        Some(PageStatus {
            state: attribute(tag, "data-state").unwrap_or_default(),
            errors: attribute(tag, "data-errors").unwrap_or_default(),
            sample: attribute(tag, "data-sample").and_then(|s| s.parse().ok()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_element_is_read() {
        let dom = r#"<html><body><div id="status" hidden="" data-state="rendered" data-errors="" data-sample="12" data-time="0.24"></div></body></html>"#;
        let s = PageStatus::from_dom(dom).unwrap();
        assert_eq!(s.state, "rendered");
        assert_eq!(s.sample, Some(12));
        assert!(PageStatus::from_dom("<html></html>").is_none());
    }
}

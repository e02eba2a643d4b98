//! `softplan view INPUT`: a 3-D view of the arm. INPUT is a robot file (the arm at rest, or at
//! `--q`), or a directory that `softplan plan`, `simulate` or `experiment` wrote. Writes one
//! self-contained HTML page (`--out`), still images drawn without a browser (`--png`, `--gif`),
//! and a screenshot of the page in headless Chromium (`--screenshot`).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;
use serde::Serialize;
use softplan_view::browser::Chromium;
use softplan_view::still::{self, StillSettings};
use softplan_view::{CameraSpec, Input, ViewSettings};

use crate::{output, robot};

/// Arguments of `softplan view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A robot file (`.toml`, `.urdf`), or a directory written by `softplan plan`, `simulate`
    /// or `experiment`.
    pub input: PathBuf,
    /// The HTML page to write; default `DIR/view.html` for a directory, `out/view-<robot>.html`
    /// for a robot file (when no image is asked for).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Robot description the data was made with (directories only); default: the shipped
    /// robots/bellows_arm.toml.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// The URDF link that is the tip (URDF robot files only).
    #[arg(long)]
    pub tip: Option<String>,
    /// The configuration to show, comma-separated (robot files only; default: all zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q: Option<Vec<f64>>,
    /// A still image (PNG) drawn without a browser.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// An animated GIF of the whole motion, drawn without a browser.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// A PNG screenshot of the page in headless Chromium (must be installed).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Time of the still image and the screenshot [s]; default: the end.
    #[arg(long, allow_hyphen_values = true)]
    pub t: Option<f64>,
    /// Camera: `az,el[,dist]` (deg, deg, m) or a preset (iso, front, side, back, top).
    #[arg(long, default_value = "iso", allow_hyphen_values = true)]
    pub camera: String,
    /// Image size `WIDTHxHEIGHT` [px] of --png, --gif and --screenshot.
    #[arg(long, default_value = "1200x900")]
    pub size: String,
    /// Display rate of the time grid [Hz] (recorded series are interpolated onto it).
    #[arg(long, default_value_t = 50.0)]
    pub rate_hz: f64,
    /// Frames per second of --gif (of the motion's own time).
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    /// Which arm of an experiment the images show (its run directory's name); default: the first.
    #[arg(long)]
    pub arm: Option<String>,
    /// Print what was read and written as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct ViewReport {
    input: String,
    kind: &'static str,
    robot: String,
    samples: usize,
    duration_s: f64,
    arms: Vec<String>,
    files: Vec<String>,
}

fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let parsed = s
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)));
    match parsed {
        Some((w, h)) if (16..=8192).contains(&w) && (16..=8192).contains(&h) => Ok((w, h)),
        _ => {
            bail!("--size {s}: expected WIDTHxHEIGHT in pixels, each in 16..=8192 (e.g. 1200x900)")
        }
    }
}

/// Run `softplan view`.
pub fn run(a: ViewArgs) -> anyhow::Result<()> {
    let input = Input::classify(&a.input)?;
    let model = match &input {
        Input::Robot(p) => {
            if a.robot.is_some() {
                bail!(
                    "--robot names the robot of a directory's data; {} is a robot file itself",
                    p.display()
                );
            }
            robot::load(Some(p), a.tip.as_deref())?
        }
        _ => robot::load(a.robot.as_deref(), a.tip.as_deref())?,
    };
    let description = robot::description(match &input {
        Input::Robot(p) => Some(p.as_path()),
        _ => a.robot.as_deref(),
    })?;
    let camera: CameraSpec = a.camera.parse()?;
    let size = parse_size(&a.size)?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 60.0) {
        bail!("--fps {}: must be in (0, 60]", a.fps);
    }
    let settings = ViewSettings {
        rate_hz: a.rate_hz,
        ..ViewSettings::default()
    };
    let scene = input
        .scene(
            model.as_ref(),
            description.as_ref(),
            a.q.as_deref(),
            &settings,
            camera,
        )
        .with_context(|| format!("viewing {}", a.input.display()))?;
    let arms: Vec<String> = scene
        .tracks
        .iter()
        .filter(|t| t.role == softplan_view::Role::Arm)
        .map(|t| t.label.clone())
        .collect();
    let arm = match &a.arm {
        None => scene.main_arm(),
        Some(name) => scene
            .tracks
            .iter()
            .position(|t| &t.label == name && t.role == softplan_view::Role::Arm)
            .with_context(|| format!("--arm {name}: the arms are {}", arms.join(", ")))?,
    };
    let t = a.t.unwrap_or(scene.duration_s);
    let k = scene.sample_at(t)?;
    let images = a.png.is_some() || a.gif.is_some() || a.screenshot.is_some();
    let out = a.out.clone().or_else(|| {
        (!images).then(|| match &input {
            Input::Robot(_) => PathBuf::from(format!(
                "out/view-{}.html",
                softplan_files::safe_component(model.name())
            )),
            other => other.path().join("view.html"),
        })
    });
    let mut files = Vec::new();
    if let Some(path) = &out {
        softplan_view::write_html(&scene, path)?;
        files.push(path.display().to_string());
    }
    let still = StillSettings {
        width: size.0,
        height: size.1,
        camera: scene.camera,
        arm,
    };
    if let Some(png) = &a.png {
        still::write_png(&scene, k, &still, png)?;
        files.push(png.display().to_string());
    }
    if let Some(gif) = &a.gif {
        still::write_gif(&scene, &still, a.fps, gif)?;
        files.push(gif.display().to_string());
    }
    if let Some(shot) = &a.screenshot {
        screenshot(&scene, out.as_deref(), shot, t, size, a.arm.as_deref())?;
        files.push(shot.display().to_string());
    }
    let report = ViewReport {
        input: a.input.display().to_string(),
        kind: input.kind(),
        robot: model.name().to_string(),
        samples: scene.samples,
        duration_s: scene.duration_s,
        arms,
        files,
    };
    if a.json {
        return output::json(&report);
    }
    output::line(format!(
        "{} ({}, robot {}): {} samples over {:.2} s, arms: {}",
        report.input,
        report.kind,
        report.robot,
        report.samples,
        report.duration_s,
        report.arms.join(", ")
    ))?;
    for f in &report.files {
        output::line(format!("  wrote {f}"))?;
    }
    Ok(())
}

/// The page at time `t` in headless Chromium, without its controls, saved as `shot`. The page
/// is the one written to `page`, or a temporary one.
fn screenshot(
    scene: &softplan_view::Scene,
    page: Option<&Path>,
    shot: &Path,
    t: f64,
    size: (u32, u32),
    arm: Option<&str>,
) -> anyhow::Result<()> {
    let browser = Chromium::find().ok_or(softplan_view::ViewError::NoBrowser)?;
    let tmp;
    let page = match page {
        Some(p) => p.to_path_buf(),
        None => {
            tmp = tempfile::tempdir()?;
            let p = tmp.path().join("view.html");
            softplan_view::write_html(scene, &p)?;
            p
        }
    };
    let mut fragment = format!("t={t}&ui=still");
    if let Some(a) = arm {
        fragment.push_str(&format!("&arm={a}"));
    }
    let (dom, _) = browser.dump_dom(&page, &fragment, size, None)?;
    let status = softplan_view::browser::PageStatus::from_dom(&dom).unwrap_or_default();
    if status.state != "rendered" || !status.errors.is_empty() {
        bail!(
            "the page did not render in {}: state `{}`, errors: {}",
            browser.program().display(),
            status.state,
            status.errors
        );
    }
    browser.screenshot(&page, &fragment, size, shot)?;
    Ok(())
}

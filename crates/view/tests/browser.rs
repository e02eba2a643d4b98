//! The page in a real browser: headless Chromium (Debian's `chromium`) opens the HTML that
//! `softplan view` writes, and the screenshots are checked against the robot model.
//!
//! - A plan of `paper-line` at two times: the page draws a magenta marker at the arm's tip; its
//!   pixel centroid must be where the model's tip (forward kinematics at the plan's
//!   configuration of that time) projects through the same camera ([`Camera::project`]), within
//!   [`TOLERANCE_PX`]; the two frames must differ; the page must render with no error; played
//!   (in virtual time) it must reach the last sample without error.
//! - A robot file with one chamber's angle changed: that chamber, drawn in cyan on top, must sit
//!   where its angle puts it (its axis's mid-point projected) in both files, and so at another
//!   pixel place in the edited one.
//!
//! Without Chromium the tests skip with a message; with `SOFTPLAN_REQUIRE_BROWSER=1` (set by
//! `.ci/run`, which installs it) they fail instead.

use std::path::Path;

use softplan_model::algorithms::forward_kinematics;
use softplan_model::{RobotModel, SoftArm};
use softplan_planner::{Planner, Trajectory};
use softplan_view::browser::{Chromium, PageStatus};
use softplan_view::{Camera, CameraSpec, Motion, SceneBuilder, ViewSettings, write_html};

/// How far the drawn marker's centroid may be from the model's projected point \[px\].
const TOLERANCE_PX: f64 = 2.0;
/// The chamber's silhouette centroid against its axis's projected mid-point \[px\]: a tube's
/// silhouette under perspective is not centred on its axis (its nearer end is larger), so the
/// centroid sits a few pixels off; the *move* between the two files is compared more tightly.
const CHAMBER_TOLERANCE_PX: f64 = 8.0;
/// The chamber's move on the screen against the move of its projected mid-point \[px\].
const MOVE_TOLERANCE_PX: f64 = 2.0;
const SIZE: (u32, u32) = (800, 600);

fn browser() -> Option<Chromium> {
    match Chromium::find() {
        Some(b) => Some(b),
        None if std::env::var("SOFTPLAN_REQUIRE_BROWSER").is_ok_and(|v| v == "1") => {
            panic!(
                "SOFTPLAN_REQUIRE_BROWSER=1 but no Chromium was found (apt-get install chromium)"
            )
        }
        None => {
            #[allow(clippy::print_stderr)]
            {
                eprintln!(
                    "skipping the browser test: no Chromium found (apt-get install chromium; SOFTPLAN_REQUIRE_BROWSER=1 makes this a failure)"
                );
            }
            None
        }
    }
}

fn fragment(cam: &Camera, extra: &str) -> String {
    format!(
        "camera={},{},{}&target={},{},{}&fov={}&ui=none&{extra}",
        cam.azimuth_deg,
        cam.elevation_deg,
        cam.distance_m,
        cam.target[0],
        cam.target[1],
        cam.target[2],
        cam.fov_deg
    )
}

/// Screenshot the page and check that it rendered without error; the RGB pixels.
fn shoot(b: &Chromium, page: &Path, frag: &str, out: &Path) -> (image::RgbImage, PageStatus) {
    let status = page_status(b, page, frag, None);
    b.screenshot(page, frag, SIZE, out).expect("screenshot");
    let img = image::open(out).expect("read the screenshot").to_rgb8();
    assert_eq!((img.width(), img.height()), SIZE);
    (img, status)
}

/// The page's status after it ran (in `virtual_ms` of virtual time), checked: rendered, no
/// error in the page or in the browser's console log.
fn page_status(b: &Chromium, page: &Path, frag: &str, virtual_ms: Option<u32>) -> PageStatus {
    let (dom, log) = b
        .dump_dom(page, frag, SIZE, virtual_ms)
        .expect("dump the DOM");
    let status = PageStatus::from_dom(&dom).expect("the page has a status element");
    assert_eq!(
        status.state, "rendered",
        "page state; errors: {}",
        status.errors
    );
    assert!(
        status.errors.is_empty(),
        "the page logged errors: {}",
        status.errors
    );
    for line in log.lines() {
        assert!(
            !(line.contains("CONSOLE") && (line.contains("Uncaught") || line.contains("Error"))),
            "the browser logged a page error: {line}"
        );
    }
    status
}

/// Centroid (pixel centres) and count of the pixels that `is` accepts.
fn centroid(
    img: &image::RgbImage,
    is: impl Fn(&image::Rgb<u8>) -> bool,
) -> Option<([f64; 2], usize)> {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for (x, y, p) in img.enumerate_pixels() {
        if is(p) {
            sx += f64::from(x) + 0.5;
            sy += f64::from(y) + 0.5;
            n += 1;
        }
    }
    (n > 0).then(|| ([sx / n as f64, sy / n as f64], n))
}

fn magenta(p: &image::Rgb<u8>) -> bool {
    p[0] > 200 && p[1] < 60 && p[2] > 200
}
fn cyan(p: &image::Rgb<u8>) -> bool {
    p[0] < 60 && p[1] > 200 && p[2] > 200
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn paper_line(arm: &SoftArm) -> Trajectory {
    let file = softplan_planner::preset("paper-line").unwrap();
    let (start, task, settings) = file.resolve(arm).unwrap();
    let planner = Planner::new(arm, settings).unwrap();
    planner.plan(&start, &task, None).unwrap().trajectory
}

#[test]
fn a_plan_is_drawn_where_the_model_puts_it() {
    let Some(b) = browser() else { return };
    let arm = SoftArm::default_robot();
    let plan = paper_line(&arm);
    let settings = ViewSettings::default();
    let scene = SceneBuilder::new(&arm, settings.clone(), "paper-line", "browser test")
        .description(Some(arm.description().clone()))
        .arm(
            "plan",
            Motion::from_plan(&arm, &plan, settings.rate_hz).unwrap(),
        )
        .build()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("plan.html");
    write_html(&scene, &page).unwrap();
    // A fixed camera, not the scene's default.
    let cam = Camera {
        target: [-0.3, 0.35, 0.35],
        azimuth_deg: -60.0,
        elevation_deg: 28.0,
        distance_m: 2.4,
        fov_deg: 40.0,
    };
    // The model's configurations at the scene's grid times: the plan resampled at its rate.
    let fine = plan.resample(&arm, settings.rate_hz).unwrap();
    let mut data = arm.create_data();
    let mut frames = Vec::new();
    for t in [1.0, 4.0] {
        let k = scene.sample_at(t).unwrap();
        let (img, status) = shoot(
            &b,
            &page,
            &fragment(&cam, &format!("t={t}&marker=1")),
            &dir.path().join(format!("plan_{t}.png")),
        );
        assert_eq!(
            status.sample,
            Some(k),
            "the page shows sample {k} at t = {t}"
        );
        let ks = fine
            .t
            .iter()
            .position(|x| (x - scene.time(k)).abs() < 1e-9)
            .expect("the grid time is a resampled time");
        let tip = forward_kinematics(&arm, &mut data, &fine.q[ks])
            .unwrap()
            .position;
        let want = cam
            .project([tip[0], tip[1], tip[2]], SIZE.0, SIZE.1)
            .unwrap();
        let (got, n) = centroid(&img, magenta).expect("the tip marker is drawn");
        assert!(n >= 50, "the marker covers {n} pixels");
        let err = distance(got, want);
        #[allow(clippy::print_stderr)]
        {
            eprintln!(
                "t = {t}: marker centroid ({:.2}, {:.2}) px, model tip projected ({:.2}, {:.2}) px, error {err:.3} px ({n} marker pixels)",
                got[0], got[1], want[0], want[1]
            );
        }
        assert!(
            err <= TOLERANCE_PX,
            "t = {t}: the tip is drawn {err:.2} px from the model's tip"
        );
        frames.push((img, got));
    }
    let (a, b2) = (&frames[0].0, &frames[1].0);
    let changed = a
        .pixels()
        .zip(b2.pixels())
        .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 30))
        .count();
    assert!(
        changed > (SIZE.0 * SIZE.1 / 100) as usize,
        "the frames at t = 1 s and 4 s differ in only {changed} pixels"
    );
    assert!(
        distance(frames[0].1, frames[1].1) > 20.0,
        "the tip moved on the screen"
    );
    // Playing at twice the speed reaches the end of the 5 s plan within 4 s of virtual time.
    let status = page_status(&b, &page, "play=1&speed=2&ui=full", Some(4000));
    assert_eq!(
        status.sample,
        Some(scene.samples - 1),
        "playing reached the last sample"
    );
}

/// The mid-point of chamber `index`'s axis at `q = 0` in the world, from its angle and moment
/// arm in the segment's bottom-plate frame (straight segment: the axis is parallel to z).
fn chamber_mid(arm: &SoftArm, index: usize) -> [f64; 3] {
    let c = &arm.pressure_actuation().unwrap().chambers()[index];
    let h = match &arm.description().segments[0] {
        softplan_model::Segment::SoftJoint(j) => j.length,
        softplan_model::Segment::RigidLink(_) => unreachable!(),
    };
    let b = arm.chain().base();
    let local = [
        c.moment_arm * c.angle.cos(),
        c.moment_arm * c.angle.sin(),
        0.5 * h,
    ];
    b.transform_point(&local)
}

#[test]
fn a_wrong_chamber_angle_is_drawn_elsewhere() {
    let Some(b) = browser() else { return };
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/bellows_arm.toml"
    ))
    .unwrap();
    // The first chamber (joint0's +u, at +y) moved to 45 degrees.
    let edited = text.replacen(
        "angle = 1.5707963267948966",
        "angle = 0.7853981633974483",
        1,
    );
    assert_ne!(edited, text);
    let dir = tempfile::tempdir().unwrap();
    let cam = Camera::fit(
        &"-135,35,1.1".parse::<CameraSpec>().unwrap(),
        [-0.15, -0.15, 0.0],
        [0.15, 0.15, 0.25],
    );
    let mut seen = Vec::new();
    for (name, toml) in [("right", &text), ("wrong", &edited)] {
        let arm = SoftArm::from_toml_str(toml, name).unwrap();
        let scene = SceneBuilder::new(&arm, ViewSettings::default(), name, "browser test")
            .description(Some(arm.description().clone()))
            .arm("at rest", Motion::at_rest(&arm, &[0.0; 6]).unwrap())
            .build()
            .unwrap();
        let page = dir.path().join(format!("{name}.html"));
        write_html(&scene, &page).unwrap();
        let (img, _) = shoot(
            &b,
            &page,
            &fragment(&cam, "highlight=0"),
            &dir.path().join(format!("{name}.png")),
        );
        let (got, n) = centroid(&img, cyan).expect("the highlighted chamber is drawn");
        let want = cam.project(chamber_mid(&arm, 0), SIZE.0, SIZE.1).unwrap();
        let err = distance(got, want);
        #[allow(clippy::print_stderr)]
        {
            eprintln!(
                "{name} angle: chamber centroid ({:.2}, {:.2}) px, its axis's mid-point projected ({:.2}, {:.2}) px, error {err:.3} px ({n} pixels)",
                got[0], got[1], want[0], want[1]
            );
        }
        assert!(n >= 200, "the chamber covers {n} pixels");
        assert!(
            err <= CHAMBER_TOLERANCE_PX,
            "{name}: the chamber is drawn {err:.2} px from where its angle puts it"
        );
        seen.push((got, want));
    }
    let moved = distance(seen[0].0, seen[1].0);
    assert!(
        moved > 15.0,
        "the edited chamber moved only {moved:.1} px on the screen"
    );
    let got = [seen[1].0[0] - seen[0].0[0], seen[1].0[1] - seen[0].0[1]];
    let want = [seen[1].1[0] - seen[0].1[0], seen[1].1[1] - seen[0].1[1]];
    let err = distance(got, want);
    #[allow(clippy::print_stderr)]
    {
        eprintln!(
            "the chamber moved ({:.2}, {:.2}) px; its angle moves it ({:.2}, {:.2}) px; error {err:.3} px",
            got[0], got[1], want[0], want[1]
        );
    }
    assert!(
        err <= MOVE_TOLERANCE_PX,
        "the chamber moved {err:.2} px otherwise than its angle says"
    );
}

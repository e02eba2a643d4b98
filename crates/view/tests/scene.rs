//! The scene against the model, for every shipped robot: the tip slot is the model's tip, the
//! disks sit on the model's disk frames, the backbone samples lie on the constant-curvature arc
//! between them, the page's packed poses decode to the scene's, and bad inputs are typed errors.

use std::path::{Path, PathBuf};

use base64::Engine;
use softplan_model::algorithms::{forward_kinematics, frame_poses};
use softplan_model::{RobotModel, SoftArm};
use softplan_view::{
    CameraSpec, Input, Motion, SceneBuilder, ViewError, ViewSettings, html, scene_json,
};

fn robots() -> Vec<PathBuf> {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots"));
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 3);
    v
}

/// A configuration inside the limits, different per coordinate.
fn bent(arm: &SoftArm) -> Vec<f64> {
    let l = arm.limits();
    (0..arm.nq())
        .map(|i| 0.6 * l.upper[i] * if i % 3 == 0 { -1.0 } else { 0.7 })
        .collect()
}

#[test]
fn slots_are_the_models_poses_for_every_shipped_robot() {
    for path in robots() {
        let arm = SoftArm::from_path(&path).unwrap();
        let q = bent(&arm);
        let scene = SceneBuilder::new(&arm, ViewSettings::default(), "t", "t")
            .description(Some(arm.description().clone()))
            .arm("bent", Motion::at_rest(&arm, &q).unwrap())
            .build()
            .unwrap();
        let poses = scene.poses(0, 0);
        let mut data = arm.create_data();
        let tip = forward_kinematics(&arm, &mut data, &q).unwrap().position;
        let t = poses[scene.skeleton.tip_slot()].p;
        assert!(
            (0..3).all(|i| (t[i] - tip[i]).abs() < 1e-12),
            "{}",
            path.display()
        );
        let frames: Vec<_> = frame_poses(&data).collect();
        let sk = &scene.skeleton;
        let disks: usize = sk.soft.iter().map(|s| s.disks.len()).sum();
        let model_disks = arm
            .chain()
            .frames()
            .iter()
            .filter(|f| f.name.contains("/disk"))
            .count();
        assert_eq!(disks, model_disks, "{}", path.display());
        // Each disk slot is one of the model's disk frames, in order.
        let disk_frames: Vec<usize> = arm
            .chain()
            .frames()
            .iter()
            .enumerate()
            .filter(|(_, f)| f.name.contains("/disk"))
            .map(|(i, _)| i)
            .collect();
        for (slot, frame) in sk.soft.iter().flat_map(|s| s.disks.iter()).zip(disk_frames) {
            let (_, p) = &frames[frame];
            let s = poses[*slot].p;
            assert!(
                (0..3).all(|i| (s[i] - p[i]).abs() < 1e-12),
                "{}",
                path.display()
            );
        }
        // Backbone samples: unit-speed along the arc, every piece of one sub-joint the same chord.
        for seg in &sk.soft {
            let chords: Vec<f64> = seg
                .slots
                .windows(2)
                .map(|w| {
                    let (a, b) = (poses[w[0]].p, poses[w[1]].p);
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                })
                .collect();
            let max = chords.iter().copied().fold(0.0, f64::max);
            let min = chords.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(max - min < 1e-9, "{}: chords {min}..{max}", path.display());
            // Rings are perpendicular to the backbone: each slot's z axis is the arc's tangent.
            for w in seg.slots.windows(3) {
                let (a, c) = (poses[w[0]].p, poses[w[2]].p);
                let r = poses[w[1]].r;
                let d: [f64; 3] = std::array::from_fn(|i| c[i] - a[i]);
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let cos = (d[0] * r[0][2] + d[1] * r[1][2] + d[2] * r[2][2]) / n;
                assert!(cos > 1.0 - 1e-9, "{}", path.display());
            }
        }
        assert_eq!(
            sk.chambers.len(),
            arm.pressure_actuation().unwrap().num_chambers()
        );
        let page = html(&scene).unwrap();
        assert!(
            !page.contains("<script src") && !page.contains("<link"),
            "the page loads nothing"
        );
    }
}

#[test]
fn packed_poses_decode_to_the_scene() {
    let arm = SoftArm::default_robot();
    let scene = SceneBuilder::new(&arm, ViewSettings::default(), "t", "t")
        .description(Some(arm.description().clone()))
        .arm("bent", Motion::at_rest(&arm, &bent(&arm)).unwrap())
        .camera("side".parse::<CameraSpec>().unwrap())
        .build()
        .unwrap();
    let v: serde_json::Value = serde_json::from_str(&scene_json(&scene).unwrap()).unwrap();
    let t = &v["tracks"][0]["positions"];
    let scale = t["scale"].as_f64().unwrap();
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(t["data"].as_str().unwrap())
        .unwrap();
    let poses = scene.poses(0, 0);
    for (k, pose) in poses.iter().enumerate() {
        for i in 0..3 {
            let j = 2 * (3 * k + i);
            let x = f64::from(i16::from_le_bytes([bytes[j], bytes[j + 1]])) * scale;
            assert!((x - pose.p[i]).abs() <= 0.5 * scale + 1e-12);
        }
    }
    let pk = &v["tracks"][0]["pressures_kpa"];
    assert_eq!(pk["len"].as_u64().unwrap(), 12);
    assert_eq!(v["camera"]["azimuth_deg"].as_f64().unwrap(), 0.0);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let e = Input::classify(dir.path()).unwrap_err();
    assert!(matches!(e, ViewError::NotAnInput { .. }), "{e}");
    assert!(e.to_string().contains("trajectory.json"), "{e}");
    let txt = dir.path().join("notes.txt");
    std::fs::write(&txt, "x").unwrap();
    assert!(matches!(
        Input::classify(&txt),
        Err(ViewError::NotAnInput { .. })
    ));
    assert!(matches!(
        Input::classify(&dir.path().join("missing")),
        Err(ViewError::NotAnInput { .. })
    ));
    // A plan of another robot.
    let arm = SoftArm::default_robot();
    let plan = dir.path().join("plan");
    std::fs::create_dir(&plan).unwrap();
    let mut traj = softplan_planner::Trajectory::new(&arm, softplan_planner::Sampling::Knots);
    traj.push(
        0.0,
        vec![0.0; 6],
        vec![0.0; 6],
        vec![0.0; 6],
        vec![0.0; 12],
        vec![0.0; 12],
        [0.0; 3],
    );
    traj.robot = "another_arm".into();
    std::fs::write(plan.join("trajectory.json"), traj.to_json().unwrap()).unwrap();
    let input = Input::classify(&plan).unwrap();
    assert_eq!(input.kind(), "plan");
    let e = input
        .scene(
            &arm,
            Some(arm.description()),
            None,
            &ViewSettings::default(),
            CameraSpec::default(),
        )
        .unwrap_err();
    assert!(matches!(e, ViewError::RobotMismatch { .. }), "{e}");
    // A configuration of the wrong length, a bad rate.
    assert!(Motion::at_rest(&arm, &[0.0; 4]).is_err());
    let bad = ViewSettings {
        rate_hz: 0.0,
        ..ViewSettings::default()
    };
    let e = SceneBuilder::new(&arm, bad, "t", "t")
        .description(Some(arm.description().clone()))
        .arm("rest", Motion::at_rest(&arm, &[0.0; 6]).unwrap())
        .build()
        .unwrap_err();
    assert!(
        matches!(
            e,
            ViewError::Setting {
                field: "rate_hz",
                ..
            }
        ),
        "{e}"
    );
}

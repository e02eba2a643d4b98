//! The result's text forms: JSON that reads back into the same result, CSV with one column per
//! recorded quantity (the files are laid out by `softplan-experiment`); references read from the
//! planner's trajectory JSON shape.

mod common;

use softplan_model::SoftArm;
use softplan_sim::{
    Reference, ReferenceTrajectory, Simulation, SimulationResult, SimulationSettings,
};

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-sim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn the_result_round_trips_through_json_and_its_csv_has_every_column() {
    let arm = SoftArm::default_robot();
    let q0 = [0.3, -0.3, 0.2, 0.0, 0.1, 0.0];
    let q1 = [0.2, -0.2, 0.3, 0.1, 0.0, 0.1];
    let reference = Reference::Trajectory(ReferenceTrajectory::minimum_jerk(&q0, &q1, 1.0, 0.1));
    let settings = SimulationSettings {
        settle_time_s: 0.5,
        output_rate_hz: 50.0,
        ..SimulationSettings::default()
    };
    let res = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings)
        .unwrap()
        .run()
        .unwrap();
    // 1.5 s at 50 Hz: 76 rows (both ends).
    assert_eq!(res.series.len(), 76);
    let back: SimulationResult = serde_json::from_str(&res.to_json().unwrap()).unwrap();
    assert_eq!(back.statistics, res.statistics);
    assert_eq!(back.series, res.series);
    assert_eq!(back.settings, res.settings);

    let csv = res.timeseries_csv();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // t, q/qd/q_ref (6 each), p/p_ref/cmd (12 each), tip and reference tip.
    assert_eq!(header.len(), 1 + 18 + 36 + 6);
    assert_eq!(header[1], "q.joint0.u [rad]");
    assert!(header.contains(&"p_ref.joint2.-v [Pa]"));
    assert_eq!(lines.clone().count(), res.series.len());
    assert!(lines.all(|l| l.split(',').count() == header.len()));

    let stats = res.statistics.to_csv();
    assert!(stats.starts_with("window,statistic,x_m,y_m,z_m,total_m\n"));
    assert_eq!(stats.lines().count(), 1 + 3 + 3);
}

#[test]
fn a_planner_shaped_trajectory_file_drives_a_run() {
    let arm = SoftArm::default_robot();
    let r = common::paper_line_reference(&arm, 2.0, 0.1);
    // The planner's file: its own keys around the arrays this crate reads.
    let mut v = serde_json::to_value(&r).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.insert("schema_version".into(), 1.into());
    obj.insert("robot".into(), "bellows_arm".into());
    obj.insert(
        "sampling".into(),
        serde_json::json!({"kind": "knots", "dt": 0.1}),
    );
    obj.insert("summary".into(), serde_json::json!({"steps": 20}));
    let dir = tmpdir("planner");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let read = ReferenceTrajectory::from_path(&path).unwrap();
    assert_eq!(read, r);
    let settings = SimulationSettings {
        settle_time_s: 0.5,
        ..SimulationSettings::default()
    };
    let res = Simulation::new(
        std::sync::Arc::new(arm.clone()),
        &Reference::Trajectory(read),
        &settings,
    )
    .unwrap()
    .run()
    .unwrap();
    let span = res.statistics.reference_span.as_ref().unwrap();
    assert!(span.median.total < 0.01, "{span:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

//! The output layout: a run's four files, written atomically, refused whole when a number is not
//! finite.

use std::sync::Arc;

use softplan_experiment::{ExperimentError, layout};
use softplan_model::{RobotModel, SoftArm};
use softplan_sim::{Reference, Rows, Simulation, SimulationResult, SimulationSettings};

fn result() -> SimulationResult {
    let arm = SoftArm::default_robot();
    let settings = SimulationSettings {
        settle_time_s: 0.2,
        ..SimulationSettings::default()
    };
    let q = [0.2, -0.2, 0.3, 0.0, 0.1, 0.0];
    let reference = Reference::Step {
        from: q.to_vec(),
        to: q.to_vec(),
    };
    Simulation::new(Arc::new(arm), &reference, &settings)
        .unwrap()
        .run()
        .unwrap()
}

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_run_is_written_as_four_files_that_read_back() {
    let r = result();
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("run");
    let written = layout::write_simulation(&dir, &r).unwrap();
    assert_eq!(written.len(), 4);
    assert_eq!(
        names(&dir),
        [
            "simulation.json",
            "statistics.csv",
            "statistics.json",
            "timeseries.csv"
        ]
    );
    let back: SimulationResult =
        serde_json::from_str(&std::fs::read_to_string(dir.join("simulation.json")).unwrap())
            .unwrap();
    assert!(back == r, "simulation.json reads back into the same result");
    assert_eq!(
        std::fs::read_to_string(dir.join("timeseries.csv")).unwrap(),
        r.timeseries_csv()
    );
    // Rewriting leaves the same four files and nothing temporary.
    layout::write_simulation(&dir, &r).unwrap();
    assert_eq!(names(&dir).len(), 4);
}

#[test]
fn a_result_with_a_nan_is_never_written() {
    let mut r = result();
    let nq = SoftArm::default_robot().nq();
    let mut rows: Vec<Vec<f64>> = r.series.q.iter().map(|x| x.to_vec()).collect();
    rows[3][2] = f64::NAN;
    let mut table = Rows::with_capacity(nq, rows.len());
    for x in &rows {
        table.push(x);
    }
    r.series.q = table;
    let d = tempfile::tempdir().unwrap();
    let dir = d.path().join("run");
    match layout::write_simulation(&dir, &r) {
        Err(ExperimentError::NonFiniteOutput { field, .. }) => assert_eq!(field, "series.q[3][2]"),
        other => panic!("expected NonFiniteOutput, got {other:?}"),
    }
    assert!(!dir.exists(), "nothing may be written");
}

//! Joint trajectories from files (`softplan_planner::import`): the planner's JSON, plain JSON and
//! CSV give the same trajectory; pressures are always the model's, never the file's; bad input is
//! a typed error naming the file, the field or column, the sample and the value.

use softplan_model::{RobotModel, SoftArm};
use softplan_planner::{
    CheckSettings, DerivativeSource, PlanError, Planner, Trajectory, TrajectoryFormat,
    parse_trajectory, preset,
};

fn line_plan(arm: &SoftArm) -> Trajectory {
    let (start, task, settings) = preset("paper-line").unwrap().resolve(arm).unwrap();
    Planner::new(arm, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap()
        .trajectory
}

fn parse(text: &str, format: TrajectoryFormat, arm: &SoftArm) -> Result<Trajectory, PlanError> {
    parse_trajectory(text, "file.x", format, arm).map(|i| i.trajectory)
}

#[test]
fn the_plan_json_and_its_csv_export_read_back_to_the_same_trajectory_and_verdict() {
    let arm = SoftArm::default_robot();
    let plan = line_plan(&arm);
    let cs = CheckSettings::default();
    let want = plan.check(&arm, &cs).unwrap();
    assert!(want.feasible);
    for (text, format) in [
        (plan.to_json().unwrap(), TrajectoryFormat::Json),
        (plan.to_json().unwrap(), TrajectoryFormat::Plan),
        (plan.to_csv(), TrajectoryFormat::Csv),
    ] {
        let got = parse_trajectory(&text, "file.x", format, &arm).unwrap();
        assert_eq!(got.qd, DerivativeSource::File);
        assert_eq!(got.qdd, DerivativeSource::File);
        let tr = &got.trajectory;
        // `{}` of f64 round-trips: the samples are the plan's bit for bit.
        assert_eq!(
            (&tr.t, &tr.q, &tr.qd, &tr.qdd),
            (&plan.t, &plan.q, &plan.qd, &plan.qdd)
        );
        // The pressures are recomputed, and are the planner's.
        for (a, b) in tr
            .pressures
            .iter()
            .flatten()
            .zip(plan.pressures.iter().flatten())
        {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        let r = tr.check(&arm, &cs).unwrap();
        assert_eq!((r.feasible, r.violations.len()), (want.feasible, 0));
        assert_eq!(r.pressures, want.pressures);
    }
}

/// Regression: a plan file whose pressures were doctored (all zero, or garbage) used to be taken
/// at its word by whoever read the pressures; the import recomputes them from the model.
#[test]
fn doctored_pressures_in_a_plan_file_are_ignored() {
    let arm = SoftArm::default_robot();
    let plan = line_plan(&arm);
    let cs = CheckSettings::default();
    let want = plan.check(&arm, &cs).unwrap();
    let truth = parse(&plan.to_json().unwrap(), TrajectoryFormat::Plan, &arm).unwrap();
    for fill in [0.0, -3.0e7, 1.0e9] {
        let mut v: serde_json::Value = serde_json::from_str(&plan.to_json().unwrap()).unwrap();
        for key in ["pressures", "p_dot"] {
            for row in v[key].as_array_mut().unwrap() {
                for x in row.as_array_mut().unwrap() {
                    *x = serde_json::json!(fill);
                }
            }
        }
        let text = serde_json::to_string(&v).unwrap();
        let tr = parse(&text, TrajectoryFormat::Json, &arm).unwrap();
        assert_eq!(tr.pressures, truth.pressures, "fill {fill}");
        assert_eq!(tr.p_dot, truth.p_dot, "fill {fill}");
        assert!(tr.pressures.iter().flatten().all(|p| *p > 1e4));
        let r = tr.check(&arm, &cs).unwrap();
        assert_eq!(r.feasible, want.feasible);
        assert_eq!(r.margins, want.margins);
    }
    // The same for the CSV export with its p.* columns overwritten.
    let csv = plan.to_csv();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let cols: Vec<&str> = header.split(',').collect();
    let mut doctored = vec![header.to_string()];
    for l in lines {
        let f: Vec<String> = l
            .split(',')
            .zip(&cols)
            .map(|(x, c)| {
                if c.starts_with("p.") || c.starts_with("p_dot.") {
                    "0".into()
                } else {
                    x.to_string()
                }
            })
            .collect();
        doctored.push(f.join(","));
    }
    let tr = parse(&doctored.join("\n"), TrajectoryFormat::Csv, &arm).unwrap();
    assert_eq!(tr.pressures, truth.pressures);
}

#[test]
fn plain_json_and_csv_of_angles_only_get_spline_derivatives() {
    let arm = SoftArm::default_robot();
    let plan = line_plan(&arm);
    // The 200 Hz resampling, angles only, as another tool would export it.
    let fine = plan.resample(&arm, 200.0).unwrap();
    let json = serde_json::json!({
        "robot": arm.name(), "dof": 6, "t": fine.t, "q": fine.q,
    })
    .to_string();
    let names = arm.coordinate_names().join(",");
    let mut csv = format!("t,{names}\n");
    for j in 0..fine.len() {
        let row: Vec<String> = fine.q[j].iter().map(|x| format!("{x}")).collect();
        csv.push_str(&format!("{},{}\n", fine.t[j], row.join(",")));
    }
    let generic = csv.replacen(&names, "q0,q1,q2,q3,q4,q5", 1);
    let cs = CheckSettings::default();
    let want = fine.check(&arm, &cs).unwrap();
    let mut results = Vec::new();
    for (text, format) in [
        (json, TrajectoryFormat::Json),
        (csv, TrajectoryFormat::Csv),
        (generic, TrajectoryFormat::Csv),
    ] {
        let got = parse_trajectory(&text, "f", format, &arm).unwrap();
        assert_eq!(got.qd, DerivativeSource::CubicSpline);
        assert_eq!(got.qdd, DerivativeSource::CubicSpline);
        let tr = got.trajectory;
        // Interior samples: the spline's derivatives match the plan's motion closely.
        let n = tr.len();
        let (mut eqd, mut eqdd) = (0.0f64, 0.0f64);
        for j in 10..n - 10 {
            for i in 0..6 {
                eqd = eqd.max((tr.qd[j][i] - fine.qd[j][i]).abs());
                eqdd = eqdd.max((tr.qdd[j][i] - fine.qdd[j][i]).abs());
            }
        }
        assert!(
            eqd < 1e-4 && eqdd < 2e-2,
            "qd error {eqd}, qdd error {eqdd}"
        );
        let r = tr.check(&arm, &cs).unwrap();
        assert_eq!(r.feasible, want.feasible, "{:?}", r.violations);
        results.push(tr.pressures);
    }
    assert_eq!(results[0], results[1]);
    assert_eq!(results[1], results[2]);
}

#[test]
fn velocities_without_accelerations_differentiate_the_velocity_spline() {
    // A smooth motion at 100 Hz with exact velocities: qdd from the spline through qd is accurate
    // to O(h^3). (For the planner's own motions, whose jerk jumps at the knots, the spline
    // smooths qdd near the knots; export qdd with them, as `softplan plan` does.)
    let arm = SoftArm::default_robot();
    let q0 = [0.3, -0.4, 0.4, 0.0, 0.1, 0.0];
    let t: Vec<f64> = (0..=200).map(|j| j as f64 * 0.01).collect();
    let w = 1.5;
    let q: Vec<Vec<f64>> = t
        .iter()
        .map(|&x| q0.iter().map(|a| a + 0.1 * (w * x).sin()).collect())
        .collect();
    let qd: Vec<Vec<f64>> = t
        .iter()
        .map(|&x| vec![0.1 * w * (w * x).cos(); 6])
        .collect();
    let text = serde_json::json!({"t": t, "q": q, "qd": qd}).to_string();
    let got = parse_trajectory(&text, "f", TrajectoryFormat::Json, &arm).unwrap();
    assert_eq!(
        (got.qd, got.qdd),
        (DerivativeSource::File, DerivativeSource::CubicSpline)
    );
    let e = (0..t.len())
        .map(|j| (got.trajectory.qdd[j][0] + 0.1 * w * w * (w * t[j]).sin()).abs())
        .fold(0.0, f64::max);
    assert!(e < 1e-5, "qdd error {e}");
}

fn err_of(text: &str, format: TrajectoryFormat) -> String {
    let arm = SoftArm::default_robot();
    match parse_trajectory(text, "traj.in", format, &arm) {
        Ok(_) => panic!("accepted: {text}"),
        Err(e) => {
            let s = e.to_string();
            assert!(s.starts_with("traj.in"), "does not name the file: {s}");
            s
        }
    }
}

#[test]
fn bad_input_is_a_typed_error_naming_file_field_sample_and_value() {
    use TrajectoryFormat::{Csv, Json};
    let q = "[0.1,0.2,0.3,0.0,0.1,0.0]";
    let cases: Vec<(String, TrajectoryFormat, Vec<&str>)> = vec![
        (
            format!(r#"{{"t":[0.0,0.2,0.1],"q":[{q},{q},{q}]}}"#),
            Json,
            vec!["`t`", "sample 2", "0.1", "increase"],
        ),
        (
            format!(r#"{{"t":[0.0,0.1],"q":[{q},[0.1,0.2]]}}"#),
            Json,
            vec!["`q`", "sample 1", "2 values"],
        ),
        (
            format!(r#"{{"t":[0.0,0.1],"q":[{q},{q}],"bogus":1}}"#),
            Json,
            vec!["bogus"],
        ),
        (
            "t,q0,q1,q2,q3,q4,q5\n0,0.1,0.2,0.3,0,0.1,0\n0.1,0.1,NaN,0.3,0,0.1,0\n".into(),
            Csv,
            vec!["`q[1]`", "sample 1", "NaN", "not finite"],
        ),
        (
            "t,q0,q1,q2,q3,q4,q5\n0,0.1,0.2,0.3,0,0.1,0\n0.1,0.1,0.2,0.3,0\n".into(),
            Csv,
            vec!["`row`", "sample 1", "5 fields", "7 columns", "line 3"],
        ),
        (
            "t,q0,q1,q2,q3,q4,q5\n0,0.1,0.2,abc,0,0.1,0\n".into(),
            Csv,
            vec!["`q2`", "sample 0", "abc"],
        ),
        (
            "t,q0,q1,q2\n0,0.1,0.2,0.3\n".into(),
            Csv,
            vec!["dof 3", "has dof 6"],
        ),
        (
            "t,q0,q1,q2,q3,q4,q5,pressure\n0,0.1,0.2,0.3,0,0.1,0,1\n".into(),
            Csv,
            vec!["`header`", "column 8 `pressure`"],
        ),
        (
            "t,q0,q1,q2,q3,q4,q5,qd_q0\n0,0.1,0.2,0.3,0,0.1,0,1\n".into(),
            Csv,
            vec!["`header`", "1 velocity"],
        ),
        (
            "q0,t,q1,q2,q3,q4,q5\n0,0.1,0.2,0.3,0,0.1,0\n".into(),
            Csv,
            vec!["first column must be `t`"],
        ),
        (
            format!(r#"{{"robot":"other_arm","t":[0.0],"q":[{q}]}}"#),
            Json,
            vec!["`other_arm`", "bellows"],
        ),
        (
            r#"{"dof":3,"t":[0.0],"q":[[0.1,0.2,0.3]]}"#.into(),
            Json,
            vec!["dof 3", "dof 6"],
        ),
    ];
    for (text, format, needles) in cases {
        let e = err_of(&text, format);
        for n in needles {
            assert!(e.contains(n), "`{n}` missing from: {e}");
        }
    }
}

#[test]
fn a_plan_file_of_another_robot_is_refused_naming_both() {
    let arm = SoftArm::default_robot();
    let plan = line_plan(&arm);
    let mut v: serde_json::Value = serde_json::from_str(&plan.to_json().unwrap()).unwrap();
    v["robot"] = serde_json::json!("my_other_arm");
    let e = err_of(&v.to_string(), TrajectoryFormat::Plan);
    assert!(
        e.contains("`my_other_arm`") && e.contains(arm.name()),
        "{e}"
    );
}

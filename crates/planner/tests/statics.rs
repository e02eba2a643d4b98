//! Static IK that honours the actuation (`static_ik`): the paper's circle holds statically at
//! every way point, answers are verified independently, and failures are typed.

use softplan_model::{IkSettings, RobotModel, SoftArm, algorithms, inverse_kinematics};
use softplan_planner::{
    PlanError, StartState, StaticIkSettings, StaticMargin, StaticSource, preset, static_ik,
};

fn margin_of(robot: &SoftArm, q: &[f64]) -> StaticMargin {
    let mut data = robot.create_data();
    StaticMargin::of(robot, &mut data, q).unwrap()
}

#[test]
fn every_way_point_of_the_papers_circle_holds_statically_within_the_margin() {
    let robot = SoftArm::default_robot();
    let file = preset("paper-circle").unwrap();
    let task = file.task.build(&robot).unwrap();
    let margin = file.planner.pressure_margin;
    let settings = StaticIkSettings {
        pressure_margin: margin,
        ..StaticIkSettings::default()
    };
    let act = robot.pressure_actuation().unwrap();
    let lim = robot.limits();
    let mut data = robot.create_data();
    let mut plain_infeasible = 0;
    for (i, p) in task.points().iter().enumerate() {
        let s = static_ik(&robot, *p, None, &settings)
            .unwrap_or_else(|e| panic!("way point {i} {p:?}: {e}"));
        // Independently: the tip by forward kinematics, the pressures by static_pressures.
        let tip = algorithms::forward_kinematics(&robot, &mut data, &s.q)
            .unwrap()
            .position;
        let err = ((0..3).map(|k| (tip[k] - p[k]).powi(2)).sum::<f64>()).sqrt();
        assert!(err < 1e-6, "way point {i}: tip {err} m off");
        assert!((err - s.tip_residual_m).abs() < 1e-12);
        let pr = algorithms::static_pressures(&robot, &mut data, &s.q)
            .unwrap()
            .clone();
        for (c, ch) in act.chambers().iter().enumerate() {
            let band = margin * (ch.p_max - ch.p_min);
            assert!(
                pr[c] >= ch.p_min + band - 1.0 && pr[c] <= ch.p_max - band + 1.0,
                "way point {i}, chamber {}: {} Pa",
                ch.name,
                pr[c]
            );
            assert!((pr[c] - s.margin.pressures[c]).abs() < 1e-9);
        }
        assert!(s.margin.margin_fraction >= margin - 1e-6);
        for (j, q) in s.q.iter().enumerate() {
            assert!(*q >= lim.lower[j] && *q <= lim.upper[j]);
        }
        // The start state built from the point holds too (the planner refuses nothing).
        let start = StartState::from_position(&robot, *p, margin).unwrap();
        assert!(start.violations(&robot).is_empty());
        let ik = inverse_kinematics(&robot, &mut data, *p, None, &IkSettings::default()).unwrap();
        if margin_of(&robot, &ik.q).margin_fraction < 0.0 {
            plain_infeasible += 1;
            assert!(
                matches!(s.source, StaticSource::ConstrainedFromIk { .. }),
                "{:?}",
                s.source
            );
        }
    }
    // The plain IK branch is statically infeasible at the way points near y = 0 (what the old
    // docs took as evidence that the circle is infeasible); the constrained search holds them.
    assert!(plain_infeasible >= 3, "{plain_infeasible}");
}

#[test]
fn a_feasible_plain_ik_answer_is_kept_unchanged() {
    let robot = SoftArm::default_robot();
    let p = [-0.769, 0.075, 0.541]; // the paper's line start
    let s = static_ik(&robot, p, None, &StaticIkSettings::default()).unwrap();
    let mut data = robot.create_data();
    let ik = inverse_kinematics(
        &robot,
        &mut data,
        p,
        None,
        &IkSettings {
            seed: 1,
            ..IkSettings::default()
        },
    )
    .unwrap();
    assert_eq!(s.source, StaticSource::PlainIk { seed: 1 });
    assert_eq!(s.q, ik.q);
    assert_eq!(s.margin, margin_of(&robot, &ik.q));
}

#[test]
fn a_point_outside_the_workspace_is_a_typed_error_with_the_residual() {
    let robot = SoftArm::default_robot();
    let p = [2.0, 0.0, 0.5];
    match static_ik(&robot, p, None, &StaticIkSettings::default()) {
        Err(PlanError::NoStaticConfiguration {
            position,
            residual_m,
            margin_pa,
            margin_fraction,
            required_fraction,
            unbalanced,
        }) => {
            assert_eq!(unbalanced, None);
            assert_eq!(position, p);
            // The base is at the origin and the arm reaches 1.12 m: at least 0.9 m short.
            assert!(residual_m > 0.8 && residual_m.is_finite(), "{residual_m}");
            assert_eq!((margin_pa, margin_fraction), (None, None));
            assert_eq!(required_fraction, 0.01);
        }
        other => panic!("expected NoStaticConfiguration, got {other:?}"),
    }
}

#[test]
fn a_reachable_point_that_no_configuration_holds_reports_the_best_margin() {
    let robot = SoftArm::default_robot();
    // Straight above the base, 0.3 m up: the arm must fold back on itself; the configurations
    // that reach it need pressures outside the limits.
    let p = [0.0, 0.0, 0.3];
    let err = static_ik(&robot, p, None, &StaticIkSettings::default()).unwrap_err();
    match &err {
        PlanError::NoStaticConfiguration {
            residual_m,
            margin_pa: Some(pa),
            margin_fraction: Some(f),
            ..
        } => {
            assert!(*residual_m < 1e-6, "{residual_m}");
            assert!(*pa < 0.0 && *f < 0.01, "{pa} {f}");
        }
        other => panic!("expected NoStaticConfiguration with a margin, got {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("no statically feasible configuration found") && msg.contains("kPa"),
        "{msg}"
    );
}

#[test]
fn bad_settings_and_non_pressure_models_are_refused() {
    let robot = SoftArm::default_robot();
    let bad = StaticIkSettings {
        pressure_margin: 0.7,
        ..StaticIkSettings::default()
    };
    assert!(matches!(
        static_ik(&robot, [-0.3, 0.3, 0.3], None, &bad),
        Err(PlanError::InvalidSetting { ref field, .. }) if field == "pressure_margin"
    ));
    assert!(matches!(
        static_ik(
            &robot,
            [f64::NAN, 0.3, 0.3],
            None,
            &StaticIkSettings::default()
        ),
        Err(PlanError::InvalidTask { .. })
    ));
}

//! Time-optimal retiming (`softplan_planner::retime`): a known optimum (the bang-bang law of a
//! point mass driven by one antagonistic chamber pair), the speed factor's exact relation,
//! joint-velocity limits, rest to rest with monotone time, and the checker at the samples and at
//! 200 Hz for the paper's line and circle on the default arm and a plan on every other shipped
//! robot, for each rate bound.

use softplan_model::{
    Bias, Chain, Chamber, Frame, Inertia, JointKind, JointLimits, Pose, PressureActuation,
    RobotModel, SoftArm, load_robot,
};
use softplan_planner::{
    CheckSettings, PlanError, Planner, RateLimit, RetimeSettings, Retimed, Sampling, TaskFile,
    Trajectory, preset, retime,
};

/// A 1 kg point mass moving in the plane on two prismatic coordinates, no gravity, no spring or
/// damping, pushed along x by the chambers `+x`, `-x` and along y by `+y`, `-y` (each
/// `k = 1e-4 N/Pa`, 0..310 kPa, lag 0.2 s): the pressure needed is affine in the acceleration
/// with constant coefficients.
#[derive(Debug)]
struct PointMass {
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
    act: PressureActuation,
}

const K_N_PER_PA: f64 = 1e-4;
const MASS_KG: f64 = 1.0;

impl PointMass {
    fn new() -> Self {
        let id = Pose {
            r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            p: [0.0; 3],
        };
        let massless = Inertia {
            mass: 0.0,
            com: [0.0; 3],
            inertia_com: [[0.0; 3]; 3],
        };
        let frames = vec![
            Frame {
                name: "x".into(),
                placement: id,
                joint: JointKind::Prismatic {
                    axis: [1.0, 0.0, 0.0],
                    coord: 0,
                },
                body: massless,
            },
            Frame {
                name: "y".into(),
                placement: id,
                joint: JointKind::Prismatic {
                    axis: [0.0, 1.0, 0.0],
                    coord: 1,
                },
                body: Inertia {
                    mass: MASS_KG,
                    com: [0.0; 3],
                    inertia_com: [[1e-3, 0.0, 0.0], [0.0, 1e-3, 0.0], [0.0, 0.0, 1e-3]],
                },
            },
        ];
        let chain = Chain::new(frames, 2, id, id, [0.0, 0.0, 0.0]);
        let chamber = |name: &str, angle_deg: f64| Chamber {
            name: name.into(),
            coord: 0,
            angle: angle_deg.to_radians(),
            moment_arm: 1.0,
            area: K_N_PER_PA,
            count: 1,
            p_min: 0.0,
            p_max: 310e3,
            tau_p: 0.2,
        };
        let chambers = vec![
            chamber("+x", 90.0),
            chamber("-x", 270.0),
            chamber("+y", 180.0),
            chamber("-y", 0.0),
        ];
        PointMass {
            chain,
            names: vec!["x".into(), "y".into()],
            limits: JointLimits {
                lower: vec![-10.0; 2],
                upper: vec![10.0; 2],
            },
            act: PressureActuation::new(2, chambers, Bias::MidRange).expect("actuation"),
        }
    }
}

impl RobotModel for PointMass {
    fn name(&self) -> &str {
        "point mass"
    }
    fn chain(&self) -> &Chain {
        &self.chain
    }
    fn coordinate_names(&self) -> &[String] {
        &self.names
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
    fn actuation(&self) -> Option<&PressureActuation> {
        Some(&self.act)
    }
}

/// A straight move of `length` m along x in `samples` samples over 2 s (a smooth time law,
/// at rest at both ends).
fn straight(model: &dyn RobotModel, length: f64, samples: usize) -> Trajectory {
    let mut t = Trajectory::new(model, Sampling::Imported);
    for j in 0..samples {
        let w = j as f64 / (samples - 1) as f64;
        let (s, sd, sdd) = (
            w * w * (3.0 - 2.0 * w),
            (6.0 * w - 6.0 * w * w) / 2.0,
            (6.0 - 12.0 * w) / 4.0,
        );
        t.push(
            2.0 * w,
            vec![length * s, 0.0],
            vec![length * sd, 0.0],
            vec![length * sdd, 0.0],
            vec![0.0; 4],
            vec![0.0; 4],
            [0.0; 3],
        );
    }
    t
}

fn rate_check(rate: Option<RateLimit>) -> CheckSettings {
    CheckSettings {
        rate_limit: rate.unwrap_or(RateLimit::Lag),
        ..CheckSettings::default()
    }
}

/// Every property a retimed trajectory must have: monotone time, rest at both ends, the path
/// of the input, and the checker at the samples and at 200 Hz (with a rate bound; without one,
/// no pressure, joint or torque violation).
fn assert_sound(model: &dyn RobotModel, input: &Trajectory, r: &Retimed, rate: Option<RateLimit>) {
    let out = &r.trajectory;
    assert_eq!(out.sampling, Sampling::Retimed);
    assert!(out.t.windows(2).all(|w| w[1] > w[0]), "time increases");
    let still = |v: &[f64]| v.iter().all(|x| x.abs() < 1e-9);
    assert!(
        still(&out.qd[0]) && still(&out.qd[out.len() - 1]),
        "rest to rest"
    );
    if rate.is_some() {
        assert!(still(&out.qdd[0]) && still(&out.qdd[out.len() - 1]));
    }
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!(dist(&out.q[0], &input.q[0]) < 1e-9);
    assert!(dist(&out.q[out.len() - 1], &input.q[input.len() - 1]) < 1e-9);
    let cs = rate_check(rate);
    for (what, traj) in [
        ("samples", out.clone()),
        ("200 Hz", out.resample(model, 200.0).expect("resample")),
    ] {
        let report = traj.check(model, &cs).expect("check");
        let counted: Vec<_> = report
            .violations
            .iter()
            .filter(|v| {
                rate.is_some()
                    || matches!(
                        v.kind,
                        softplan_planner::BoundKind::PressureMax
                            | softplan_planner::BoundKind::PressureMin
                            | softplan_planner::BoundKind::JointLower
                            | softplan_planner::BoundKind::JointUpper
                            | softplan_planner::BoundKind::TorqueResidual
                    )
            })
            .collect();
        assert!(
            counted.is_empty(),
            "{} {what}: {} violations, first {}",
            model.name(),
            counted.len(),
            counted[0]
        );
    }
    assert!(r.summary.check.feasible);
}

#[test]
fn a_point_mass_retimes_to_the_analytic_bang_bang_law() {
    let robot = PointMass::new();
    let length = 0.8;
    let input = straight(&robot, length, 60);
    let settings = RetimeSettings {
        rate_limit: None,
        grid_intervals: Some(400),
        ..RetimeSettings::default()
    };
    let r = retime(&robot, &input, &settings).expect("retime");
    // |p - 155 kPa| <= 155 kPa - 3.1 kPa with p = 155 kPa +- m L sdd / (2 k): |sdd| <= U.
    let u = 2.0 * K_N_PER_PA * (155e3 - 3.1e3) / (MASS_KG * length);
    let t_opt = 2.0 / u.sqrt();
    let t = r.summary.motion_s;
    assert!(
        (t / t_opt - 1.0).abs() < 1e-9,
        "{t} vs the analytic {t_opt}"
    );
    assert_eq!(r.summary.pressure_only_s, t);
    assert_sound(&robot, &input, &r, None);
    // Full pressure at the start, braking into the end.
    assert!(matches!(
        r.active[0],
        softplan_planner::ActiveConstraint::PressureMax { .. }
            | softplan_planner::ActiveConstraint::PressureMin { .. }
    ));
    // With the lag bound the move is slower than the bound-free optimum, and sound.
    let lag = retime(&robot, &input, &RetimeSettings::default()).expect("retime lag");
    assert!(
        lag.summary.motion_s > t_opt * 1.05,
        "{}",
        lag.summary.motion_s
    );
    assert!(lag.summary.pressure_only_s <= lag.summary.motion_s);
    assert_sound(&robot, &input, &lag, Some(RateLimit::Lag));
}

#[test]
fn the_speed_factor_stretches_the_motion_exactly() {
    let robot = PointMass::new();
    let input = straight(&robot, 0.5, 40);
    for rate in [None, Some(RateLimit::Lag)] {
        let at = |f: f64| {
            let s = RetimeSettings {
                rate_limit: rate,
                speed_factor: f,
                ..RetimeSettings::default()
            };
            retime(&robot, &input, &s).expect("retime")
        };
        let (full, half) = (at(1.0), at(0.5));
        // The output's motion lasts motion / (f * repair) rounded up to whole control periods
        // (+ a period at rest at each end with a rate bound): at f = 0.5 twice that of f = 1,
        // to a control period.
        let (h, rest) = (0.005, if rate.is_some() { 2.0 * 0.005 } else { 0.0 });
        let out = |r: &Retimed| r.summary.duration_after_s - rest;
        let expect = |r: &Retimed| {
            let m = r.summary.motion_s / (r.summary.speed_factor * r.summary.repair_factor);
            (m / h - 1e-9).ceil() * h
        };
        assert!((out(&half) - expect(&half)).abs() < 1e-9);
        assert!((out(&full) - expect(&full)).abs() < 1e-9);
        assert_eq!(half.summary.motion_s, full.summary.motion_s);
        assert!(out(&half) >= 2.0 * out(&full) - h - 1e-9);
        // Every sample is on the 200 Hz grid.
        for t in &half.trajectory.t {
            assert!((t / h - (t / h).round()).abs() < 1e-6, "{t}");
        }
        assert_sound(&robot, &input, &half, rate);
    }
}

/// The paper's presets on the default arm, planned once.
fn paper_plan(name: &str) -> (SoftArm, Trajectory, softplan_planner::PlannerSettings) {
    let robot = SoftArm::default_robot();
    let (start, task, settings) = preset(name)
        .and_then(|f| f.resolve(&robot))
        .expect("preset");
    let plan = Planner::new(&robot, settings.clone())
        .and_then(|p| p.plan(&start, &task, None))
        .expect("plan");
    (robot, plan.trajectory, settings)
}

#[test]
fn the_paper_line_and_circle_retime_within_every_bound() {
    for name in ["paper-line", "paper-circle"] {
        let (robot, plan, planner) = paper_plan(name);
        let mut durations = Vec::new();
        for rate in [
            None,
            Some(RateLimit::Lag),
            Some(RateLimit::ConstantBox { rate_pa_s: None }),
        ] {
            let s = RetimeSettings {
                rate_limit: rate,
                ..RetimeSettings::from_planner(&planner)
            };
            let r = retime(&robot, &plan, &s).expect("retime");
            assert_sound(&robot, &plan, &r, rate);
            assert!(r.summary.duration_after_s < r.summary.duration_before_s);
            assert!(r.summary.pressure_only_s <= r.summary.motion_s * (1.0 + 1e-9));
            // A plan keeps its summary, with the new duration and bound.
            let sum = r.trajectory.summary.as_ref().expect("summary kept");
            assert_eq!(sum.duration_s, r.trajectory.duration());
            durations.push(r.summary.motion_s);
        }
        // The lag bound is the tightest, the constant box in between.
        assert!(
            durations[0] < durations[2] && durations[2] < durations[1],
            "{durations:?}"
        );
    }
}

#[test]
fn joint_velocity_limits_are_honoured() {
    let (robot, plan, planner) = paper_plan("paper-line");
    for rate in [None, Some(RateLimit::Lag)] {
        let free = retime(
            &robot,
            &plan,
            &RetimeSettings {
                rate_limit: rate,
                ..RetimeSettings::from_planner(&planner)
            },
        )
        .expect("retime");
        let top = |t: &Trajectory| {
            t.qd.iter()
                .flatten()
                .fold(0.0_f64, |m: f64, v: &f64| m.max(v.abs()))
        };
        let v_free = top(&free.trajectory);
        let limit = 0.5 * v_free;
        let capped = retime(
            &robot,
            &plan,
            &RetimeSettings {
                rate_limit: rate,
                joint_velocity_limits: vec![limit],
                ..RetimeSettings::from_planner(&planner)
            },
        )
        .expect("retime capped");
        let v = top(&capped.trajectory);
        assert!(v <= limit * 1.005, "{v} vs limit {limit}");
        assert!(capped.summary.motion_s > free.summary.motion_s);
        assert!(
            capped
                .active
                .contains(&softplan_planner::ActiveConstraint::VelocityLimit)
        );
        assert_sound(&robot, &plan, &capped, rate);
    }
}

#[test]
fn every_shipped_robot_retimes_its_example_plan() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    for (robot_file, task_file) in [
        (
            "robots/tri_chamber_arm.toml",
            "examples/tri_chamber_arm/reach.toml",
        ),
        (
            "robots/four_joint_arm.toml",
            "examples/four_joint_arm/reach.toml",
        ),
        ("robots/bellows_arm.toml", "examples/waypoints.toml"),
    ] {
        let robot =
            load_robot(std::path::Path::new(&format!("{root}/{robot_file}")), None).expect("robot");
        let robot = robot.as_ref();
        let file = TaskFile::from_path(std::path::Path::new(&format!("{root}/{task_file}")))
            .expect("task");
        let (start, task, planner) = file.resolve(robot).expect("resolve");
        let plan = Planner::new(robot, planner.clone())
            .and_then(|p| p.plan(&start, &task, None))
            .expect("plan");
        let r = retime(
            robot,
            &plan.trajectory,
            &RetimeSettings::from_planner(&planner),
        )
        .expect("retime");
        assert_sound(robot, &plan.trajectory, &r, Some(planner.rate_limit));
    }
}

#[test]
fn bad_input_is_refused_with_a_typed_error() {
    let robot = PointMass::new();
    let input = straight(&robot, 0.5, 10);
    let bad = RetimeSettings {
        speed_factor: 1.2,
        ..RetimeSettings::default()
    };
    assert!(matches!(
        retime(&robot, &input, &bad),
        Err(PlanError::InvalidSetting { field, .. }) if field == "speed_factor"
    ));
    let mut still = straight(&robot, 0.0, 5);
    still.q.iter_mut().for_each(|q| q[0] = 0.3);
    assert!(matches!(
        retime(&robot, &still, &RetimeSettings::default()),
        Err(PlanError::InvalidTask { .. })
    ));
    let mut short = input.clone();
    short.q[3] = vec![0.1];
    assert!(matches!(
        retime(&robot, &short, &RetimeSettings::default()),
        Err(PlanError::InvalidTask { .. })
    ));
    // A path whose static pressures leave the limits cannot be retimed: 400 kPa at rest on +x.
    let mut heavy = PointMass::new();
    heavy.act = PressureActuation::new(
        2,
        heavy.act.chambers().to_vec(),
        Bias::Fixed { pressure: 400e3 },
    )
    .expect("actuation");
    let e = retime(&heavy, &input, &RetimeSettings::default()).unwrap_err();
    assert!(matches!(e, PlanError::PathNotRetimeable { .. }), "{e}");
}

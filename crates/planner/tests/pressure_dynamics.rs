//! Slower pressure dynamics (larger `tau_p`) or a tighter constant rate box make the plan slower,
//! not infeasible.

use softplan_model::Segment;
use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, PlanOutcome, Planner, RateLimit, preset};

fn arm_with_lag_scale(scale: f64) -> SoftArm {
    let mut d = SoftArm::default_robot().description().clone();
    for s in &mut d.segments {
        if let Segment::SoftJoint(j) = s {
            for c in &mut j.chambers {
                c.tau_p *= scale;
            }
        }
    }
    SoftArm::from_description(d, "<scaled>").unwrap()
}

fn duration(robot: &SoftArm, rate: RateLimit) -> f64 {
    let mut file = preset("paper-line").unwrap();
    file.planner.rate_limit = rate;
    let (start, task, settings) = file.resolve(robot).unwrap();
    let plan = Planner::new(robot, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    assert_eq!(
        plan.outcome,
        PlanOutcome::Reached,
        "{rate:?}: {}",
        plan.summary().message
    );
    let cs = CheckSettings {
        rate_limit: rate,
        ..Default::default()
    };
    let fine = plan.trajectory.resample(robot, 200.0).unwrap();
    let r = fine.check(robot, &cs).unwrap();
    assert!(
        r.feasible,
        "{rate:?}: {:?}",
        &r.violations[..r.violations.len().min(3)]
    );
    plan.summary().duration_s
}

#[test]
fn slower_chambers_make_the_plan_slower() {
    let fast = duration(&SoftArm::default_robot(), RateLimit::Lag);
    let slow = duration(&arm_with_lag_scale(3.0), RateLimit::Lag);
    assert!(slow > fast, "tau_p x3: {slow} s vs {fast} s");
}

#[test]
fn a_tighter_constant_box_makes_the_plan_slower() {
    let robot = SoftArm::default_robot();
    let loose = duration(
        &robot,
        RateLimit::ConstantBox {
            rate_pa_s: Some(400e3),
        },
    );
    let tight = duration(
        &robot,
        RateLimit::ConstantBox {
            rate_pa_s: Some(100e3),
        },
    );
    assert!(
        tight > loose,
        "100 kPa/s: {tight} s vs 400 kPa/s: {loose} s"
    );
}

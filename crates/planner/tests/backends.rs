//! Every optimizer backend of the registry that is built into this build plans `paper-line`
//! to the goal with a feasible trajectory (the conformance run over the registry).
//! (NLopt's CCSAQ relies on the optimizer layer's rule that a "converged" point violating the
//! constraints gives way to the best feasible point seen: see `softplan_optim::Report`.)
#![allow(clippy::print_stderr)]

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, PlanOutcome, Planner, preset};

#[test]
fn every_built_backend_plans_paper_line() {
    let robot = SoftArm::default_robot();
    let mut tried = Vec::new();
    for info in softplan_optim::backends() {
        if !info.built || !info.inequality {
            continue;
        }
        let mut file = preset("paper-line").unwrap();
        file.planner.solver = info.name.to_string();
        let (start, task, settings) = file.resolve(&robot).unwrap();
        let plan = Planner::new(&robot, settings)
            .unwrap()
            .plan(&start, &task, None)
            .unwrap();
        let s = plan.summary();
        assert_eq!(
            plan.outcome,
            PlanOutcome::Reached,
            "{}: {}",
            info.name,
            s.message
        );
        let fine = plan.trajectory.resample(&robot, 200.0).unwrap();
        let r = fine.check(&robot, &CheckSettings::default()).unwrap();
        assert!(
            r.feasible,
            "{}: {:?}",
            info.name,
            &r.violations[..r.violations.len().min(3)]
        );
        tried.push(format!(
            "{}: {:.1} s robot time, {} steps, {:.2} s wall",
            info.name, s.duration_s, s.steps, s.timing.wall_time_s
        ));
    }
    assert!(!tried.is_empty());
    eprintln!("{}", tried.join("\n"));
}

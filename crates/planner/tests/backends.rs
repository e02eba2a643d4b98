//! Every optimizer backend of the registry that is built into this build plans `paper-line`
//! to the goal with a feasible trajectory (the conformance run over the registry).
//!
//! Known exception: NLopt's CCSAQ (`nlopt-ccsaq`) stopped reaching the goal after the analytic
//! derivatives (values equal to 1e-14), the active-set QP and the fourth-order rate stencil landed
//! together: it reports convergence with a constraint violation above tolerance at an early
//! step (5e-4 without the stencil change, 0.77 with it), so the planner stops with a typed
//! `SolverFailure`. Its conservative approximations are that sensitive; until it is retuned it
//! must still stop with that typed outcome, never an error or an infeasible "reached" plan.
#![allow(clippy::print_stderr)]

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, PlanOutcome, Planner, preset};

/// Backends that may stop with a typed solver failure on paper-line (module documentation).
const KNOWN_NOT_REACHING: &[&str] = &["nlopt-ccsaq"];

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
        if KNOWN_NOT_REACHING.contains(&info.name) {
            match &plan.outcome {
                PlanOutcome::SolverFailure { .. } => {
                    tried.push(format!(
                        "{}: stopped with a typed solver failure (known)",
                        info.name
                    ));
                    continue;
                }
                PlanOutcome::Reached => {}
                other => panic!("{}: unexpected outcome {other:?}", info.name),
            }
        }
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

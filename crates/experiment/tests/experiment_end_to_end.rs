//! A quick line experiment with the replanner's rows and a one-draw Monte-Carlo study, through
//! the library: the progress counts every simulated run once, the statistics hold every row, and
//! the layout writes exactly the documented files.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use softplan_experiment::{
    ClosedLoopSpec, Controller, ControllerOptions, Event, ExperimentSpec, MonteCarloSpec, Which,
    layout,
};
use softplan_model::{RobotModel, SoftArm};

fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p: PathBuf = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_quick_line_with_the_replanner_and_a_study_counts_and_writes_every_run() {
    let arm: Arc<dyn RobotModel> = Arc::new(SoftArm::default_robot());
    let c = |n: &str| Controller::new(n, ControllerOptions::default()).unwrap();
    let mut spec = ExperimentSpec::paper(Which::Line).unwrap();
    spec.quick = true;
    spec.closed_loop = Some(ClosedLoopSpec {
        controller: c("mpc"),
        goal: false,
    });
    spec.monte_carlo = Some(MonteCarloSpec {
        draws: 1,
        controllers: vec![c("default"), c("paper-pid"), c("mpc")],
    });
    assert_eq!(spec.simulations(), 5 + 2 + 3);
    let events = Mutex::new(Vec::new());
    let record = |e: &Event<'_>| {
        let line = match e {
            Event::PlanStarted { label } => format!("plan started {label}"),
            Event::PlanFinished { label, summary } => {
                format!("plan finished {label} {}", summary.outcome.as_str())
            }
            Event::SimulationsStarted { total } => format!("simulations {total}"),
            Event::SimulationFinished { done, total, .. } => format!("run {done}/{total}"),
            Event::SimulationsFinished { total } => format!("simulated {total}"),
            _ => return,
        };
        events.lock().unwrap().push(line);
    };
    let e = softplan_experiment::run(&arm, &spec, &record).unwrap();
    let events = events.into_inner().unwrap();
    let mut want = vec![
        "plan started paper-line".to_string(),
        format!(
            "plan finished paper-line {}",
            e.statistics.plan.outcome.as_str()
        ),
        "simulations 10".to_string(),
    ];
    want.extend((1..=10).map(|d| format!("run {d}/10")));
    want.push("simulated 10".into());
    assert_eq!(events, want);

    let s = &e.statistics;
    assert!(s.quick && s.plan.steps <= 12);
    assert!(s.mpc_nominal.is_some() && s.mpc_hardware_like.is_some());
    assert_eq!(s.mpc_realtime.len(), 2);
    let mc = s.monte_carlo.as_ref().unwrap();
    assert_eq!((mc.draws, mc.first_seed, mc.controllers.len()), (1, 1, 3));
    // The one draw of the default controller is the experiment's own hardware-like run (seed 1).
    assert_eq!(
        mc.controllers[0].draws[0].median_m,
        s.hardware_like.median.total
    );
    assert_eq!(
        mc.controllers[1].draws[0].median_m,
        s.hardware_like_pid_only.median.total
    );
    assert_eq!(
        mc.controllers[2].draws[0].median_m,
        s.mpc_hardware_like.as_ref().unwrap().median.total
    );

    let dir = tempfile::tempdir().unwrap();
    let written = layout::write_experiment(dir.path(), &e).unwrap();
    let mut want: Vec<String> = [
        "statistics.json",
        "targets.json",
        "trajectory.csv",
        "trajectory.json",
    ]
    .map(String::from)
    .to_vec();
    for run in [
        "hardware_like",
        "hardware_like_pid_only",
        "mpc_hardware_like",
        "mpc_nominal",
        "nominal",
        "nominal_pid_only",
        "step_baseline",
    ] {
        for f in [
            "simulation.json",
            "statistics.csv",
            "statistics.json",
            "timeseries.csv",
        ] {
            want.push(format!("{run}/{f}"));
        }
    }
    want.sort();
    assert_eq!(files_under(dir.path()), want);
    assert_eq!(written.len(), want.len());
    let back: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join(layout::STATISTICS_JSON)).unwrap(),
    )
    .unwrap();
    assert_eq!(back, serde_json::to_value(&e.statistics).unwrap());
    let md = softplan_experiment::markdown("line", s, &e.executed, e.baseline, &[], 1.0);
    assert!(
        md.contains("## Closed-loop replanner")
            && md.contains("## Monte Carlo (1 hardware-like draws")
    );
}

#[test]
fn goal_mode_steers_to_the_task_goal_without_the_plan() {
    let arm: Arc<dyn RobotModel> = Arc::new(SoftArm::default_robot());
    let mut spec = ExperimentSpec::paper(Which::Line).unwrap();
    spec.quick = true;
    spec.closed_loop = Some(ClosedLoopSpec {
        controller: Controller::new("mpc", ControllerOptions::default()).unwrap(),
        goal: true,
    });
    let e = softplan_experiment::run(&arm, &spec, &()).unwrap();
    assert_eq!(e.closed_loop.len(), 2);
    for r in &e.closed_loop {
        assert_eq!(r.mode, "goal");
        let d = r.final_distance_to_goal_m.unwrap();
        assert!(d.is_finite() && d < 0.05, "{}: {d} m", r.key);
    }
    assert!(
        e.statistics
            .mpc_realtime
            .iter()
            .all(|r| r.final_distance_to_goal_m.is_some())
    );
}

//! Plan a preset and print the summary: `cargo run -p softplan-planner --example plan_preset -- paper-line sqp`.
#![allow(clippy::print_stdout)]
use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, Planner, preset};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("paper-line");
    let robot = SoftArm::default_robot();
    let mut file = preset(name)?;
    if let Some(s) = args.get(2) {
        file.planner.solver = s.clone();
    }
    if let Ok(m) = std::env::var("SUBSTEPS") {
        file.planner.substeps = m.parse()?;
    }
    if let Ok(m) = std::env::var("RHO_END") {
        file.planner.solver_settings.cobyla.rho_end = m.parse()?;
    }
    if let Ok(m) = std::env::var("SQP_TOL") {
        let v: f64 = m.parse()?;
        file.planner.solver_settings.sqp.stationarity_tol = v;
        file.planner.solver_settings.sqp.complementarity_tol = v;
    }
    if let Ok(m) = std::env::var("RHO_BEGIN") {
        file.planner.solver_settings.cobyla.rho_begin = m.parse()?;
    }
    if let Ok(m) = std::env::var("MAXEV") {
        file.planner.solver_settings.cobyla.max_evaluations = m.parse()?;
    }
    if std::env::var("BACKWARD").is_ok() {
        file.planner.scheme = softplan_planner::Scheme::BackwardDifference;
        file.planner.substeps = 1;
    }
    if let Ok(m) = std::env::var("MARGIN") {
        file.planner.pressure_margin = m.parse()?;
    }
    let (start, task, settings) = file.resolve(&robot)?;
    println!("start q = {:?}\nstart p = {:?}", start.q, start.p);
    let plan = Planner::new(&robot, settings)?.plan(&start, &task, None)?;
    let s = plan.summary();
    if let Ok(p) = std::env::var("DUMP") {
        std::fs::write(p, plan.trajectory.to_json()?)?;
    }
    println!(
        "outcome {:?}: {}\nduration {:.2} s, steps {}, final distance {:.4} m, wall {:.3} s (solver {:.3} s), evals {:?}\nmargins {:?}",
        plan.outcome,
        s.message,
        s.duration_s,
        s.steps,
        s.final_distance_m,
        s.timing.wall_time_s,
        s.timing.solver_time_s,
        s.totals.evaluations,
        s.margins
    );
    let cs = CheckSettings {
        rate_limit: file.planner.rate_limit,
        ..Default::default()
    };
    let k = plan.trajectory.check(&robot, &cs)?;
    println!(
        "knots feasible {} ({} violations) margins {:?}",
        k.feasible,
        k.violations.len(),
        k.margins
    );
    let r = plan
        .trajectory
        .resample(&robot, 200.0)?
        .check(&robot, &cs)?;
    println!(
        "200 Hz feasible {} ({} violations) margins {:?}",
        r.feasible,
        r.violations.len(),
        r.margins
    );
    let mut times: Vec<String> = r
        .violations
        .iter()
        .map(|v| format!("{:.3}:{}:{:.0}", v.t, v.name, v.amount))
        .collect();
    times.dedup();
    println!("  {}", times.join(" "));
    if std::env::var("TAIL").is_ok() {
        for st in s.per_step.iter().rev().take(45).rev() {
            print!(
                "{}:{}:{:.4}:{}:{}:{:.2e} ",
                st.step, st.target, st.distance_m, st.status, st.iterations, st.cost
            );
        }
        println!();
    }
    for st in s
        .per_step
        .iter()
        .take(3)
        .chain(s.per_step.iter().rev().take(2))
    {
        println!(
            "  step {} {} it {} ev {:?} {:.4}s d {:.4}",
            st.step,
            st.status,
            st.iterations,
            st.evaluations,
            s.timing.step_wall_time_s[st.step - 1],
            st.distance_m
        );
    }
    Ok(())
}

#![allow(clippy::print_stdout, missing_docs)]
use softplan_optim::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case_name = args.get(1).map(|s| s.as_str()).unwrap_or("planner_like");
    let mode = match args.get(2).map(|s| s.as_str()) { Some("exact") => HessianMode::Exact, Some("gn") => HessianMode::GaussNewton, _ => HessianMode::Bfgs };
    let mut case = test_problems::by_name(case_name).unwrap();
    let mut s = SolverSettings::default();
    s.sqp.hessian = mode;
    let mut o = create("sqp", &s).unwrap();
    let mut obs = |r: &IterationRecord<'_>| { println!("it {:3} f={:.12} viol={:.2e} step={:.2e} kkt={:.2e} nf={}", r.iteration, r.cost, r.max_violation, r.step_norm.unwrap_or(0.0), r.kkt_residual.unwrap_or(0.0), r.evaluations); Control::Continue };
    let r = o.solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), Some(&mut obs)).unwrap();
    println!("{:?} f={:.12} it={} {}", r.status, r.cost, r.iterations, r.backend_status);
}

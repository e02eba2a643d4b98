//! Runs one backend on one test problem with a time limit (exploration aid).
#![allow(clippy::print_stdout)]
use softplan_optim::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mut s = SolverSettings::default();
    let t: f64 = a.get(3).and_then(|v| v.parse().ok()).unwrap_or(10.0);
    s.nlopt.max_time_s = Some(t);
    s.cobyla.max_time_s = Some(t);
    s.sqp.max_time_s = Some(t);
    s.auglag.max_time_s = Some(t);
    let mut case = test_problems::by_name(&a[2]).unwrap();
    let mut o = create(&a[1], &s).unwrap();
    let r = o.solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None).unwrap();
    println!("{:?} f={:.10} f*={:.10} viol={:e} it={} nf={} t={:?} {} {}", r.status, r.cost, case.f_star, r.max_violation, r.iterations, r.evaluations.cost, r.wall_time, r.backend_status, r.message);
}

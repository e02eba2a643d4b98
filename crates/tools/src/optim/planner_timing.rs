//! Times cold solves of the planner-shaped problem (18 variables, 180 inequalities): minimum and
//! median over 200 solves, per backend. `cargo run --release -p softplan-tools --bin
//! planner_timing [--features nlopt]`.
#![allow(clippy::print_stdout)]
use std::time::Instant;

use softplan_optim::*;
use softplan_optim_testproblems as test_problems;

fn main() {
    let mut variants: Vec<(&str, SolverSettings)> = vec![("sqp", SolverSettings::default())];
    let mut exact = SolverSettings::default();
    exact.sqp.hessian = HessianMode::Exact;
    variants.push(("sqp", exact));
    if backend_info("nlopt-slsqp").is_some_and(|b| b.built) {
        variants.push(("nlopt-slsqp", SolverSettings::default()));
    }
    for (name, s) in variants {
        let mut p = test_problems::PlannerLike::new();
        let mut o = create(name, &s).unwrap();
        let start = WarmStart::new(vec![0.0; 18]);
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..200 {
            let t = Instant::now();
            let r = o.solve(&mut p, &start, None).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let r = last.unwrap();
        println!(
            "{name:12} hessian={:?}: {:?} in {} iterations; min {:.3} ms, median {:.3} ms",
            s.sqp.hessian, r.status, r.iterations, times[0], times[100]
        );
    }
}

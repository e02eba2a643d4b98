//! Recomputes the planner-like reference optimum (printed as Rust constants):
//! `cargo run --release -p softplan-tools --bin planner_like_reference`.
#![allow(clippy::print_stdout)]
use softplan_optim::*;
use softplan_optim_testproblems as test_problems;
fn main() {
    let mut s = SolverSettings::default();
    s.sqp.hessian = HessianMode::Exact;
    s.sqp.stationarity_tol = 1e-12;
    s.sqp.complementarity_tol = 1e-12;
    s.sqp.feasibility_tol = 1e-13;
    let mut p = test_problems::PlannerLike::new();
    let mut o = create("sqp", &s).unwrap();
    let r = o
        .solve(&mut p, &WarmStart::new(vec![0.0; 18]), None)
        .unwrap();
    println!(
        "// {:?} kkt={:?} viol={:e}",
        r.status, r.kkt_residual, r.max_violation
    );
    println!("pub const PLANNER_X_STAR: [f64; 18] = {:?};", r.x);
    println!("pub const PLANNER_F_STAR: f64 = {:?};", r.cost);
}

#![allow(clippy::print_stdout, missing_docs)]
use softplan_optim::*;
fn main() {
    let mut rng = test_problems::SplitMix64(5);
    for mode in [HessianMode::Bfgs, HessianMode::Exact, HessianMode::GaussNewton] {
        let mut s = SolverSettings::default();
        s.sqp.hessian = mode;
        s.sqp.qp_screening = std::env::var("SCREEN").map(|v| v != "0").unwrap_or(true);
        for k in 0..6 {
            let mut p = test_problems::PlannerLike::new();
            let x0: Vec<f64> = if k == 0 { vec![0.0; 18] } else { (0..18).map(|_| 0.3 * (2.0 * rng.uniform() - 1.0)).collect() };
            let mut o = create("sqp", &s).unwrap();
            let r = o.solve(&mut p, &WarmStart::new(x0), None).unwrap();
            let nact = r.multipliers_ineq.as_ref().unwrap().iter().filter(|l| **l > 1e-8).count();
            println!("{mode:?} start {k}: {:?} f={:.12} it={} act={} t={:?}", r.status, r.cost, r.iterations, nact, r.wall_time);
            if k == 0 && mode == HessianMode::Exact { println!("x={:?}", r.x); }
        }
    }
    let mut p = test_problems::PlannerLike::new();
    let mut o = create("cobyla", &SolverSettings::default()).unwrap();
    let r = o.solve(&mut p, &WarmStart::new(vec![0.0; 18]), None).unwrap();
    println!("cobyla: {:?} f={:.12} it={}", r.status, r.cost, r.iterations);
}

#![allow(clippy::print_stdout, missing_docs)]
use clarabel::algebra::CscMatrix;
use clarabel::solver::*;
use softplan_optim::test_problems::SplitMix64;
fn main() {
    for m in [216usize, 100, 50, 30] { let n = 18usize;
    let mut r = SplitMix64(3);
    let mut cp = vec![0]; let mut rp = vec![]; let mut vp = vec![];
    for j in 0..n { for i in 0..=j { rp.push(i); vp.push(if i==j {2.0} else {0.01}); } cp.push(rp.len()); }
    let p = CscMatrix::new(n, n, cp, rp, vp);
    let mut ca = vec![0]; let mut ra = vec![]; let mut va = vec![];
    for _j in 0..n { for i in 0..m { ra.push(i); va.push(r.normal()); } ca.push(ra.len()); }
    let a = CscMatrix::new(m, n, ca, ra, va);
    let q: Vec<f64> = (0..n).map(|_| 3.0*r.normal()).collect();
    let b: Vec<f64> = (0..m).map(|_| 0.1 + r.uniform()).collect();
    for (name, refine, tol, eq) in [("default",true,1e-8,true),("tight",true,1e-10,true)] {
        let settings = DefaultSettings { verbose: false, presolve_enable: false, iterative_refinement_enable: refine, tol_gap_abs: tol, tol_gap_rel: tol, tol_feas: tol, equilibrate_enable: eq, ..DefaultSettings::default() };
        let mut s = DefaultSolver::new(&p, &q, &a, &b, &[NonnegativeConeT(m)], settings).unwrap();
        let t0 = std::time::Instant::now();
        let reps = 50;
        for _ in 0..reps { s.update_q(&q).unwrap(); s.solve(); }
        println!("m={m} {name}: {:?} per solve, {} iters, status {:?}", t0.elapsed()/reps, s.solution.iterations, s.solution.status);
    }
    }
}

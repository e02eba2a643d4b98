//! Every built backend on every conformance problem (`cargo bench -p softplan-optim
//! [--features nlopt]`). Each benchmark is one full solve from the problem's start point.
//!
//! Before measuring, each pair is solved once and a summary line (status, iterations,
//! evaluations) is printed; pairs that do not converge with the bench settings (3 s time
//! limit) are reported but not timed. `sqp-exact` is `sqp` with `HessianMode::Exact`;
//! `sqp-clarabel` and `sqp-exact-clarabel` the same with `qp_solver = "clarabel"`.

#![allow(missing_docs, clippy::print_stdout)]

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_optim::*;
use softplan_optim_testproblems as test_problems;

fn settings() -> SolverSettings {
    let mut s = SolverSettings::default();
    s.cobyla.max_time_s = Some(3.0);
    s.sqp.max_time_s = Some(3.0);
    s.auglag.max_time_s = Some(3.0);
    s.nlopt.max_time_s = Some(3.0);
    s
}

fn variants() -> Vec<(String, SolverSettings, &'static str)> {
    let mut v = Vec::new();
    for b in backends().into_iter().filter(|b| b.built) {
        v.push((b.name.to_string(), settings(), b.name));
        if b.name == "sqp" {
            let mut s = settings();
            s.sqp.hessian = HessianMode::Exact;
            v.push(("sqp-exact".to_string(), s.clone(), b.name));
            // the same two with clarabel instead of the active-set QP
            s.sqp.qp_solver = QpSolver::Clarabel;
            v.push(("sqp-exact-clarabel".to_string(), s, b.name));
            let mut s = settings();
            s.sqp.qp_solver = QpSolver::Clarabel;
            v.push(("sqp-clarabel".to_string(), s, b.name));
        }
    }
    v
}

fn bench_backends(c: &mut Criterion) {
    println!("| backend | problem | status | iterations | cost evals | gradient evals |");
    println!("| --- | --- | --- | ---: | ---: | ---: |");
    for (label, s, name) in variants() {
        let mut group = c.benchmark_group(label.clone());
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(300));
        group.measurement_time(Duration::from_secs(1));
        for mut case in test_problems::all() {
            let mut opt = create(name, &s).expect("built backend");
            let start = WarmStart::new(case.x0.clone());
            let r = match opt.solve(&mut *case.problem, &start, None) {
                Ok(r) => r,
                Err(e) => {
                    println!("| {label} | {} | error: {e} | | | |", case.name);
                    continue;
                }
            };
            println!(
                "| {label} | {} | {:?} | {} | {} | {} |",
                case.name, r.status, r.iterations, r.evaluations.cost, r.evaluations.gradient
            );
            if r.status != Status::Converged {
                continue;
            }
            group.bench_function(case.name, |bch| {
                bch.iter(|| opt.solve(&mut *case.problem, &start, None).expect("solve"))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench_backends);
criterion_main!(benches);

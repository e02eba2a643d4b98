//! Criterion benchmarks of the planner per optimizer backend: one horizon solve (the first one of
//! `paper-line`, cold from the held start; and step 21, warm-started from the shifted step-20
//! solution) and the whole `paper-line` plan. The plan's robot-time
//! duration, its number of receding-horizon steps and the median per-step solve time are printed
//! beside criterion's wall times, and the SQP iterations and evaluations of the two horizon
//! solves, and after each criterion bench the fastest, 10th-percentile and median wall time of
//! single calls (the load-robust figure on a shared machine). `sqp` runs twice: with the
//! active-set QP (`sqp`) and with clarabel (`sqp-clarabel`).
//! Figures and the machine are recorded in docs/planner.md and docs/benchmarks.md.
#![allow(clippy::print_stderr)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_model::SoftArm;
use softplan_optim::{QpSolver, WarmStart};
use softplan_planner::{Planner, preset};

/// `(label, backend, QP solver of sqp)`: every built backend with inequalities, and `sqp` once
/// per QP solver (`sqp` = the default active-set QP, `sqp-clarabel`); filtered by the
/// comma-separated labels in `SOFTPLAN_BENCH_BACKENDS`.
fn backends() -> Vec<(String, &'static str, Option<QpSolver>)> {
    let only = std::env::var("SOFTPLAN_BENCH_BACKENDS").ok();
    let mut out = Vec::new();
    for b in softplan_optim::backends() {
        if !(b.built && b.inequality) {
            continue;
        }
        if b.name == "sqp" {
            out.push(("sqp".to_string(), b.name, Some(QpSolver::ActiveSet)));
            out.push(("sqp-clarabel".to_string(), b.name, Some(QpSolver::Clarabel)));
        } else {
            out.push((b.name.to_string(), b.name, None));
        }
    }
    out.retain(|(label, _, _)| match &only {
        Some(list) => list.split(',').any(|n| n == label),
        None => true,
    });
    out
}

/// Per-call wall times of `f` over `calls` calls: fastest, 10th percentile and median \[ms\]. On a
/// loaded machine the fastest call is the load-robust estimate of the uncontended cost (criterion's
/// means move with the load).
fn fastest(calls: usize, mut f: impl FnMut()) -> [f64; 3] {
    let mut t: Vec<f64> = (0..calls)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(|a, b| a.total_cmp(b));
    [t[0], t[calls / 10], t[calls / 2]]
}

fn bench(c: &mut Criterion) {
    let robot = SoftArm::default_robot();
    for (label, name, qp) in backends() {
        let mut file = preset("paper-line").unwrap();
        file.planner.solver = name.to_string();
        if let Some(qp) = qp {
            file.planner.solver_settings.sqp.qp_solver = qp;
        }
        let (start, task, settings) = file.resolve(&robot).unwrap();
        let planner = Planner::new(&robot, settings.clone()).unwrap();

        // One horizon solve.
        let mut hp = planner.horizon_problem(&start, task.final_goal()).unwrap();
        let mut opt = softplan_optim::create(name, &settings.solver_settings).unwrap();
        let warm = WarmStart::new(hp.hold_start());
        let mut g = c.benchmark_group(format!("planner/{label}"));
        g.sample_size(if name == "sqp" { 50 } else { 10 });
        g.measurement_time(Duration::from_secs(5));
        hp.set_target(task.final_goal(), &[]);
        let r = opt.solve(&mut hp, &warm, None).unwrap();
        eprintln!(
            "planner/{label}: cold horizon solve {:?} in {} iterations, {} value / {} derivative evaluations",
            r.status, r.iterations, r.evaluations.constraints, r.evaluations.jacobian
        );
        g.bench_function("horizon_solve", |b| {
            b.iter(|| {
                hp.set_target(task.final_goal(), &[]);
                black_box(opt.solve(&mut hp, &warm, None).unwrap())
            })
        });
        let [f, p10, med] = fastest(if name == "sqp" { 300 } else { 10 }, || {
            hp.set_target(task.final_goal(), &[]);
            black_box(opt.solve(&mut hp, &warm, None).unwrap());
        });
        eprintln!(
            "planner/{label}: cold horizon solve fastest {f:.3} ms, p10 {p10:.3} ms, median {med:.3} ms"
        );

        // A warm-started horizon solve in mid-plan: step 21, from the shifted step-20 solution.
        let mut hp2 = planner.horizon_problem(&start, task.final_goal()).unwrap();
        let mut w = WarmStart::new(hp2.hold_start());
        for _ in 0..20 {
            let r = opt.solve(&mut hp2, &w, None).unwrap();
            let (next, _) = hp2.advance(&r.x).unwrap();
            hp2.set_state(next).unwrap();
            w = WarmStart::from_report(&r);
            w.shift(hp2.nq(), hp2.rows_per_knot(), 0);
            hp2.clamp(&mut w.x);
        }
        hp2.set_target(task.final_goal(), &[]);
        let r = opt.solve(&mut hp2, &w, None).unwrap();
        eprintln!(
            "planner/{label}: warm horizon solve (step 21) {:?} in {} iterations, {} value / {} derivative evaluations",
            r.status, r.iterations, r.evaluations.constraints, r.evaluations.jacobian
        );
        g.bench_function("horizon_solve_warm_step21", |b| {
            b.iter(|| {
                hp2.set_target(task.final_goal(), &[]);
                black_box(opt.solve(&mut hp2, &w, None).unwrap())
            })
        });
        let [f, p10, med] = fastest(if name == "sqp" { 300 } else { 10 }, || {
            hp2.set_target(task.final_goal(), &[]);
            black_box(opt.solve(&mut hp2, &w, None).unwrap());
        });
        eprintln!(
            "planner/{label}: warm horizon solve fastest {f:.3} ms, p10 {p10:.3} ms, median {med:.3} ms"
        );

        // The whole plan.
        let plan = planner.plan(&start, &task, None).unwrap();
        let s = plan.summary();
        let mut per: Vec<f64> = s.timing.step_wall_time_s.clone();
        per.sort_by(|a, b| a.total_cmp(b));
        eprintln!(
            "planner/{label}: paper-line {} in {:.2} s robot time, {} steps, wall {:.3} s, per-step solve median {:.2} ms (max {:.2} ms), {} iterations",
            s.outcome,
            s.duration_s,
            s.steps,
            s.timing.wall_time_s,
            1e3 * per[per.len() / 2],
            1e3 * per[per.len() - 1],
            s.totals.iterations
        );
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(if name == "sqp" { 5 } else { 30 }));
        g.bench_function("paper_line_plan", |b| {
            b.iter(|| black_box(planner.plan(&start, &task, None).unwrap()))
        });
        let [f, p10, med] = fastest(if name == "sqp" { 30 } else { 3 }, || {
            black_box(planner.plan(&start, &task, None).unwrap());
        });
        eprintln!(
            "planner/{label}: paper-line plan fastest {f:.1} ms, p10 {p10:.1} ms, median {med:.1} ms"
        );
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

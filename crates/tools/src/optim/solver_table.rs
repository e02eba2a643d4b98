//! Runs every built backend (or those named on the command line) on every test problem and
//! prints one line per run: `cargo run --release -p softplan-tools --bin solver_table [--features nlopt] -- [names…]`.
#![allow(clippy::print_stdout)]
use softplan_optim::*;
use softplan_optim_testproblems as test_problems;

fn main() {
    let settings = SolverSettings::default();
    let only: Vec<String> = std::env::args().skip(1).collect();
    for info in backends() {
        if !info.built || (!only.is_empty() && !only.iter().any(|o| o == info.name)) {
            continue;
        }
        for mut case in test_problems::all() {
            let mut opt = create(info.name, &settings).unwrap();
            let r = match opt.solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None) {
                Ok(r) => r,
                Err(e) => {
                    println!("{:8} {:14} error: {e}", info.name, case.name);
                    continue;
                }
            };
            let dx =
                r.x.iter()
                    .zip(&case.x_star)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
            println!(
                "{:8} {:14} {:18} f={:.10} df={:.2e} dx={:.2e} viol={:.1e} it={} nf={} ng={} t={:?} [{}] {}",
                info.name,
                case.name,
                format!("{:?}", r.status),
                r.cost,
                r.cost - case.f_star,
                dx,
                r.max_violation,
                r.iterations,
                r.evaluations.cost,
                r.evaluations.gradient,
                r.wall_time,
                r.backend_status,
                r.message
            );
        }
    }
}

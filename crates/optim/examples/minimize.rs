//! Defines a small constrained problem (Hock–Schittkowski 71) through the problem traits and
//! solves it with a backend chosen by name: `cargo run -p softplan-optim --example minimize
//! [backend]` (default `cobyla`; `softplan solvers` lists the names).
#![allow(clippy::print_stdout)]
use softplan_optim::*;

/// Hock–Schittkowski 71: min x0 x3 (x0+x1+x2) + x2
/// s.t. x0 x1 x2 x3 >= 25, x0²+x1²+x2²+x3² = 40, 1 <= x <= 5.
struct Hs71 {
    lb: [f64; 4],
    ub: [f64; 4],
}

impl Domain for Hs71 {
    fn dim(&self) -> usize {
        4
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}

impl Cost for Hs71 {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2])
    }
}

impl Constraints for Hs71 {
    fn num_ineq(&self) -> usize {
        1
    }
    fn num_eq(&self) -> usize {
        1
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 25.0 - x[0] * x[1] * x[2] * x[3]; // g(x) <= 0
        Ok(())
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        h[0] = x.iter().map(|v| v * v).sum::<f64>() - 40.0; // h(x) = 0
        Ok(())
    }
}

impl Problem for Hs71 {}

fn main() -> Result<(), OptimError> {
    let backend = std::env::args().nth(1).unwrap_or_else(|| "cobyla".into());
    let mut problem = Hs71 {
        lb: [1.0; 4],
        ub: [5.0; 4],
    };
    let mut solver = create(&backend, &SolverSettings::default())?;
    let report = solver.solve(
        &mut problem,
        &WarmStart::new(vec![1.0, 5.0, 5.0, 1.0]),
        None,
    )?;
    println!(
        "{backend}: {:?} after {} iterations, f = {:.8}, x = {:?}, violation {:.1e}",
        report.status, report.iterations, report.cost, report.x, report.max_violation
    );
    Ok(())
}

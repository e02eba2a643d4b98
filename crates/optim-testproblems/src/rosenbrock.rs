//! The tilted, constrained extended Rosenbrock function.

use crate::TestCase;
use crate::fn_problem::{FnProblem, none};

const RB_N: usize = 20;

/// Extended Rosenbrock in 20 variables (Moré–Garbow–Hillstrom no. 21: ten independent 2-D
/// Rosenbrock valleys, so the minimizer is unique), tilted by `+Σxᵢ` and constrained by
/// `Σxᵢ >= 20`, so the minimizer stays `(1, …, 1)` but the inequality is active with
/// multiplier 1: `f(x) = Σₖ [100(x₂ₖ₊₁ − x₂ₖ²)² + (1 − x₂ₖ)²] + Σᵢ xᵢ`, `−2 <= x <= 2`,
/// start `(−1.2, 1, −1.2, 1, …)`.
pub fn rosenbrock20() -> TestCase {
    let p = FnProblem {
        n: RB_N,
        mi: 1,
        me: 0,
        lb: vec![-2.0; RB_N],
        ub: vec![2.0; RB_N],
        f: |x| {
            let mut f = x.iter().sum::<f64>();
            for i in (0..RB_N).step_by(2) {
                let a = x[i + 1] - x[i] * x[i];
                f += 100.0 * a * a + (1.0 - x[i]) * (1.0 - x[i]);
            }
            f
        },
        df: |x, d| {
            d.iter_mut().for_each(|v| *v = 1.0);
            for i in (0..RB_N).step_by(2) {
                let a = x[i + 1] - x[i] * x[i];
                d[i] += -400.0 * x[i] * a - 2.0 * (1.0 - x[i]);
                d[i + 1] += 200.0 * a;
            }
        },
        g: |x, g| g[0] = RB_N as f64 - x.iter().sum::<f64>(),
        jg: |_, j| j.iter_mut().for_each(|v| *v = -1.0),
        h: none,
        jh: none,
        hess: |x, s, _, _, h| {
            let n = RB_N;
            h.iter_mut().for_each(|v| *v = 0.0);
            for i in (0..n).step_by(2) {
                h[i * n + i] += s * (1200.0 * x[i] * x[i] - 400.0 * x[i + 1] + 2.0);
                h[i * n + i + 1] += s * (-400.0 * x[i]);
                h[(i + 1) * n + i] += s * (-400.0 * x[i]);
                h[(i + 1) * n + i + 1] += s * 200.0;
            }
        },
    };
    let x0 = (0..RB_N)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    TestCase {
        name: "rosenbrock20",
        problem: Box::new(p),
        x0,
        x_star: vec![1.0; RB_N],
        f_star: RB_N as f64,
    }
}

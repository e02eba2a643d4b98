//! Validation of a problem and a start point before any backend touches them.

use crate::{OptimError, Problem, WarmStart};

/// Validates a problem and start point against each other. Used by every backend before it
/// touches the problem.
pub(crate) fn validate_input(problem: &dyn Problem, start: &WarmStart) -> Result<(), OptimError> {
    let n = problem.dim();
    if n == 0 {
        return Err(OptimError::DimensionMismatch {
            what: "problem dimension (must be at least 1)",
            expected: 1,
            got: 0,
        });
    }
    let (lb, ub) = problem.bounds();
    if lb.len() != n {
        return Err(OptimError::DimensionMismatch {
            what: "lower bounds",
            expected: n,
            got: lb.len(),
        });
    }
    if ub.len() != n {
        return Err(OptimError::DimensionMismatch {
            what: "upper bounds",
            expected: n,
            got: ub.len(),
        });
    }
    for i in 0..n {
        if lb[i].is_nan()
            || ub[i].is_nan()
            || lb[i] > ub[i]
            || lb[i] == f64::INFINITY
            || ub[i] == f64::NEG_INFINITY
        {
            return Err(OptimError::InvalidBounds {
                index: i,
                lower: lb[i],
                upper: ub[i],
            });
        }
    }
    if start.x.len() != n {
        return Err(OptimError::DimensionMismatch {
            what: "start point",
            expected: n,
            got: start.x.len(),
        });
    }
    check_finite("start point", &start.x)?;
    for i in 0..n {
        let v = start.x[i];
        if v < lb[i] || v > ub[i] {
            return Err(OptimError::StartOutsideBounds {
                index: i,
                value: v,
                lower: lb[i],
                upper: ub[i],
            });
        }
    }
    if let Some(l) = &start.multipliers_ineq {
        if l.len() != problem.num_ineq() {
            return Err(OptimError::DimensionMismatch {
                what: "warm-start inequality multipliers",
                expected: problem.num_ineq(),
                got: l.len(),
            });
        }
        check_finite("warm-start inequality multipliers", l)?;
    }
    if let Some(m) = &start.multipliers_eq {
        if m.len() != problem.num_eq() {
            return Err(OptimError::DimensionMismatch {
                what: "warm-start equality multipliers",
                expected: problem.num_eq(),
                got: m.len(),
            });
        }
        check_finite("warm-start equality multipliers", m)?;
    }
    if let Some(h) = &start.hessian {
        if h.len() != n * n {
            return Err(OptimError::DimensionMismatch {
                what: "warm-start Hessian (n*n entries)",
                expected: n * n,
                got: h.len(),
            });
        }
        check_finite("warm-start Hessian", h)?;
    }
    Ok(())
}

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), OptimError> {
    match v.iter().position(|a| !a.is_finite()) {
        Some(index) => Err(OptimError::NonFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

//! Small dense kernels on row-major `f64` slices, shared by `softplan-model` (forward dynamics),
//! `softplan-sim` (the plant's implicit step) and `softplan-optim` (the SQP's Hessian tests), and
//! a banded Cholesky for the planner's retiming (its Newton systems over a path grid).
//!
//! The matrices in softplan are small (a 6x6 mass matrix, an 18x18 quasi-Newton Hessian), the hot
//! loops must not allocate, and the caller owns the storage. This crate therefore works on plain
//! slices: an `n x n` matrix is `n * n` values in row-major order. For the symmetric matrices the
//! factorization is used on, row-major and column-major storage are the same, so an nalgebra
//! `DMatrix` can be passed as `m.as_slice()`.
//!
//! Why hand-written and not nalgebra's `Cholesky`: nalgebra's decomposition takes the matrix by
//! value and allocates its result; on the 6x6 mass matrix the in-place factor-and-solve here is
//! faster (`cargo bench -p softplan-dense`, figures in `docs/architecture.md`).

#![forbid(unsafe_code)]

mod banded;

pub use banded::{banded_cholesky_in_place, banded_cholesky_solve};

/// A Cholesky factorization met a pivot that is not positive and finite: the matrix is not
/// (numerically) positive definite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    /// Row/column of the failing pivot.
    pub index: usize,
    /// The pivot's value before the square root (zero, negative or not finite).
    pub pivot: f64,
}

impl std::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "matrix is not positive definite (pivot {} at index {})",
            self.pivot, self.index
        )
    }
}

impl std::error::Error for NotPositiveDefinite {}

/// `sum_i a_i b_i` over the common length.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `max_i |a_i|` (0 for an empty slice; NaN entries are skipped by `f64::max`).
#[inline]
pub fn inf_norm(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// `out = M v` for a row-major `M` of `out.len()` rows and `v.len()` columns.
pub fn mat_vec(m: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    debug_assert_eq!(m.len(), out.len() * n);
    for (i, o) in out.iter_mut().enumerate() {
        *o = dot(&m[i * n..(i + 1) * n], v);
    }
}

/// In-place Cholesky factorization `A = L L^T` of a symmetric positive-definite `n x n` matrix
/// stored row-major in `a`. Only the lower triangle is read; on success it holds `L` (the strict
/// upper triangle is left as it was and is never read by [`cholesky_solve`]).
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), NotPositiveDefinite> {
    debug_assert_eq!(a.len(), n * n);
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(NotPositiveDefinite { index: j, pivot: d });
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in (j + 1)..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Solve `L L^T x = b` in place for the factor `l` of [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    debug_assert_eq!(l.len(), n * n);
    debug_assert_eq!(b.len(), n);
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softplan_model::Rng;

    /// A random SPD matrix `B B^T + n I`, `B` uniform in [-1, 1) from the project's seeded
    /// generator.
    fn spd(n: usize, rng: &mut Rng) -> Vec<f64> {
        let b: Vec<f64> = (0..n * n).map(|_| rng.uniform_in(-1.0, 1.0)).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = dot(&b[i * n..(i + 1) * n], &b[j * n..(j + 1) * n]);
            }
            a[i * n + i] += n as f64;
        }
        a
    }

    #[test]
    fn solve_matches_nalgebra_and_residual_is_tiny() {
        let mut rng = Rng::new(3, 0);
        for n in [1, 2, 6, 18, 40] {
            let a = spd(n, &mut rng);
            let b: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.5).collect();
            let mut l = a.clone();
            cholesky_in_place(&mut l, n).unwrap();
            let mut x = b.clone();
            cholesky_solve(&l, n, &mut x);
            let mut r = vec![0.0; n];
            mat_vec(&a, &x, &mut r);
            for i in 0..n {
                assert!((r[i] - b[i]).abs() < 1e-12 * (1.0 + b[i].abs()), "n={n}");
            }
            let m = nalgebra::DMatrix::from_row_slice(n, n, &a);
            let xr = m
                .cholesky()
                .unwrap()
                .solve(&nalgebra::DVector::from_column_slice(&b));
            for i in 0..n {
                assert!((x[i] - xr[i]).abs() < 1e-12 * (1.0 + xr[i].abs()));
            }
        }
    }

    #[test]
    fn indefinite_and_nan_are_reported_with_the_pivot() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let e = cholesky_in_place(&mut a, 2).unwrap_err();
        assert_eq!(e.index, 1);
        assert!(e.pivot < 0.0);
        let mut a = vec![f64::NAN, 0.0, 0.0, 1.0];
        assert_eq!(cholesky_in_place(&mut a, 2).unwrap_err().index, 0);
        let mut a = vec![4.0, 0.0, 0.0, 0.0];
        let e = cholesky_in_place(&mut a, 2).unwrap_err();
        assert_eq!((e.index, e.pivot), (1, 0.0));
    }

    #[test]
    fn norms_and_products() {
        assert_eq!(dot(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]), 32.0);
        assert_eq!(inf_norm(&[1.0, -7.0, 3.0]), 7.0);
        assert_eq!(inf_norm(&[]), 0.0);
        let mut out = [0.0; 2];
        mat_vec(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[1.0, 0.0, -1.0], &mut out);
        assert_eq!(out, [-2.0, -2.0]);
    }
}

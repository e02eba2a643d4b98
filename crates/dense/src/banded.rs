//! In-place Cholesky factorization and solve of a symmetric positive-definite **banded** matrix,
//! on caller-owned storage: the Newton systems of the planner's time-optimal retiming
//! (`softplan_planner::retime`), whose barrier Hessian over a path grid of `n` points couples each
//! point only with its `w` neighbours on either side, so the factorization costs `O(n w^2)`
//! instead of `O(n^3)`.
//!
//! Storage: the lower band row by row, `w + 1` values per row, `band[i * (w + 1) + k]` =
//! `A[i][i - k]` for `k = 0..=w` (`k = 0` the diagonal); entries with `i - k < 0` are unused. The
//! factor `L` (lower triangular, same band) overwrites it.

use crate::NotPositiveDefinite;

/// Factor the banded SPD matrix in `band` (`n` rows, half-bandwidth `w`, the layout of the module
/// documentation) into `L L^T` in place.
pub fn banded_cholesky_in_place(
    band: &mut [f64],
    n: usize,
    w: usize,
) -> Result<(), NotPositiveDefinite> {
    let stride = w + 1;
    debug_assert_eq!(band.len(), n * stride);
    for i in 0..n {
        let first = i.saturating_sub(w);
        for j in first..=i {
            // A[i][j] - sum_{l} L[i][l] L[j][l] over the columns both rows reach.
            let mut s = band[i * stride + (i - j)];
            for l in first.max(j.saturating_sub(w))..j {
                s -= band[i * stride + (i - l)] * band[j * stride + (j - l)];
            }
            if j == i {
                if !(s > 0.0 && s.is_finite()) {
                    return Err(NotPositiveDefinite { index: i, pivot: s });
                }
                band[i * stride] = s.sqrt();
            } else {
                band[i * stride + (i - j)] = s / band[j * stride];
            }
        }
    }
    Ok(())
}

/// Solve `L L^T x = b` in place for the factor of [`banded_cholesky_in_place`].
pub fn banded_cholesky_solve(l: &[f64], n: usize, w: usize, b: &mut [f64]) {
    let stride = w + 1;
    debug_assert_eq!(l.len(), n * stride);
    debug_assert_eq!(b.len(), n);
    for i in 0..n {
        let mut s = b[i];
        for j in i.saturating_sub(w)..i {
            s -= l[i * stride + (i - j)] * b[j];
        }
        b[i] = s / l[i * stride];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n.min(i + w + 1) {
            s -= l[k * stride + (k - i)] * b[k];
        }
        b[i] = s / l[i * stride];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{cholesky_in_place, cholesky_solve};

    /// A random banded SPD matrix (dense row-major and band storage) from a fixed LCG.
    fn banded_spd(n: usize, w: usize, seed: &mut u64) -> (Vec<f64>, Vec<f64>) {
        let mut next = || {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut dense = vec![0.0; n * n];
        for i in 0..n {
            for j in i.saturating_sub(w)..i {
                let v = next();
                dense[i * n + j] = v;
                dense[j * n + i] = v;
            }
            dense[i * n + i] = 2.0 * w as f64 + 1.0 + next().abs();
        }
        let mut band = vec![0.0; n * (w + 1)];
        for i in 0..n {
            for k in 0..=w.min(i) {
                band[i * (w + 1) + k] = dense[i * n + i - k];
            }
        }
        (dense, band)
    }

    #[test]
    fn banded_solve_equals_the_dense_cholesky() {
        let mut seed = 11;
        for (n, w) in [(1, 0), (1, 2), (5, 1), (9, 2), (30, 3), (40, 7)] {
            let (dense, mut band) = banded_spd(n, w, &mut seed);
            let b: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).cos()).collect();
            banded_cholesky_in_place(&mut band, n, w).unwrap();
            let mut x = b.clone();
            banded_cholesky_solve(&band, n, w, &mut x);
            let mut l = dense.clone();
            cholesky_in_place(&mut l, n).unwrap();
            let mut xr = b.clone();
            cholesky_solve(&l, n, &mut xr);
            for i in 0..n {
                assert!(
                    (x[i] - xr[i]).abs() < 1e-12 * (1.0 + xr[i].abs()),
                    "n {n} w {w}"
                );
            }
        }
    }

    #[test]
    fn an_indefinite_band_is_reported_with_its_pivot() {
        // [[1, 2], [2, 1]] with half-bandwidth 1.
        let mut band = vec![1.0, 0.0, 1.0, 2.0];
        let e = banded_cholesky_in_place(&mut band, 2, 1).unwrap_err();
        assert_eq!(e.index, 1);
        assert!(e.pivot < 0.0);
    }
}

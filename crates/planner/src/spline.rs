//! The not-a-knot cubic spline (the default of MATLAB's `spline` and scipy's `CubicSpline`)
//! through sampled values: the derivatives an imported joint trajectory gets when its file has
//! only angles (velocity error `O(h^3)`, acceleration `O(h^2)` in the sample spacing).

/// First and second derivatives at the samples of the not-a-knot cubic spline through `y`
/// (one row per sample) over the times `t` (strictly increasing), per column. Three samples use
/// the parabola through them, two a line, one is at rest.
pub fn spline_derivatives(t: &[f64], y: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let n = t.len();
    let m = y.first().map_or(0, Vec::len);
    let mut d1 = vec![vec![0.0; m]; n];
    let mut d2 = vec![vec![0.0; m]; n];
    let mut col = vec![0.0; n];
    for i in 0..m {
        for j in 0..n {
            col[j] = y[j][i];
        }
        let (s, a) = spline_column(t, &col);
        for j in 0..n {
            d1[j][i] = s[j];
            d2[j][i] = a[j];
        }
    }
    (d1, d2)
}

/// Slopes and second derivatives of the not-a-knot cubic spline of one column.
fn spline_column(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len();
    if n < 2 {
        return (vec![0.0; n], vec![0.0; n]);
    }
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let del: Vec<f64> = (0..n - 1).map(|j| (y[j + 1] - y[j]) / h[j]).collect();
    if n == 2 {
        return (vec![del[0]; 2], vec![0.0; 2]);
    }
    if n == 3 {
        // The parabola through the three points.
        let a = (del[1] - del[0]) / (h[0] + h[1]);
        let s0 = del[0] - a * h[0];
        let s = vec![s0, s0 + 2.0 * a * h[0], s0 + 2.0 * a * (h[0] + h[1])];
        return (s, vec![2.0 * a; 3]);
    }
    // Tridiagonal system for the slopes s_j (de Boor's not-a-knot ends).
    let mut lower = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut upper = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    diag[0] = h[1];
    upper[0] = h[0] + h[1];
    rhs[0] = ((h[0] + 2.0 * upper[0]) * h[1] * del[0] + h[0] * h[0] * del[1]) / upper[0];
    for j in 1..n - 1 {
        lower[j] = h[j];
        diag[j] = 2.0 * (h[j - 1] + h[j]);
        upper[j] = h[j - 1];
        rhs[j] = 3.0 * (h[j] * del[j - 1] + h[j - 1] * del[j]);
    }
    let (a, b) = (h[n - 2], h[n - 3]);
    lower[n - 1] = a + b;
    diag[n - 1] = b;
    rhs[n - 1] = (a * a * del[n - 3] + (2.0 * (a + b) + a) * b * del[n - 2]) / (a + b);
    // Thomas algorithm.
    for j in 1..n {
        let w = lower[j] / diag[j - 1];
        diag[j] -= w * upper[j - 1];
        rhs[j] -= w * rhs[j - 1];
    }
    let mut s = vec![0.0; n];
    s[n - 1] = rhs[n - 1] / diag[n - 1];
    for j in (0..n - 1).rev() {
        s[j] = (rhs[j] - upper[j] * s[j + 1]) / diag[j];
    }
    // Second derivatives: at the left end of each interval, and the right end of the last.
    let mut acc = vec![0.0; n];
    for j in 0..n - 1 {
        acc[j] = (6.0 * del[j] - 4.0 * s[j] - 2.0 * s[j + 1]) / h[j];
    }
    let k = n - 2;
    acc[n - 1] = (-6.0 * del[k] + 2.0 * s[k] + 4.0 * s[k + 1]) / h[k];
    (s, acc)
}

#[cfg(test)]
mod tests {
    use super::spline_column;

    #[test]
    fn the_not_a_knot_spline_reproduces_cubics_on_uneven_samples() {
        let f = |t: f64| {
            (
                1.0 - 2.0 * t + 0.5 * t * t - 3.0 * t.powi(3),
                -2.0 + t - 9.0 * t * t,
                1.0 - 18.0 * t,
            )
        };
        for n in [4usize, 5, 9] {
            let t: Vec<f64> = (0..n)
                .map(|j| 0.1 * j as f64 + 0.013 * (j * j) as f64)
                .collect();
            let y: Vec<f64> = t.iter().map(|&x| f(x).0).collect();
            let (s, a) = spline_column(&t, &y);
            for j in 0..n {
                let e = f(t[j]);
                assert!(
                    (s[j] - e.1).abs() < 1e-9,
                    "n {n} j {j}: {} vs {}",
                    s[j],
                    e.1
                );
                assert!(
                    (a[j] - e.2).abs() < 1e-8,
                    "n {n} j {j}: {} vs {}",
                    a[j],
                    e.2
                );
            }
        }
        // The parabola and the line.
        let t = [0.0, 0.3, 0.4];
        let y: Vec<f64> = t.iter().map(|&x| 2.0 + x - 4.0 * x * x).collect();
        let (s, a) = spline_column(&t, &y);
        assert!((s[2] - (1.0 - 8.0 * 0.4)).abs() < 1e-12 && (a[1] + 8.0).abs() < 1e-12);
        let (s, a) = spline_column(&[0.0, 2.0], &[1.0, 2.0]);
        assert_eq!((s, a), (vec![0.5, 0.5], vec![0.0, 0.0]));
    }

    #[test]
    fn the_spline_derivatives_converge_at_their_order() {
        // sin on [0, 1]: halving h cuts the slope error by about 8 and the second derivative's
        // by about 4 (h^3 and h^2 at the ends).
        let err = |n: usize| {
            let t: Vec<f64> = (0..n).map(|j| j as f64 / (n - 1) as f64).collect();
            let y: Vec<f64> = t.iter().map(|x| (3.0 * x).sin()).collect();
            let (s, a) = spline_column(&t, &y);
            let mut e = (0.0f64, 0.0f64);
            for j in 0..n {
                e.0 = e.0.max((s[j] - 3.0 * (3.0 * t[j]).cos()).abs());
                e.1 = e.1.max((a[j] + 9.0 * (3.0 * t[j]).sin()).abs());
            }
            e
        };
        let (c, f) = (err(21), err(41));
        let r1 = c.0 / f.0;
        let r2 = c.1 / f.1;
        assert!(r1 > 6.0, "slope error ratio {r1}");
        assert!(r2 > 3.0, "second-derivative error ratio {r2}");
    }
}

//! The discrete form of the rate part's continuous-acceleration law (`rows.rs`): the point
//! accelerations `u_i = x'(s_i) / 2` as three-point stencils of the profile, the interval
//! midpoints' `x` and `u` of the cubic Hermite through the points, the evaluation grid (points and
//! midpoints), and the law carried to another grid.

/// `u_i = x'(s_i) / 2` of the grid point `i` as weights on `x_f, x_{f+1}, x_{f+2}`, with `f` its
/// stencil's first index: the three-point derivative inside (`f = i - 1`), `x_1 / (2 ds_0)` at
/// the start (`f = 0`), `-x_{N-1} / (2 ds_{N-1})` at the end (`f = N - 1`).
pub fn node(s: &[f64], i: usize) -> (usize, [f64; 3]) {
    let n = s.len() - 1;
    if i == 0 || i == n {
        let f = if i == 0 { 0 } else { n - 1 };
        let h = s[f + 1] - s[f];
        (f, [-0.5 / h, 0.5 / h, 0.0])
    } else {
        let (h0, h1) = (s[i] - s[i - 1], s[i + 1] - s[i]);
        let (w0, w1) = (h1 / (h0 + h1), h0 / (h0 + h1));
        (
            i - 1,
            [-0.5 * w0 / h0, 0.5 * (w0 / h0 - w1 / h1), 0.5 * w1 / h1],
        )
    }
}

/// Evaluation point `e` of the grid `s` (points `e = 2 i`, midpoints `e = 2 i + 1`): its
/// stencil's first index and `x_e`, `u_e` as weights on the four `x` from there.
pub fn stencil(s: &[f64], e: usize) -> (usize, [f64; 4], [f64; 4]) {
    let i = e / 2;
    let (fi, ui) = node(s, i);
    if e.is_multiple_of(2) {
        let mut wx = [0.0; 4];
        wx[i - fi] = 1.0;
        return (fi, wx, [ui[0], ui[1], ui[2], 0.0]);
    }
    let (fj, uj) = node(s, i + 1);
    let h = s[i + 1] - s[i];
    let (mut wx, mut wu) = ([0.0; 4], [0.0; 4]);
    // x_mid = (x_i + x_{i+1}) / 2 + h (u_i - u_{i+1}) / 4,
    // u_mid = 3 (x_{i+1} - x_i) / (4 h) - (u_i + u_{i+1}) / 4.
    wx[i - fi] += 0.5;
    wx[i + 1 - fi] += 0.5;
    wu[i - fi] -= 0.75 / h;
    wu[i + 1 - fi] += 0.75 / h;
    for k in 0..3 {
        wx[fi + k - fi] += 0.25 * h * ui[k];
        wx[fj + k - fi] -= 0.25 * h * uj[k];
        wu[fi + k - fi] -= 0.25 * ui[k];
        wu[fj + k - fi] -= 0.25 * uj[k];
    }
    (fi, wx, wu)
}

/// The point accelerations `u_i` of the profile `x` (`N + 1` values) on the grid `s`.
pub fn point_accelerations(s: &[f64], x: &[f64]) -> Vec<f64> {
    (0..s.len())
        .map(|i| {
            let (f, w) = node(s, i);
            (0..3)
                .map(|k| w[k] * x.get(f + k).copied().unwrap_or(0.0))
                .sum()
        })
        .collect()
}

/// The continuous law of the profile `x` on the grid `s` (the cubic Hermite through the `x_i`
/// with slopes `2 u_i`) at the increasing positions `at`: a profile carried to another grid.
pub fn law_at(s: &[f64], x: &[f64], at: &[f64]) -> Vec<f64> {
    let u = point_accelerations(s, x);
    let n = s.len() - 1;
    let mut i = 0;
    at.iter()
        .map(|&v| {
            while i + 1 < n && s[i + 1] <= v {
                i += 1;
            }
            let h = s[i + 1] - s[i];
            let w = ((v - s[i]) / h).clamp(0.0, 1.0);
            let (w2, w3) = (w * w, w * w * w);
            ((2.0 * w3 - 3.0 * w2 + 1.0) * x[i]
                + (w3 - 2.0 * w2 + w) * 2.0 * u[i] * h
                + (-2.0 * w3 + 3.0 * w2) * x[i + 1]
                + (w3 - w2) * 2.0 * u[i + 1] * h)
                .max(0.0)
        })
        .collect()
}

/// The evaluation grid of the grid `s`: its points and interval midpoints.
pub fn evaluation_grid(s: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * s.len() - 1);
    for w in s.windows(2) {
        out.push(w[0]);
        out.push(0.5 * (w[0] + w[1]));
    }
    out.extend(s.last());
    out
}

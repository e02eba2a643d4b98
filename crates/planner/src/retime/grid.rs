//! The path grid `0 = s_0 < s_1 < ... < s_N = 1` the retiming discretizes on.
//!
//! With the pressure limits only, the grid is uniform (as TOPP-RA's). With a pressure-rate bound
//! it is refined towards both ends by the quintic smoothstep `s = 10 r^3 - 15 r^4 + 6 r^5` of a
//! uniform `r`: a rate-limited start from rest moves as `s ~ t^3` (the pressure, and with it the
//! path acceleration, can only ramp up), and under that law points `s ~ r^3` are equally spaced in
//! time, so no interval near rest lasts much longer than its neighbours.

/// How the grid points are spread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridKind {
    /// Equally spaced in `s`.
    Uniform,
    /// Refined towards both ends (module documentation).
    EndRefined,
}

/// The grid of `n` intervals (`n + 1` points) of `kind`.
pub fn grid(n: usize, kind: GridKind) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            let r = i as f64 / n as f64;
            match kind {
                GridKind::Uniform => r,
                GridKind::EndRefined => r * r * r * (10.0 + r * (-15.0 + 6.0 * r)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_run_from_0_to_1_strictly_increasing() {
        for kind in [GridKind::Uniform, GridKind::EndRefined] {
            let s = grid(50, kind);
            assert_eq!((s[0], s[50]), (0.0, 1.0));
            assert!(s.windows(2).all(|w| w[1] > w[0]));
        }
        // Near the ends the refined grid goes as r^3.
        let s = grid(1000, GridKind::EndRefined);
        assert!((s[1] / 1e-8 - 10.0).abs() < 1e-3);
        assert!((1.0 - s[999] - s[1]).abs() < 1e-12);
    }
}

//! The pressure colour map: matplotlib's viridis (perceptually uniform, readable in grey and by
//! most colour-blind readers), as nine stops interpolated linearly. The page receives the same
//! stops in its scene, so the browser and the still images colour a pressure alike. Viridis holds
//! no pure magenta or cyan, the colours the page keeps for its test markers.

/// The stops, evenly spaced from the lowest to the highest pressure (sRGB).
pub const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 45, 123],
    [59, 82, 139],
    [44, 114, 142],
    [33, 145, 140],
    [39, 173, 129],
    [94, 201, 98],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour of `x` in `[lo, hi]` (clamped to the ends; the middle of the map when the range
/// is empty).
pub fn colour(x: f64, lo: f64, hi: f64) -> [u8; 3] {
    let f = if hi > lo {
        ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let f = if f.is_nan() { 0.5 } else { f };
    let s = f * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let w = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| (f64::from(a[k]) * (1.0 - w) + f64::from(b[k]) * w).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_clamping() {
        assert_eq!(colour(0.0, 0.0, 1.0), VIRIDIS[0]);
        assert_eq!(colour(1.0, 0.0, 1.0), VIRIDIS[8]);
        assert_eq!(colour(-5.0, 0.0, 1.0), VIRIDIS[0]);
        assert_eq!(colour(0.5, 0.0, 1.0), VIRIDIS[4]);
        assert_eq!(colour(f64::NAN, 0.0, 1.0), VIRIDIS[4]);
        assert_eq!(colour(3.0, 1.0, 1.0), VIRIDIS[4]);
    }
}

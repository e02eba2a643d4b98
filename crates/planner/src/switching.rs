//! The way-point switching rule of the receding horizon, and the equilibrium offset of the
//! future-way-point term that it accounts for.
//!
//! While way point `i` is the target, the horizon's tip cost is
//! `(c - c_i)^T Q (c - c_i) + sum_f w_f (c - c_f)^T Q (c - c_f)` over the `lookahead` way points
//! `f` after `i`. Both terms carry the same `Q`, so (for any positive definite `Q`) its minimum is
//! at `c* = (c_i + sum_f w_f c_f) / (1 + sum_f w_f)`, at the **equilibrium offset**
//! `delta_i = |sum_f w_f (c_f - c_i)| / (1 + sum_f w_f)` from the way point. A tip that settles
//! there never comes closer than `delta_i`, so a switching tolerance below `delta_i` alone would
//! stall the plan (the shipped `examples/waypoints.toml`: `delta_1 = 0.0327 m`, tolerance
//! 0.03 m).
//!
//! The rule: way point `i` is passed when the predicted tip is within the switching tolerance
//! `s` of it, **or** when the tip is within the capture radius `s + delta_i` and its distance to
//! the way point shrank by less than `eta = stall_tolerance_m / stall_window` over the last step
//! (the approach has stopped: it is slower than the pace the stall test demands, or the tip is
//! moving away again). A tip whose distance to the way point converges to a limit inside the
//! capture radius (in particular one that settles at `c*`) therefore always passes it, after
//! finitely many steps; a way point whose limit lies farther than `s + delta_i` is genuinely out
//! of reach and the stall test ends the plan. The first condition alone is the rule of Algorithm
//! 1 as before; the second only acts where that one would have stalled or turned back, which the
//! paper's tasks never do (their plans are unchanged).

use crate::task::dist;

/// The equilibrium offset `delta_i` [m] of every way point: the distance from way point `i` to
/// the minimum of its tip cost with the future-way-point term (`weight` for each of the
/// `lookahead` following way points). Zero for the last way point and for `weight = 0`.
pub fn equilibrium_offsets(points: &[[f64; 3]], weight: f64, lookahead: usize) -> Vec<f64> {
    (0..points.len())
        .map(|i| {
            let future = &points[(i + 1).min(points.len())..];
            let future = &future[..lookahead.min(future.len())];
            let total = weight * future.len() as f64;
            if future.is_empty() || total <= 0.0 {
                return 0.0;
            }
            let mut pull = [0.0; 3];
            for f in future {
                for d in 0..3 {
                    pull[d] += weight * (f[d] - points[i][d]);
                }
            }
            dist(&pull, &[0.0; 3]) / (1.0 + total)
        })
        .collect()
}

/// The switching rule over one task's way points (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Switching {
    /// The switching tolerance `s` [m].
    pub tolerance_m: f64,
    /// The capture radius `s + delta_i` of every way point [m].
    pub capture_m: Vec<f64>,
    /// Per-step progress below which an approach inside the capture radius counts as stopped [m].
    pub stopped_progress_m: f64,
}

impl Switching {
    /// The rule for `points` with switching tolerance `tolerance_m`, the future term
    /// `(weight, lookahead)`, and the stall test's `stall_tolerance_m` over `stall_window` steps.
    pub fn new(
        points: &[[f64; 3]],
        tolerance_m: f64,
        future: (f64, usize),
        stall_tolerance_m: f64,
        stall_window: usize,
    ) -> Self {
        let capture_m = equilibrium_offsets(points, future.0, future.1)
            .into_iter()
            .map(|d| tolerance_m + d)
            .collect();
        Switching {
            tolerance_m,
            capture_m,
            stopped_progress_m: stall_tolerance_m / stall_window.max(1) as f64,
        }
    }

    /// The target after the current `target` for a predicted tip at `tip`, whose previous
    /// predicted tip was `previous`: every way point the rule passes is skipped (the final one
    /// never is). The capture condition applies to the current target only, the one whose
    /// approach `previous -> tip` measures; the following ones are passed within the tolerance.
    /// Without a previous tip (at the start, before any step) only the tolerance counts: a start
    /// at rest near a way point has not tried to approach it yet.
    pub fn next_target(
        &self,
        points: &[[f64; 3]],
        tip: &[f64; 3],
        previous: Option<&[f64; 3]>,
        mut target: usize,
    ) -> usize {
        let mut first = true;
        while target + 1 < points.len() {
            let d = dist(tip, &points[target]);
            let within = d <= self.tolerance_m;
            let captured = first
                && d <= self.capture_m[target]
                && previous.is_some_and(|p| dist(p, &points[target]) - d < self.stopped_progress_m);
            if !(within || captured) {
                break;
            }
            target += 1;
            first = false;
        }
        target
    }
}

#[cfg(test)]
mod tests {
    use super::{Switching, equilibrium_offsets};

    #[test]
    fn the_offset_is_the_distance_to_the_cost_minimum() {
        let pts = [[0.0, 0.0, 0.0], [0.11, 0.0, 0.0], [0.11, 0.22, 0.0]];
        let d = equilibrium_offsets(&pts, 0.1, 1);
        assert!((d[0] - 0.01).abs() < 1e-15, "{d:?}");
        assert!((d[1] - 0.02).abs() < 1e-15, "{d:?}");
        assert_eq!(d[2], 0.0);
        // Two future points pull with their sum.
        let d2 = equilibrium_offsets(&pts, 0.1, 2);
        let pull = (0.11f64 * 0.2).hypot(0.022);
        assert!((d2[0] - pull / 1.2).abs() < 1e-15, "{d2:?}");
        assert_eq!(equilibrium_offsets(&pts, 0.0, 1), vec![0.0; 3]);
    }

    #[test]
    fn a_tip_settled_at_the_equilibrium_passes_and_a_moving_one_does_not() {
        let pts = [[0.0, 0.0, 0.0], [0.11, 0.0, 0.0], [0.11, 0.22, 0.0]];
        // Tolerance 0.005 m, below the 0.01 m offset of way point 0.
        let s = Switching::new(&pts, 0.005, (0.1, 1), 1e-3, 30);
        let settled = [0.01, 0.0, 0.0];
        // Within the tolerance: passed whatever the approach.
        assert_eq!(
            s.next_target(&pts, &[0.004, 0.0, 0.0], Some(&[0.1, 0.0, 0.0]), 0),
            1
        );
        // Settled at the equilibrium (no progress): passed.
        assert_eq!(s.next_target(&pts, &settled, Some(&settled), 0), 1);
        // Still approaching fast inside the capture radius: not yet.
        assert_eq!(s.next_target(&pts, &settled, Some(&[0.02, 0.0, 0.0]), 0), 0);
        // Stopped, but outside the capture radius (0.015 m): not passed (the stall test decides).
        let far = [0.02, 0.0, 0.0];
        assert_eq!(s.next_target(&pts, &far, Some(&far), 0), 0);
        // At the start (no previous step) only the tolerance counts.
        assert_eq!(s.next_target(&pts, &settled, None, 0), 0);
        // The final way point is never skipped.
        let end = pts[2];
        assert_eq!(s.next_target(&pts, &end, Some(&end), 2), 2);
    }
}

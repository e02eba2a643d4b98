//! What the horizon aims at: the offline plan (tip and joints at the knots' times), or the goal
//! and way points from the measured state (the paper's Algorithm 1 run online).

use softplan_model::RobotModel;
use softplan_planner::{TrackingTarget, Trajectory};

use crate::error::MpcError;

/// Rate of the resampled offline plan the horizon interpolates \[Hz\].
const TRACK_RATE_HZ: f64 = 1000.0;

/// The horizon's aim.
#[derive(Clone, Debug)]
pub enum Target {
    /// Track an offline plan: knot `k` aims at the plan's tip, angles and velocities at its own
    /// time `t_k` (the plan's timing; held at its last sample afterwards).
    Track(TrackReference),
    /// Steer the tip to the way points in turn (the last one is the goal), from the measured
    /// state: every knot aims at the current point at zero velocity; the point advances when the
    /// measured tip is within `goal_epsilon_m`.
    Goal {
        /// Way points \[m\], the last is the goal.
        points: Vec<[f64; 3]>,
    },
}

/// An offline plan resampled finely (1 kHz), for the knots' targets.
#[derive(Clone, Debug)]
pub struct TrackReference {
    t0: f64,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
    tip: Vec<[f64; 3]>,
}

impl TrackReference {
    /// The plan `traj` of `model`, resampled exactly (quintic Hermite, see
    /// [`Trajectory::resample`]).
    pub fn new(model: &dyn RobotModel, traj: &Trajectory) -> Result<Self, MpcError> {
        if traj.t.is_empty() {
            return Err(MpcError::invalid(
                "reference",
                "empty",
                "the plan has no knots",
            ));
        }
        let r = traj.resample(model, TRACK_RATE_HZ)?;
        Ok(TrackReference {
            t0: r.t[0],
            q: r.q,
            qd: r.qd,
            tip: r.tip,
        })
    }

    /// The targets at time `t` \[s, from the plan's start\] into `out` (linear between the
    /// 1 kHz samples).
    pub(crate) fn sample(&self, t: f64, out: &mut TrackingTarget) {
        let last = self.q.len() - 1;
        let x = ((t - self.t0) * TRACK_RATE_HZ).max(0.0);
        let i = (x.floor() as usize).min(last);
        let j = (i + 1).min(last);
        let s = if i == last { 0.0 } else { x - i as f64 };
        // After the plan's end the velocity target is zero (a hold).
        let past_end = x > last as f64;
        for c in 0..out.q.len() {
            out.q[c] = self.q[i][c] + s * (self.q[j][c] - self.q[i][c]);
            out.qd[c] = if past_end {
                0.0
            } else {
                self.qd[i][c] + s * (self.qd[j][c] - self.qd[i][c])
            };
        }
        for d in 0..3 {
            out.tip[d] = self.tip[i][d] + s * (self.tip[j][d] - self.tip[i][d]);
        }
    }
}

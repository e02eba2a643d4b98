//! What a retiming returns: the trajectory and its status as data (durations before and after,
//! the active constraint of every grid interval, how the damping and rate parts went, the
//! checker's verdict), and the second-order problem it solved, in a form other solvers read
//! ([`SecondOrderProblem`], written by `softplan retime --export-constraints`).

use serde::{Deserialize, Serialize};

use crate::trajectory::Trajectory;
use crate::violation::Margins;

/// The constraint that limits the time law on one grid interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum ActiveConstraint {
    /// None within the reporting tolerance (the rate part's interior solution leaves every row a
    /// little slack; below 0.1 % of the chamber's range counts as active).
    None,
    /// A chamber's pressure at its upper bound (with the margin).
    PressureMax {
        /// The chamber (index in pressure order).
        chamber: usize,
    },
    /// A chamber's pressure at its lower bound.
    PressureMin {
        /// The chamber.
        chamber: usize,
    },
    /// The lag bound's command `p + tau_p p_dot` at its upper bound.
    CommandMax {
        /// The chamber.
        chamber: usize,
    },
    /// The lag command at its lower bound.
    CommandMin {
        /// The chamber.
        chamber: usize,
    },
    /// The constant rate box, rising.
    RateMax {
        /// The chamber.
        chamber: usize,
    },
    /// The constant rate box, falling.
    RateMin {
        /// The chamber.
        chamber: usize,
    },
    /// A joint-velocity limit.
    VelocityLimit,
    /// The controllable set of the next grid point: braking for a limit further along.
    Reachability,
}

/// How the rate (third-order) part went: the barrier method of `barrier.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatePart {
    /// Newton steps taken.
    pub newton_steps: usize,
    /// Barrier parameters centered at.
    pub centerings: usize,
    /// The barrier's gap bound fell below the tolerance times the duration.
    pub converged: bool,
    /// The final gap bound `m mu` [s]: for a convex problem the duration is within it of the
    /// optimum; here a measure of how far from stationary the last iterate is.
    pub gap_s: f64,
    /// The solve started from the previous grid's solution (after a refinement).
    pub warm_started: bool,
}

/// The checker's verdict on the retimed trajectory (at its samples, which are the control rate).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RetimeCheck {
    /// No violated bound (with the pressure limits only: no violated pressure, joint or torque
    /// bound; the rates are not bounded then).
    pub feasible: bool,
    /// Violated bounds counted by that rule.
    pub violations: usize,
    /// The smallest slack of each bound family (the rate margins against the lag bound when
    /// the retiming honoured none).
    pub margins: Margins,
}

/// A retimed trajectory and how the retiming went.
#[derive(Clone, Debug)]
pub struct Retimed {
    /// The trajectory: the input's path under the new time law, sampled at the control rate.
    pub trajectory: Trajectory,
    /// The status (everything but the trajectory and the arrays).
    pub summary: RetimeSummary,
    /// The grid `s_0..s_N` of the final solve.
    pub s: Vec<f64>,
    /// The path velocity `sd` at each grid point, at speed factor 1 [1/s].
    pub sd: Vec<f64>,
    /// The time of each grid point, at speed factor 1 [s].
    pub t: Vec<f64>,
    /// The active constraint of each grid interval.
    pub active: Vec<ActiveConstraint>,
    /// The second-order problem on the final grid, with its solution.
    pub problem: SecondOrderProblem,
}

/// The status of a retiming, as data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RetimeSummary {
    /// Duration of the input trajectory [s].
    pub duration_before_s: f64,
    /// Duration of the retimed trajectory [s]: the motion at the speed factor and the repair
    /// factor, `motion_s / (speed_factor * repair_factor)`, rounded up to a whole number of
    /// control periods, plus one control period at rest before and after it with a rate bound.
    pub duration_after_s: f64,
    /// The retimed motion at speed factor 1 [s].
    pub motion_s: f64,
    /// The pressure-only optimum on the same grid [s] (TOPP-RA): the result itself without a
    /// rate bound, a lower bound on the rate-bounded optimum with one.
    pub pressure_only_s: f64,
    /// The speed factor applied.
    pub speed_factor: f64,
    /// The uniform slowdown of the last resort (1 when the solved law passed the checker; else
    /// the first `0.99^k` that made it pass): the output's motion lasts
    /// `motion_s / (speed_factor * repair_factor)`.
    pub repair_factor: f64,
    /// The bound honoured: `"none"` (pressure limits only), `"lag"` or `"constant-box"`.
    pub rate_limit: String,
    /// Grid intervals of the final solve.
    pub grid_intervals: usize,
    /// Times the grid was doubled because the output failed the checker.
    pub refinements: usize,
    /// Joint-space length of the path [rad].
    pub path_length_rad: f64,
    /// Second-order iterations with the damping's tangent (1 without damping).
    pub damping_iterations: usize,
    /// The damping iteration reached its fixed point.
    pub damping_converged: bool,
    /// The rate part, with a rate bound.
    pub rate: Option<RatePart>,
    /// Grid intervals per active constraint kind (`pressure-max`, `command-min`, ...).
    pub active_counts: Vec<(String, usize)>,
    /// The checker's verdict on the output.
    pub check: RetimeCheck,
}

/// The second-order problem on a grid, as TOPP-RA's canonical form: at point `i`, chamber `c`,
/// `p_lower[c] <= a u + b x + c + d sqrt(x) <= p_upper[c]`, `0 <= x <= x_cap[i]`, with
/// `x = sd^2`, `u = sdd` (collocation: constant `u` on `[s_i, s_{i+1}]`), rest at both ends.
/// Arrays of the points are row-major (`a[i][c]`). `b_linearized`, `c_linearized` replace `d
/// sqrt(x)` by its tangent at the solution `sd` (`b + d / (2 sd)`, `c + d sd / 2`): the linear
/// problem whose TOPP-RA optimum the solution is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SecondOrderProblem {
    /// Robot name.
    pub robot: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Chamber names.
    pub chambers: Vec<String>,
    /// The grid.
    pub s: Vec<f64>,
    /// `a` [Pa s^2].
    pub a: Vec<Vec<f64>>,
    /// `b` [Pa s^2].
    pub b: Vec<Vec<f64>>,
    /// `c` (static pressures) [Pa].
    pub c: Vec<Vec<f64>>,
    /// `d` (damping) [Pa s].
    pub d: Vec<Vec<f64>>,
    /// `b` with the damping's tangent [Pa s^2].
    pub b_linearized: Vec<Vec<f64>>,
    /// `c` with the damping's tangent [Pa].
    pub c_linearized: Vec<Vec<f64>>,
    /// Lower pressure bound per chamber, with the margin [Pa].
    pub p_lower: Vec<f64>,
    /// Upper pressure bound per chamber, with the margin [Pa].
    pub p_upper: Vec<f64>,
    /// `sd^2` cap per point from the joint-velocity limits (`None`: no limit) [1/s^2].
    pub x_cap: Vec<Option<f64>>,
    /// `q(s_i)` [rad].
    pub q: Vec<Vec<f64>>,
    /// `q'(s_i)` [rad].
    pub dq: Vec<Vec<f64>>,
    /// `q''(s_i)` [rad].
    pub ddq: Vec<Vec<f64>>,
    /// The pressure-only optimum's `sd` per point [1/s].
    pub sd: Vec<f64>,
    /// Its duration [s].
    pub duration_s: f64,
}

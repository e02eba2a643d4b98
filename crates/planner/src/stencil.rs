//! The knot scheme: the stencil that turns design-variable blocks into a sample's angle, velocity
//! and acceleration, the state carried from one horizon to the next, and the state at one knot.

use crate::settings::Scheme;

/// Weights of `X_k, X_{k-1}, X_{k-2}, X_{k-3}` for a sample's angle, velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    /// Weights of the angle `q`.
    pub cq: [f64; 4],
    /// Weights of the velocity `qd` [1/s].
    pub cv: [f64; 4],
    /// Weights of the acceleration `qdd` [1/s^2].
    pub ca: [f64; 4],
}

impl Stencil {
    /// The stencil of `scheme` at fraction `u` in `(0, 1]` of segment `k` (from knot `k-1` to
    /// knot `k`) for knot spacing `dt`. `u = 1` is knot `k` itself. The backward-difference
    /// scheme exists only at knots (`u = 1`).
    pub fn new(scheme: Scheme, dt: f64, u: f64) -> Self {
        let dt2 = dt * dt;
        match scheme {
            Scheme::BackwardDifference => Stencil {
                cq: [1.0, 0.0, 0.0, 0.0],
                cv: [1.0 / dt, -1.0 / dt, 0.0, 0.0],
                ca: [1.0 / dt2, -2.0 / dt2, 1.0 / dt2, 0.0],
            },
            Scheme::Bspline => {
                // Uniform cubic B-spline basis on control points (X_{k-3}, X_{k-2}, X_{k-1}, X_k).
                let w = 1.0 - u;
                let b = [
                    w * w * w / 6.0,
                    (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
                    (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
                    u * u * u / 6.0,
                ];
                let db = [
                    -0.5 * w * w,
                    1.5 * u * u - 2.0 * u,
                    -1.5 * u * u + u + 0.5,
                    0.5 * u * u,
                ];
                let ddb = [w, 3.0 * u - 2.0, 1.0 - 3.0 * u, u];
                // Reorder to (X_k, X_{k-1}, X_{k-2}, X_{k-3}).
                Stencil {
                    cq: [b[3], b[2], b[1], b[0]],
                    cv: [db[3] / dt, db[2] / dt, db[1] / dt, db[0] / dt],
                    ca: [ddb[3] / dt2, ddb[2] / dt2, ddb[1] / dt2, ddb[0] / dt2],
                }
            }
        }
    }

    /// The carried blocks `(X_{-1}, X_{-2}, X_{-3})` that reproduce a knot state
    /// `(q, qd, qdd)` (exactly for the B-spline; the backward scheme keeps `q` and `qd`).
    pub fn carried_from_state(
        scheme: Scheme,
        dt: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> [Vec<f64>; 3] {
        let mut out = [vec![0.0; q.len()], vec![0.0; q.len()], vec![0.0; q.len()]];
        Self::carried_from_state_into(scheme, dt, q, qd, qdd, &mut out);
        out
    }

    /// [`Self::carried_from_state`] into `out` (three blocks of `q.len()` entries), without
    /// allocating.
    pub fn carried_from_state_into(
        scheme: Scheme,
        dt: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [Vec<f64>; 3],
    ) {
        let [x1, x2, x3] = out;
        match scheme {
            Scheme::BackwardDifference => {
                for i in 0..q.len() {
                    x1[i] = q[i];
                    x2[i] = q[i] - dt * qd[i];
                    x3[i] = x2[i] - dt * qd[i];
                }
            }
            Scheme::Bspline => {
                // centre P = q - a dt^2/6; neighbours P +- dt v + a dt^2/2.
                for i in 0..q.len() {
                    let (v, a) = (qd[i], qdd[i]);
                    let c = q[i] - a * dt * dt / 6.0;
                    x1[i] = c + dt * v + a * dt * dt / 2.0;
                    x2[i] = c;
                    x3[i] = c + -dt * v + a * dt * dt / 2.0;
                }
            }
        }
    }

    /// The angles, velocities and accelerations (`nq` each, into `q`, `qd`, `qdd`) of knot
    /// interval `k` at this stencil's fraction, from the blocks `X_k, ..., X_{k-3}` of the design
    /// variables `x` after the carried `state` (see [`CarriedState::block`]). Columns whose three
    /// weights are zero are skipped.
    pub fn apply(
        &self,
        state: &CarriedState,
        x: &[f64],
        k: usize,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) {
        let nq = q.len();
        for i in 0..nq {
            let (mut a, mut v, mut acc) = (0.0, 0.0, 0.0);
            for s in 0..4 {
                if self.cq[s] == 0.0 && self.cv[s] == 0.0 && self.ca[s] == 0.0 {
                    continue;
                }
                let xv = state.block(x, nq, k as isize - s as isize)[i];
                a += self.cq[s] * xv;
                v += self.cv[s] * xv;
                acc += self.ca[s] * xv;
            }
            q[i] = a;
            qd[i] = v;
            qdd[i] = acc;
        }
    }
}

/// What a horizon solve starts from: the last three design-variable blocks and the last
/// accepted knot's angles, pressures and tip.
#[derive(Clone, Debug, PartialEq)]
pub struct CarriedState {
    /// `X_{-1}, X_{-2}, X_{-3}` [rad].
    pub x: [Vec<f64>; 3],
    /// Angles of the last accepted knot `q_{-1}` [rad].
    pub q: Vec<f64>,
    /// Its chamber pressures `p_{-1}` [Pa].
    pub p: Vec<f64>,
    /// Its tip position `c_{-1}` [m].
    pub tip: [f64; 3],
}

impl CarriedState {
    /// A state of `nq` angles and `nc` pressures, all zero (to be set before a solve).
    pub fn zeros(nq: usize, nc: usize) -> Self {
        CarriedState {
            x: [vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]],
            q: vec![0.0; nq],
            p: vec![0.0; nc],
            tip: [0.0; 3],
        }
    }

    /// Block `j` (`nq` values) of a horizon with design variables `x`: `X_j` of `x` for
    /// `j >= 0`, the carried `X_{-1}, X_{-2}, X_{-3}` for `j = -1, -2, -3`.
    #[inline]
    pub fn block<'a>(&'a self, x: &'a [f64], nq: usize, j: isize) -> &'a [f64] {
        if j < 0 {
            &self.x[(-j - 1) as usize]
        } else {
            &x[j as usize * nq..(j as usize + 1) * nq]
        }
    }
}

/// The state at one knot.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotState {
    /// Joint angles [rad].
    pub q: Vec<f64>,
    /// Joint velocities [rad/s].
    pub qd: Vec<f64>,
    /// Joint accelerations [rad/s^2].
    pub qdd: Vec<f64>,
    /// Chamber pressures [Pa].
    pub p: Vec<f64>,
    /// Pressure rates `(p_k - p_{k-1})/dt` [Pa/s].
    pub p_dot: Vec<f64>,
    /// Tip position [m].
    pub tip: [f64; 3],
}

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
        match scheme {
            Scheme::BackwardDifference => {
                let x2: Vec<f64> = q.iter().zip(qd).map(|(q, v)| q - dt * v).collect();
                let x3 = x2.iter().zip(qd).map(|(q, v)| q - dt * v).collect();
                [q.to_vec(), x2, x3]
            }
            Scheme::Bspline => {
                // centre P = q - a dt^2/6; neighbours P +- dt v + a dt^2/2.
                let c: Vec<f64> = q
                    .iter()
                    .zip(qdd)
                    .map(|(q, a)| q - a * dt * dt / 6.0)
                    .collect();
                let side = |sign: f64| -> Vec<f64> {
                    c.iter()
                        .zip(qd.iter().zip(qdd))
                        .map(|(c, (v, a))| c + sign * dt * v + a * dt * dt / 2.0)
                        .collect()
                };
                [side(1.0), c.clone(), side(-1.0)]
            }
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

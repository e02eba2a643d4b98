//! The chamber pressures along a fixed path as functions of the time law.
//!
//! On the path `q(s)`, `qd = q' sd` and `qdd = q' sdd + q'' sd^2`, and Eq. 1's right-hand side
//! `tau = M qdd + C(q, qd) qd + G + K (q - q_rest) + D qd` becomes
//!
//! ```text
//! tau = (M q') sdd + (M q'' + C(q, q') q') sd^2 + (D q') sd + (G + K (q - q_rest))
//! ```
//!
//! (`C(q, qd) qd` is quadratic in `qd`, so `C(q, q' sd) q' sd = C(q, q') q' sd^2`). The
//! allocation `p = offset + K_prs^+ tau` is affine, so every chamber's pressure is
//!
//! ```text
//! p(s) = a(s) sdd + b(s) sd^2 + c(s) + d(s) sd
//! ```
//!
//! with `a = K^+ M q'`, `b = K^+ (M q'' + C(q, q') q')`, `c = alloc(G + K (q - q_rest))` (the
//! static pressures) and `d = K^+ D q'` (the damping, the one term that is not affine in
//! `(sdd, sd^2)`). They are computed exactly from four evaluations of the model's
//! [`algorithms::pressures`] at each grid point, without knowing `M`, `C` or `D`:
//! `c = P(q, 0, 0)`, `a = P(q, 0, q') - c`, and with `r_pm = P(q, +-q', q'') - c = b +- d`,
//! `b = (r_+ + r_-)/2`, `d = (r_+ - r_-)/2`.

use softplan_model::{RobotModel, algorithms};

use super::path::Path;
use crate::check::allocation_residual;
use crate::error::PlanError;

/// The pressure coefficients of every chamber at every grid point, with the path's tangent
/// there. Arrays are row-major per grid point: entry `i * nc + c` is chamber `c` at point `i`.
#[derive(Clone, Debug)]
pub struct Coefficients {
    /// Number of chambers.
    pub nc: usize,
    /// Number of coordinates.
    pub nq: usize,
    /// The grid `s_0..s_N`.
    pub s: Vec<f64>,
    /// `a` [Pa s^2] (pressure per unit `sdd`).
    pub a: Vec<f64>,
    /// `b` [Pa s^2] (pressure per unit `sd^2`).
    pub b: Vec<f64>,
    /// `c`, the static pressures [Pa].
    pub c: Vec<f64>,
    /// `d` [Pa s] (damping pressure per unit `sd`).
    pub d: Vec<f64>,
    /// `q'(s_i)` [rad], row-major per point (`i * nq + j`).
    pub dq: Vec<f64>,
}

impl Coefficients {
    /// The coefficients of `path` at the grid `s` (module documentation).
    pub fn compute(model: &dyn RobotModel, path: &Path, s: &[f64]) -> Result<Self, PlanError> {
        let act = model.pressure_actuation()?;
        let nc = act.num_chambers();
        let nq = model.nq();
        let n = s.len();
        let mut out = Coefficients {
            nc,
            nq,
            s: s.to_vec(),
            a: vec![0.0; n * nc],
            b: vec![0.0; n * nc],
            c: vec![0.0; n * nc],
            d: vec![0.0; n * nc],
            dq: vec![0.0; n * nq],
        };
        let underactuated = !act.unactuated_directions().is_empty();
        let mut data = model.create_data();
        let (mut q, mut dq, mut ddq) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let (zero, mut minus) = (vec![0.0; nq], vec![0.0; nq]);
        for (i, &si) in s.iter().enumerate() {
            path.eval(si, &mut q, &mut dq, &mut ddq);
            for j in 0..nq {
                minus[j] = -dq[j];
            }
            out.dq[i * nq..(i + 1) * nq].copy_from_slice(&dq);
            let states: [(&[f64], &[f64]); 4] =
                [(&zero, &zero), (&zero, &dq), (&dq, &ddq), (&minus, &ddq)];
            let mut p = [vec![0.0; nc], vec![0.0; nc], vec![0.0; nc], vec![0.0; nc]];
            for (k, (qd, qdd)) in states.iter().enumerate() {
                if underactuated {
                    let r = allocation_residual(
                        model,
                        &mut data,
                        act.pressure_to_torque(),
                        &q,
                        qd,
                        qdd,
                    )?;
                    refuse_residual(&r.residual, &r.tau, path, si, k)?;
                    p[k].copy_from_slice(&r.p);
                } else {
                    let v = algorithms::pressures(model, &mut data, &q, qd, qdd)?;
                    p[k].copy_from_slice(v.as_slice());
                }
            }
            for ch in 0..nc {
                let c0 = p[0][ch];
                let (rp, rm) = (p[2][ch] - c0, p[3][ch] - c0);
                let k = i * nc + ch;
                out.c[k] = c0;
                out.a[k] = p[1][ch] - c0;
                out.b[k] = 0.5 * (rp + rm);
                out.d[k] = 0.5 * (rp - rm);
            }
        }
        if let Some(k) = (0..n * nc).find(|&k| {
            ![out.a[k], out.b[k], out.c[k], out.d[k]]
                .iter()
                .all(|v| v.is_finite())
        }) {
            let i = k / nc;
            return Err(PlanError::PathNotRetimeable {
                s: s[i],
                t_s: path.input_time(s[i]),
                reason: "the model's pressures along the path are not finite".into(),
            });
        }
        Ok(out)
    }

    /// The coefficients of every other point (`0, 2, 4, ...`): a grid's points from its
    /// evaluation grid of points and midpoints.
    pub fn every_other(&self) -> Coefficients {
        let (nc, nq) = (self.nc, self.nq);
        let pick = |v: &[f64], w: usize| -> Vec<f64> {
            v.chunks(w).step_by(2).flatten().copied().collect()
        };
        Coefficients {
            nc,
            nq,
            s: self.s.iter().step_by(2).copied().collect(),
            a: pick(&self.a, nc),
            b: pick(&self.b, nc),
            c: pick(&self.c, nc),
            d: pick(&self.d, nc),
            dq: pick(&self.dq, nq),
        }
    }

    /// Number of grid points `N + 1`.
    pub fn points(&self) -> usize {
        self.s.len()
    }

    /// Chamber `c`'s pressure at grid point `i` for `sd^2 = x`, `sdd = u` [Pa].
    #[cfg(test)]
    pub fn pressure(&self, i: usize, c: usize, x: f64, u: f64) -> f64 {
        let k = i * self.nc + c;
        self.a[k] * u + self.b[k] * x + self.c[k] + self.d[k] * x.max(0.0).sqrt()
    }

    /// The largest `sd^2` at point `i` within the joint-velocity limits `v` [1/s^2]
    /// (`min_j (v_j / |q'_j|)^2`; `+inf` without limits).
    pub fn velocity_cap(&self, i: usize, v: &[f64]) -> f64 {
        (0..self.nq)
            .map(|j| {
                let t = self.dq[i * self.nq + j].abs();
                if t > 0.0 {
                    (v[j] / t).powi(2)
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// Refuse a path on which the chambers cannot make the torque the time law asks for (a robot
/// with an unactuated direction, loaded along it): evaluation `k` of the module documentation.
fn refuse_residual(
    residual: &[f64],
    tau: &[f64],
    path: &Path,
    s: f64,
    k: usize,
) -> Result<(), PlanError> {
    let tol = crate::check::CheckSettings::default().torque_tolerance(tau);
    match residual.iter().position(|r| r.is_nan() || r.abs() > tol) {
        None => Ok(()),
        Some(j) => Err(PlanError::PathNotRetimeable {
            s,
            t_s: path.input_time(s),
            reason: format!(
                "coordinate {j} has a torque no chamber makes ({} N m, from the {} term), which retiming would change: a robot with unactuated directions can only follow this path with its own timing",
                softplan_model::serde_util::number(residual[j]),
                ["static", "sdd", "sd^2 + sd", "sd^2 - sd"][k]
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{Sampling, Trajectory};
    use softplan_model::SoftArm;

    /// A curved joint-space motion of the default arm (every coordinate moving), at rest at
    /// both ends.
    fn motion(robot: &SoftArm) -> Trajectory {
        let mut t = Trajectory::new(robot, Sampling::Imported);
        let q0 = [0.3, -0.4, 0.35, 0.0, 0.1, 0.0];
        let amp = [0.25, 0.2, -0.3, 0.25, -0.2, 0.15];
        for j in 0..=50 {
            let w = j as f64 / 50.0;
            let (s, sd, sdd) = (
                w * w * (3.0 - 2.0 * w),
                6.0 * w - 6.0 * w * w,
                6.0 - 12.0 * w,
            );
            let f = |k: usize| {
                let ph = 1.0 + 0.4 * k as f64;
                let (g, dg, ddg) = (
                    (ph * s).sin(),
                    ph * (ph * s).cos(),
                    -ph * ph * (ph * s).sin(),
                );
                (
                    q0[k] + amp[k] * g,
                    amp[k] * dg * sd,
                    amp[k] * (ddg * sd * sd + dg * sdd),
                )
            };
            let q = (0..6).map(|k| f(k).0).collect();
            let qd = (0..6).map(|k| f(k).1).collect();
            let qdd = (0..6).map(|k| f(k).2).collect();
            t.push(w, q, qd, qdd, vec![0.0; 12], vec![0.0; 12], [0.0; 3]);
        }
        t
    }

    #[test]
    fn pressures_along_a_time_law_match_finite_differences_of_the_path() {
        let robot = SoftArm::default_robot();
        let path = Path::from_trajectory(&motion(&robot), 6).unwrap();
        // A time law s(t) = (1 - cos(pi t / T)) / 2 over T = 1.3 s, sampled at interior times.
        let big_t = 1.3;
        let law = |t: f64| {
            let w = std::f64::consts::PI / big_t;
            (
                0.5 * (1.0 - (w * t).cos()),
                0.5 * w * (w * t).sin(),
                0.5 * w * w * (w * t).cos(),
            )
        };
        let times: Vec<f64> = (1..12).map(|k| big_t * k as f64 / 12.0).collect();
        let s: Vec<f64> = times.iter().map(|&t| law(t).0).collect();
        let coef = Coefficients::compute(&robot, &path, &s).unwrap();
        let mut data = robot.create_data();
        let (mut q, mut dq, mut ddq) = (vec![0.0; 6], vec![0.0; 6], vec![0.0; 6]);
        let at = |t: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]| {
            path.eval(law(t).0, q, dq, ddq);
            q.to_vec()
        };
        let h = 1e-4;
        let mut worst: f64 = 0.0;
        for (i, &t) in times.iter().enumerate() {
            // qd and qdd of q(s(t)) by central differences in time: independent of q', q''.
            let qm = at(t - h, &mut q, &mut dq, &mut ddq);
            let qp = at(t + h, &mut q, &mut dq, &mut ddq);
            let q0 = at(t, &mut q, &mut dq, &mut ddq);
            let qd: Vec<f64> = (0..6).map(|k| (qp[k] - qm[k]) / (2.0 * h)).collect();
            let qdd: Vec<f64> = (0..6)
                .map(|k| (qp[k] - 2.0 * q0[k] + qm[k]) / (h * h))
                .collect();
            let direct = algorithms::pressures(&robot, &mut data, &q0, &qd, &qdd)
                .unwrap()
                .clone();
            let (_, sd, sdd) = law(t);
            for c in 0..coef.nc {
                let p = coef.pressure(i, c, sd * sd, sdd);
                worst = worst.max((p - direct[c]).abs());
            }
        }
        // Pressures of order 1e5 Pa; the finite differences are good to about 1e-3 Pa.
        assert!(worst < 0.05, "largest difference {worst} Pa");
        // The damping term is the model's D q' through the allocation: nonzero on this arm.
        assert!(coef.d.iter().any(|d| d.abs() > 1.0));
    }

    #[test]
    fn every_other_point_is_the_coarse_grid() {
        let robot = SoftArm::default_robot();
        let path = Path::from_trajectory(&motion(&robot), 6).unwrap();
        let fine: Vec<f64> = (0..=10).map(|k| k as f64 / 10.0).collect();
        let coarse: Vec<f64> = (0..=5).map(|k| k as f64 / 5.0).collect();
        let a = Coefficients::compute(&robot, &path, &fine)
            .unwrap()
            .every_other();
        let b = Coefficients::compute(&robot, &path, &coarse).unwrap();
        assert_eq!(a.s, b.s);
        assert_eq!((a.a, a.b, a.c, a.d, a.dq), (b.a, b.b, b.c, b.d, b.dq));
    }
}

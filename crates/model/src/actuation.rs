//! Pressure actuation (model-spec §3): the pressure-to-torque map `K_prs` derived from chamber
//! geometry, the allocation from joint torques to chamber pressures, and its feasibility test.
//!
//! Pressures are gauge pressures in Pa throughout.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::ModelError;

/// One pressure chamber (or a group of `count` identical bellows acting as one, such as the base's
/// 8 bellows in 4 pairs).
#[derive(Clone, Debug, PartialEq)]
pub struct Chamber {
    /// Name, e.g. `joint0.+u`.
    pub name: String,
    /// Index of the soft joint's `u` coordinate in `q` (`v` is `coord + 1`).
    pub coord: usize,
    /// Angle around the spine, from +x toward +y \[rad\].
    pub angle: f64,
    /// Distance of the chamber's axis from the spine \[m\].
    pub moment_arm: f64,
    /// Effective area of one bellows \[m^2\].
    pub area: f64,
    /// Number of identical bellows acting together.
    pub count: u32,
    /// Lowest commandable gauge pressure \[Pa\].
    pub p_min: f64,
    /// Highest commandable gauge pressure \[Pa\].
    pub p_max: f64,
    /// First-order time constant of the chamber's pressure response \[s\].
    pub tau_p: f64,
}

impl Chamber {
    /// The chamber's torque per Pa on `(u, v)`: `count A d (sin psi, -cos psi)` \[N m/Pa\]
    /// (virtual work with the chamber length `L = h + d (u sin psi - v cos psi)`).
    pub fn torque_per_pascal(&self) -> [f64; 2] {
        let k = f64::from(self.count) * self.area * self.moment_arm;
        [k * self.angle.sin(), -k * self.angle.cos()]
    }

    /// The commandable range `p_max - p_min` \[Pa\].
    pub fn range(&self) -> f64 {
        self.p_max - self.p_min
    }

    /// The band `(p_min + m r, p_max - m r)` \[Pa\]: the limits moved inwards by the fraction
    /// `margin` (`m`) of the range `r` (see [`Self::range`]).
    pub fn band(&self, margin: f64) -> (f64, f64) {
        let r = self.range();
        (self.p_min + margin * r, self.p_max - margin * r)
    }

    /// The fastest rate of the first-order lag, `(p_max - p_min) / tau_p` \[Pa/s\]: the default
    /// of a constant pressure-rate box.
    pub fn default_box_rate(&self) -> f64 {
        self.range() / self.tau_p
    }

    /// The lag-compensating command over a step `h` \[s\]: the pressure `u` whose first-order
    /// lag `tau_p p_dot = u - p` moves the chamber from `p_prev` to `p` in `h`,
    /// `u = p + tau_p (p - p_prev) / h` \[Pa\], evaluated as `a p + b p_prev` with the
    /// coefficients of [`Self::lag_coefficients`].
    pub fn lag_command(&self, p: f64, p_prev: f64, h: f64) -> f64 {
        let (a, b) = self.lag_coefficients(h);
        a * p + b * p_prev
    }

    /// The derivatives `(d u / d p, d u / d p_prev) = (1 + tau_p / h, -tau_p / h)` of
    /// [`Self::lag_command`] over a step `h` \[s\].
    pub fn lag_coefficients(&self, h: f64) -> (f64, f64) {
        let r = self.tau_p / h;
        (1.0 + r, -r)
    }

    /// The lag-compensating command at a pressure rate `p_dot` \[Pa/s\]:
    /// `u = p + tau_p p_dot` \[Pa\] (the continuous form of [`Self::lag_command`]).
    pub fn lag_command_at_rate(&self, p: f64, p_dot: f64) -> f64 {
        p + self.tau_p * p_dot
    }
}

/// How the null space (common-mode pressure) of the allocation is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "mode", deny_unknown_fields)]
pub enum Bias {
    /// Each chamber's bias is the middle of its range, `(p_min + p_max)/2`: symmetric rise and fall
    /// authority; for antagonistic pairs the allocation is then feasible exactly when the torque is
    /// reachable at all.
    MidRange,
    /// The same fixed bias for every chamber \[Pa\].
    Fixed {
        /// The bias pressure \[Pa\].
        pressure: f64,
    },
}

/// The result of testing a torque against the pressure limits.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueFeasibility {
    /// True when the allocated pressures are within every chamber's limits.
    pub feasible: bool,
    /// The allocated pressures \[Pa\].
    pub pressures: Vec<f64>,
    /// Per chamber: how far the allocated pressure lies outside `[p_min, p_max]` \[Pa\] (0 inside).
    pub pressure_violation: Vec<f64>,
    /// Per coordinate: the torque that no pressures within the limits can produce
    /// (`tau - K_prs p*` for the bounded least-squares `p*`) \[N m\].
    pub torque_miss: Vec<f64>,
}

/// The pressure-to-torque map of a pressure-driven robot and its inverse.
#[derive(Clone, Debug)]
pub struct PressureActuation {
    chambers: Vec<Chamber>,
    k_prs: DMatrix<f64>,
    k_pinv: DMatrix<f64>,
    bias: Bias,
    bias_vec: DVector<f64>,
    /// `p_bias - K^+ K p_bias`: the allocation is `p = offset + K^+ tau`.
    offset: DVector<f64>,
}

impl PressureActuation {
    /// Build from chambers for a robot with `nq` coordinates.
    pub fn new(nq: usize, chambers: Vec<Chamber>, bias: Bias) -> Result<Self, ModelError> {
        let nc = chambers.len();
        let mut k = DMatrix::zeros(nq, nc);
        for (j, c) in chambers.iter().enumerate() {
            if c.coord + 1 >= nq {
                return Err(ModelError::DimensionMismatch {
                    what: "chamber coordinate",
                    expected: nq,
                    got: c.coord + 2,
                });
            }
            let t = c.torque_per_pascal();
            k[(c.coord, j)] = t[0];
            k[(c.coord + 1, j)] = t[1];
        }
        let k_pinv = k
            .clone()
            .pseudo_inverse(1e-12)
            .map_err(|e| ModelError::Parse {
                source_name: "actuation".into(),
                message: e.to_string(),
            })?;
        let bias_vec = DVector::from_iterator(
            nc,
            chambers.iter().map(|c| match bias {
                Bias::MidRange => 0.5 * (c.p_min + c.p_max),
                Bias::Fixed { pressure } => pressure,
            }),
        );
        let offset = &bias_vec - &k_pinv * (&k * &bias_vec);
        Ok(PressureActuation {
            chambers,
            k_prs: k,
            k_pinv,
            bias,
            bias_vec,
            offset,
        })
    }

    /// The chambers, in pressure-vector order.
    pub fn chambers(&self) -> &[Chamber] {
        &self.chambers
    }
    /// Number of chambers.
    pub fn num_chambers(&self) -> usize {
        self.chambers.len()
    }
    /// `K_prs` (nq x n_chambers) \[N m/Pa\].
    pub fn pressure_to_torque(&self) -> &DMatrix<f64> {
        &self.k_prs
    }
    /// `d p / d tau` of the allocation (n_chambers x nq): the pseudo-inverse `K_prs^+`.
    pub fn allocation_matrix(&self) -> &DMatrix<f64> {
        &self.k_pinv
    }
    /// The bias rule.
    pub fn bias(&self) -> Bias {
        self.bias
    }
    /// The bias pressures \[Pa\].
    pub fn bias_pressures(&self) -> &DVector<f64> {
        &self.bias_vec
    }
    /// Lower pressure limits \[Pa\].
    pub fn p_min(&self) -> impl Iterator<Item = f64> + '_ {
        self.chambers.iter().map(|c| c.p_min)
    }
    /// Upper pressure limits \[Pa\].
    pub fn p_max(&self) -> impl Iterator<Item = f64> + '_ {
        self.chambers.iter().map(|c| c.p_max)
    }

    /// An orthonormal basis of the torques no pressures can produce (the left null space of
    /// `K_prs`, the range of `P_perp = I - K_prs K_prs^+`), one row of `nq` entries per
    /// direction, sorted so that a basis vector along one coordinate comes out as that unit
    /// vector. Empty for a fully actuated robot. A coordinate without chambers gives its unit
    /// vector; chambers of a joint all at one angle leave the perpendicular `(u, v)` direction.
    pub fn unactuated_directions(&self) -> Vec<Vec<f64>> {
        let nq = self.k_prs.nrows();
        let proj = DMatrix::<f64>::identity(nq, nq) - &self.k_prs * &self.k_pinv;
        let eig = proj.symmetric_eigen();
        let mut out: Vec<Vec<f64>> = (0..nq)
            .filter(|&i| eig.eigenvalues[i] > 0.5)
            .map(|i| {
                let mut v: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
                // Sign: the largest entry positive; tiny entries exactly zero.
                let big = v
                    .iter()
                    .fold(0.0_f64, |a, &x| if x.abs() > a.abs() { x } else { a });
                for x in &mut v {
                    if x.abs() < 1e-12 {
                        *x = 0.0;
                    } else if big < 0.0 {
                        *x = -*x;
                    }
                }
                v
            })
            .collect();
        out.sort_by(|a, b| {
            let key = |v: &[f64]| v.iter().position(|x| x.abs() > 1e-9).unwrap_or(nq);
            key(a).cmp(&key(b))
        });
        out
    }

    /// Joint torque from pressures: `tau = K_prs p` into `tau`.
    pub fn torque(&self, p: &[f64], tau: &mut [f64]) {
        for (i, t) in tau.iter_mut().enumerate() {
            *t = (0..p.len()).map(|j| self.k_prs[(i, j)] * p[j]).sum();
        }
    }

    /// Allocate pressures for a joint torque: `p = p_bias + K^+ (tau - K p_bias)` into `p`.
    /// Affine in `tau`, so `d p / d tau = K^+` ([`Self::allocation_matrix`]). Does not clamp: use
    /// [`Self::check`] to test the limits.
    pub fn allocate(&self, tau: &[f64], p: &mut [f64]) {
        for (j, pj) in p.iter_mut().enumerate() {
            *pj = self.offset[j]
                + (0..tau.len())
                    .map(|i| self.k_pinv[(j, i)] * tau[i])
                    .sum::<f64>();
        }
    }

    /// Test whether `tau` is reachable within the pressure limits; report the allocation, each
    /// chamber's violation, and the torque that the closest feasible pressures miss.
    pub fn check(&self, tau: &[f64]) -> TorqueFeasibility {
        let nc = self.chambers.len();
        let mut p = vec![0.0; nc];
        self.allocate(tau, &mut p);
        let violation: Vec<f64> = p
            .iter()
            .zip(&self.chambers)
            .map(|(&x, c)| (c.p_min - x).max(x - c.p_max).max(0.0))
            .collect();
        let feasible = violation.iter().all(|&v| v == 0.0);
        let miss = if feasible {
            vec![0.0; tau.len()]
        } else {
            self.bounded_least_squares_miss(tau, &p)
        };
        TorqueFeasibility {
            feasible,
            pressures: p,
            pressure_violation: violation,
            torque_miss: miss,
        }
    }

    /// `tau - K p*` for `p* = argmin |K p - tau|^2` over the pressure box, by projected coordinate
    /// descent (exact for independent antagonistic pairs after a few sweeps).
    fn bounded_least_squares_miss(&self, tau: &[f64], start: &[f64]) -> Vec<f64> {
        let nq = tau.len();
        let mut p: Vec<f64> = start
            .iter()
            .zip(&self.chambers)
            .map(|(&x, c)| x.clamp(c.p_min, c.p_max))
            .collect();
        let mut r: Vec<f64> = (0..nq)
            .map(|i| tau[i] - (0..p.len()).map(|j| self.k_prs[(i, j)] * p[j]).sum::<f64>())
            .collect();
        for _ in 0..500 {
            let mut change: f64 = 0.0;
            for (j, c) in self.chambers.iter().enumerate() {
                let col = self.k_prs.column(j);
                let nn = col.norm_squared();
                if nn == 0.0 {
                    continue;
                }
                let g: f64 = (0..nq).map(|i| col[i] * r[i]).sum();
                let new = (p[j] + g / nn).clamp(c.p_min, c.p_max);
                let d = new - p[j];
                if d != 0.0 {
                    for i in 0..nq {
                        r[i] -= col[i] * d;
                    }
                    p[j] = new;
                    change = change.max(d.abs());
                }
            }
            if change < 1e-9 {
                break;
            }
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair_joint() -> Vec<Chamber> {
        let mk = |name: &str, angle: f64| Chamber {
            name: name.into(),
            coord: 0,
            angle,
            moment_arm: 0.05,
            area: 1.9635e-3,
            count: 1,
            p_min: 0.0,
            p_max: 310e3,
            tau_p: 0.5,
        };
        use std::f64::consts::PI;
        vec![
            mk("+u", PI / 2.0),
            mk("-u", 3.0 * PI / 2.0),
            mk("+v", PI),
            mk("-v", 0.0),
        ]
    }

    #[test]
    fn k_prs_signs_follow_the_spec() {
        let a = PressureActuation::new(2, pair_joint(), Bias::MidRange).unwrap();
        let k = a.pressure_to_torque();
        let ad = 1.9635e-3 * 0.05;
        let expected = [[ad, -ad, 0.0, 0.0], [0.0, 0.0, ad, -ad]];
        for i in 0..2 {
            for j in 0..4 {
                assert!((k[(i, j)] - expected[i][j]).abs() < 1e-15, "{i},{j}");
            }
        }
    }

    #[test]
    fn allocation_inverts_and_feasible_set_is_exact() {
        let a = PressureActuation::new(2, pair_joint(), Bias::MidRange).unwrap();
        let ad = 1.9635e-3 * 0.05;
        let tau = [10.0, -20.0];
        let mut p = [0.0; 4];
        a.allocate(&tau, &mut p);
        let mut back = [0.0; 2];
        a.torque(&p, &mut back);
        assert!((back[0] - tau[0]).abs() < 1e-9 && (back[1] - tau[1]).abs() < 1e-9);
        assert!(
            (p[0] + p[1] - 310e3).abs() < 1e-6,
            "common mode is the mid range"
        );
        // |Delta| = p_max exactly is the edge of feasibility.
        let edge = 310e3 * ad;
        assert!(a.check(&[edge * (1.0 - 1e-9), 0.0]).feasible);
        let out = a.check(&[edge * 1.1, 0.0]);
        assert!(!out.feasible);
        assert!((out.torque_miss[0] - 0.1 * edge).abs() < 1e-6 * edge);
        assert!(out.torque_miss[1].abs() < 1e-9);
        assert!(out.pressure_violation[0] > 0.0 && out.pressure_violation[1] > 0.0);
    }

    #[test]
    fn chamber_band_rate_and_lag_command() {
        let c = &pair_joint()[0];
        assert_eq!(c.range(), 310e3);
        assert_eq!(c.band(0.0), (0.0, 310e3));
        let (lo, hi) = c.band(0.1);
        assert!((lo - 31e3).abs() < 1e-9 && (hi - 279e3).abs() < 1e-9);
        assert_eq!(c.default_box_rate(), 310e3 / 0.5);
        // The lag `tau_p p_dot = u - p`, stepped backward over `h`, reaches `p` from `p_prev`
        // under the command.
        let (p_prev, p, h) = (100e3, 104e3, 0.01);
        let u = c.lag_command(p, p_prev, h);
        assert!((c.tau_p * (p - p_prev) / h - (u - p)).abs() < 1e-6);
        let (a, b) = c.lag_coefficients(h);
        assert_eq!((a, b), (1.0 + 50.0, -50.0));
        let pd = (p - p_prev) / h;
        assert!((c.lag_command_at_rate(p, pd) - u).abs() < 1e-6);
    }
}

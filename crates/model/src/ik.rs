//! Inverse kinematics of the tip position within the joint limits: damped least squares
//! (Levenberg-Marquardt with an adaptive damping), projected onto the limit box, from several
//! seeds.

use serde::{Deserialize, Serialize};

use crate::algorithms::{forward_kinematics, tip_jacobian};
use crate::data::Data;
use crate::error::ModelError;
use crate::limits::{MAX_IK_ITERATIONS, MAX_IK_SEEDS};
use crate::model::RobotModel;
use crate::rng::Rng;

/// Settings of [`inverse_kinematics`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IkSettings {
    /// Stop when the tip position error is below this \[m\].
    pub tolerance: f64,
    /// Iterations per seed.
    pub max_iterations: usize,
    /// Initial Levenberg-Marquardt damping \[m\].
    pub damping: f64,
    /// Number of seeds: the first is the given start (or zero), the others are pseudo-random
    /// within the limits (deterministic, from `seed`).
    pub seeds: usize,
    /// Seed of the pseudo-random starts.
    pub seed: u64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            tolerance: 1e-9,
            max_iterations: 200,
            damping: 1e-3,
            seeds: 8,
            seed: 1,
        }
    }
}

/// Result of [`inverse_kinematics`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IkSolution {
    /// The configuration \[rad\], within the limits.
    pub q: Vec<f64>,
    /// Tip position error `|target - tip(q)|` \[m\].
    pub residual: f64,
    /// Whether the residual is below the tolerance.
    pub converged: bool,
    /// Which seed produced it (0 = the given start).
    pub seed_index: usize,
    /// Iterations used on that seed.
    pub iterations: usize,
}

/// Solve `tip(q) = target` within the limits. Seeds are tried in order; the first that converges
/// is returned, otherwise the one with the smallest residual. `start` defaults to zero (clamped into
/// the limits).
pub fn inverse_kinematics(
    model: &dyn RobotModel,
    data: &mut Data,
    target: [f64; 3],
    start: Option<&[f64]>,
    settings: &IkSettings,
) -> Result<IkSolution, ModelError> {
    let n = model.nq();
    for (i, &x) in target.iter().enumerate() {
        if !x.is_finite() {
            return Err(ModelError::NonFinite {
                what: "target",
                index: i,
                value: x,
            });
        }
    }
    if let Some(s) = start
        && s.len() != n
    {
        return Err(ModelError::DimensionMismatch {
            what: "start",
            expected: n,
            got: s.len(),
        });
    }
    if settings.seeds == 0 || settings.seeds > MAX_IK_SEEDS {
        return Err(ModelError::InvalidParameter {
            source_name: "IkSettings".into(),
            field: "seeds".into(),
            value: settings.seeds.to_string(),
            reason: format!("must be in 1..={MAX_IK_SEEDS} (the size limit)"),
        });
    }
    if settings.max_iterations > MAX_IK_ITERATIONS {
        return Err(ModelError::InvalidParameter {
            source_name: "IkSettings".into(),
            field: "max_iterations".into(),
            value: settings.max_iterations.to_string(),
            reason: format!("must be at most {MAX_IK_ITERATIONS} (the size limit)"),
        });
    }
    let lim = model.limits();
    let clamp = |q: &mut [f64]| {
        for i in 0..n {
            q[i] = q[i].clamp(lim.lower[i], lim.upper[i]);
        }
    };
    // The project's one generator, stream 0 of `settings.seed`.
    let mut rng = Rng::new(settings.seed, 0);
    let mut best: Option<IkSolution> = None;
    for seed_index in 0..settings.seeds {
        let mut q: Vec<f64> = if seed_index == 0 {
            start.map(|s| s.to_vec()).unwrap_or_else(|| vec![0.0; n])
        } else {
            (0..n)
                .map(|i| {
                    let (lo, hi) = (lim.lower[i].max(-3.0), lim.upper[i].min(3.0));
                    rng.uniform_in(lo, hi)
                })
                .collect()
        };
        clamp(&mut q);
        let (sol_q, residual, iterations) = solve_from(model, data, target, q, settings, &clamp)?;
        let sol = IkSolution {
            converged: residual <= settings.tolerance,
            q: sol_q,
            residual,
            seed_index,
            iterations,
        };
        if sol.converged {
            return Ok(sol);
        }
        if best.as_ref().is_none_or(|b| sol.residual < b.residual) {
            best = Some(sol);
        }
    }
    best.ok_or(ModelError::DimensionMismatch {
        what: "seeds",
        expected: 1,
        got: 0,
    })
}

fn solve_from(
    model: &dyn RobotModel,
    data: &mut Data,
    target: [f64; 3],
    mut q: Vec<f64>,
    settings: &IkSettings,
    clamp: &dyn Fn(&mut [f64]),
) -> Result<(Vec<f64>, f64, usize), ModelError> {
    let n = q.len();
    let err_of = |p: &nalgebra::Vector3<f64>| {
        nalgebra::Vector3::new(target[0] - p[0], target[1] - p[1], target[2] - p[2])
    };
    let mut lambda = settings.damping;
    let tip = tip_jacobian(model, data, &q)?;
    let mut e = err_of(&tip.position);
    let mut trial = vec![0.0; n];
    let mut it = 0;
    while it < settings.max_iterations && e.norm() > settings.tolerance {
        it += 1;
        let j = data.tip_jacobian.rows(0, 3).into_owned();
        // dq = J^T (J J^T + lambda^2 I)^-1 e
        let a = &j * j.transpose() + nalgebra::Matrix3::identity() * (lambda * lambda);
        let Some(chol) = a.cholesky() else {
            lambda *= 10.0;
            continue;
        };
        let y = chol.solve(&e);
        let dq = j.transpose() * y;
        for i in 0..n {
            trial[i] = q[i] + dq[i];
        }
        clamp(&mut trial);
        let t = forward_kinematics(model, data, &trial)?;
        let et = err_of(&t.position);
        if et.norm() < e.norm() {
            q.copy_from_slice(&trial);
            tip_jacobian(model, data, &q)?;
            e = et;
            lambda = (lambda * 0.5).max(1e-9);
        } else {
            lambda *= 4.0;
            if lambda > 1e3 {
                break;
            }
        }
    }
    Ok((q, e.norm(), it))
}

//! Mechanical energy of the chain in one O(n) sweep (Pinocchio's `computeKineticEnergy` and
//! `computePotentialEnergy`): the kinetic energy `1/2 qd^T M(q) qd` as the sum of
//! `1/2 v_i^T I_i v_i` over the bodies of the expanded chain, and the gravitational potential
//! `-sum m_i g . c_i` from the frame poses, without forming the mass matrix.
//!
//! The sweep carries, frame by frame, the body's spatial velocity `v_i = X_i v_(i-1) + S_i alpha qd`
//! (the same recursion as the RNEA's velocity pass) and, for gravity, the world gravity vector in
//! the frame's axes `g_i = R_i^T g` and the height-like scalar `g . p_i` of its origin
//! (`g . p_i = g . p_(i-1) + g_(i-1) . t_i`, `g_i = r_i^T g_(i-1)` for a local pose `(r_i, t_i)`),
//! which is cheaper than composing the world poses.

use crate::checks::check_args;
use crate::data::Data;
use crate::error::ModelError;
use crate::kinematics::{joint_motion, update_kinematics};
use crate::model::RobotModel;
use crate::spatial::{V6, add6, cross, dot3, mtv, mv};

/// Kinetic and gravitational potential energy of a chain \[J\] (no spring energy: see
/// [`crate::PassiveElements::spring_energy`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEnergy {
    /// Kinetic energy `1/2 qd^T M(q) qd` \[J\].
    pub kinetic: f64,
    /// Gravitational potential energy `-sum m g . c` over every body, zero at the world origin's
    /// height \[J\].
    pub gravity: f64,
}

impl ChainEnergy {
    /// `kinetic + gravity` \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity
    }
}

/// Kinetic and gravitational energy at `(q, qd)` (`q` \[rad or m\], `qd` \[rad/s or m/s\], model
/// coordinate order): a kinematics update at `q` (local poses and motion subspaces, stored in
/// `data` like any algorithm's) and the O(n) energy sweep. Equals `1/2 qd^T M qd` with the
/// [`crate::algorithms::mass_matrix`] and the potential from [`crate::algorithms::frame_poses`]
/// to round-off.
pub fn energy(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<ChainEnergy, ModelError> {
    let chain = check_args(model, data, &[("q", q)])?;
    update_kinematics(chain, &mut data.ws, q, None, false);
    energy_at_last_configuration(model, data, qd)
}

/// [`energy`] at the configuration of the last kinematics update on `data` (the last call of any
/// algorithm that takes `q`: [`crate::algorithms::bias`], [`crate::algorithms::rnea`],
/// [`crate::algorithms::forward_dynamics`], [`crate::algorithms::forward_kinematics`], ...),
/// with velocities `qd`: the sweep alone, no trigonometry, nothing written. For an integrator
/// that has just evaluated the dynamics at the new `q` and wants the energy at the new
/// velocities.
pub fn energy_at_last_configuration(
    model: &dyn RobotModel,
    data: &Data,
    qd: &[f64],
) -> Result<ChainEnergy, ModelError> {
    let chain = check_args(model, data, &[("qd", qd)])?;
    let ws = &data.ws;
    let g = chain.gravity();
    let base = chain.base();
    // Gravity in the parent frame's axes and g . (parent origin).
    let mut g_parent = mtv(&base.r, &g);
    let mut gp_parent = dot3(&g, &base.p);
    let mut v_parent: V6<f64> = [0.0; 6];
    let mut kinetic = 0.0;
    let mut gravity = 0.0;
    for (i, fr) in chain.frames().iter().enumerate() {
        let x = &ws.local[i];
        let mut v = x.motion_to_child(&v_parent);
        if let Some(vj) = joint_motion(&fr.joint, &ws.s[i], qd) {
            v = add6(&v, &vj);
        }
        let gp = gp_parent + dot3(&g_parent, &x.p);
        let gi = mtv(&x.r, &g_parent);
        let b = &fr.body;
        if b.mass != 0.0 {
            // v^T I v = w^T Ic w + m |v_c|^2 with v_c = v + w x c the velocity of the centre of
            // mass (I [w; v] = [Ic w + c x l; l], l = m v_c).
            let w = [v[0], v[1], v[2]];
            let mut vc = [v[3], v[4], v[5]];
            if b.com != [0.0; 3] {
                let wc = cross(&w, &b.com);
                vc = [vc[0] + wc[0], vc[1] + wc[1], vc[2] + wc[2]];
            }
            let icw = mv(&b.inertia_com, &w);
            kinetic += 0.5 * (dot3(&w, &icw) + b.mass * dot3(&vc, &vc));
            gravity -= b.mass * (gp + dot3(&gi, &b.com));
        }
        v_parent = v;
        g_parent = gi;
        gp_parent = gp;
    }
    Ok(ChainEnergy { kinetic, gravity })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms;
    use crate::{SoftArm, UrdfChain};

    /// A small deterministic generator (xorshift) for random states.
    struct Lcg(u64);
    impl Lcg {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    /// `1/2 qd^T M qd` from the CRBA and the potential from the world frame poses: the
    /// independent reference.
    fn reference(model: &dyn RobotModel, data: &mut Data, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let n = q.len();
        let m = algorithms::mass_matrix(model, data, q).unwrap().clone();
        let mut kinetic = 0.0;
        for i in 0..n {
            for j in 0..n {
                kinetic += 0.5 * qd[i] * m[(i, j)] * qd[j];
            }
        }
        algorithms::forward_kinematics(model, data, q).unwrap();
        let g = model.chain().gravity();
        let mut gravity = 0.0;
        for ((r, o), fr) in algorithms::frame_poses(data).zip(model.chain().frames()) {
            let c = r * nalgebra::Vector3::from(fr.body.com) + o;
            gravity -= fr.body.mass * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2]);
        }
        (kinetic, gravity)
    }

    fn check_random_states(model: &dyn RobotModel, seed: u64) {
        let n = model.nq();
        let mut data = model.create_data();
        let mut rng = Lcg(seed);
        let mut scale: f64 = 0.0;
        for _ in 0..200 {
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.8, 0.8)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let (k_ref, g_ref) = reference(model, &mut data, &q, &qd);
            let e = energy(model, &mut data, &q, &qd).unwrap();
            let tol = 1e-12 * (1.0 + k_ref.abs() + g_ref.abs());
            assert!((e.kinetic - k_ref).abs() <= tol, "{} vs {k_ref}", e.kinetic);
            assert!((e.gravity - g_ref).abs() <= tol, "{} vs {g_ref}", e.gravity);
            // The sweep alone after a dynamics pass at q (other velocities) gives the same.
            let other: Vec<f64> = qd.iter().map(|x| -0.5 * x).collect();
            algorithms::bias(model, &mut data, &q, &other).unwrap();
            let e2 = energy_at_last_configuration(model, &data, &qd).unwrap();
            assert!((e2.kinetic - k_ref).abs() <= tol);
            assert!((e2.gravity - g_ref).abs() <= tol);
            scale = scale.max(k_ref);
        }
        // The states move the arm (not a vacuous comparison of zeros).
        assert!(scale > 1e-2, "{scale}");
    }

    #[test]
    fn energy_matches_the_mass_matrix_and_frame_poses_on_the_soft_arm() {
        check_random_states(&SoftArm::default_robot(), 0x9e37_79b9_7f4a_7c15);
    }

    #[test]
    fn energy_matches_the_mass_matrix_and_frame_poses_on_urdf_chains() {
        for (file, seed) in [
            ("mixed_chain.urdf", 0x2545_f491_4f6c_dd1d),
            ("panda_like.urdf", 0x1234_5678_9abc_def1),
        ] {
            let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
            let chain = UrdfChain::from_path(std::path::Path::new(&path), None).unwrap();
            check_random_states(&chain, seed);
        }
    }

    #[test]
    fn energy_rejects_wrong_lengths() {
        let arm = SoftArm::default_robot();
        let mut data = arm.create_data();
        let e = energy(&arm, &mut data, &[0.0; 5], &[0.0; 6]);
        assert!(matches!(
            e,
            Err(ModelError::DimensionMismatch { what: "q", .. })
        ));
        let e = energy_at_last_configuration(&arm, &data, &[0.0; 7]);
        assert!(matches!(
            e,
            Err(ModelError::DimensionMismatch { what: "qd", .. })
        ));
    }
}

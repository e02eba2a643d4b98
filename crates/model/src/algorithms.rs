//! The algorithms, as free functions over `(&model, &mut data, ...)` (Pinocchio style). Each
//! documents its inputs (SI units, `q` in the model's coordinate order) and where its result is
//! stored in [`Data`].
//!
//! Sign conventions: `inverse_dynamics` returns the full right-hand side of the paper's Eq. 1,
//! `tau = M qdd + C qd + G + K q + D qd`, i.e. the actuation torque `K_prs p` that produces `qdd`.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::actuation::PressureActuation;
use crate::checks::{check_args, check_len};
use crate::crba::crba;
use crate::data::{Data, TipPose};
use crate::derivatives::rnea_derivatives;
use crate::error::ModelError;
use crate::kinematics::{tip_pose, update_kinematics};
use crate::model::RobotModel;
use crate::rnea::rnea_pass;
use crate::spatial::{V6, cross, mv};

pub use crate::checks::check_data;
#[cfg(feature = "dual-reference")]
pub use crate::dual_reference::inverse_dynamics_derivatives_dual;
pub use crate::energy::{energy, energy_at_last_configuration};
pub use crate::subframe::partial_frame_pose;

/// Forward kinematics at `q`: world poses of every frame (see [`frame_poses`]) and the tip pose.
pub fn forward_kinematics(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
) -> Result<TipPose, ModelError> {
    let chain = check_args(model, data, &[("q", q)])?;
    update_kinematics(chain, &mut data.ws, q, None, true);
    let t = tip_pose(chain, &data.ws);
    Ok(TipPose {
        position: Vector3::new(t.p[0], t.p[1], t.p[2]),
        rotation: Matrix3::from_fn(|i, j| t.r[i][j]),
    })
}

/// World poses `(rotation, origin)` of every chain frame from the last [`forward_kinematics`] (or
/// [`tip_jacobian`]) call, root first.
pub fn frame_poses(data: &Data) -> impl Iterator<Item = (Matrix3<f64>, Vector3<f64>)> + '_ {
    data.ws.world.iter().map(|w| {
        (
            Matrix3::from_fn(|i, j| w.r[i][j]),
            Vector3::new(w.p[0], w.p[1], w.p[2]),
        )
    })
}

/// Geometric tip Jacobian at `q`, stored in `data.tip_jacobian` (6 x nq, rows `[linear; angular]`,
/// world coordinates, linear part for the tip point). Also returns the tip pose.
pub fn tip_jacobian(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
) -> Result<TipPose, ModelError> {
    let tip = forward_kinematics(model, data, q)?;
    let chain = model.chain();
    let pt = [tip.position[0], tip.position[1], tip.position[2]];
    data.tip_jacobian.fill(0.0);
    for (i, fr) in chain.frames.iter().enumerate() {
        let Some(c0) = fr.joint.coord() else { continue };
        let w = &data.ws.world[i];
        let al = fr.joint.fraction();
        let r = [w.p[0] - pt[0], w.p[1] - pt[1], w.p[2] - pt[2]];
        for col in 0..fr.joint.dofs() {
            let s: &V6<f64> = &data.ws.s[i][col];
            let om = mv(&w.r, &[s[0], s[1], s[2]]);
            let vo = mv(&w.r, &[s[3], s[4], s[5]]);
            // velocity of the tip point = v_origin + omega x (p_tip - p_origin) = v_o + r x omega
            let vt = cross(&r, &om);
            for k in 0..3 {
                data.tip_jacobian[(k, c0 + col)] += al * (vo[k] + vt[k]);
                data.tip_jacobian[(3 + k, c0 + col)] += al * om[k];
            }
        }
    }
    Ok(tip)
}

/// Rigid-body inverse dynamics `tau = M(q) qdd + C(q, qd) qd + G(q)` (no spring, damping or
/// actuation), stored in `data.tau`.
pub fn rnea<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let chain = check_args(model, data, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    update_kinematics(chain, &mut data.ws, q, Some(qd), false);
    rnea_pass(
        chain,
        &mut data.ws,
        Some(qd),
        Some(qdd),
        true,
        data.tau.as_mut_slice(),
    );
    Ok(&data.tau)
}

/// Gravity torques `G(q)`, stored in `data.g`.
pub fn gravity<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let chain = check_args(model, data, &[("q", q)])?;
    update_kinematics(chain, &mut data.ws, q, None, false);
    rnea_pass(chain, &mut data.ws, None, None, true, data.g.as_mut_slice());
    Ok(&data.g)
}

/// Bias torques `C(q, qd) qd + G(q)` (no spring or damping), stored in `data.nle`.
pub fn bias<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let chain = check_args(model, data, &[("q", q), ("qd", qd)])?;
    update_kinematics(chain, &mut data.ws, q, Some(qd), false);
    rnea_pass(
        chain,
        &mut data.ws,
        Some(qd),
        None,
        true,
        data.nle.as_mut_slice(),
    );
    Ok(&data.nle)
}

/// The full right-hand side of Eq. 1: `tau = M qdd + C qd + G + K q + D qd` (the model's passive
/// spring and damping included), stored in `data.tau`.
pub fn inverse_dynamics<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    rnea(model, data, q, qd, qdd)?;
    passive_torque(model, q, qd, &mut data.tau_passive);
    data.tau += &data.tau_passive;
    Ok(&data.tau)
}

/// The chamber pressures that produce the state `(q, qd, qdd)`: the full inverse dynamics
/// `tau` of Eq. 1 (see [`inverse_dynamics`], stored in `data.tau`) through the actuation's
/// allocation `p = alloc(tau)` (see [`crate::PressureActuation::allocate`]), stored in
/// `data.pressures` (gauge \[Pa\], one per chamber). Fails with
/// [`ModelError::NotPressureActuated`] for a model without pressure actuation.
pub fn pressures<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let act = model.pressure_actuation()?;
    inverse_dynamics(model, data, q, qd, qdd)?;
    Ok(allocate_tau(act, data))
}

/// [`inverse_dynamics_derivatives`] and the pressures of the state (as [`pressures`], in
/// `data.pressures`): what a planner needs at one sample, from one pass. The pressure Jacobians
/// follow as `A dtau/dx` with the actuation's allocation matrix `A`.
pub fn pressures_and_derivatives<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let act = model.pressure_actuation()?;
    inverse_dynamics_derivatives(model, data, q, qd, qdd)?;
    Ok(allocate_tau(act, data))
}

/// `data.pressures = alloc(data.tau)` (sized to the chambers on first use).
fn allocate_tau<'d>(act: &PressureActuation, data: &'d mut Data) -> &'d DVector<f64> {
    if data.pressures.len() != act.num_chambers() {
        data.pressures = DVector::zeros(act.num_chambers());
    }
    act.allocate(data.tau.as_slice(), data.pressures.as_mut_slice());
    &data.pressures
}

/// The pressures that hold `q` at rest: [`pressures`] at `qd = qdd = 0` (`data.pressures`).
pub fn static_pressures<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let zero = vec![0.0; model.nq()];
    pressures(model, data, q, &zero, &zero)
}

/// Mass matrix `M(q)` (composite-rigid-body algorithm on the expanded chain, contracted with the
/// sub-joint fractions), stored in `data.mass_matrix`. Also updates the frame poses of
/// [`frame_poses`].
pub fn mass_matrix<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
) -> Result<&'d DMatrix<f64>, ModelError> {
    let chain = check_args(model, data, &[("q", q)])?;
    update_kinematics(chain, &mut data.ws, q, None, true);
    crba(
        chain,
        &data.ws,
        &mut data.crba,
        data.mass_matrix.as_mut_slice(),
    );
    Ok(&data.mass_matrix)
}

/// Mass-matrix columns `M e_j = RNEA(q, 0, e_j)` without gravity from an already updated
/// kinematics pass in `data.ws`: the reference that the CRBA is tested against.
#[cfg(test)]
fn mass_matrix_columns(model: &dyn RobotModel, data: &mut Data) {
    let chain = model.chain();
    let n = chain.nq();
    let mut unit = vec![0.0; n];
    let mut column = vec![0.0; n];
    for j in 0..n {
        unit[j] = 1.0;
        rnea_pass(chain, &mut data.ws, None, Some(&unit), false, &mut column);
        for i in 0..n {
            data.mass_matrix[(i, j)] = column[i];
        }
        unit[j] = 0.0;
    }
    // Symmetrize against round-off.
    for i in 0..n {
        for j in (i + 1)..n {
            let m = 0.5 * (data.mass_matrix[(i, j)] + data.mass_matrix[(j, i)]);
            data.mass_matrix[(i, j)] = m;
            data.mass_matrix[(j, i)] = m;
        }
    }
}

/// The passive spring and damping torques `K (q - q_rest) + D qd` into `out` (zero for a model
/// without passive elements).
fn passive_torque(model: &dyn RobotModel, q: &[f64], qd: &[f64], out: &mut DVector<f64>) {
    match model.passive() {
        Some(p) => p.torque(q, qd, out.as_mut_slice()),
        None => out.fill(0.0),
    }
}

/// Forward dynamics: `qdd = M^{-1} (tau_act - C qd - G - K q - D qd)` for an actuation torque
/// `tau_act` (for a pressure-driven arm `K_prs p`, see
/// [`crate::actuation::PressureActuation::torque`]). Stored in `data.qdd`; afterwards
/// `data.mass_matrix` holds `M(q)`, `data.nle` the nonlinear effects `C qd + G`,
/// `data.tau_passive` the spring and damping torques, and the factorization of `M` is kept for
/// [`solve_mass`].
pub fn forward_dynamics<'d>(
    model: &dyn RobotModel,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau_act: &[f64],
) -> Result<&'d DVector<f64>, ModelError> {
    let chain = check_args(model, data, &[("tau_act", tau_act), ("q", q), ("qd", qd)])?;
    let n = chain.nq();
    update_kinematics(chain, &mut data.ws, q, Some(qd), true);
    rnea_pass(
        chain,
        &mut data.ws,
        Some(qd),
        None,
        true,
        data.nle.as_mut_slice(),
    );
    passive_torque(model, q, qd, &mut data.tau_passive);
    // Kinematics in data.ws are those at q (with qd); the CRBA ignores the rates.
    crba(
        chain,
        &data.ws,
        &mut data.crba,
        data.mass_matrix.as_mut_slice(),
    );
    for i in 0..n {
        data.qdd[i] = tau_act[i] - (data.nle[i] + data.tau_passive[i]);
    }
    // M is exactly symmetric (the CRBA writes both triangles alike), so its column-major storage
    // is also its row-major storage.
    data.mass_chol_valid = false;
    data.mass_chol.copy_from_slice(data.mass_matrix.as_slice());
    softplan_dense::cholesky_in_place(&mut data.mass_chol, n)?;
    data.mass_chol_valid = true;
    softplan_dense::cholesky_solve(&data.mass_chol, n, data.qdd.as_mut_slice());
    Ok(&data.qdd)
}

/// Solve `M x = b` in place with the factorization of `M` kept by the last [`forward_dynamics`]
/// call on `data` (no new factorization): for integrators that hold the mass matrix over several
/// steps. Fails with [`ModelError::NoFactorization`] if `data` holds none.
pub fn solve_mass(data: &Data, b: &mut [f64]) -> Result<(), ModelError> {
    let n = data.mass_matrix.nrows();
    check_len("b", n, b.len())?;
    if !data.mass_chol_valid {
        return Err(ModelError::NoFactorization);
    }
    softplan_dense::cholesky_solve(&data.mass_chol, n, b);
    Ok(())
}

/// Exact derivatives of the full Eq. 1 right-hand side (see [`inverse_dynamics`]):
/// `data.dtau_dq`, `data.dtau_dqd`, and `data.mass_matrix` (`= d tau / d qdd`); also `data.tau`
/// itself.
///
/// Analytic: after one kinematics pass, one forward and one backward sweep over the chain in world
/// coordinates (Carpentier & Mansard) give `tau`, `d tau / d q`, `d tau / d qd` and `M`,
/// constant-curvature sub-joints included (their `S(q)`, placement and `Sdot` terms; see
/// docs/architecture.md, "Derivatives"). Allocates nothing. The dual-number reference it is
/// tested and benchmarked against is `inverse_dynamics_derivatives_dual` (cargo feature
/// `dual-reference`, for the crate's own tests and benches).
pub fn inverse_dynamics_derivatives(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(), ModelError> {
    let chain = check_args(model, data, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    let n = chain.nq();
    // One kinematics pass (poses, subspaces, world poses); the derivative sweeps run the RNEA
    // itself in world coordinates.
    update_kinematics(chain, &mut data.ws, q, None, true);
    rnea_derivatives(
        chain,
        &data.ws,
        &mut data.deriv,
        q,
        qd,
        qdd,
        data.tau.as_mut_slice(),
        data.dtau_dq.as_mut_slice(),
        data.dtau_dqd.as_mut_slice(),
        data.mass_matrix.as_mut_slice(),
    );
    passive_torque(model, q, qd, &mut data.tau_passive);
    data.tau += &data.tau_passive;
    if let Some(p) = model.passive() {
        for i in 0..n {
            data.dtau_dq[(i, i)] += p.stiffness[i];
            data.dtau_dqd[(i, i)] += p.damping[i];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soft_arm::SoftArm;

    const PENDULUM: &str = r#"<robot name="p">
      <link name="a"/>
      <link name="b"><inertial><origin xyz="0.1 0 -0.3" rpy="0.2 0.1 0"/><mass value="1.5"/>
        <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
      <link name="c"><inertial><origin xyz="0 0.05 -0.2"/><mass value="0.7"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.004"/></inertial></link>
      <link name="d"><inertial><origin xyz="0 0 0.1"/><mass value="0.3"/>
        <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 1" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="0 0 -0.6"/><axis xyz="1 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
      <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
        <origin xyz="0.1 0 -0.4" rpy="0 0 0.5"/><axis xyz="0 0 1"/></joint>
    </robot>"#;

    /// The production CRBA equals the RNEA-column mass matrix on the soft arm (including the
    /// straight configuration) and on a rigid chain with revolute, prismatic and continuous joints.
    #[test]
    fn crba_equals_rnea_columns() {
        let arm = SoftArm::default_robot();
        let rigid = crate::urdf::UrdfChain::from_str(PENDULUM, "<string>", None).unwrap();
        let models: [&dyn RobotModel; 2] = [&arm, &rigid];
        let mut rng = crate::rng::Rng::new(5, 0);
        for model in models {
            let n = model.nq();
            let mut d = model.create_data();
            for case in 0..20 {
                let scale = [0.0, 1e-9, 1e-4, 0.9][case % 4];
                let q: Vec<f64> = (0..n).map(|_| scale * rng.uniform_in(-1.0, 1.0)).collect();
                let m = mass_matrix(model, &mut d, &q).unwrap().clone();
                update_kinematics(model.chain(), &mut d.ws, &q, None, false);
                mass_matrix_columns(model, &mut d);
                let reference = d.mass_matrix.clone();
                let err = (&m - &reference).amax();
                assert!(err < 1e-13 * reference.amax(), "{}: {err:e}", model.name());
                assert_eq!(m, m.transpose());
            }
        }
    }
}

#[cfg(test)]
mod derivative_tests {
    use super::*;
    use crate::kinematics::Workspace;
    use crate::rnea::rnea_generic;
    use crate::soft_arm::SoftArm;
    use num_dual::Dual64;

    /// The prefix-skipping derivative passes equal plain full dual passes.
    #[test]
    fn derivatives_equal_full_dual_passes() {
        let arm = SoftArm::default_robot();
        let chain = arm.chain();
        let n = arm.nq();
        let mut d = arm.create_data();
        let q = [0.3, -0.5, 1e-9, 0.0, 0.7, -0.2];
        let qd = [0.4, 1.2, -0.8, 0.3, -1.5, 0.9];
        let qdd = [1.0, -2.0, 0.5, 3.0, -0.7, 0.2];
        inverse_dynamics_derivatives(&arm, &mut d, &q, &qd, &qdd).unwrap();
        let mut ws = Workspace::<Dual64>::new(chain);
        let mut tau = vec![Dual64::from(0.0); n];
        let p = arm.passive().unwrap();
        for j in 0..2 * n {
            let unit = |i: usize, k: usize| if i == k { 1.0 } else { 0.0 };
            let qb: Vec<Dual64> = (0..n).map(|i| Dual64::new(q[i], unit(i, j))).collect();
            let qdb: Vec<Dual64> = (0..n).map(|i| Dual64::new(qd[i], unit(i + n, j))).collect();
            let qddb: Vec<Dual64> = qdd.iter().map(|&x| Dual64::from(x)).collect();
            rnea_generic(chain, &mut ws, &qb, Some(&qdb), Some(&qddb), true, &mut tau);
            for i in 0..n {
                let (got, passive) = if j < n {
                    (d.dtau_dq[(i, j)], p.stiffness[i] * unit(i, j))
                } else {
                    (d.dtau_dqd[(i, j - n)], p.damping[i] * unit(i, j - n))
                };
                let want = tau[i].eps + passive;
                assert!(
                    (got - want).abs() < 1e-12 * (1.0 + want.abs()),
                    "({i},{j}): {got} vs {want}"
                );
            }
        }
    }
}

//! The dual-number reference of the analytic derivatives (cargo feature `dual-reference`, on
//! for the crate's own tests and benches through its dev-dependency on itself; off in every
//! other build, so no `Data` carries the dual scratch): one forward-mode dual RNEA pass per
//! direction.

use num_dual::Dual64;

use crate::algorithms::inverse_dynamics;
use crate::chain::Chain;
use crate::crba::crba;
use crate::data::Data;
use crate::error::ModelError;
use crate::kinematics::{Workspace, update_kinematics, update_kinematics_from};
use crate::model::RobotModel;
use crate::rnea::{carry_to_root, first_frames, rnea_pass_from};

/// The scratch of [`inverse_dynamics_derivatives_dual`] in a [`Data`].
#[derive(Clone, Debug)]
pub(crate) struct DualScratch {
    /// Kinematics over dual numbers.
    wsd: Workspace<Dual64>,
    /// `q`, `qd`, `qdd` and `tau` as dual numbers.
    qd_buf: [Vec<Dual64>; 4],
    /// First frame moving each coordinate (a pass starts there).
    first_frame: Vec<usize>,
    /// Derivative accumulator of one pass.
    eps: Vec<f64>,
}

impl DualScratch {
    pub(crate) fn new(chain: &Chain) -> Self {
        let n = chain.nq();
        DualScratch {
            wsd: Workspace::new(chain),
            qd_buf: std::array::from_fn(|_| vec![Dual64::from(0.0); n]),
            first_frame: first_frames(chain),
            eps: vec![0.0; n],
        }
    }
}

/// The reference for [`inverse_dynamics_derivatives`]: the same results (`data.dtau_dq`,
/// `data.dtau_dqd`, `data.mass_matrix`, `data.tau`) by forward-mode dual numbers, one dual RNEA
/// pass per direction (`2 nq` passes, each starting at the first frame its coordinate moves).
/// Slower; kept as the reference of the crate's derivative tests and benchmarks (cargo feature
/// `dual-reference`).
pub fn inverse_dynamics_derivatives_dual(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<(), ModelError> {
    // The f64 pass leaves every frame's kinematics, velocity and acceleration in data.ws.
    inverse_dynamics(model, data, q, qd, qdd)?;
    let chain = model.chain();
    let n = chain.nq();
    // One dual pass per direction (d/dq_j, then d/dqd_j). The frames before the first frame that
    // moves coordinate j do not depend on it: the pass starts there from the f64 velocity and
    // acceleration, and the derivative of the force it transmits to frame start - 1 is carried
    // down to the root through the f64 kinematics.
    let [qb, qdb, qddb, taub] = &mut data.dual.qd_buf;
    for i in 0..n {
        qb[i] = Dual64::from(q[i]);
        qdb[i] = Dual64::from(qd[i]);
        qddb[i] = Dual64::from(qdd[i]);
    }
    for pass in 0..2 * n {
        let (j, wrt_q) = (pass % n, pass < n);
        if wrt_q {
            qb[j].eps = 1.0;
        } else {
            qdb[j].eps = 1.0;
        }
        let start = data.dual.first_frame[j];
        let (v0, a0) = if start == 0 {
            let g = &chain.root_accel;
            ([0.0; 6], [0.0, 0.0, 0.0, g[0], g[1], g[2]])
        } else {
            (data.ws.v[start - 1], data.ws.a[start - 1])
        };
        update_kinematics_from(chain, &mut data.dual.wsd, qb, Some(qdb), false, start);
        rnea_pass_from(
            chain,
            &mut data.dual.wsd,
            Some(qdb),
            Some(qddb),
            taub,
            start,
            v0.map(Dual64::from),
            a0.map(Dual64::from),
        );
        for i in 0..n {
            data.dual.eps[i] = taub[i].eps;
        }
        if start > 0 {
            // The force on frame start - 1, in dual arithmetic: frame start's own transform
            // depends on coordinate j.
            let f = data.dual.wsd.local[start].force_to_parent(&data.dual.wsd.f[start]);
            carry_to_root(chain, &data.ws, start, f.map(|x| x.eps), &mut data.dual.eps);
        }
        let out = if wrt_q {
            &mut data.dtau_dq
        } else {
            &mut data.dtau_dqd
        };
        for i in 0..n {
            out[(i, j)] = data.dual.eps[i];
        }
        qb[j].eps = 0.0;
        qdb[j].eps = 0.0;
    }
    if let Some(p) = model.passive() {
        for i in 0..n {
            data.dtau_dq[(i, i)] += p.stiffness[i];
            data.dtau_dqd[(i, i)] += p.damping[i];
        }
    }
    update_kinematics(chain, &mut data.ws, q, None, true);
    crba(
        chain,
        &data.ws,
        &mut data.crba,
        data.mass_matrix.as_mut_slice(),
    );
    Ok(())
}

//! The Data of the Model/Data split (Pinocchio's `multibody/data.hpp`): per-thread scratch of the
//! algorithms and their named results. Nothing here knows how a result is computed; the
//! algorithms of [`crate::algorithms`] write into it.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::chain::Chain;
use crate::crba::CrbaScratch;
use crate::derivatives::DerivScratch;
#[cfg(feature = "dual-reference")]
use crate::dual_reference::DualScratch;
use crate::kinematics::Workspace;

/// Per-thread scratch and results for one model. Create it with
/// [`crate::RobotModel::create_data`]; every algorithm writes its result into a named field, and
/// each field means one thing whatever call wrote it last.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) ws: Workspace<f64>,
    pub(crate) crba: CrbaScratch,
    /// Scratch of the analytic inverse-dynamics derivatives.
    pub(crate) deriv: DerivScratch,
    /// The structure this data was made for (`Chain::layout`, see [`crate::algorithms::check_data`])
    /// and its sizes, for the error.
    pub(crate) layout: u64,
    pub(crate) nq: usize,
    pub(crate) frames: usize,
    /// Scratch of the dual-number reference (tests and benches only).
    #[cfg(feature = "dual-reference")]
    pub(crate) dual: DualScratch,
    /// Row-major Cholesky factor `L` of the mass matrix of the last `forward_dynamics` call (lower
    /// triangle; see [`crate::algorithms::solve_mass`]).
    pub(crate) mass_chol: Vec<f64>,
    /// Whether `mass_chol` holds a factor.
    pub(crate) mass_chol_valid: bool,
    /// Joint torques of the last `rnea` (`M qdd + C qd + G`) or `inverse_dynamics` /
    /// `pressures` / `inverse_dynamics_derivatives` call (the full right-hand side of Eq. 1,
    /// passive terms included) \[N m or N\].
    pub tau: DVector<f64>,
    /// Nonlinear effects `C(q, qd) qd + G(q)` of the last `bias` or `forward_dynamics` call
    /// (no spring or damping) \[N m or N\].
    pub nle: DVector<f64>,
    /// Gravity torques `G(q)` of the last `gravity` call \[N m or N\].
    pub g: DVector<f64>,
    /// Passive spring and damping torques `K (q - q_rest) + D qd` of the last `inverse_dynamics` /
    /// `pressures` / `forward_dynamics` call (zero for a model without passive elements).
    pub tau_passive: DVector<f64>,
    /// Chamber pressures `alloc(tau)` of the last [`crate::algorithms::pressures`] call, gauge
    /// \[Pa\] (empty until that is called; one entry per chamber).
    pub pressures: DVector<f64>,
    /// Mass matrix of the last `mass_matrix`, `forward_dynamics` or derivative call (nq x nq,
    /// symmetric).
    pub mass_matrix: DMatrix<f64>,
    /// Geometric tip Jacobian of the last `tip_jacobian` call (6 x nq): rows 0..3 the tip point's
    /// linear velocity, rows 3..6 the angular velocity, both in world coordinates.
    pub tip_jacobian: DMatrix<f64>,
    /// `d tau / d q` of the last `inverse_dynamics_derivatives` call (nq x nq).
    pub dtau_dq: DMatrix<f64>,
    /// `d tau / d qd` of the last `inverse_dynamics_derivatives` call (nq x nq).
    pub dtau_dqd: DMatrix<f64>,
    /// Accelerations of the last `forward_dynamics` call \[rad/s^2\].
    pub qdd: DVector<f64>,
}

impl Data {
    /// Scratch for a model with the given chain.
    pub fn new(chain: &Chain) -> Self {
        let n = chain.nq();
        Data {
            layout: chain.layout,
            nq: n,
            frames: chain.frames.len(),
            ws: Workspace::new(chain),
            crba: CrbaScratch::new(chain),
            deriv: DerivScratch::new(chain),
            #[cfg(feature = "dual-reference")]
            dual: DualScratch::new(chain),
            mass_chol: vec![0.0; n * n],
            mass_chol_valid: false,
            tau: DVector::zeros(n),
            nle: DVector::zeros(n),
            g: DVector::zeros(n),
            tau_passive: DVector::zeros(n),
            pressures: DVector::zeros(0),
            mass_matrix: DMatrix::zeros(n, n),
            tip_jacobian: DMatrix::zeros(6, n),
            dtau_dq: DMatrix::zeros(n, n),
            dtau_dqd: DMatrix::zeros(n, n),
            qdd: DVector::zeros(n),
        }
    }
}

/// The world pose of the tip: position \[m\] and rotation (tip axes in world coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipPose {
    /// Tip position in the world \[m\].
    pub position: Vector3<f64>,
    /// Tip rotation (columns: tip axes in world coordinates).
    pub rotation: Matrix3<f64>,
}

//! `Robot`: a loaded robot model (TOML soft arm or URDF chain) and its evaluations.

use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use pyo3::prelude::*;
use serde_json::json;
use softplan_model::algorithms as alg;
use softplan_model::{IkSettings, ModelError, RobotInfo, RobotModel, SoftArm};

use crate::convert::{from_json, to_py};
use crate::errors;

/// A robot model: immutable and thread safe (every call makes its own scratch `Data`).
#[pyclass(frozen, module = "softplan._native", name = "Robot")]
pub struct Robot {
    /// The model.
    pub model: Arc<dyn RobotModel>,
}

/// Row-major rows of a matrix.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn vec(v: &DVector<f64>) -> Vec<f64> {
    v.as_slice().to_vec()
}

impl Robot {
    fn new(model: Arc<dyn RobotModel>) -> Self {
        Robot { model }
    }
    fn m(&self) -> &dyn RobotModel {
        self.model.as_ref()
    }
}

#[pymethods]
impl Robot {
    /// Load a robot description file through the model's format registry: `.toml` (soft arm) or
    /// `.urdf` (`tip` names the tip link).
    #[staticmethod]
    #[pyo3(signature = (path, tip=None))]
    fn load(py: Python<'_>, path: PathBuf, tip: Option<String>) -> PyResult<Self> {
        let m =
            softplan_model::load_robot(&path, tip.as_deref()).map_err(|e| errors::model(py, e))?;
        Ok(Robot::new(Arc::from(m)))
    }

    /// The shipped default robot (robots/bellows_arm.toml).
    #[staticmethod]
    fn default_robot() -> Self {
        Robot::new(Arc::new(SoftArm::default_robot()))
    }

    /// A robot from description text of the format named `format` (a file extension of the
    /// model's format registry: `toml` soft arm, `urdf` rigid chain whose tip link `tip` names);
    /// `source_name` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, format, source_name="<string>", tip=None))]
    fn from_text(
        py: Python<'_>,
        text: &str,
        format: &str,
        source_name: &str,
        tip: Option<&str>,
    ) -> PyResult<Self> {
        let m = softplan_model::load_robot_str(text, format, source_name, tip)
            .map_err(|e| errors::model(py, e))?;
        Ok(Robot::new(Arc::from(m)))
    }

    /// Short name of the robot.
    #[getter]
    fn name(&self) -> String {
        self.m().name().to_string()
    }

    /// Number of coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.m().nq()
    }

    /// Coordinate names in `q` order.
    #[getter]
    fn coordinate_names(&self) -> Vec<String> {
        self.m().coordinate_names().to_vec()
    }

    /// Position limits `(lower, upper)` [rad or m].
    #[getter]
    fn limits(&self) -> (Vec<f64>, Vec<f64>) {
        let l = self.m().limits();
        (l.lower.clone(), l.upper.clone())
    }

    /// The model's facts as a dict: the model crate's `RobotInfo` (name, `nq`, coordinates with
    /// their limits, bodies, backbone length, passive elements, chambers with `p_min_pa`,
    /// `p_max_pa`, `tau_p_s` ..., the actuation matrices, the unactuated directions): the same
    /// keys as `softplan model info --json`.
    fn info(&self, py: Python<'_>) -> PyResult<PyObject> {
        let info = RobotInfo::new(self.m()).map_err(|e| errors::model(py, e))?;
        to_py(py, &info)
    }

    /// Every quantity of the state `(q, qd, qdd)`: tip pose, full Eq. 1 torque `tau`, passive
    /// torque, gravity `G`, bias `C qd + G`, mass matrix `M`, chamber pressures (None without
    /// actuation).
    fn eval(&self, py: Python<'_>, q: Vec<f64>, qd: Vec<f64>, qdd: Vec<f64>) -> PyResult<PyObject> {
        let m = self.m();
        let r = (|| -> Result<serde_json::Value, ModelError> {
            let mut d = m.create_data();
            let tip = alg::forward_kinematics(m, &mut d, &q)?;
            let g = vec(alg::gravity(m, &mut d, &q)?);
            let b = vec(alg::bias(m, &mut d, &q, &qd)?);
            let mm = rows(alg::mass_matrix(m, &mut d, &q)?);
            let tau = vec(alg::inverse_dynamics(m, &mut d, &q, &qd, &qdd)?);
            let passive = vec(&d.tau_passive);
            let p = if m.actuation().is_some() {
                Some(vec(alg::pressures(m, &mut d, &q, &qd, &qdd)?))
            } else {
                None
            };
            Ok(json!({
                "tip_position": tip.position.as_slice(),
                "tip_rotation": rows(&DMatrix::from_iterator(3, 3, tip.rotation.iter().copied())),
                "tau": tau,
                "tau_passive": passive,
                "gravity": g,
                "bias": b,
                "mass_matrix": mm,
                "pressures": p,
            }))
        })()
        .map_err(|e| errors::model(py, e))?;
        to_py(py, &r)
    }

    /// Tip pose and geometric tip Jacobian (6 x nq, rows `[linear; angular]`, world frame).
    fn tip_jacobian(&self, py: Python<'_>, q: Vec<f64>) -> PyResult<PyObject> {
        let m = self.m();
        let mut d = m.create_data();
        let tip = alg::tip_jacobian(m, &mut d, &q).map_err(|e| errors::model(py, e))?;
        let v = json!({
            "tip_position": tip.position.as_slice(),
            "tip_rotation": rows(&DMatrix::from_iterator(3, 3, tip.rotation.iter().copied())),
            "jacobian": rows(&d.tip_jacobian),
        });
        to_py(py, &v)
    }

    /// Forward dynamics `qdd = M^-1 (tau_act - C qd - G - K q - D qd)` [rad/s^2].
    fn forward_dynamics(
        &self,
        py: Python<'_>,
        q: Vec<f64>,
        qd: Vec<f64>,
        tau_act: Vec<f64>,
    ) -> PyResult<Vec<f64>> {
        let m = self.m();
        let mut d = m.create_data();
        alg::forward_dynamics(m, &mut d, &q, &qd, &tau_act)
            .map(vec)
            .map_err(|e| errors::model(py, e))
    }

    /// The actuation torque `K_prs p` of chamber pressures `p` [Pa] -> [N m].
    fn pressure_torque(&self, py: Python<'_>, p: Vec<f64>) -> PyResult<Vec<f64>> {
        let m = self.m();
        let act = m.pressure_actuation().map_err(|e| errors::model(py, e))?;
        if p.len() != act.num_chambers() {
            return Err(errors::model(
                py,
                ModelError::DimensionMismatch {
                    what: "p",
                    expected: act.num_chambers(),
                    got: p.len(),
                },
            ));
        }
        let mut tau = vec![0.0; m.nq()];
        act.torque(&p, &mut tau);
        Ok(tau)
    }

    /// Exact derivatives of Eq. 1 at `(q, qd, qdd)`: `tau`, `dtau_dq`, `dtau_dqd`,
    /// `mass_matrix` (= dtau/dqdd), and for a pressure-driven robot the pressures with their
    /// Jacobians `dp_dq`, `dp_dqd`, `dp_dqdd` (the allocation matrix times the torque Jacobians).
    fn derivatives(
        &self,
        py: Python<'_>,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
    ) -> PyResult<PyObject> {
        let m = self.m();
        let mut d = m.create_data();
        let pressures = match m.actuation() {
            Some(_) => Some(
                alg::pressures_and_derivatives(m, &mut d, &q, &qd, &qdd)
                    .map(vec)
                    .map_err(|e| errors::model(py, e))?,
            ),
            None => {
                alg::inverse_dynamics_derivatives(m, &mut d, &q, &qd, &qdd)
                    .map_err(|e| errors::model(py, e))?;
                None
            }
        };
        let jac = m.actuation().map(|a| {
            let al = a.allocation_matrix();
            json!({
                "dp_dq": rows(&(al * &d.dtau_dq)),
                "dp_dqd": rows(&(al * &d.dtau_dqd)),
                "dp_dqdd": rows(&(al * &d.mass_matrix)),
            })
        });
        let v = json!({
            "tau": vec(&d.tau),
            "dtau_dq": rows(&d.dtau_dq),
            "dtau_dqd": rows(&d.dtau_dqd),
            "mass_matrix": rows(&d.mass_matrix),
            "pressures": pressures,
            "pressure_jacobians": jac,
        });
        to_py(py, &v)
    }

    /// Inverse kinematics of the tip position within the limits (`settings_json`: the library's
    /// `IkSettings` as JSON, omitted fields default). Releases the GIL.
    #[pyo3(signature = (target, start=None, settings_json="{}"))]
    fn ik(
        &self,
        py: Python<'_>,
        target: [f64; 3],
        start: Option<Vec<f64>>,
        settings_json: &str,
    ) -> PyResult<PyObject> {
        let settings: IkSettings =
            from_json(py, settings_json, "IK settings", "InvalidInputError")?;
        let model = Arc::clone(&self.model);
        let sol = py
            .allow_threads(move || {
                let m = model.as_ref();
                let mut d = m.create_data();
                softplan_model::inverse_kinematics(m, &mut d, target, start.as_deref(), &settings)
            })
            .map_err(|e| errors::model(py, e))?;
        to_py(py, &sol)
    }

    /// The configuration at rest with the tip at `position` and static pressures inside the
    /// limits (`settings_json`: the planner's `StaticIkSettings`). Releases the GIL.
    #[pyo3(signature = (position, start=None, settings_json="{}"))]
    fn static_ik(
        &self,
        py: Python<'_>,
        position: [f64; 3],
        start: Option<Vec<f64>>,
        settings_json: &str,
    ) -> PyResult<PyObject> {
        let settings: softplan_planner::StaticIkSettings =
            from_json(py, settings_json, "static IK settings", "InvalidInputError")?;
        let model = Arc::clone(&self.model);
        let sol = py
            .allow_threads(move || {
                softplan_planner::static_ik(model.as_ref(), position, start.as_deref(), &settings)
            })
            .map_err(|e| errors::plan(py, e))?;
        to_py(py, &sol)
    }

    fn __repr__(&self) -> String {
        format!("Robot(name={:?}, nq={})", self.m().name(), self.m().nq())
    }
}

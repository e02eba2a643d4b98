//! The capability of a model to be rebuilt with some of its physical parameters changed
//! ([`PerturbableModel`]): what a model-mismatch study (the simulator's hardware-like plant)
//! needs, and all it needs, from a robot model. A model has it when it says so through
//! [`crate::RobotModel::as_perturbable`]; a wrapper that changes a model (an offset plant)
//! does not inherit it, so nothing it adds is lost by a rebuild from the wrapped model's
//! parameters.

use crate::error::ModelError;
use crate::model::RobotModel;

/// What a [`Parameter`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParameterKind {
    /// A body's mass \[kg\] (a rigid body's rotational inertia scales with it).
    Mass,
    /// A coordinate's spring stiffness \[N m/rad\].
    Stiffness,
    /// A coordinate's damping \[N m s/rad\].
    Damping,
    /// A chamber's pressure-to-torque gain, through its effective area \[m^2\].
    PressureGain,
    /// A chamber's pressure time constant `tau_p` \[s\].
    PressureTimeConstant,
}

/// One physical parameter of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Where it is in the model's description, as a dotted path (`segment[2].stiffness[1]`,
    /// `segment[0].chamber[3].tau_p`): what run records and errors name.
    pub path: String,
    /// What it is (and so its unit).
    pub kind: ParameterKind,
    /// The model's value, in the SI unit of its kind.
    pub value: f64,
}

/// A model that can be rebuilt with new values of its physical parameters.
pub trait PerturbableModel: RobotModel {
    /// The parameters, in a fixed order (the order a caller that draws random factors for them
    /// draws in).
    fn parameters(&self) -> Vec<Parameter>;
    /// This model with parameter `i` of [`Self::parameters`] set to `values[i]` (same length and
    /// order), named `name` (also the source name of its errors). The new values go through the
    /// same checks as a description file's; a wrong length is
    /// [`ModelError::DimensionMismatch`].
    fn with_parameters(
        &self,
        values: &[f64],
        name: &str,
    ) -> Result<Box<dyn RobotModel>, ModelError>;
}

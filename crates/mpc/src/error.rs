//! The crate's error type.

use thiserror::Error;

/// What can go wrong building or running the closed-loop replanner.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MpcError {
    /// A setting is out of range; `field` is its dotted path (e.g. `mpc.knots`).
    #[error("invalid setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Dotted path of the setting.
        field: String,
        /// The offending value, as text.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The robot cannot be controlled by this replanner.
    #[error("robot `{robot}`: {reason}")]
    UnsupportedModel {
        /// The robot's name.
        robot: String,
        /// Why.
        reason: String,
    },
    /// A model evaluation failed.
    #[error("model error while {context}: {source}")]
    Model {
        /// What was being computed.
        context: &'static str,
        /// The model's error.
        source: softplan_model::ModelError,
    },
    /// The reference could not be prepared.
    #[error("preparing the reference: {0}")]
    Plan(#[from] softplan_planner::PlanError),
    /// The horizon refused its settings or a state (a model error at the predicted state is
    /// its source: [`softplan_planner::PlanError::model_error`]).
    #[error("{context}: {source}")]
    Horizon {
        /// What was being set.
        context: &'static str,
        /// The horizon's error.
        source: Box<softplan_planner::PlanError>,
    },
    /// The optimizer could not be created or refused the problem.
    #[error("optimizer: {0}")]
    Optim(#[from] softplan_optim::OptimError),
}

impl MpcError {
    pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        MpcError::InvalidSetting {
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
    pub(crate) fn model(context: &'static str) -> impl FnOnce(softplan_model::ModelError) -> Self {
        move |source| MpcError::Model { context, source }
    }
    pub(crate) fn horizon(
        context: &'static str,
    ) -> impl FnOnce(softplan_planner::PlanError) -> Self {
        move |source| MpcError::Horizon {
            context,
            source: Box::new(source),
        }
    }
}

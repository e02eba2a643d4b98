//! The formats a trajectory is imported from, by name (`json`, `csv`, `plan`).

use serde::{Deserialize, Serialize};

use crate::error::PlanError;

/// How a trajectory file is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryFormat {
    /// A plain JSON object: `t`, `q` and optional `qd`, `qdd`, `robot`, `dof`, `coordinates`.
    Json,
    /// CSV with a header row (`t,<coordinates...>` or `t,q0,q1,...`, optional `qd_*`, `qdd_*`).
    Csv,
    /// The planner's trajectory JSON (`schema_version` 1).
    Plan,
}

impl std::str::FromStr for TrajectoryFormat {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<Self, PlanError> {
        match s {
            "json" => Ok(TrajectoryFormat::Json),
            "csv" => Ok(TrajectoryFormat::Csv),
            "plan" => Ok(TrajectoryFormat::Plan),
            _ => Err(PlanError::setting(
                "format",
                s,
                "must be `json`, `csv` or `plan`",
            )),
        }
    }
}

impl std::fmt::Display for TrajectoryFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TrajectoryFormat::Json => "json",
            TrajectoryFormat::Csv => "csv",
            TrajectoryFormat::Plan => "plan",
        })
    }
}

//! The reader of a plain JSON trajectory (`json`): `t`, `q`, optional `qd`, `qdd`, `robot`,
//! `dof`, `coordinates`; pressures, rates and tips accepted and ignored.

use serde::Deserialize;

use super::raw::{Raw, bad, parse_error};
use crate::error::PlanError;

/// Read a plain JSON trajectory.
pub(super) fn parse(text: &str, source_name: &str) -> Result<Raw, PlanError> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Plain {
        t: Vec<f64>,
        q: Vec<Vec<f64>>,
        #[serde(default)]
        qd: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        qdd: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        robot: Option<String>,
        #[serde(default)]
        dof: Option<usize>,
        #[serde(default)]
        coordinates: Option<Vec<String>>,
        #[serde(default)]
        pressures: Option<serde::de::IgnoredAny>,
        #[serde(default)]
        p_dot: Option<serde::de::IgnoredAny>,
        #[serde(default)]
        tip: Option<serde::de::IgnoredAny>,
    }
    let p: Plain = serde_json::from_str(text).map_err(|e| {
        parse_error(
            source_name,
            softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        )
    })?;
    let mut ignored = Vec::new();
    for (k, v) in [
        ("pressures", p.pressures.is_some()),
        ("p_dot", p.p_dot.is_some()),
        ("tip", p.tip.is_some()),
    ] {
        if v {
            ignored.push(k.to_string());
        }
    }
    let dof = match (p.dof, &p.coordinates) {
        (Some(d), Some(c)) if d != c.len() => {
            return Err(bad(
                source_name,
                "dof",
                None,
                d,
                &format!("differs from the {} names in `coordinates`", c.len()),
            ));
        }
        (Some(d), _) => Some(d),
        (None, Some(c)) => Some(c.len()),
        (None, None) => None,
    };
    Ok(Raw {
        robot: p.robot,
        dof,
        names: None,
        t: p.t,
        q: p.q,
        qd: p.qd,
        qdd: p.qdd,
        summary: None,
        sampling: None,
        ignored,
    })
}

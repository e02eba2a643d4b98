//! The reader of the planner's own trajectory JSON (`plan`): its joint samples, names and
//! summary; the fields the import recomputes must only have the right shape.

use serde::Deserialize;

use super::raw::{Raw, bad};
use crate::error::PlanError;
use crate::trajectory::Trajectory;

/// Whether a JSON text has a `schema_version` key (then it is read as `plan`).
pub(super) fn has_schema_version(text: &str) -> bool {
    #[derive(Deserialize)]
    struct Probe {
        schema_version: Option<serde::de::IgnoredAny>,
    }
    serde_json::from_str::<Probe>(text).is_ok_and(|p| p.schema_version.is_some())
}

/// Read the planner's trajectory JSON.
pub(super) fn parse(text: &str, source_name: &str) -> Result<Raw, PlanError> {
    let tr = Trajectory::from_json_str(text, source_name)?;
    // The recomputed fields are not used, but a file whose arrays disagree with its own `t`,
    // `coordinates` and `chambers` is malformed.
    let n = tr.t.len();
    let nc = tr.chambers.len();
    let nq = tr.coordinates.len();
    for (what, rows, width, per) in [
        ("pressures", &tr.pressures, nc, "chamber in `chambers`"),
        ("p_dot", &tr.p_dot, nc, "chamber in `chambers`"),
    ] {
        shape(
            source_name,
            what,
            rows.len(),
            n,
            rows.iter().map(Vec::len),
            width,
            per,
        )?;
    }
    shape(
        source_name,
        "tip",
        tr.tip.len(),
        n,
        std::iter::empty(),
        3,
        "",
    )?;
    for (what, rows) in [("q", &tr.q), ("qd", &tr.qd), ("qdd", &tr.qdd)] {
        shape(
            source_name,
            what,
            rows.len(),
            n,
            rows.iter().map(Vec::len),
            nq,
            "coordinate in `coordinates`",
        )?;
    }
    Ok(Raw {
        robot: Some(tr.robot),
        dof: Some(tr.coordinates.len()),
        names: Some((tr.coordinates, tr.chambers)),
        t: tr.t,
        q: tr.q,
        qd: Some(tr.qd),
        qdd: Some(tr.qdd),
        summary: tr.summary,
        sampling: Some(tr.sampling),
        ignored: vec!["pressures".into(), "p_dot".into(), "tip".into()],
    })
}

/// `rows` rows (one per sample of `t`, `n`) of `width` values each (`widths`), or the error
/// naming the file, the field and the expected shape.
fn shape(
    source_name: &str,
    what: &str,
    rows: usize,
    n: usize,
    widths: impl Iterator<Item = usize>,
    width: usize,
    per: &str,
) -> Result<(), PlanError> {
    if rows != n {
        return Err(bad(
            source_name,
            what,
            None,
            format!("{rows} rows"),
            &format!("needs {n} rows (one per sample of `t`)"),
        ));
    }
    for (j, w) in widths.enumerate() {
        if w != width {
            return Err(bad(
                source_name,
                what,
                Some(j),
                format!("{w} values"),
                &format!("needs {width} (one per {per})"),
            ));
        }
    }
    Ok(())
}

//! Joint trajectories from files, as another tool exports them: the planner's own trajectory JSON
//! (`plan`), a plain JSON object (`json`), or CSV (`csv`), turned into a [`Trajectory`] whose
//! pressures, pressure rates and tips are **always computed from the model**
//! (`p = alloc(ID(q, qd, qdd))`, `p_dot` by backward differences, `tip = fk(q)`), never taken
//! from the file.
//!
//! - **plan**: the trajectory JSON of `softplan plan` (`schema_version`, ...; docs/planner.md §7).
//!   Its `t`, `q`, `qd`, `qdd`, `robot`, `coordinates` and `summary` are used; `pressures`,
//!   `p_dot` and `tip` are ignored.
//! - **json**: `{"t": [...], "q": [[...], ...]}` with optional `qd`, `qdd` (same shape as `q`),
//!   `robot` (a name), `dof` (the number of coordinates) and `coordinates` (names in `q` order);
//!   `pressures`, `p_dot` and `tip` are accepted and ignored; any other key is an error.
//! - **csv**: a header row, then one row per sample. The first column is `t`; every other column
//!   is a joint angle named by the model's coordinate name (`joint0.u`), `q.<name>` or `q<i>`,
//!   a velocity (`qd.<name>`, `qd_<name>`, `qd<i>`, `qd_q<i>`) or an acceleration (`qdd.` /
//!   `qdd_` likewise). The planner's own CSV columns `p.*`, `p_dot.*` and `tip.*` are accepted and
//!   ignored. Either all or none of the velocities (accelerations) must be present.
//!
//! Samples read elsewhere (a rosbag2 bag: `softplan-experiment` reads it with `softplan-interop`)
//! become a trajectory through [`import_samples`], exactly as from a file.
//!
//! A `.csv` file is read as CSV; a `.json` file as `plan` when it has a `schema_version` key,
//! else as plain JSON; [`TrajectoryFormat`] overrides the choice.
//!
//! **Missing derivatives** come from the not-a-knot cubic spline through the samples (the
//! interpolant of de Boor, MATLAB's `spline`, scipy's `CubicSpline` default): `qd` and `qdd` are
//! the spline's first and second derivatives at the samples when only `q` is given (errors
//! `O(h^3)` and `O(h^2)` in the sample spacing `h`; exact for cubic motions); when `qd` is given
//! but not `qdd`, `qdd` is the derivative of the spline through `qd` (`O(h^3)`). Three samples use
//! the parabola through them, two a straight line (`qdd = 0`), one sample is at rest.
//!
//! Errors are typed and name the file, the key or column, the sample and the value
//! ([`PlanError::BadTrajectory`]); a file recorded for another robot (name or number of
//! coordinates) is refused naming both ([`PlanError::RobotMismatch`]).

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::{RobotModel, algorithms};

use crate::error::PlanError;
use crate::spline::spline_derivatives;
use crate::trajectory::{Sampling, Trajectory};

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

/// Where a derivative of an imported trajectory came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DerivativeSource {
    /// Read from the file.
    File,
    /// From the not-a-knot cubic spline through the samples (module documentation).
    CubicSpline,
}

/// A trajectory read from a file, with how it was read.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedTrajectory {
    /// The trajectory; its pressures, rates and tips are computed from the model.
    pub trajectory: Trajectory,
    /// The format it was read as (`None` for samples read elsewhere, [`import_samples`]).
    pub format: Option<TrajectoryFormat>,
    /// Where the velocities came from.
    pub qd: DerivativeSource,
    /// Where the accelerations came from.
    pub qdd: DerivativeSource,
    /// Columns or keys of the file that were ignored (pressures, rates, tips: recomputed).
    pub ignored: Vec<String>,
}

/// The joint samples as read, before the model is applied.
struct Raw {
    robot: Option<String>,
    dof: Option<usize>,
    /// The coordinate and chamber names the file was recorded with (the planner's format).
    names: Option<(Vec<String>, Vec<String>)>,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Option<Vec<Vec<f64>>>,
    qdd: Option<Vec<Vec<f64>>>,
    summary: Option<crate::trajectory::Summary>,
    sampling: Option<Sampling>,
    ignored: Vec<String>,
}

/// Read the trajectory file `path` for `model`: the format from `format`, else from the file's
/// extension and content (module documentation).
pub fn read_trajectory(
    path: &Path,
    format: Option<TrajectoryFormat>,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let csv_ext = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let format = format.unwrap_or(if csv_ext {
        TrajectoryFormat::Csv
    } else {
        TrajectoryFormat::Json
    });
    parse_trajectory(&text, &path.display().to_string(), format, model)
}

/// Parse trajectory text (`source_name` names it in errors) in `format` for `model`. A `json`
/// text with a `schema_version` key is read as `plan`.
pub fn parse_trajectory(
    text: &str,
    source_name: &str,
    format: TrajectoryFormat,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let format = match format {
        TrajectoryFormat::Json if has_schema_version(text) => TrajectoryFormat::Plan,
        f => f,
    };
    let raw = match format {
        TrajectoryFormat::Plan => parse_plan(text, source_name)?,
        TrajectoryFormat::Json => parse_plain_json(text, source_name)?,
        TrajectoryFormat::Csv => parse_csv(text, source_name, model)?,
    };
    build(raw, source_name, Some(format), model)
}

/// Joint samples read elsewhere (a ROS 2 bag, ...), columns in the model's coordinate order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawSamples {
    /// The robot they were recorded for, if the source names it.
    pub robot: Option<String>,
    /// Sample times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<Vec<f64>>,
    /// Velocities [rad/s], if the source has them.
    pub qd: Option<Vec<Vec<f64>>>,
    /// Accelerations [rad/s^2], if the source has them.
    pub qdd: Option<Vec<Vec<f64>>>,
    /// What the source held that was not used.
    pub ignored: Vec<String>,
}

/// Build the trajectory of `samples` for `model` exactly as a file is imported: the same
/// checks, spline derivatives where missing, pressures, rates and tips from the model.
pub fn import_samples(
    samples: RawSamples,
    source_name: &str,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let raw = Raw {
        robot: samples.robot,
        dof: samples.q.first().map(Vec::len),
        // Already in the model's coordinate order (the caller matched the names).
        names: None,
        t: samples.t,
        q: samples.q,
        qd: samples.qd,
        qdd: samples.qdd,
        summary: None,
        sampling: None,
        ignored: samples.ignored,
    };
    build(raw, source_name, None, model)
}

fn has_schema_version(text: &str) -> bool {
    #[derive(Deserialize)]
    struct Probe {
        schema_version: Option<serde::de::IgnoredAny>,
    }
    serde_json::from_str::<Probe>(text).is_ok_and(|p| p.schema_version.is_some())
}

fn parse_error(source_name: &str, e: impl std::fmt::Display) -> PlanError {
    PlanError::Parse {
        source_name: source_name.into(),
        message: e.to_string(),
    }
}

fn parse_plan(text: &str, source_name: &str) -> Result<Raw, PlanError> {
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

fn parse_plain_json(text: &str, source_name: &str) -> Result<Raw, PlanError> {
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

/// What a CSV column holds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    Time,
    Q(usize),
    Qd(usize),
    Qdd(usize),
    Ignored,
}

fn column_of(
    name: &str,
    coords: &[String],
    source_name: &str,
    col: usize,
) -> Result<Column, PlanError> {
    // A unit in brackets after the name (`t [s]`, `q.joint0.u [rad]`) is not part of it.
    let name = match name.trim().rsplit_once(" [") {
        Some((base, unit)) if unit.ends_with(']') => base.trim_end(),
        _ => name.trim(),
    };
    if name == "t" {
        return Ok(Column::Time);
    }
    for pre in ["p.", "p_dot.", "tip."] {
        if name.starts_with(pre) {
            return Ok(Column::Ignored);
        }
    }
    // Order matters: `qdd` before `qd` before `q`.
    let (kind, rest): (fn(usize) -> Column, &str) = if let Some(r) = strip(name, "qdd") {
        (Column::Qdd, r)
    } else if let Some(r) = strip(name, "qd") {
        (Column::Qd, r)
    } else if let Some(r) = name.strip_prefix("q.") {
        (Column::Q, r)
    } else {
        (Column::Q, name)
    };
    if let Some(i) = coords.iter().position(|c| c == rest) {
        return Ok(kind(i));
    }
    let digits = rest.strip_prefix('q').unwrap_or(rest);
    if !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && let Ok(i) = digits.parse::<usize>()
    {
        return Ok(kind(i));
    }
    Err(bad(
        source_name,
        "header",
        None,
        format!("column {} `{name}`", col + 1),
        &format!(
            "not `t`, a coordinate (`{}`, `q.<name>` or `q<i>`), `qd_*`/`qdd_*`, or an ignored `p.*`, `p_dot.*`, `tip.*`",
            coords.first().map(String::as_str).unwrap_or("joint0.u")
        ),
    ))
}

/// `name` without the derivative prefix `pre` and its separator (`qd.x`, `qd_x`, `qd3`).
fn strip<'a>(name: &'a str, pre: &str) -> Option<&'a str> {
    let rest = name.strip_prefix(pre)?;
    if let Some(r) = rest.strip_prefix('.').or_else(|| rest.strip_prefix('_')) {
        return Some(r);
    }
    (!rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit())).then_some(rest)
}

fn parse_csv(text: &str, source_name: &str, model: &dyn RobotModel) -> Result<Raw, PlanError> {
    let coords = model.coordinate_names();
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| parse_error(source_name, e))?
        .iter()
        .map(String::from)
        .collect();
    let cols: Vec<Column> = header
        .iter()
        .enumerate()
        .map(|(c, h)| column_of(h, coords, source_name, c))
        .collect::<Result<_, _>>()?;
    if cols.first() != Some(&Column::Time) {
        return Err(bad(
            source_name,
            "header",
            None,
            header.first().cloned().unwrap_or_default(),
            "the first column must be `t`",
        ));
    }
    // Which coordinate each column fills; duplicates are errors.
    let mut seen = std::collections::HashSet::new();
    let mut counts = [0usize; 3];
    let mut max_index = [0usize; 3];
    for (c, col) in cols.iter().enumerate().skip(1) {
        let (k, i) = match *col {
            Column::Q(i) => (0, i),
            Column::Qd(i) => (1, i),
            Column::Qdd(i) => (2, i),
            Column::Time => {
                return Err(bad(
                    source_name,
                    "header",
                    None,
                    format!("column {} `t`", c + 1),
                    "`t` appears twice",
                ));
            }
            Column::Ignored => continue,
        };
        if !seen.insert((k, i)) {
            return Err(bad(
                source_name,
                "header",
                None,
                format!("column {} `{}`", c + 1, header[c]),
                "the same coordinate appears twice",
            ));
        }
        counts[k] += 1;
        max_index[k] = max_index[k].max(i + 1);
    }
    let dof = counts[0].max(max_index[0]);
    for (k, what) in [(1, "velocity (qd_*)"), (2, "acceleration (qdd_*)")] {
        if counts[k] != 0 && (counts[k] != dof || max_index[k] > dof) {
            return Err(bad(
                source_name,
                "header",
                None,
                format!("{} {what} columns", counts[k]),
                &format!("needs none or one per joint-angle column ({dof})"),
            ));
        }
    }
    if counts[0] != dof {
        return Err(bad(
            source_name,
            "header",
            None,
            format!("{} joint-angle columns up to q{}", counts[0], dof - 1),
            "the joint-angle columns must be q0..q{n-1} without gaps",
        ));
    }
    let ignored: Vec<String> = header
        .iter()
        .zip(&cols)
        .filter(|(_, c)| **c == Column::Ignored)
        .map(|(h, _)| h.clone())
        .collect();
    let mut t = Vec::new();
    let mut q = Vec::new();
    let mut qd = Vec::new();
    let mut qdd = Vec::new();
    for (j, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| parse_error(source_name, e))?;
        if rec.len() != header.len() {
            return Err(bad(
                source_name,
                "row",
                Some(j),
                format!("{} fields", rec.len()),
                &format!(
                    "the header has {} columns (line {})",
                    header.len(),
                    rec.position().map(|p| p.line()).unwrap_or(0)
                ),
            ));
        }
        let mut row = [vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]];
        for (c, field) in rec.iter().enumerate() {
            let v = match cols[c] {
                Column::Ignored => continue,
                _ => field
                    .parse::<f64>()
                    .map_err(|_| bad(source_name, &header[c], Some(j), field, "is not a number"))?,
            };
            match cols[c] {
                Column::Time => t.push(v),
                Column::Q(i) => row[0][i] = v,
                Column::Qd(i) => row[1][i] = v,
                Column::Qdd(i) => row[2][i] = v,
                Column::Ignored => {}
            }
        }
        let [a, b, c] = row;
        q.push(a);
        qd.push(b);
        qdd.push(c);
    }
    Ok(Raw {
        robot: None,
        names: None,
        dof: Some(dof),
        t,
        q,
        qd: (counts[1] > 0).then_some(qd),
        qdd: (counts[2] > 0).then_some(qdd),
        summary: None,
        sampling: None,
        ignored,
    })
}

fn bad(
    source_name: &str,
    field: &str,
    sample: Option<usize>,
    value: impl std::fmt::Display,
    reason: &str,
) -> PlanError {
    PlanError::BadTrajectory {
        source_name: source_name.into(),
        field: field.into(),
        sample,
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Check the rows of `what` (`n` rows of `nq` finite values).
fn check_rows(
    source_name: &str,
    what: &str,
    rows: &[Vec<f64>],
    n: usize,
    nq: usize,
) -> Result<(), PlanError> {
    if rows.len() != n {
        return Err(bad(
            source_name,
            what,
            None,
            format!("{} rows", rows.len()),
            &format!("`t` has {n} samples"),
        ));
    }
    for (j, r) in rows.iter().enumerate() {
        if r.len() != nq {
            return Err(bad(
                source_name,
                what,
                Some(j),
                format!("{} values", r.len()),
                &format!("needs {nq} (one per coordinate)"),
            ));
        }
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                source_name,
                &format!("{what}[{i}]"),
                Some(j),
                r[i],
                "is not finite",
            ));
        }
    }
    Ok(())
}

fn build(
    raw: Raw,
    source_name: &str,
    format: Option<TrajectoryFormat>,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let nq = model.nq();
    if let Some(name) = &raw.robot
        && name != model.name()
    {
        return Err(PlanError::RobotMismatch {
            source_name: source_name.into(),
            what: "robot".into(),
            in_file: format!("`{name}`"),
            robot: model.name().into(),
            robot_value: format!("`{}`", model.name()),
        });
    }
    let dof = raw.dof.or_else(|| raw.q.first().map(Vec::len));
    if let Some(d) = dof
        && d != nq
    {
        return Err(PlanError::RobotMismatch {
            source_name: source_name.into(),
            what: "dof".into(),
            in_file: d.to_string(),
            robot: model.name().into(),
            robot_value: nq.to_string(),
        });
    }
    if let Some((coords, chambers)) = &raw.names {
        let want_chambers: Vec<String> = model
            .actuation()
            .map(|a| a.chambers().iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        for (what, in_file, want) in [
            ("coordinates", coords, model.coordinate_names().to_vec()),
            ("chambers", chambers, want_chambers),
        ] {
            if *in_file != want {
                return Err(PlanError::RobotMismatch {
                    source_name: source_name.into(),
                    what: what.into(),
                    in_file: format!("{in_file:?}"),
                    robot: model.name().into(),
                    robot_value: format!("{want:?}"),
                });
            }
        }
    }
    let n = raw.t.len();
    if n == 0 {
        return Err(bad(
            source_name,
            "t",
            None,
            "[]",
            "needs at least one sample",
        ));
    }
    for j in 0..n {
        if !raw.t[j].is_finite() {
            return Err(bad(source_name, "t", Some(j), raw.t[j], "is not finite"));
        }
        if j > 0 && raw.t[j].partial_cmp(&raw.t[j - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(bad(
                source_name,
                "t",
                Some(j),
                raw.t[j],
                &format!(
                    "sample times must increase strictly (sample {} is at {})",
                    j - 1,
                    raw.t[j - 1]
                ),
            ));
        }
    }
    check_rows(source_name, "q", &raw.q, n, nq)?;
    if let Some(v) = &raw.qd {
        check_rows(source_name, "qd", v, n, nq)?;
    }
    if let Some(v) = &raw.qdd {
        check_rows(source_name, "qdd", v, n, nq)?;
    }
    let (qd, qd_src) = match raw.qd {
        Some(v) => (v, DerivativeSource::File),
        None => (
            spline_derivatives(&raw.t, &raw.q).0,
            DerivativeSource::CubicSpline,
        ),
    };
    let (qdd, qdd_src) = match (raw.qdd, qd_src) {
        (Some(v), _) => (v, DerivativeSource::File),
        (None, DerivativeSource::CubicSpline) => (
            spline_derivatives(&raw.t, &raw.q).1,
            DerivativeSource::CubicSpline,
        ),
        (None, DerivativeSource::File) => (
            spline_derivatives(&raw.t, &qd).0,
            DerivativeSource::CubicSpline,
        ),
    };
    let act = model.pressure_actuation()?;
    let nc = act.num_chambers();
    let mut tr = Trajectory::new(model, raw.sampling.unwrap_or(Sampling::Imported));
    tr.summary = raw.summary;
    let mut data = model.create_data();
    let mut prev: Option<Vec<f64>> = None;
    for j in 0..n {
        let tip = algorithms::forward_kinematics(model, &mut data, &raw.q[j])?.position;
        let p = algorithms::pressures(model, &mut data, &raw.q[j], &qd[j], &qdd[j])?
            .as_slice()
            .to_vec();
        let p_dot = match &prev {
            Some(pp) => {
                let h = raw.t[j] - raw.t[j - 1];
                (0..nc).map(|c| (p[c] - pp[c]) / h).collect()
            }
            None => vec![0.0; nc],
        };
        prev = Some(p.clone());
        tr.push(
            raw.t[j],
            raw.q[j].clone(),
            qd[j].clone(),
            qdd[j].clone(),
            p,
            p_dot,
            [tip[0], tip[1], tip[2]],
        );
    }
    Ok(ImportedTrajectory {
        trajectory: tr,
        format,
        qd: qd_src,
        qdd: qdd_src,
        ignored: raw.ignored,
    })
}

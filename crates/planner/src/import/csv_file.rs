//! The reader of a CSV trajectory (`csv`): a header naming each column (time, joint angles,
//! velocities, accelerations, or ignored planner columns), then one row per sample.

use softplan_model::RobotModel;

use super::raw::{Raw, bad, parse_error};
use crate::error::PlanError;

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

/// Read a CSV trajectory for `model` (whose coordinate names the columns may use).
pub(super) fn parse(
    text: &str,
    source_name: &str,
    model: &dyn RobotModel,
) -> Result<Raw, PlanError> {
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
    let layout = Layout::of(&header, model.coordinate_names(), source_name)?;
    let ignored: Vec<String> = header
        .iter()
        .zip(&layout.cols)
        .filter(|(_, c)| **c == Column::Ignored)
        .map(|(h, _)| h.clone())
        .collect();
    let (t, q, qd, qdd) = read_rows(&mut reader, &header, &layout, source_name)?;
    Ok(Raw {
        robot: None,
        names: None,
        dof: Some(layout.dof),
        t,
        q,
        qd: (layout.counts[1] > 0).then_some(qd),
        qdd: (layout.counts[2] > 0).then_some(qdd),
        summary: None,
        sampling: None,
        ignored,
    })
}

/// What the header says: the kind of every column, the number of joint angles, and how many
/// angle, velocity and acceleration columns there are.
struct Layout {
    cols: Vec<Column>,
    dof: usize,
    /// Columns of `q`, `qd`, `qdd`.
    counts: [usize; 3],
}

impl Layout {
    /// The layout of `header`: `t` first and once, each coordinate at most once per quantity,
    /// the angles `q0..q{n-1}` without gaps, velocities and accelerations none or one per angle.
    fn of(header: &[String], coords: &[String], source_name: &str) -> Result<Self, PlanError> {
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
        Ok(Layout { cols, dof, counts })
    }
}

/// Rows of `(t, q, qd, qdd)` (zeros where the file has no such column).
type Rows = (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>);

/// Every record after the header: as many fields as the header, every used field a number.
fn read_rows(
    reader: &mut csv::Reader<&[u8]>,
    header: &[String],
    layout: &Layout,
    source_name: &str,
) -> Result<Rows, PlanError> {
    let (cols, dof) = (&layout.cols, layout.dof);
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
    Ok((t, q, qd, qdd))
}

//! Recorded time series and file output (JSON and CSV). Files are written atomically: to a
//! temporary file in the destination directory, then renamed over the destination. A result that
//! holds any non-finite number is refused, so no file ever contains a NaN.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::Deserializer;
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// A row-major table of `width` columns in one flat buffer (serialized as an array of arrays).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    width: usize,
    data: Vec<f64>,
}

impl Rows {
    /// An empty table of `width` columns with room for `capacity` rows.
    pub fn with_capacity(width: usize, capacity: usize) -> Self {
        Rows {
            width,
            data: Vec::with_capacity(width * capacity),
        }
    }
    /// Number of columns.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }
    /// `true` without rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    /// Append a row (`row.len()` must be the width).
    pub fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.width);
        self.data.extend_from_slice(row);
    }
    /// Row `k`.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }
    /// Iterate over the rows.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.data.chunks_exact(self.width.max(1))
    }
    /// The first non-finite value, as `(row, column)`.
    pub fn first_non_finite(&self) -> Option<(usize, usize)> {
        let i = self.data.iter().position(|x| !x.is_finite())?;
        Some((i / self.width.max(1), i % self.width.max(1)))
    }
}

impl Serialize for Rows {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.len()))?;
        for r in self.iter() {
            seq.serialize_element(r)?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for Rows {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: Vec<Vec<f64>> = Vec::deserialize(d)?;
        let width = v.first().map_or(0, |r| r.len());
        if v.iter().any(|r| r.len() != width) {
            return Err(serde::de::Error::custom("rows of different lengths"));
        }
        Ok(Rows {
            width,
            data: v.into_iter().flatten().collect(),
        })
    }
}

/// The recorded (decimated) time series of a run; one row per recorded joint-controller tick.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    /// Times (reference clock) \[s\].
    pub t: Vec<f64>,
    /// Joint angles \[rad\].
    pub q: Rows,
    /// Joint velocities [rad/s].
    pub qd: Rows,
    /// Reference joint angles \[rad\].
    pub reference_q: Rows,
    /// Chamber pressures, gauge \[Pa\].
    pub pressures: Rows,
    /// Reference pressures sent to the pressure controller \[Pa\].
    pub reference_pressures: Rows,
    /// Valve commands: PWM duties in `[-1, 1]` (orifice valves) or pressure commands \[Pa\] (lag);
    /// see `SimulationResult::command_kind`.
    pub valve_commands: Rows,
    /// Tip position \[m\].
    pub tip: Rows,
    /// Reference tip position \[m\].
    pub reference_tip: Rows,
}

impl TimeSeries {
    pub(crate) fn with_capacity(nq: usize, nc: usize, n: usize) -> Self {
        TimeSeries {
            t: Vec::with_capacity(n),
            q: Rows::with_capacity(nq, n),
            qd: Rows::with_capacity(nq, n),
            reference_q: Rows::with_capacity(nq, n),
            pressures: Rows::with_capacity(nc, n),
            reference_pressures: Rows::with_capacity(nc, n),
            valve_commands: Rows::with_capacity(nc, n),
            tip: Rows::with_capacity(3, n),
            reference_tip: Rows::with_capacity(3, n),
        }
    }

    /// Number of recorded rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` without rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn fields(&self) -> [(&'static str, &Rows); 8] {
        [
            ("q", &self.q),
            ("qd", &self.qd),
            ("reference_q", &self.reference_q),
            ("pressures", &self.pressures),
            ("reference_pressures", &self.reference_pressures),
            ("valve_commands", &self.valve_commands),
            ("tip", &self.tip),
            ("reference_tip", &self.reference_tip),
        ]
    }

    /// The first field holding a non-finite value, as `field[row][column]`.
    pub fn first_non_finite(&self) -> Option<String> {
        if let Some(k) = self.t.iter().position(|x| !x.is_finite()) {
            return Some(format!("t[{k}]"));
        }
        self.fields()
            .iter()
            .find_map(|(n, r)| r.first_non_finite().map(|(k, c)| format!("{n}[{k}][{c}]")))
    }

    /// CSV with a header `t,q.<coord>...,qd.<coord>...,q_ref.<coord>...,p.<chamber>...,
    /// p_ref.<chamber>...,cmd.<chamber>...,tip.x,tip.y,tip.z,tip_ref.x,tip_ref.y,tip_ref.z`.
    pub fn to_csv(&self, coordinates: &[String], chambers: &[String]) -> String {
        let mut s = String::from("t");
        for (pre, names) in [
            ("q", coordinates),
            ("qd", coordinates),
            ("q_ref", coordinates),
            ("p", chambers),
            ("p_ref", chambers),
            ("cmd", chambers),
        ] {
            for n in names {
                s.push_str(&format!(",{pre}.{n}"));
            }
        }
        s.push_str(",tip.x,tip.y,tip.z,tip_ref.x,tip_ref.y,tip_ref.z\n");
        for k in 0..self.len() {
            s.push_str(&format!("{}", self.t[k]));
            for (_, r) in self.fields() {
                for x in r.row(k) {
                    s.push(',');
                    s.push_str(&format!("{x}"));
                }
            }
            s.push('\n');
        }
        s
    }
}

/// Write `bytes` to `path` atomically: a temporary file beside it, flushed and synced, then
/// renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SimError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp: PathBuf = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let io = |action: &'static str, p: &Path| {
        let p = p.to_path_buf();
        move |source| SimError::Io {
            action,
            path: p,
            source,
        }
    };
    {
        let mut f = std::fs::File::create(&tmp).map_err(io("create", &tmp))?;
        f.write_all(bytes).map_err(io("write", &tmp))?;
        f.sync_all().map_err(io("sync", &tmp))?;
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(io("rename", path)(e));
    }
    Ok(())
}

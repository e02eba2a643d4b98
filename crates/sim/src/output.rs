//! Recorded time series and their text forms (JSON through serde, CSV through the `csv`
//! crate). The simulator writes no files: `softplan-experiment` lays them out in a directory.

use serde::de::Deserializer;
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};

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
    /// The first three columns of row `k` (a tip position \[m\]); the table must be at least
    /// three wide.
    pub fn row3(&self, k: usize) -> [f64; 3] {
        let r = self.row(k);
        [r[0], r[1], r[2]]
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

    /// CSV with a header `t [s]`, `q.<coord> [rad]`..., `qd.<coord> [rad/s]`...,
    /// `q_ref.<coord> [rad]`..., `p.<chamber> [Pa]`..., `p_ref.<chamber> [Pa]`...,
    /// `cmd.<chamber> [<command_unit>]`..., `tip.x [m]` ... `tip_ref.z [m]`: each header names
    /// its unit in brackets. `command_unit` is the valve command's (`Pa` for pressure commands,
    /// `duty` for PWM duties in `[-1, 1]`).
    pub fn to_csv(
        &self,
        coordinates: &[String],
        chambers: &[String],
        command_unit: &str,
    ) -> String {
        let mut header = vec!["t [s]".to_string()];
        for (pre, names, unit) in [
            ("q", coordinates, "rad"),
            ("qd", coordinates, "rad/s"),
            ("q_ref", coordinates, "rad"),
            ("p", chambers, "Pa"),
            ("p_ref", chambers, "Pa"),
            ("cmd", chambers, command_unit),
        ] {
            header.extend(names.iter().map(|n| format!("{pre}.{n} [{unit}]")));
        }
        header.extend(
            [
                "tip.x [m]",
                "tip.y [m]",
                "tip.z [m]",
                "tip_ref.x [m]",
                "tip_ref.y [m]",
                "tip_ref.z [m]",
            ]
            .map(String::from),
        );
        let mut w = CsvText::new();
        w.record(&header);
        let mut row = Vec::with_capacity(header.len());
        for k in 0..self.len() {
            row.clear();
            row.push(format!("{}", self.t[k]));
            for (_, r) in self.fields() {
                row.extend(r.row(k).iter().map(|x| format!("{x}")));
            }
            w.record(&row);
        }
        w.finish()
    }
}

/// CSV text built in memory with the `csv` crate (fields quoted where needed, `\n` line ends).
pub(crate) struct CsvText(csv::Writer<Vec<u8>>);

impl CsvText {
    pub(crate) fn new() -> Self {
        CsvText(csv::Writer::from_writer(Vec::new()))
    }

    /// Append one record.
    pub(crate) fn record<I, T>(&mut self, fields: I)
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        if let Err(e) = self.0.write_record(fields) {
            unreachable!("writing CSV into memory cannot fail: {e}");
        }
    }

    /// The text written so far.
    pub(crate) fn finish(self) -> String {
        match self.0.into_inner().map(String::from_utf8) {
            Ok(Ok(s)) => s,
            Ok(Err(e)) => unreachable!("CSV of UTF-8 fields is UTF-8: {e}"),
            Err(e) => unreachable!("flushing CSV into memory cannot fail: {e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row3_is_the_first_three_columns() {
        let mut r = Rows::with_capacity(4, 2);
        r.push(&[1.0, 2.0, 3.0, 4.0]);
        r.push(&[5.0, 6.0, 7.0, 8.0]);
        assert_eq!(r.row3(1), [5.0, 6.0, 7.0]);
    }

    #[test]
    fn timeseries_csv_quotes_a_chamber_name_with_a_comma() {
        let mut ts = TimeSeries::with_capacity(1, 1, 1);
        ts.t.push(0.5);
        for r in [&mut ts.q, &mut ts.qd, &mut ts.reference_q] {
            r.push(&[0.25]);
        }
        for r in [
            &mut ts.pressures,
            &mut ts.reference_pressures,
            &mut ts.valve_commands,
        ] {
            r.push(&[1000.0]);
        }
        ts.tip.push(&[0.1, 0.2, 0.3]);
        ts.reference_tip.push(&[0.1, 0.2, -0.3]);
        let text = ts.to_csv(&["a".to_string()], &["+u,x".to_string()], "Pa");
        assert!(
            text.ends_with("\n0.5,0.25,0.25,0.25,1000,1000,1000,0.1,0.2,0.3,0.1,0.2,-0.3\n"),
            "{text}"
        );
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(
            header,
            [
                "t [s]",
                "q.a [rad]",
                "qd.a [rad/s]",
                "q_ref.a [rad]",
                "p.+u,x [Pa]",
                "p_ref.+u,x [Pa]",
                "cmd.+u,x [Pa]",
                "tip.x [m]",
                "tip.y [m]",
                "tip.z [m]",
                "tip_ref.x [m]",
                "tip_ref.y [m]",
                "tip_ref.z [m]"
            ]
        );
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].len(), header.len());
    }
}

//! Trajectory files: JSON (the versioned schema, with the migration of schema-1 files) and CSV
//! (units in the headers, the `csv` crate).

use std::path::Path;

use serde::Deserialize;

use super::{OLDEST_SCHEMA_VERSION, SCHEMA_VERSION, Trajectory};
use crate::error::PlanError;

impl Trajectory {
    /// JSON text (pretty).
    pub fn to_json(&self) -> Result<String, PlanError> {
        serde_json::to_string_pretty(self).map_err(|e| PlanError::Parse {
            source_name: "<trajectory>".into(),
            message: e.to_string(),
        })
    }

    /// Parse JSON text; `source_name` names it in errors.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, PlanError> {
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let v: Version = serde_json::from_str(text).map_err(|e| PlanError::Parse {
            source_name: source_name.into(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })?;
        if !(OLDEST_SCHEMA_VERSION..=SCHEMA_VERSION).contains(&v.schema_version) {
            return Err(PlanError::UnsupportedSchema {
                source_name: source_name.into(),
                found: v.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        if v.schema_version == 1 {
            return Self::from_schema_1(text, source_name);
        }
        serde_json::from_str(text).map_err(|e| PlanError::Parse {
            source_name: source_name.into(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })
    }

    /// A file of schema version 1: its wall-clock fields moved into `summary.timing`, then read
    /// as version 2 (strictly: every other key must be one of version 2).
    fn from_schema_1(text: &str, source_name: &str) -> Result<Self, PlanError> {
        let parse = |message: String| PlanError::Parse {
            source_name: source_name.into(),
            message,
        };
        let mut v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            parse(softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ))
        })?;
        let Some(top) = v.as_object_mut() else {
            return Err(parse("a trajectory must be a JSON object".into()));
        };
        top.insert("schema_version".into(), SCHEMA_VERSION.into());
        if let Some(summary) = v.get_mut("summary").and_then(|s| s.as_object_mut()) {
            let num = |x: Option<serde_json::Value>| x.and_then(|x| x.as_f64()).unwrap_or(0.0);
            let wall = num(summary.remove("wall_time_s"));
            let solver = num(summary
                .get_mut("totals")
                .and_then(|t| t.as_object_mut())
                .and_then(|t| t.remove("solver_time_s")));
            let steps: Vec<f64> = summary
                .get_mut("per_step")
                .and_then(|p| p.as_array_mut())
                .map(|rows| {
                    rows.iter_mut()
                        .map(|r| num(r.as_object_mut().and_then(|r| r.remove("wall_time_s"))))
                        .collect()
                })
                .unwrap_or_default();
            summary.insert(
                "timing".into(),
                serde_json::json!({
                    "wall_time_s": wall,
                    "solver_time_s": solver,
                    "step_wall_time_s": steps,
                }),
            );
        }
        serde_json::from_value(v).map_err(|e| parse(format!("(schema version 1) {e}")))
    }

    /// Read a JSON file.
    pub fn read_json(path: &Path) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// CSV text: a header row, then one row per sample with the columns `t [s]`,
    /// `q.<coordinate> [rad]`..., `qd.<coordinate> [rad/s]`..., `qdd.<coordinate> [rad/s^2]`...,
    /// `p.<chamber> [Pa]`..., `p_dot.<chamber> [Pa/s]`..., `tip.x [m]`, `tip.y [m]`, `tip.z [m]`
    /// (each header names its unit in brackets; readers strip it).
    pub fn to_csv(&self) -> String {
        let mut header = vec!["t [s]".to_string()];
        for (pre, unit) in [("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2")] {
            header.extend(
                self.coordinates
                    .iter()
                    .map(|n| format!("{pre}.{n} [{unit}]")),
            );
        }
        for (pre, unit) in [("p", "Pa"), ("p_dot", "Pa/s")] {
            header.extend(self.chambers.iter().map(|n| format!("{pre}.{n} [{unit}]")));
        }
        header.extend(["tip.x [m]", "tip.y [m]", "tip.z [m]"].map(String::from));
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut records = vec![header];
        for j in 0..self.len() {
            let mut row: Vec<String> = vec![format!("{}", self.t[j])];
            for v in [
                &self.q[j],
                &self.qd[j],
                &self.qdd[j],
                &self.pressures[j],
                &self.p_dot[j],
            ] {
                row.extend(v.iter().map(|x| format!("{x}")));
            }
            row.extend(self.tip[j].iter().map(|x| format!("{x}")));
            records.push(row);
        }
        for r in &records {
            if let Err(e) = w.write_record(r) {
                unreachable!("writing CSV into memory cannot fail: {e}");
            }
        }
        match w.into_inner().map(String::from_utf8) {
            Ok(Ok(s)) => s,
            Ok(Err(e)) => unreachable!("CSV of UTF-8 fields is UTF-8: {e}"),
            Err(e) => unreachable!("flushing CSV into memory cannot fail: {e}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Sampling, Trajectory};

    #[test]
    fn csv_quotes_names_and_keeps_the_column_order_and_numbers() {
        let traj = Trajectory {
            schema_version: super::SCHEMA_VERSION,
            robot: "r".into(),
            coordinates: vec!["a".into()],
            chambers: vec!["+u,x".into(), "say \"hi\"".into()],
            sampling: Sampling::Knots,
            t: vec![0.0, 0.25],
            q: vec![vec![0.1], vec![-2.5e-7]],
            qd: vec![vec![0.0], vec![1.0]],
            qdd: vec![vec![0.0], vec![3.0]],
            pressures: vec![vec![1000.0, 2.5], vec![0.0, 1.0]],
            p_dot: vec![vec![0.0, 0.0], vec![4.0, 5.0]],
            tip: vec![[0.0, 0.1, 0.2], [0.3, 0.4, 0.5]],
            summary: None,
        };
        let text = traj.to_csv();
        // Plain names and numbers are written as before (`{}` of f64, `\n` line ends).
        assert!(
            text.ends_with("\n0.25,-0.00000025,1,3,0,1,4,5,0.3,0.4,0.5\n"),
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
                "qdd.a [rad/s^2]",
                "p.+u,x [Pa]",
                "p.say \"hi\" [Pa]",
                "p_dot.+u,x [Pa/s]",
                "p_dot.say \"hi\" [Pa/s]",
                "tip.x [m]",
                "tip.y [m]",
                "tip.z [m]"
            ]
        );
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[0][0], "0");
        assert_eq!(&rows[0][4], "1000");
        assert!(rows.iter().all(|row| row.len() == header.len()));
    }
}

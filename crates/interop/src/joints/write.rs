//! Joint samples and pressure series to ROS 2 messages and to a rosbag2 bag: one
//! JointTrajectory, one Float64MultiArray per pressure sample, one JointState per measured
//! sample, everything validated before anything is written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::topics::{
    METADATA_RECORD, TOPIC_CHAMBER_PRESSURE, TOPIC_JOINT_STATES, TOPIC_JOINT_TRAJECTORY,
    TOPIC_PRESSURE_REFERENCE,
};
use super::{JointSeries, PressureSeries, check_rows, check_times};
use crate::bag::BagWriter;
use crate::error::InteropError;
use crate::msg::{
    Float64MultiArray, Header, JointState, JointTrajectory, JointTrajectoryPoint, MessageType,
    MultiArrayDimension, Time,
};

/// The series as one JointTrajectory starting at `stamp` (empty `effort`; `velocities` /
/// `accelerations` empty where unknown).
pub fn joint_trajectory_message(
    s: &JointSeries<'_>,
    stamp: Time,
    frame_id: &str,
) -> Result<JointTrajectory, InteropError> {
    let ns = s.validate()?;
    let mut points = Vec::with_capacity(ns.len());
    for (j, &n) in ns.iter().enumerate() {
        points.push(JointTrajectoryPoint {
            positions: s.q[j].clone(),
            velocities: s.qd.map(|v| v[j].clone()).unwrap_or_default(),
            accelerations: s.qdd.map(|v| v[j].clone()).unwrap_or_default(),
            effort: Vec::new(),
            time_from_start: Time::from_nanos(n)?,
        });
    }
    Ok(JointTrajectory {
        header: Header {
            stamp,
            frame_id: frame_id.to_string(),
        },
        joint_names: s.names.to_vec(),
        points,
    })
}

/// The label of a pressure array's one dimension: what it holds, the unit and the chambers in
/// order.
pub fn pressure_label(chambers: &[String]) -> String {
    format!("chamber pressure [Pa]: {}", chambers.join(", "))
}

/// What to write into a bag; `None` parts are left out.
#[derive(Clone, Debug, Default)]
pub struct BagContents<'a> {
    /// Bag time of `t = 0` [ns since the epoch].
    pub start_ns: u64,
    /// `header.frame_id` of the JointTrajectory and JointState messages.
    pub frame_id: String,
    /// The joint trajectory ([`TOPIC_JOINT_TRAJECTORY`], one message at the start).
    pub trajectory: Option<JointSeries<'a>>,
    /// Pressure references ([`TOPIC_PRESSURE_REFERENCE`], one message per sample).
    pub pressure_reference: Option<PressureSeries<'a>>,
    /// Measured joint states ([`TOPIC_JOINT_STATES`]; `q` and `qd` are written, `qdd` is not).
    pub joint_states: Option<JointSeries<'a>>,
    /// Measured chamber pressures ([`TOPIC_CHAMBER_PRESSURE`]).
    pub chamber_pressure: Option<PressureSeries<'a>>,
    /// Key-value pairs of the [`METADATA_RECORD`] record.
    pub metadata: BTreeMap<String, String>,
}

fn bag_time(start: u64, ns: i64, field: &str) -> Result<u64, InteropError> {
    start
        .checked_add(ns as u64)
        .ok_or_else(|| InteropError::bad(field, format!("{ns} ns"), "overflows the bag clock"))
}

fn time_of(ns: u64) -> Result<Time, InteropError> {
    Time::from_nanos(i64::try_from(ns).unwrap_or(i64::MAX))
}

fn pressure_series(
    w: &mut BagWriter,
    topic: &str,
    s: &PressureSeries<'_>,
    start: u64,
) -> Result<(), InteropError> {
    let ns = check_times(&format!("{topic} t"), s.t)?;
    check_rows(&format!("{topic} p"), s.p, s.t.len(), s.chambers.len())?;
    let id = w.add_topic(topic, MessageType::Float64MultiArray)?;
    let nc = u32::try_from(s.chambers.len()).unwrap_or(u32::MAX);
    for (j, &n) in ns.iter().enumerate() {
        let m = Float64MultiArray {
            dim: vec![MultiArrayDimension {
                label: pressure_label(s.chambers),
                size: nc,
                stride: nc,
            }],
            data_offset: 0,
            data: s.p[j].clone(),
        };
        w.write(id, bag_time(start, n, topic)?, &m.encode())?;
    }
    Ok(())
}

/// Write a rosbag2 bag at the directory `dest` (replacing an earlier bag there). Returns the
/// directory.
pub fn write_bag(dest: &Path, c: &BagContents<'_>) -> Result<PathBuf, InteropError> {
    // Validate everything before anything is written.
    let stamp = time_of(c.start_ns)?;
    let traj = c
        .trajectory
        .as_ref()
        .map(|s| joint_trajectory_message(s, stamp, &c.frame_id))
        .transpose()?;
    let states = match &c.joint_states {
        Some(s) => Some((s, s.validate()?)),
        None => None,
    };
    let mut w = BagWriter::create(dest)?;
    if let Some(m) = &traj {
        let id = w.add_topic(TOPIC_JOINT_TRAJECTORY, MessageType::JointTrajectory)?;
        w.write(id, c.start_ns, &m.encode())?;
    }
    if let Some(p) = &c.pressure_reference {
        pressure_series(&mut w, TOPIC_PRESSURE_REFERENCE, p, c.start_ns)?;
    }
    if let Some((s, ns)) = states {
        let id = w.add_topic(TOPIC_JOINT_STATES, MessageType::JointState)?;
        for (j, &n) in ns.iter().enumerate() {
            let t = bag_time(c.start_ns, n, TOPIC_JOINT_STATES)?;
            let m = JointState {
                header: Header {
                    stamp: time_of(t)?,
                    frame_id: c.frame_id.clone(),
                },
                name: s.names.to_vec(),
                position: s.q[j].clone(),
                velocity: s.qd.map(|v| v[j].clone()).unwrap_or_default(),
                effort: Vec::new(),
            };
            w.write(id, t, &m.encode())?;
        }
    }
    if let Some(p) = &c.chamber_pressure {
        pressure_series(&mut w, TOPIC_CHAMBER_PRESSURE, p, c.start_ns)?;
    }
    if !c.metadata.is_empty() {
        w.add_metadata(METADATA_RECORD, c.metadata.clone())?;
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec!["a".into(), "b".into()]
    }

    #[test]
    fn bad_series_are_refused_before_writing() {
        let dir = tempfile::tempdir().unwrap();
        let names = names();
        let dest = dir.path().join("bag");
        let q = vec![vec![0.0, 0.0], vec![0.0, f64::NAN]];
        for (t, q, what) in [
            (vec![0.0, 0.1], q.clone(), "q[1][1]"),
            (vec![0.0, 0.0], vec![vec![0.0; 2]; 2], "t[1]"),
            (vec![-1.0, 0.0], vec![vec![0.0; 2]; 2], "t[0]"),
            (vec![0.0, 0.1], vec![vec![0.0; 2], vec![0.0]], "q[1]"),
        ] {
            let c = BagContents {
                trajectory: Some(JointSeries {
                    names: &names,
                    t: &t,
                    q: &q,
                    qd: None,
                    qdd: None,
                }),
                ..BagContents::default()
            };
            let e = write_bag(&dest, &c).unwrap_err();
            assert!(e.to_string().starts_with(what), "{what}: {e}");
            assert!(!dest.exists());
        }
    }
}

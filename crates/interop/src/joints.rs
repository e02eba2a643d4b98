//! Joint trajectories and pressure series to and from ROS 2 messages and bags: the topic
//! names, the message each sample becomes, and the samples a recorded bag yields.
//!
//! Times: a sample at `t` [s] (softplan's trajectories start at `t = 0`) is written at
//! `start + round(t * 1e9)` ns; `time_from_start` of a JointTrajectory point is
//! `round(t * 1e9)` ns, its `header.stamp` the start. Reading back, `t = ns / 1e9`, so times
//! agree to 0.5 ns; every other number is written and read bit for bit.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::bag::{Bag, BagWriter};
use crate::error::InteropError;
use crate::msg::{
    Float64MultiArray, Header, JointState, JointTrajectory, JointTrajectoryPoint, MessageType,
    MultiArrayDimension, Time,
};

/// The planned joint trajectory: one `trajectory_msgs/msg/JointTrajectory`.
pub const TOPIC_JOINT_TRAJECTORY: &str = "/softplan/joint_trajectory";
/// The chamber pressure references: one `std_msgs/msg/Float64MultiArray` per control tick.
pub const TOPIC_PRESSURE_REFERENCE: &str = "/softplan/pressure_reference";
/// The measured chamber pressures of a simulation: `std_msgs/msg/Float64MultiArray`.
pub const TOPIC_CHAMBER_PRESSURE: &str = "/softplan/chamber_pressure";
/// The measured joint states of a simulation: `sensor_msgs/msg/JointState`.
pub const TOPIC_JOINT_STATES: &str = "/joint_states";
/// Name of the MCAP metadata record softplan writes (what made the bag, robot, rate limit).
pub const METADATA_RECORD: &str = "softplan";

/// Joint samples in plain form: `t` [s], `q` [rad], `qd` [rad/s], `qdd` [rad/s^2], one row
/// per sample, one column per name.
#[derive(Clone, Copy, Debug)]
pub struct JointSeries<'a> {
    /// Joint (coordinate) names.
    pub names: &'a [String],
    /// Sample times [s].
    pub t: &'a [f64],
    /// Positions.
    pub q: &'a [Vec<f64>],
    /// Velocities, if known.
    pub qd: Option<&'a [Vec<f64>]>,
    /// Accelerations, if known.
    pub qdd: Option<&'a [Vec<f64>]>,
}

/// Chamber pressures [Pa, gauge] at times [s].
#[derive(Clone, Copy, Debug)]
pub struct PressureSeries<'a> {
    /// Chamber names.
    pub chambers: &'a [String],
    /// Sample times [s].
    pub t: &'a [f64],
    /// Pressures, one row per sample.
    pub p: &'a [Vec<f64>],
}

/// Nanoseconds of `t` [s] (rounded), named `field` in errors.
pub fn nanos_of(t: f64, field: &str) -> Result<i64, InteropError> {
    if !t.is_finite() || t.abs() > 9.2e9 {
        return Err(InteropError::bad(
            field,
            t,
            "is not a finite time within ±9.2e9 s",
        ));
    }
    Ok((t * 1e9).round() as i64)
}

fn check_rows(what: &str, rows: &[Vec<f64>], n: usize, width: usize) -> Result<(), InteropError> {
    if rows.len() != n {
        return Err(InteropError::bad(
            what,
            format!("{} rows", rows.len()),
            format!("there are {n} sample times"),
        ));
    }
    for (j, r) in rows.iter().enumerate() {
        if r.len() != width {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                format!("{} values", r.len()),
                format!("needs one per name ({width})"),
            ));
        }
        if let Some(i) = r.iter().position(|x| !x.is_finite()) {
            return Err(InteropError::bad(
                format!("{what}[{j}][{i}]"),
                r[i],
                "is not finite",
            ));
        }
    }
    Ok(())
}

fn check_times(what: &str, t: &[f64]) -> Result<Vec<i64>, InteropError> {
    let mut out = Vec::with_capacity(t.len());
    for (j, &x) in t.iter().enumerate() {
        let ns = nanos_of(x, &format!("{what}[{j}]"))?;
        if ns < 0 {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                x,
                "is before the start (t < 0)",
            ));
        }
        if let Some(&prev) = out.last()
            && ns <= prev
        {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                x,
                "does not increase by at least 1 ns over the sample before",
            ));
        }
        out.push(ns);
    }
    Ok(out)
}

impl JointSeries<'_> {
    fn validate(&self) -> Result<Vec<i64>, InteropError> {
        let ns = check_times("t", self.t)?;
        let (n, w) = (self.t.len(), self.names.len());
        check_rows("q", self.q, n, w)?;
        if let Some(v) = self.qd {
            check_rows("qd", v, n, w)?;
        }
        if let Some(v) = self.qdd {
            check_rows("qdd", v, n, w)?;
        }
        Ok(ns)
    }
}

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

/// Joint samples read from a bag, in the order of `names`.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSamples {
    /// The topic they came from.
    pub topic: String,
    /// Its message type.
    pub message_type: MessageType,
    /// Joint names (columns).
    pub names: Vec<String>,
    /// Times [s] from the first sample's time (JointTrajectory: `time_from_start`).
    pub t: Vec<f64>,
    /// Positions.
    pub q: Vec<Vec<f64>>,
    /// Velocities, when every sample has them.
    pub qd: Option<Vec<Vec<f64>>>,
    /// Accelerations, when every sample has them (never for JointState).
    pub qdd: Option<Vec<Vec<f64>>>,
    /// What was read but not used (efforts, other topics).
    pub ignored: Vec<String>,
}

fn bag_err(bag: &Bag, message: String) -> InteropError {
    InteropError::Bag {
        path: bag.path.clone(),
        message,
    }
}

/// Rows of a derivative: all present (`Some`), all absent (`None`), anything else an error.
fn all_or_none(
    bag: &Bag,
    what: &str,
    rows: Vec<Vec<f64>>,
    width: usize,
) -> Result<Option<Vec<Vec<f64>>>, InteropError> {
    if rows.iter().all(Vec::is_empty) {
        return Ok(None);
    }
    if let Some(j) = rows.iter().position(|r| r.len() != width) {
        return Err(bag_err(
            bag,
            format!(
                "{what} of sample {j} has {} values; needs none in every sample or {width} (one per joint) in every sample",
                rows[j].len()
            ),
        ));
    }
    Ok(Some(rows))
}

/// The joint samples of a bag: from `topic`, or else from its only JointTrajectory topic, or
/// else its only JointState topic. A JointTrajectory topic must hold one message (its points
/// are the samples); a JointState topic gives one sample per message, timed by `header.stamp`
/// (by the receive time when some stamp is zero), with the joint order of the first message.
pub fn joint_samples(bag: &Bag, topic: Option<&str>) -> Result<JointSamples, InteropError> {
    let usable = |i: usize| {
        MessageType::from_name(&bag.topics[i].type_name)
            .filter(|t| matches!(t, MessageType::JointTrajectory | MessageType::JointState))
    };
    let listing = || {
        bag.topics
            .iter()
            .map(|t| format!("{} ({}, {} messages)", t.name, t.type_name, t.count))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let index = match topic {
        Some(name) => {
            let i = bag.topic(name).ok_or_else(|| {
                bag_err(bag, format!("no topic `{name}`; the bag has {}", listing()))
            })?;
            if usable(i).is_none() {
                return Err(bag_err(
                    bag,
                    format!(
                        "topic `{name}` is {}, not trajectory_msgs/msg/JointTrajectory or sensor_msgs/msg/JointState",
                        bag.topics[i].type_name
                    ),
                ));
            }
            i
        }
        None => {
            let of = |ty: MessageType| -> Vec<usize> {
                (0..bag.topics.len())
                    .filter(|&i| usable(i) == Some(ty))
                    .collect()
            };
            let (jt, js) = (
                of(MessageType::JointTrajectory),
                of(MessageType::JointState),
            );
            match (jt.as_slice(), js.as_slice()) {
                ([i], _) => *i,
                ([], [i]) => *i,
                ([], []) => {
                    return Err(bag_err(
                        bag,
                        format!(
                            "no JointTrajectory or JointState topic; the bag has {}",
                            listing()
                        ),
                    ));
                }
                _ => {
                    return Err(bag_err(
                        bag,
                        format!(
                            "several joint topics; choose one with --topic: {}",
                            listing()
                        ),
                    ));
                }
            }
        }
    };
    let info = &bag.topics[index];
    if info.encoding != "cdr" {
        return Err(bag_err(
            bag,
            format!(
                "topic `{}` is encoded as `{}`, not cdr",
                info.name, info.encoding
            ),
        ));
    }
    let ty = usable(index).unwrap_or(MessageType::JointState);
    let mut ignored: Vec<String> = bag
        .topics
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != index)
        .map(|(_, t)| format!("topic {}", t.name))
        .collect();
    let msgs: Vec<_> = bag.messages_on(index).collect();
    let ctx = |k: usize| format!("{} message {k}", info.name);
    match ty {
        MessageType::JointTrajectory => {
            if msgs.len() != 1 {
                return Err(bag_err(
                    bag,
                    format!(
                        "topic `{}` holds {} JointTrajectory messages; importing takes a topic with exactly one",
                        info.name,
                        msgs.len()
                    ),
                ));
            }
            let m = JointTrajectory::decode(&msgs[0].payload, &ctx(0))?;
            let w = m.joint_names.len();
            let mut t = Vec::new();
            let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
            for (j, p) in m.points.iter().enumerate() {
                if p.positions.len() != w {
                    return Err(bag_err(
                        bag,
                        format!(
                            "{}: point {j} has {} positions for {w} joint names",
                            ctx(0),
                            p.positions.len()
                        ),
                    ));
                }
                if !p.effort.is_empty() && !ignored.iter().any(|s| s == "effort") {
                    ignored.push("effort".into());
                }
                t.push(p.time_from_start.nanos() as f64 / 1e9);
                q.push(p.positions.clone());
                qd.push(p.velocities.clone());
                qdd.push(p.accelerations.clone());
            }
            Ok(JointSamples {
                topic: info.name.clone(),
                message_type: ty,
                names: m.joint_names,
                t,
                q,
                qd: all_or_none(bag, "velocities", qd, w)?,
                qdd: all_or_none(bag, "accelerations", qdd, w)?,
                ignored,
            })
        }
        _ => {
            let mut states = Vec::with_capacity(msgs.len());
            for (k, m) in msgs.iter().enumerate() {
                states.push((m.log_time_ns, JointState::decode(&m.payload, &ctx(k))?));
            }
            let Some((_, first)) = states.first() else {
                return Err(bag_err(
                    bag,
                    format!("topic `{}` has no messages", info.name),
                ));
            };
            let names = first.name.clone();
            let w = names.len();
            let use_stamp = states
                .iter()
                .all(|(_, s)| s.header.stamp != Time::default());
            let t_of = |(log, s): &(u64, JointState)| -> i64 {
                if use_stamp {
                    s.header.stamp.nanos()
                } else {
                    i64::try_from(*log).unwrap_or(i64::MAX)
                }
            };
            let t0 = t_of(&states[0]);
            let (mut t, mut q, mut qd) = (Vec::new(), Vec::new(), Vec::new());
            for (k, st) in states.iter().enumerate() {
                let s = &st.1;
                // Columns of this message in the first message's joint order.
                let mut order = Vec::with_capacity(w);
                for n in &names {
                    let i = s.name.iter().position(|x| x == n).ok_or_else(|| {
                        bag_err(
                            bag,
                            format!("{}: joint `{n}` of the first message is missing", ctx(k)),
                        )
                    })?;
                    order.push(i);
                }
                if s.name.len() != w || s.position.len() != w {
                    return Err(bag_err(
                        bag,
                        format!(
                            "{}: {} names and {} positions; the first message has {w} joints",
                            ctx(k),
                            s.name.len(),
                            s.position.len()
                        ),
                    ));
                }
                if !s.effort.is_empty() && !ignored.iter().any(|x| x == "effort") {
                    ignored.push("effort".into());
                }
                t.push((t_of(st) - t0) as f64 / 1e9);
                q.push(order.iter().map(|&i| s.position[i]).collect());
                qd.push(if s.velocity.len() == w {
                    order.iter().map(|&i| s.velocity[i]).collect()
                } else {
                    s.velocity.clone()
                });
            }
            Ok(JointSamples {
                topic: info.name.clone(),
                message_type: ty,
                names,
                t,
                q,
                qd: all_or_none(bag, "velocity", qd, w)?,
                qdd: None,
                ignored,
            })
        }
    }
}

impl JointSamples {
    /// The samples with columns in the order of `names` (a robot's coordinates): every name
    /// must be present; joints not named are dropped and listed in `ignored`.
    pub fn reorder(
        mut self,
        names: &[String],
        bag_path: &Path,
    ) -> Result<JointSamples, InteropError> {
        let mut order = Vec::with_capacity(names.len());
        let mut missing = Vec::new();
        for n in names {
            match self.names.iter().position(|x| x == n) {
                Some(i) => order.push(i),
                None => missing.push(n.as_str()),
            }
        }
        if !missing.is_empty() {
            return Err(InteropError::Bag {
                path: bag_path.to_path_buf(),
                message: format!(
                    "topic `{}` lacks the robot's joints {}; it has {}",
                    self.topic,
                    missing.join(", "),
                    self.names.join(", ")
                ),
            });
        }
        for n in &self.names {
            if !names.contains(n) {
                self.ignored.push(format!("joint {n}"));
            }
        }
        fn pick(rows: &[Vec<f64>], order: &[usize]) -> Vec<Vec<f64>> {
            rows.iter()
                .map(|r| order.iter().map(|&i| r[i]).collect())
                .collect()
        }
        self.q = pick(&self.q, &order);
        self.qd = self.qd.as_deref().map(|r| pick(r, &order));
        self.qdd = self.qdd.as_deref().map(|r| pick(r, &order));
        self.names = names.to_vec();
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::read_bag;

    fn names() -> Vec<String> {
        vec!["a".into(), "b".into()]
    }

    #[test]
    fn a_trajectory_bag_reads_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let names = names();
        let t: Vec<f64> = vec![0.0, 0.05, 0.1, 1.0 / 3.0];
        let q: Vec<Vec<f64>> = t.iter().map(|&x| vec![x.sin(), -x]).collect();
        let qd: Vec<Vec<f64>> = t.iter().map(|&x| vec![x.cos(), -1.0]).collect();
        let qdd: Vec<Vec<f64>> = t.iter().map(|&x| vec![-x.sin(), 0.0]).collect();
        let chambers = vec!["c0".to_string()];
        let p: Vec<Vec<f64>> = t.iter().map(|&x| vec![1e5 * x]).collect();
        let series = JointSeries {
            names: &names,
            t: &t,
            q: &q,
            qd: Some(&qd),
            qdd: Some(&qdd),
        };
        let c = BagContents {
            start_ns: 7_000_000_000,
            trajectory: Some(series),
            pressure_reference: Some(PressureSeries {
                chambers: &chambers,
                t: &t,
                p: &p,
            }),
            joint_states: Some(JointSeries {
                qdd: None,
                ..series
            }),
            ..BagContents::default()
        };
        let dest = dir.path().join("bag");
        write_bag(&dest, &c).unwrap();
        let bag = read_bag(&dest).unwrap();
        assert_eq!(bag.topics.len(), 3);
        assert!(
            joint_samples(&bag, None).is_ok(),
            "the JointTrajectory topic is chosen"
        );
        let s = joint_samples(&bag, Some(TOPIC_JOINT_TRAJECTORY)).unwrap();
        assert_eq!(s.message_type, MessageType::JointTrajectory);
        assert_eq!(s.q, q);
        assert_eq!(s.qd.as_ref(), Some(&qd));
        assert_eq!(s.qdd.as_ref(), Some(&qdd));
        for (a, b) in s.t.iter().zip(&t) {
            assert!((a - b).abs() <= 0.5e-9, "{a} {b}");
        }
        let s = joint_samples(&bag, Some(TOPIC_JOINT_STATES)).unwrap();
        assert_eq!(s.q, q);
        assert_eq!(s.qd.as_ref(), Some(&qd));
        assert_eq!(s.qdd, None);
        for (a, b) in s.t.iter().zip(&t) {
            assert!((a - b).abs() <= 1e-9, "{a} {b}");
        }
        let r = s.clone().reorder(&["b".into(), "a".into()], &dest).unwrap();
        assert_eq!(r.q[1], vec![q[1][1], q[1][0]]);
        let e = s.reorder(&["a".into(), "z".into()], &dest).unwrap_err();
        assert!(e.to_string().contains("lacks the robot's joints z"), "{e}");
        let e = joint_samples(&bag, Some(TOPIC_PRESSURE_REFERENCE)).unwrap_err();
        assert!(e.to_string().contains("Float64MultiArray"), "{e}");
        let e = joint_samples(&bag, Some("/nope")).unwrap_err();
        assert!(e.to_string().contains("no topic `/nope`"), "{e}");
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

//! A recorded bag back to joint samples: the topic (given, or the only joint topic), its
//! JointTrajectory points or JointState messages as rows, and the columns reordered to a
//! robot's coordinates.

use std::path::Path;

use crate::bag::{Bag, BagMessage};
use crate::error::InteropError;
use crate::msg::{JointState, JointTrajectory, MessageType, Time};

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
    let (index, ty) = choose_topic(bag, topic)?;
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
    let ignored: Vec<String> = bag
        .topics
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != index)
        .map(|(_, t)| format!("topic {}", t.name))
        .collect();
    let msgs: Vec<&BagMessage> = bag.messages_on(index).collect();
    match ty {
        MessageType::JointTrajectory => trajectory_samples(bag, &info.name, &msgs, ignored),
        _ => state_samples(bag, &info.name, &msgs, ignored),
    }
}

/// The topic to read and its type: `topic` when given (it must be a JointTrajectory or
/// JointState topic), else the bag's only JointTrajectory topic, else its only JointState topic.
fn choose_topic(bag: &Bag, topic: Option<&str>) -> Result<(usize, MessageType), InteropError> {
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
    Ok((index, usable(index).unwrap_or(MessageType::JointState)))
}

/// The samples of a JointTrajectory topic: the points of its one message, timed by
/// `time_from_start`.
fn trajectory_samples(
    bag: &Bag,
    topic: &str,
    msgs: &[&BagMessage],
    mut ignored: Vec<String>,
) -> Result<JointSamples, InteropError> {
    let ctx = |k: usize| format!("{topic} message {k}");
    if msgs.len() != 1 {
        return Err(bag_err(
            bag,
            format!(
                "topic `{topic}` holds {} JointTrajectory messages; importing takes a topic with exactly one",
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
        topic: topic.to_string(),
        message_type: MessageType::JointTrajectory,
        names: m.joint_names,
        t,
        q,
        qd: all_or_none(bag, "velocities", qd, w)?,
        qdd: all_or_none(bag, "accelerations", qdd, w)?,
        ignored,
    })
}

/// The samples of a JointState topic: one per message, timed by `header.stamp` (by the receive
/// time when some stamp is zero) from the first, columns in the first message's joint order.
fn state_samples(
    bag: &Bag,
    topic: &str,
    msgs: &[&BagMessage],
    mut ignored: Vec<String>,
) -> Result<JointSamples, InteropError> {
    let ctx = |k: usize| format!("{topic} message {k}");
    let mut states = Vec::with_capacity(msgs.len());
    for (k, m) in msgs.iter().enumerate() {
        states.push((m.log_time_ns, JointState::decode(&m.payload, &ctx(k))?));
    }
    let Some((_, first)) = states.first() else {
        return Err(bag_err(bag, format!("topic `{topic}` has no messages")));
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
        topic: topic.to_string(),
        message_type: MessageType::JointState,
        names,
        t,
        q,
        qd: all_or_none(bag, "velocity", qd, w)?,
        qdd: None,
        ignored,
    })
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
    use crate::joints::topics::{
        TOPIC_JOINT_STATES, TOPIC_JOINT_TRAJECTORY, TOPIC_PRESSURE_REFERENCE,
    };
    use crate::joints::write::{BagContents, write_bag};
    use crate::joints::{JointSeries, PressureSeries};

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
}

//! A `trajectory_msgs/msg/JointTrajectory` as YAML, in the form `ros2 topic pub` takes for a
//! message and `ros2 action send_goal` takes for a `control_msgs/action/FollowJointTrajectory`
//! goal (the message under `trajectory:`; the goal's tolerances keep their defaults).
//!
//! Every `float64` is written with a decimal point (`1.0`, `2.5e-07`), so YAML 1.1 readers
//! (PyYAML, which the ROS 2 command line uses) read floats, never integers; times are integer
//! `sec` / `nanosec`; strings are single-quoted.

use crate::msg::{JointTrajectory, Time};

/// A float as a YAML 1.1 float: shortest round-trip digits with a `.` and a signed exponent.
pub fn yaml_float(x: f64) -> String {
    if x.is_nan() {
        return ".nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            ".inf".into()
        } else {
            "-.inf".into()
        };
    }
    let s = format!("{x:?}");
    let (mantissa, exp) = match s.split_once('e') {
        Some((m, e)) => (m.to_string(), Some(e.to_string())),
        None => (s, None),
    };
    let mantissa = if mantissa.contains('.') {
        mantissa
    } else {
        format!("{mantissa}.0")
    };
    match exp {
        Some(e) if e.starts_with('-') => format!("{mantissa}e{e}"),
        Some(e) => format!("{mantissa}e+{e}"),
        None => mantissa,
    }
}

fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| yaml_float(x)).collect();
    format!("[{}]", items.join(", "))
}

fn time(out: &mut String, indent: &str, key: &str, t: Time) {
    out.push_str(&format!(
        "{indent}{key}:\n{indent}  sec: {}\n{indent}  nanosec: {}\n",
        t.sec, t.nanosec
    ));
}

fn message(m: &JointTrajectory, indent: &str) -> String {
    let mut o = String::new();
    o.push_str(&format!("{indent}header:\n"));
    time(&mut o, &format!("{indent}  "), "stamp", m.header.stamp);
    o.push_str(&format!(
        "{indent}  frame_id: {}\n",
        quoted(&m.header.frame_id)
    ));
    let names: Vec<String> = m.joint_names.iter().map(|n| quoted(n)).collect();
    o.push_str(&format!("{indent}joint_names: [{}]\n", names.join(", ")));
    if m.points.is_empty() {
        o.push_str(&format!("{indent}points: []\n"));
    } else {
        o.push_str(&format!("{indent}points:\n"));
    }
    for p in &m.points {
        o.push_str(&format!("{indent}- positions: {}\n", list(&p.positions)));
        o.push_str(&format!("{indent}  velocities: {}\n", list(&p.velocities)));
        o.push_str(&format!(
            "{indent}  accelerations: {}\n",
            list(&p.accelerations)
        ));
        o.push_str(&format!("{indent}  effort: {}\n", list(&p.effort)));
        time(
            &mut o,
            &format!("{indent}  "),
            "time_from_start",
            p.time_from_start,
        );
    }
    o
}

/// The message as YAML (`ros2 topic pub TOPIC trajectory_msgs/msg/JointTrajectory "$(cat F)"`).
pub fn joint_trajectory_yaml(m: &JointTrajectory) -> String {
    message(m, "")
}

/// A `FollowJointTrajectory` goal holding the message (`ros2 action send_goal ACTION
/// control_msgs/action/FollowJointTrajectory "$(cat F)"`).
pub fn follow_joint_trajectory_goal_yaml(m: &JointTrajectory) -> String {
    format!("trajectory:\n{}", message(m, "  "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Header, JointTrajectoryPoint};

    #[test]
    fn floats_always_read_as_floats() {
        assert_eq!(yaml_float(1.0), "1.0");
        assert_eq!(yaml_float(-0.25), "-0.25");
        assert_eq!(yaml_float(1e-7), "1.0e-7");
        assert_eq!(yaml_float(2.5e300), "2.5e+300");
        assert_eq!(yaml_float(0.1), "0.1");
        for x in [0.1, 1.0 / 3.0, -7.25e-12, 123456.789, 1e21] {
            let s = yaml_float(x);
            assert!(s.contains('.'), "{s}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }

    #[test]
    fn message_layout() {
        let m = JointTrajectory {
            header: Header {
                stamp: Time { sec: 0, nanosec: 0 },
                frame_id: String::new(),
            },
            joint_names: vec!["a".into(), "b'c".into()],
            points: vec![JointTrajectoryPoint {
                positions: vec![0.0, 1.0],
                velocities: vec![0.5, 0.0],
                accelerations: vec![0.0, 0.0],
                effort: vec![],
                time_from_start: Time {
                    sec: 1,
                    nanosec: 50_000_000,
                },
            }],
        };
        let y = joint_trajectory_yaml(&m);
        assert!(y.contains("joint_names: ['a', 'b''c']\n"), "{y}");
        assert!(y.contains("- positions: [0.0, 1.0]\n"), "{y}");
        assert!(y.contains("  effort: []\n"), "{y}");
        assert!(
            y.contains("  time_from_start:\n    sec: 1\n    nanosec: 50000000\n"),
            "{y}"
        );
        let g = follow_joint_trajectory_goal_yaml(&m);
        assert!(g.starts_with("trajectory:\n  header:\n"), "{g}");
        assert!(g.contains("\n  - positions: [0.0, 1.0]\n"), "{g}");
    }
}

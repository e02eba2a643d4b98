//! The ROS 2 messages softplan writes and reads, their CDR encoding and their definitions
//! (the `ros2msg` text rosbag2 stores as an MCAP schema: the message, then each type it uses
//! after a line of 80 `=` and a `MSG: pkg/Type` line).
//!
//! Field order and types follow the standard definitions (`trajectory_msgs/msg/JointTrajectory`,
//! `sensor_msgs/msg/JointState`, `std_msgs/msg/Float64MultiArray` and what they include), so any
//! ROS 2 node or tool deserializes them.

use crate::cdr::{CdrReader, CdrWriter};
use crate::error::InteropError;

/// `builtin_interfaces/msg/Time` (and, with the same layout, `builtin_interfaces/msg/Duration`):
/// `sec` and `nanosec` in `[0, 1e9)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds in `[0, 1e9)`.
    pub nanosec: u32,
}

/// `builtin_interfaces/msg/Duration` has the layout of [`Time`].
pub type Duration = Time;

impl Time {
    /// Nanoseconds `ns` as a time (`sec` must fit an `int32`).
    pub fn from_nanos(ns: i64) -> Result<Time, InteropError> {
        let sec = ns.div_euclid(1_000_000_000);
        let nanosec = ns.rem_euclid(1_000_000_000) as u32;
        let sec = i32::try_from(sec).map_err(|_| {
            InteropError::bad(
                "time",
                format!("{ns} ns"),
                "does not fit a ROS time (int32 seconds)",
            )
        })?;
        Ok(Time { sec, nanosec })
    }

    /// The time in nanoseconds.
    pub fn nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    /// The time in seconds.
    pub fn seconds(self) -> f64 {
        f64::from(self.sec) + 1e-9 * f64::from(self.nanosec)
    }

    fn write(self, w: &mut CdrWriter) {
        w.i32(self.sec);
        w.u32(self.nanosec);
    }

    fn read(r: &mut CdrReader<'_>) -> Result<Time, InteropError> {
        Ok(Time {
            sec: r.i32()?,
            nanosec: r.u32()?,
        })
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Coordinate frame.
    pub frame_id: String,
}

impl Header {
    fn write(&self, w: &mut CdrWriter) {
        self.stamp.write(w);
        w.string(&self.frame_id);
    }

    fn read(r: &mut CdrReader<'_>) -> Result<Header, InteropError> {
        Ok(Header {
            stamp: Time::read(r)?,
            frame_id: r.string()?,
        })
    }
}

/// `trajectory_msgs/msg/JointTrajectoryPoint` [rad, rad/s, rad/s^2 for revolute coordinates].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectoryPoint {
    /// Joint positions.
    pub positions: Vec<f64>,
    /// Joint velocities.
    pub velocities: Vec<f64>,
    /// Joint accelerations.
    pub accelerations: Vec<f64>,
    /// Joint efforts (softplan leaves this empty).
    pub effort: Vec<f64>,
    /// Time of the point after `header.stamp`.
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectory {
    /// Start time and frame.
    pub header: Header,
    /// Joint names, in the order of every point's values.
    pub joint_names: Vec<String>,
    /// The points.
    pub points: Vec<JointTrajectoryPoint>,
}

/// `sensor_msgs/msg/JointState`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    /// Measurement time and frame.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (same order as `name`).
    pub position: Vec<f64>,
    /// Velocities (empty or one per name).
    pub velocity: Vec<f64>,
    /// Efforts (empty or one per name).
    pub effort: Vec<f64>,
}

/// `std_msgs/msg/MultiArrayDimension`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MultiArrayDimension {
    /// Label of the dimension.
    pub label: String,
    /// Number of elements along it.
    pub size: u32,
    /// Stride of the dimension (elements).
    pub stride: u32,
}

/// `std_msgs/msg/Float64MultiArray` with its `MultiArrayLayout`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Float64MultiArray {
    /// `layout.dim`.
    pub dim: Vec<MultiArrayDimension>,
    /// `layout.data_offset`.
    pub data_offset: u32,
    /// The values.
    pub data: Vec<f64>,
}

/// One of the message types of this module, with its name and definition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MessageType {
    /// `trajectory_msgs/msg/JointTrajectory`.
    JointTrajectory,
    /// `sensor_msgs/msg/JointState`.
    JointState,
    /// `std_msgs/msg/Float64MultiArray`.
    Float64MultiArray,
}

const SEPARATOR: &str =
    "================================================================================";

const TIME_MSG: &str = "int32 sec\nuint32 nanosec\n";
const HEADER_MSG: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";

impl MessageType {
    /// The ROS 2 type name (`pkg/msg/Type`).
    pub fn name(self) -> &'static str {
        match self {
            MessageType::JointTrajectory => "trajectory_msgs/msg/JointTrajectory",
            MessageType::JointState => "sensor_msgs/msg/JointState",
            MessageType::Float64MultiArray => "std_msgs/msg/Float64MultiArray",
        }
    }

    /// The type of a ROS 2 type name (`pkg/msg/Type` or `pkg/Type`), if it is one of these.
    pub fn from_name(name: &str) -> Option<MessageType> {
        let short = name.replace("/msg/", "/");
        [
            MessageType::JointTrajectory,
            MessageType::JointState,
            MessageType::Float64MultiArray,
        ]
        .into_iter()
        .find(|t| t.name().replace("/msg/", "/") == short)
    }

    /// The full definition: the message's fields, then each type it uses (rosbag2's
    /// `ros2msg` schema encoding).
    pub fn definition(self) -> String {
        let (top, deps): (&str, &[(&str, &str)]) = match self {
            MessageType::JointTrajectory => (
                "# Start time (header.stamp) and joint names; each point's values follow joint_names.\n\
                 std_msgs/Header header\n\
                 string[] joint_names\n\
                 JointTrajectoryPoint[] points\n",
                &[
                    ("std_msgs/Header", HEADER_MSG),
                    ("builtin_interfaces/Time", TIME_MSG),
                    (
                        "trajectory_msgs/JointTrajectoryPoint",
                        "float64[] positions\n\
                         float64[] velocities\n\
                         float64[] accelerations\n\
                         float64[] effort\n\
                         builtin_interfaces/Duration time_from_start\n",
                    ),
                    ("builtin_interfaces/Duration", TIME_MSG),
                ],
            ),
            MessageType::JointState => (
                "std_msgs/Header header\n\
                 string[] name\n\
                 float64[] position\n\
                 float64[] velocity\n\
                 float64[] effort\n",
                &[
                    ("std_msgs/Header", HEADER_MSG),
                    ("builtin_interfaces/Time", TIME_MSG),
                ],
            ),
            MessageType::Float64MultiArray => (
                "MultiArrayLayout layout\nfloat64[] data\n",
                &[
                    (
                        "std_msgs/MultiArrayLayout",
                        "MultiArrayDimension[] dim\nuint32 data_offset\n",
                    ),
                    (
                        "std_msgs/MultiArrayDimension",
                        "string label\nuint32 size\nuint32 stride\n",
                    ),
                ],
            ),
        };
        let mut s = top.to_string();
        for (name, text) in deps {
            s.push_str(SEPARATOR);
            s.push_str("\nMSG: ");
            s.push_str(name);
            s.push('\n');
            s.push_str(text);
        }
        s
    }
}

impl JointTrajectory {
    /// The CDR payload.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.header.write(&mut w);
        w.string_seq(&self.joint_names);
        w.seq_len(self.points.len());
        for p in &self.points {
            w.f64_seq(&p.positions);
            w.f64_seq(&p.velocities);
            w.f64_seq(&p.accelerations);
            w.f64_seq(&p.effort);
            p.time_from_start.write(&mut w);
        }
        w.finish()
    }

    /// Decode a CDR payload (`context` names it in errors).
    pub fn decode(payload: &[u8], context: &str) -> Result<JointTrajectory, InteropError> {
        let mut r = CdrReader::new(payload, context)?;
        let header = Header::read(&mut r)?;
        let joint_names = r.string_seq()?;
        // A point takes at least 4 empty sequences and a duration: 24 bytes.
        let n = r.seq_len(24)?;
        let mut points = Vec::with_capacity(n);
        for _ in 0..n {
            points.push(JointTrajectoryPoint {
                positions: r.f64_seq()?,
                velocities: r.f64_seq()?,
                accelerations: r.f64_seq()?,
                effort: r.f64_seq()?,
                time_from_start: Time::read(&mut r)?,
            });
        }
        Ok(JointTrajectory {
            header,
            joint_names,
            points,
        })
    }
}

impl JointState {
    /// The CDR payload.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        self.header.write(&mut w);
        w.string_seq(&self.name);
        w.f64_seq(&self.position);
        w.f64_seq(&self.velocity);
        w.f64_seq(&self.effort);
        w.finish()
    }

    /// Decode a CDR payload (`context` names it in errors).
    pub fn decode(payload: &[u8], context: &str) -> Result<JointState, InteropError> {
        let mut r = CdrReader::new(payload, context)?;
        Ok(JointState {
            header: Header::read(&mut r)?,
            name: r.string_seq()?,
            position: r.f64_seq()?,
            velocity: r.f64_seq()?,
            effort: r.f64_seq()?,
        })
    }
}

impl Float64MultiArray {
    /// The CDR payload.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        w.seq_len(self.dim.len());
        for d in &self.dim {
            w.string(&d.label);
            w.u32(d.size);
            w.u32(d.stride);
        }
        w.u32(self.data_offset);
        w.f64_seq(&self.data);
        w.finish()
    }

    /// Decode a CDR payload (`context` names it in errors).
    pub fn decode(payload: &[u8], context: &str) -> Result<Float64MultiArray, InteropError> {
        let mut r = CdrReader::new(payload, context)?;
        let n = r.seq_len(13)?;
        let mut dim = Vec::with_capacity(n);
        for _ in 0..n {
            dim.push(MultiArrayDimension {
                label: r.string()?,
                size: r.u32()?,
                stride: r.u32()?,
            });
        }
        Ok(Float64MultiArray {
            dim,
            data_offset: r.u32()?,
            data: r.f64_seq()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn vecf(n: usize) -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(proptest::num::f64::ANY, 0..n)
    }

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    proptest! {
        #[test]
        fn joint_trajectory_round_trips(
            names in proptest::collection::vec("[a-z0-9._]{0,12}", 0..5),
            frame in "[a-z_]{0,7}",
            sec in any::<i32>(), ns in 0u32..1_000_000_000,
            pts in proptest::collection::vec((vecf(5), vecf(5), vecf(5), vecf(3), 0i32..100, 0u32..1_000_000_000), 0..6),
        ) {
            let m = JointTrajectory {
                header: Header { stamp: Time { sec, nanosec: ns }, frame_id: frame },
                joint_names: names,
                points: pts.into_iter().map(|(p, v, a, e, s, n)| JointTrajectoryPoint {
                    positions: p, velocities: v, accelerations: a, effort: e,
                    time_from_start: Time { sec: s, nanosec: n },
                }).collect(),
            };
            let b = m.encode();
            let d = JointTrajectory::decode(&b, "t").unwrap();
            prop_assert_eq!(&d.header, &m.header);
            prop_assert_eq!(&d.joint_names, &m.joint_names);
            prop_assert_eq!(d.points.len(), m.points.len());
            for (x, y) in d.points.iter().zip(&m.points) {
                prop_assert!(same(&x.positions, &y.positions));
                prop_assert!(same(&x.velocities, &y.velocities));
                prop_assert!(same(&x.accelerations, &y.accelerations));
                prop_assert!(same(&x.effort, &y.effort));
                prop_assert_eq!(x.time_from_start, y.time_from_start);
            }
            // Every truncation is an error, never a panic.
            for cut in 0..b.len() {
                prop_assert!(JointTrajectory::decode(&b[..cut], "t").is_err());
            }
        }

        #[test]
        fn joint_state_and_multi_array_round_trip(
            names in proptest::collection::vec("[a-z0-9.]{1,8}", 0..4),
            p in vecf(4), v in vecf(4), e in vecf(2), label in "[ -~]{0,20}",
            size in any::<u32>(), stride in any::<u32>(), off in any::<u32>(), data in vecf(7),
        ) {
            let s = JointState { header: Header::default(), name: names, position: p, velocity: v, effort: e };
            let d = JointState::decode(&s.encode(), "s").unwrap();
            prop_assert_eq!(&d.name, &s.name);
            prop_assert!(same(&d.position, &s.position) && same(&d.velocity, &s.velocity) && same(&d.effort, &s.effort));
            let m = Float64MultiArray { dim: vec![MultiArrayDimension { label, size, stride }], data_offset: off, data };
            let d = Float64MultiArray::decode(&m.encode(), "m").unwrap();
            prop_assert_eq!(&d.dim, &m.dim);
            prop_assert_eq!(d.data_offset, m.data_offset);
            prop_assert!(same(&d.data, &m.data));
        }
    }

    /// The exact bytes of a small JointTrajectory, laid out by hand from the CDR rules.
    #[test]
    fn joint_trajectory_bytes_by_hand() {
        let m = JointTrajectory {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: String::new(),
            },
            joint_names: vec!["j".into()],
            points: vec![JointTrajectoryPoint {
                positions: vec![0.5],
                velocities: vec![],
                accelerations: vec![],
                effort: vec![],
                time_from_start: Time { sec: 3, nanosec: 4 },
            }],
        };
        let mut e: Vec<u8> = vec![0, 1, 0, 0];
        let u = |e: &mut Vec<u8>, v: u32| e.extend_from_slice(&v.to_le_bytes());
        u(&mut e, 1); // sec            @0
        u(&mut e, 2); // nanosec        @4
        u(&mut e, 1); // frame_id len   @8
        e.push(0); //   ""              @12
        e.extend_from_slice(&[0; 3]); // pad to 16
        u(&mut e, 1); // names count    @16
        u(&mut e, 2); // "j" len        @20
        e.extend_from_slice(b"j\0"); //  @24
        e.extend_from_slice(&[0; 2]); // pad to 28
        u(&mut e, 1); // points count   @28
        u(&mut e, 1); // positions count @32
        e.extend_from_slice(&0.5f64.to_le_bytes()); // @36 is not 8-aligned: 40
        let pos = e.len() - 8;
        e.splice(pos..pos, [0u8; 4]);
        u(&mut e, 0); // velocities     @48
        u(&mut e, 0); // accelerations  @52
        u(&mut e, 0); // effort         @56
        u(&mut e, 3); // sec            @60
        u(&mut e, 4); // nanosec        @64
        assert_eq!(m.encode(), e);
    }

    #[test]
    fn definitions_name_every_dependency() {
        let d = MessageType::JointTrajectory.definition();
        for dep in [
            "MSG: std_msgs/Header",
            "MSG: builtin_interfaces/Time",
            "MSG: trajectory_msgs/JointTrajectoryPoint",
            "MSG: builtin_interfaces/Duration",
        ] {
            assert!(d.contains(dep), "{dep}");
        }
        assert_eq!(
            MessageType::from_name("sensor_msgs/JointState"),
            Some(MessageType::JointState)
        );
        assert_eq!(MessageType::from_name("std_msgs/msg/String"), None);
    }

    #[test]
    fn times_split_into_seconds_and_nanoseconds() {
        assert_eq!(
            Time::from_nanos(1_500_000_000).unwrap(),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(
            Time::from_nanos(-1).unwrap(),
            Time {
                sec: -1,
                nanosec: 999_999_999
            }
        );
        assert!(Time::from_nanos(i64::MAX).is_err());
        assert_eq!(
            Time::from_nanos(123_456_789_012).unwrap().nanos(),
            123_456_789_012
        );
    }
}

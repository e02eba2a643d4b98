//! rosbag2 bags in MCAP storage: a directory holding `metadata.yaml` and one `<dir>_0.mcap`
//! file, messages CDR-encoded ([`crate::msg`]), schemas in `ros2msg` encoding, the MCAP profile
//! `ros2`. This is the layout `ros2 bag record -s mcap` writes and `ros2 bag info` / `ros2 bag
//! play` read (rosbag2 metadata version 5: the fields every distribution since Humble reads).
//!
//! [`BagWriter`] writes into a temporary directory beside the destination
//! ([`softplan_files::TempDir`]) and renames it into place on [`BagWriter::finish`], so a bag is
//! either complete or absent (the temporary directory is removed on every error path); an existing bag
//! directory (one with a `metadata.yaml`) is replaced, anything else at the destination is
//! refused. [`read_bag`] reads a bag directory (every `.mcap` file its metadata lists) or a bare
//! `.mcap` file.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::InteropError;
use crate::msg::MessageType;

/// The QoS profile offered on every topic (rosbag2's YAML text, integer enums): keep last 10
/// (history 1), reliable (1), volatile (2), automatic liveliness (1), default (zero) deadline,
/// lifespan and lease.
const QOS: &str = "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false";

/// A topic added to a [`BagWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopicId(usize);

struct Topic {
    name: String,
    ty: MessageType,
    channel: u16,
    count: u64,
}

/// Writes one rosbag2 bag (module documentation).
pub struct BagWriter {
    dest: PathBuf,
    tmp: softplan_files::TempDir,
    mcap_name: String,
    mcap_path: PathBuf,
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    schemas: BTreeMap<MessageType, u16>,
    topics: Vec<Topic>,
    first_ns: Option<u64>,
    last_ns: u64,
}

fn mcap_err(path: &Path, e: mcap::McapError) -> InteropError {
    InteropError::Mcap {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl BagWriter {
    /// Start a bag that [`finish`](Self::finish) puts at the directory `dest`.
    pub fn create(dest: &Path) -> Result<BagWriter, InteropError> {
        refuse_foreign(dest)?;
        let name = dest
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && *n != "..")
            .ok_or_else(|| InteropError::Refused {
                path: dest.to_path_buf(),
                reason: "a bag needs a directory name (UTF-8) as its last path component".into(),
            })?
            .to_string();
        let tmp = softplan_files::TempDir::beside(dest)?;
        let mcap_name = format!("{name}_0.mcap");
        let mcap_path = tmp.path().join(&mcap_name);
        let file = std::fs::File::create(&mcap_path)
            .map_err(|e| InteropError::io("creating", &mcap_path, e))?;
        let writer = mcap::WriteOptions::new()
            .compression(None)
            .profile("ros2")
            .library(concat!("softplan-interop ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| mcap_err(&mcap_path, e))?;
        Ok(BagWriter {
            dest: dest.to_path_buf(),
            tmp,
            mcap_name,
            mcap_path,
            writer,
            schemas: BTreeMap::new(),
            topics: Vec::new(),
            first_ns: None,
            last_ns: 0,
        })
    }

    /// Add a topic of type `ty` (its schema is written once per type).
    pub fn add_topic(&mut self, name: &str, ty: MessageType) -> Result<TopicId, InteropError> {
        if self.topics.iter().any(|t| t.name == name) {
            return Err(InteropError::bad(
                "topic",
                name,
                "is added twice to the same bag",
            ));
        }
        let schema = match self.schemas.get(&ty) {
            Some(&s) => s,
            None => {
                let s = self
                    .writer
                    .add_schema(ty.name(), "ros2msg", ty.definition().as_bytes())
                    .map_err(|e| mcap_err(&self.mcap_path, e))?;
                self.schemas.insert(ty, s);
                s
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), QOS.to_string());
        let channel = self
            .writer
            .add_channel(schema, name, "cdr", &meta)
            .map_err(|e| mcap_err(&self.mcap_path, e))?;
        self.topics.push(Topic {
            name: name.to_string(),
            ty,
            channel,
            count: 0,
        });
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Write one CDR payload on `topic`, received (log time) and published at `time_ns`
    /// [ns since the epoch of the bag's clock].
    pub fn write(
        &mut self,
        topic: TopicId,
        time_ns: u64,
        payload: &[u8],
    ) -> Result<(), InteropError> {
        let t = &mut self.topics[topic.0];
        let header = mcap::records::MessageHeader {
            channel_id: t.channel,
            sequence: u32::try_from(t.count).unwrap_or(u32::MAX),
            log_time: time_ns,
            publish_time: time_ns,
        };
        t.count += 1;
        self.first_ns = Some(self.first_ns.map_or(time_ns, |f| f.min(time_ns)));
        self.last_ns = self.last_ns.max(time_ns);
        self.writer
            .write_to_known_channel(&header, payload)
            .map_err(|e| mcap_err(&self.mcap_path, e))
    }

    /// Add an MCAP metadata record `name` (string keys and values), e.g. what wrote the bag.
    pub fn add_metadata(
        &mut self,
        name: &str,
        values: BTreeMap<String, String>,
    ) -> Result<(), InteropError> {
        self.writer
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: values,
            })
            .map_err(|e| mcap_err(&self.mcap_path, e))
    }

    /// Close the MCAP file, write `metadata.yaml`, and move the bag into place. Returns the bag
    /// directory.
    pub fn finish(mut self) -> Result<PathBuf, InteropError> {
        let yaml = self.metadata_yaml();
        self.writer
            .finish()
            .map_err(|e| mcap_err(&self.mcap_path, e))?;
        let BagWriter {
            dest, tmp, writer, ..
        } = self;
        // Flushes and closes the file.
        drop(writer);
        let meta = tmp.path().join("metadata.yaml");
        std::fs::write(&meta, yaml).map_err(|e| InteropError::io("writing", &meta, e))?;
        // Into place: the old bag (if any) replaced; anything else at the destination refused.
        refuse_foreign(&dest)?;
        Ok(tmp.commit()?)
    }

    fn metadata_yaml(&self) -> String {
        let start = self.first_ns.unwrap_or(0);
        let duration = self.last_ns.saturating_sub(start);
        let count: u64 = self.topics.iter().map(|t| t.count).sum();
        let mut y = String::new();
        y.push_str("rosbag2_bagfile_information:\n");
        y.push_str("  version: 5\n");
        y.push_str("  storage_identifier: mcap\n");
        y.push_str(&format!("  duration:\n    nanoseconds: {duration}\n"));
        y.push_str(&format!(
            "  starting_time:\n    nanoseconds_since_epoch: {start}\n"
        ));
        y.push_str(&format!("  message_count: {count}\n"));
        y.push_str("  topics_with_message_count:\n");
        for t in &self.topics {
            y.push_str("    - topic_metadata:\n");
            y.push_str(&format!("        name: {}\n", yaml_str(&t.name)));
            y.push_str(&format!("        type: {}\n", t.ty.name()));
            y.push_str("        serialization_format: cdr\n");
            y.push_str(&format!(
                "        offered_qos_profiles: {}\n",
                yaml_str(QOS)
            ));
            y.push_str(&format!("      message_count: {}\n", t.count));
        }
        y.push_str("  compression_format: \"\"\n");
        y.push_str("  compression_mode: \"\"\n");
        y.push_str("  relative_file_paths:\n");
        y.push_str(&format!("    - {}\n", yaml_str(&self.mcap_name)));
        y.push_str("  files:\n");
        y.push_str(&format!("    - path: {}\n", yaml_str(&self.mcap_name)));
        y.push_str(&format!(
            "      starting_time:\n        nanoseconds_since_epoch: {start}\n"
        ));
        y.push_str(&format!(
            "      duration:\n        nanoseconds: {duration}\n"
        ));
        y.push_str(&format!("      message_count: {count}\n"));
        y
    }
}

/// A YAML double-quoted scalar.
fn yaml_str(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\x{:02x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// Refuse to replace anything but a bag directory.
fn refuse_foreign(dest: &Path) -> Result<(), InteropError> {
    match std::fs::symlink_metadata(dest) {
        Err(_) => Ok(()),
        Ok(m) if m.is_dir() && dest.join("metadata.yaml").is_file() => Ok(()),
        Ok(m) if m.is_dir() => {
            let empty = std::fs::read_dir(dest)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            if empty {
                Ok(())
            } else {
                Err(InteropError::Refused {
                    path: dest.to_path_buf(),
                    reason: "exists and is not a rosbag2 bag (no metadata.yaml): not replaced"
                        .into(),
                })
            }
        }
        Ok(_) => Err(InteropError::Refused {
            path: dest.to_path_buf(),
            reason: "exists and is not a directory: not replaced".into(),
        }),
    }
}

/// One message of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct BagMessage {
    /// Topic index into [`Bag::topics`].
    pub topic: usize,
    /// Receive time [ns].
    pub log_time_ns: u64,
    /// The CDR payload.
    pub payload: Vec<u8>,
}

/// A topic of a bag as read.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    /// Topic name.
    pub name: String,
    /// ROS 2 type name (the channel's schema name).
    pub type_name: String,
    /// Message encoding (`cdr` for ROS 2).
    pub encoding: String,
    /// Messages on it.
    pub count: usize,
}

/// A whole bag in memory: topics, messages in log-time order, MCAP metadata records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bag {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its topics.
    pub topics: Vec<TopicInfo>,
    /// Every message, sorted by log time (stable within a time).
    pub messages: Vec<BagMessage>,
    /// The MCAP metadata records, by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl Bag {
    /// The index of topic `name`.
    pub fn topic(&self, name: &str) -> Option<usize> {
        self.topics.iter().position(|t| t.name == name)
    }

    /// The messages on topic `index`, in log-time order.
    pub fn messages_on(&self, index: usize) -> impl Iterator<Item = &BagMessage> {
        self.messages.iter().filter(move |m| m.topic == index)
    }
}

/// The `.mcap` files of a bag directory: those `metadata.yaml` lists under
/// `relative_file_paths` (read line by line: the `- name` items of that key), else every
/// `*.mcap` file in it, sorted by name.
fn mcap_files(dir: &Path) -> Result<Vec<PathBuf>, InteropError> {
    let meta = dir.join("metadata.yaml");
    let mut files = Vec::new();
    if let Ok(text) = std::fs::read_to_string(&meta) {
        if !text.contains("storage_identifier: mcap") {
            return Err(InteropError::Bag {
                path: dir.to_path_buf(),
                message: "metadata.yaml does not name `storage_identifier: mcap` (only MCAP bags are read; convert sqlite3 bags with `ros2 bag convert`)".into(),
            });
        }
        let mut in_list = false;
        for line in text.lines() {
            let t = line.trim();
            if t.starts_with("relative_file_paths:") {
                in_list = true;
                continue;
            }
            if in_list {
                match t.strip_prefix("- ") {
                    Some(item) => {
                        let item = item.trim().trim_matches(|c| c == '"' || c == '\'');
                        files.push(dir.join(item));
                    }
                    None => in_list = false,
                }
            }
        }
    }
    if files.is_empty() {
        let rd = std::fs::read_dir(dir).map_err(|e| InteropError::io("reading", dir, e))?;
        for e in rd {
            let p = e.map_err(|e| InteropError::io("reading", dir, e))?.path();
            if p.extension().is_some_and(|x| x == "mcap") {
                files.push(p);
            }
        }
        files.sort();
    }
    if files.is_empty() {
        return Err(InteropError::Bag {
            path: dir.to_path_buf(),
            message: "no .mcap file in the bag directory".into(),
        });
    }
    Ok(files)
}

/// Read a bag: a rosbag2 directory or a single `.mcap` file.
pub fn read_bag(path: &Path) -> Result<Bag, InteropError> {
    let files = if path.is_dir() {
        mcap_files(path)?
    } else {
        vec![path.to_path_buf()]
    };
    let mut bag = Bag {
        path: path.to_path_buf(),
        ..Bag::default()
    };
    for f in &files {
        let bytes = std::fs::read(f).map_err(|e| InteropError::io("reading", f, e))?;
        if let Some(summary) = mcap::read::Summary::read(&bytes).map_err(|e| mcap_err(f, e))? {
            for idx in &summary.metadata_indexes {
                let m = mcap::read::metadata(&bytes, idx).map_err(|e| mcap_err(f, e))?;
                bag.metadata.insert(m.name, m.metadata);
            }
        }
        let stream = mcap::MessageStream::new(&bytes).map_err(|e| mcap_err(f, e))?;
        for m in stream {
            let m = m.map_err(|e| mcap_err(f, e))?;
            let ch = &m.channel;
            let type_name = ch
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default();
            let topic = match bag
                .topics
                .iter()
                .position(|t| t.name == ch.topic && t.type_name == type_name)
            {
                Some(i) => i,
                None => {
                    bag.topics.push(TopicInfo {
                        name: ch.topic.clone(),
                        type_name,
                        encoding: ch.message_encoding.clone(),
                        count: 0,
                    });
                    bag.topics.len() - 1
                }
            };
            bag.topics[topic].count += 1;
            bag.messages.push(BagMessage {
                topic,
                log_time_ns: m.log_time,
                payload: m.data.into_owned(),
            });
        }
    }
    bag.messages.sort_by_key(|m| m.log_time_ns);
    Ok(bag)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Float64MultiArray, MultiArrayDimension};

    #[test]
    fn a_bag_round_trips_and_replaces_only_bags() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("b");
        for round in 0..2 {
            let mut w = BagWriter::create(&dest).unwrap();
            let t = w.add_topic("/x", MessageType::Float64MultiArray).unwrap();
            assert!(w.add_topic("/x", MessageType::JointState).is_err());
            for k in 0..3u64 {
                let m = Float64MultiArray {
                    dim: vec![MultiArrayDimension {
                        label: "a".into(),
                        size: 1,
                        stride: 1,
                    }],
                    data_offset: 0,
                    data: vec![k as f64 + round as f64],
                };
                w.write(t, 1_000 + k * 10, &m.encode()).unwrap();
            }
            let mut meta = BTreeMap::new();
            meta.insert("k".to_string(), "v".to_string());
            w.add_metadata("softplan", meta).unwrap();
            w.finish().unwrap();
            let bag = read_bag(&dest).unwrap();
            assert_eq!(bag.topics.len(), 1);
            assert_eq!(bag.topics[0].type_name, "std_msgs/msg/Float64MultiArray");
            assert_eq!(bag.topics[0].encoding, "cdr");
            assert_eq!(bag.messages.len(), 3);
            assert_eq!(bag.messages[2].log_time_ns, 1_020);
            let m = Float64MultiArray::decode(&bag.messages[1].payload, "m").unwrap();
            assert_eq!(m.data, vec![1.0 + round as f64]);
            assert_eq!(bag.metadata["softplan"]["k"], "v");
            let yaml = std::fs::read_to_string(dest.join("metadata.yaml")).unwrap();
            assert!(yaml.contains("nanoseconds_since_epoch: 1000"), "{yaml}");
            assert!(yaml.contains("nanoseconds: 20"), "{yaml}");
            assert!(yaml.contains("message_count: 3"), "{yaml}");
            assert!(dest.join("b_0.mcap").is_file());
            // Nothing but the bag is left beside it.
            assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        }
        // A directory that is not a bag, or a file, is not replaced.
        let other = dir.path().join("other");
        std::fs::create_dir(&other).unwrap();
        std::fs::write(other.join("keep.txt"), "x").unwrap();
        assert!(matches!(
            BagWriter::create(&other),
            Err(InteropError::Refused { .. })
        ));
        let file = dir.path().join("f");
        std::fs::write(&file, "x").unwrap();
        assert!(BagWriter::create(&file).is_err());
    }

    #[test]
    fn a_bag_abandoned_on_an_error_path_leaves_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("sub").join("bag");
        let mut w = BagWriter::create(&dest).unwrap();
        let t = w.add_topic("/x", MessageType::Float64MultiArray).unwrap();
        w.write(t, 1, &Float64MultiArray::default().encode())
            .unwrap();
        // The caller fails here (a bad sample, say) and drops the writer.
        drop(w);
        assert!(!dest.exists());
        assert_eq!(
            std::fs::read_dir(dir.path().join("sub")).unwrap().count(),
            0
        );
    }

    #[test]
    fn the_mcap_file_has_the_ros2_profile_and_schemas() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("p");
        let mut w = BagWriter::create(&dest).unwrap();
        w.add_topic("/a", MessageType::JointTrajectory).unwrap();
        w.add_topic("/b", MessageType::JointState).unwrap();
        w.finish().unwrap();
        let bytes = std::fs::read(dest.join("p_0.mcap")).unwrap();
        let mut profile = None;
        let mut schemas = Vec::new();
        for r in mcap::read::LinearReader::new(&bytes).unwrap() {
            match r.unwrap() {
                mcap::records::Record::Header(h) => profile = Some(h.profile),
                mcap::records::Record::Schema { header, data } => {
                    assert_eq!(header.encoding, "ros2msg");
                    let text = String::from_utf8(data.into_owned()).unwrap();
                    schemas.push((header.name, text));
                }
                _ => {}
            }
        }
        assert_eq!(profile.as_deref(), Some("ros2"));
        assert!(
            schemas
                .iter()
                .any(|(n, t)| n == "trajectory_msgs/msg/JointTrajectory"
                    && t.contains("MSG: trajectory_msgs/JointTrajectoryPoint"))
        );
        assert!(
            schemas
                .iter()
                .any(|(n, _)| n == "sensor_msgs/msg/JointState")
        );
    }

    #[test]
    fn non_bags_are_typed_errors() {
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            read_bag(dir.path()),
            Err(InteropError::Bag { .. })
        ));
        let f = dir.path().join("x.mcap");
        std::fs::write(&f, b"not an mcap file").unwrap();
        assert!(matches!(read_bag(&f), Err(InteropError::Mcap { .. })));
        assert!(matches!(
            read_bag(&dir.path().join("missing.mcap")),
            Err(InteropError::Io { .. })
        ));
    }
}

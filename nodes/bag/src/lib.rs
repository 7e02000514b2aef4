//! rosbag2 bag directories (storage `mcap`, MCAP profile `ros2`) written from Rust.
//!
//! A bag is a directory holding `metadata.yaml` (rosbag2 metadata version 9, as ROS 2
//! Jazzy writes it) and one MCAP file `<dirname>_0.mcap`: schemas with encoding
//! `ros2msg` (the full .msg text with its dependencies, so no type files are needed to
//! decode), channels with message encoding `cdr` and the `offered_qos_profiles`
//! metadata, chunked and zstd-compressed messages whose log time and publish time are
//! the simulated time. The same run therefore gives the same bytes.
//!
//! The message payloads are CDR exactly as ROS 2 (Fast DDS, XCDR1) puts them on the wire:
//! a 4-byte encapsulation header `00 01 00 00` (CDR little endian) and the plain CDR body
//! with alignment counted from the start of the body ([`cdr_bytes`], [`from_cdr`]).
//!
//! [`read_messages`] is a small reader for tests and tools; it tolerates a file whose
//! writer died (no summary, no footer) and returns everything up to the last complete
//! chunk, which [`BagWriter::flush`] guarantees to be on disk.

pub mod scan;
mod schema;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use byteorder::{BigEndian, LittleEndian};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub use schema::{msg_text, schema_text, SEPARATOR};

/// The library name written into the MCAP header.
pub const LIBRARY: &str = "acf_bag";
/// The rosbag2 metadata version written (ROS 2 Jazzy).
pub const METADATA_VERSION: u32 = 9;
/// The ROS distribution named in metadata.yaml.
pub const ROS_DISTRO: &str = "jazzy";
/// Encapsulation header of little-endian plain CDR (`CDR_LE`), with zero options.
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// Encapsulation header of big-endian plain CDR (`CDR_BE`), with zero options.
pub const CDR_BE_HEADER: [u8; 4] = [0x00, 0x00, 0x00, 0x00];
/// Default target size of an uncompressed chunk: 1 MiB.
pub const DEFAULT_CHUNK_SIZE: u64 = 1024 * 1024;

/// Everything that can go wrong writing or reading a bag.
#[derive(Debug)]
pub enum BagError {
    /// File system error.
    Io(std::io::Error),
    /// Error from the MCAP library.
    Mcap(mcap::McapError),
    /// CDR (de)serialization error.
    Cdr(String),
    /// The directory already holds a bag (metadata.yaml or an .mcap file).
    BagExists(PathBuf),
    /// No built-in message definition for this type name.
    UnknownType(String),
    /// A message for a topic that was never added.
    UnknownTopic(String),
    /// Anything else: bad topic name, conflicting topic, malformed payload or bag.
    Invalid(String),
}

impl fmt::Display for BagError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BagError::Io(e) => write!(f, "bag i/o error: {e}"),
            BagError::Mcap(e) => {
                // The mcap crate's own text hides the cause ("I/O error from writing"):
                // name it, e.g. "No space left on device".
                write!(f, "mcap error: {e}")?;
                let mut cause = std::error::Error::source(e);
                while let Some(c) = cause {
                    write!(f, ": {c}")?;
                    cause = c.source();
                }
                Ok(())
            }
            BagError::Cdr(e) => write!(f, "cdr error: {e}"),
            BagError::BagExists(p) => write!(f, "{} already holds a bag", p.display()),
            BagError::UnknownType(t) => write!(f, "no message definition for type {t}"),
            BagError::UnknownTopic(t) => write!(f, "topic {t} was not added to the bag"),
            BagError::Invalid(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for BagError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            BagError::Io(e) => Some(e),
            BagError::Mcap(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for BagError {
    fn from(e: std::io::Error) -> Self {
        BagError::Io(e)
    }
}

impl From<mcap::McapError> for BagError {
    fn from(e: mcap::McapError) -> Self {
        BagError::Mcap(e)
    }
}

impl From<cdr_encoding::Error> for BagError {
    fn from(e: cdr_encoding::Error) -> Self {
        BagError::Cdr(e.to_string())
    }
}

/// QoS reliability of the publisher recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reliability {
    /// `reliable`.
    Reliable,
    /// `best_effort`.
    BestEffort,
}

/// QoS durability of the publisher recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// `volatile`.
    Volatile,
    /// `transient_local` (latched).
    TransientLocal,
}

/// The QoS a topic's publisher offers (history keep_last with `depth`; deadline, lifespan
/// and liveliness lease infinite, liveliness automatic, as Fast DDS reports them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// History depth (keep_last).
    pub depth: u32,
}

impl Default for Qos {
    /// rclcpp's default: reliable, volatile, keep_last 10.
    fn default() -> Self {
        Qos {
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            depth: 10,
        }
    }
}

/// `RMW_DURATION_INFINITE` as rosbag2 (Jazzy) writes it: seconds part.
pub const INFINITE_SEC: u64 = 9_223_372_036;
/// `RMW_DURATION_INFINITE` as rosbag2 (Jazzy) writes it: nanoseconds part.
pub const INFINITE_NSEC: u64 = 854_775_807;

impl Qos {
    /// The profile list as rosbag2 (metadata version 9) serializes it with yaml-cpp's
    /// `YAML::Dump`: the MCAP channel's `offered_qos_profiles` string (no final newline).
    /// metadata.yaml holds the same YAML sequence, indented into place.
    pub fn to_yaml(&self) -> String {
        let reliability = match self.reliability {
            Reliability::Reliable => "reliable",
            Reliability::BestEffort => "best_effort",
        };
        let durability = match self.durability {
            Durability::Volatile => "volatile",
            Durability::TransientLocal => "transient_local",
        };
        let inf = format!("\n    sec: {INFINITE_SEC}\n    nsec: {INFINITE_NSEC}");
        format!(
            "- history: keep_last\n  depth: {depth}\n  reliability: {reliability}\n  \
             durability: {durability}\n  deadline:{inf}\n  lifespan:{inf}\n  \
             liveliness: automatic\n  liveliness_lease_duration:{inf}\n  \
             avoid_ros_namespace_conventions: false",
            depth = self.depth
        )
    }
}

impl Qos {
    /// The QoS of an `offered_qos_profiles` text as [`Qos::to_yaml`] writes it (first
    /// profile); None when it names no depth, reliability and durability.
    pub fn from_yaml(text: &str) -> Option<Qos> {
        let field = |key: &str| {
            text.lines()
                .map(|l| l.trim_start_matches(['-', ' ']))
                .find_map(|l| l.strip_prefix(key).map(|v| v.trim().to_string()))
        };
        let reliability = match field("reliability:")?.as_str() {
            "reliable" => Reliability::Reliable,
            "best_effort" => Reliability::BestEffort,
            _ => return None,
        };
        let durability = match field("durability:")?.as_str() {
            "volatile" => Durability::Volatile,
            "transient_local" => Durability::TransientLocal,
            _ => return None,
        };
        let depth = field("depth:")?.parse().ok()?;
        Some(Qos {
            reliability,
            durability,
            depth,
        })
    }
}

/// One topic of a bag.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicInfo {
    /// Absolute topic name, e.g. `/rotor/revolution`.
    pub name: String,
    /// ROS 2 type name, e.g. `acf_msgs/msg/RevolutionSamples`.
    pub type_name: String,
    /// The QoS its publisher offers.
    pub qos: Qos,
}

impl TopicInfo {
    /// A topic with the given name, type and QoS.
    pub fn new(name: &str, type_name: &str, qos: Qos) -> Self {
        TopicInfo {
            name: name.to_string(),
            type_name: type_name.to_string(),
            qos,
        }
    }
}

/// Serializes a message to CDR as ROS 2 puts it on the wire and rosbag2 stores it: the
/// encapsulation header `00 01 00 00` (CDR_LE) then the little-endian plain CDR body
/// (XCDR1 alignment: each primitive aligned to its size, 8-byte ones to 8, counted from
/// the start of the body; strings as u32 length including the NUL, then the bytes and
/// the NUL; sequences as u32 count then the elements).
pub fn cdr_bytes<T: Serialize>(msg: &T) -> Result<Vec<u8>, BagError> {
    let mut out = Vec::with_capacity(256);
    out.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, msg)?;
    Ok(out)
}

/// Deserializes a CDR payload with its encapsulation header (CDR_LE or CDR_BE; option
/// bytes and trailing padding are ignored).
pub fn from_cdr<T: DeserializeOwned>(cdr: &[u8]) -> Result<T, BagError> {
    if cdr.len() < 4 {
        return Err(BagError::Cdr(format!(
            "payload of {} bytes has no encapsulation header",
            cdr.len()
        )));
    }
    let body = &cdr[4..];
    let (value, _) = match (cdr[0], cdr[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body)?,
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, BigEndian>(body)?,
        (a, b) => {
            return Err(BagError::Cdr(format!(
                "unsupported encapsulation {a:02x} {b:02x} (only plain CDR_LE / CDR_BE)"
            )))
        }
    };
    Ok(value)
}

/// rcl_interfaces/msg/Log (the `/rosout` message), field for field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Log {
    /// Time the message was generated.
    pub stamp: acf_msgs::Time,
    /// Severity: [`Log::DEBUG`] .. [`Log::FATAL`].
    pub level: u8,
    /// Logger name.
    pub name: String,
    /// The message.
    pub msg: String,
    /// Source file.
    pub file: String,
    /// Source function.
    pub function: String,
    /// Source line.
    pub line: u32,
}

impl Log {
    /// Debug level.
    pub const DEBUG: u8 = 10;
    /// Info level.
    pub const INFO: u8 = 20;
    /// Warning level.
    pub const WARN: u8 = 30;
    /// Error level.
    pub const ERROR: u8 = 40;
    /// Fatal level.
    pub const FATAL: u8 = 50;
}

/// Options of a [`BagWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BagOptions {
    /// Target uncompressed chunk size in bytes; a chunk is closed once it exceeds this.
    pub chunk_size: u64,
    /// zstd level (0 = zstd's default, 3).
    pub compression_level: u32,
}

impl Default for BagOptions {
    /// 1 MiB chunks, default zstd level.
    fn default() -> Self {
        BagOptions {
            chunk_size: DEFAULT_CHUNK_SIZE,
            compression_level: 0,
        }
    }
}

/// What a finished bag holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BagStats {
    /// Messages written.
    pub messages: u64,
    /// Messages per topic, in the order the topics were added (topics without messages
    /// included).
    pub per_topic: Vec<(String, u64)>,
    /// Earliest log time, ns (0 without messages).
    pub start_ns: u64,
    /// Latest log time, ns (0 without messages).
    pub end_ns: u64,
}

struct TopicEntry {
    info: TopicInfo,
    qos_yaml: String,
    channel_id: u16,
    count: u64,
}

/// Writes one rosbag2 directory. Dropping it without [`BagWriter::finish`] finishes it
/// anyway (best effort, errors ignored); a process that dies leaves an MCAP without
/// summary that [`read_messages`] still reads up to the last flushed chunk.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    topics: Vec<TopicEntry>,
    by_name: HashMap<String, usize>,
    bounds: Option<(u64, u64)>,
}

impl BagWriter {
    /// Creates the bag directory `dir` (and its parents) with default options and opens
    /// `<dirname>_0.mcap` in it. Fails if `dir` already holds a bag.
    pub fn create(dir: &Path) -> Result<Self, BagError> {
        Self::create_with_options(dir, BagOptions::default())
    }

    /// As [`BagWriter::create`], with explicit chunking and compression options.
    pub fn create_with_options(dir: &Path, options: BagOptions) -> Result<Self, BagError> {
        let dirname = dir
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                BagError::Invalid(format!(
                    "bag directory {} needs a plain UTF-8 final name",
                    dir.display()
                ))
            })?
            .to_string();
        if dir.exists() {
            if !dir.is_dir() {
                return Err(BagError::Invalid(format!(
                    "{} exists and is not a directory",
                    dir.display()
                )));
            }
            for entry in fs::read_dir(dir)? {
                let path = entry?.path();
                let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if name == "metadata.yaml" || name.ends_with(".mcap") || name.ends_with(".db3") {
                    return Err(BagError::BagExists(dir.to_path_buf()));
                }
            }
        }
        fs::create_dir_all(dir)?;
        let file_name = format!("{dirname}_0.mcap");
        let file = File::create(dir.join(&file_name))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(LIBRARY)
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(options.compression_level)
            // Single-threaded zstd: identical bytes for identical input.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size.max(1)))
            .use_chunks(true)
            .create(BufWriter::with_capacity(1 << 16, file))?;
        Ok(BagWriter {
            dir: dir.to_path_buf(),
            file_name,
            writer: Some(writer),
            topics: Vec::new(),
            by_name: HashMap::new(),
            bounds: None,
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of the MCAP file being written.
    pub fn mcap_path(&self) -> PathBuf {
        self.dir.join(&self.file_name)
    }

    fn mcap(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, BagError> {
        self.writer
            .as_mut()
            .ok_or_else(|| BagError::Invalid("bag already finished".into()))
    }

    /// Adds a topic: its schema (encoding `ros2msg`, the full definition from
    /// [`schema_text`]) and channel (message encoding `cdr`, metadata
    /// `offered_qos_profiles`). Adding the same topic again is a no-op; the same name with
    /// another type or QoS is an error.
    pub fn add_topic(&mut self, t: &TopicInfo) -> Result<(), BagError> {
        if let Some(&i) = self.by_name.get(&t.name) {
            return if self.topics[i].info == *t {
                Ok(())
            } else {
                Err(BagError::Invalid(format!(
                    "topic {} added twice with different type or QoS",
                    t.name
                )))
            };
        }
        if !t.name.starts_with('/') || t.name.len() < 2 || t.name.contains(char::is_whitespace) {
            return Err(BagError::Invalid(format!(
                "topic name {:?} must be absolute (start with '/')",
                t.name
            )));
        }
        let definition =
            schema_text(&t.type_name).ok_or_else(|| BagError::UnknownType(t.type_name.clone()))?;
        if t.type_name.split('/').count() != 3 {
            return Err(BagError::Invalid(format!(
                "type name {:?} must be pkg/msg/Type",
                t.type_name
            )));
        }
        let qos_yaml = t.qos.to_yaml();
        let mut metadata = BTreeMap::new();
        metadata.insert("offered_qos_profiles".to_string(), qos_yaml.clone());
        let mcap = self.mcap()?;
        let schema_id = mcap.add_schema(&t.type_name, "ros2msg", definition.as_bytes())?;
        let channel_id = mcap.add_channel(schema_id, &t.name, "cdr", &metadata)?;
        self.by_name.insert(t.name.clone(), self.topics.len());
        self.topics.push(TopicEntry {
            info: t.clone(),
            qos_yaml,
            channel_id,
            count: 0,
        });
        Ok(())
    }

    /// Writes one CDR payload (with its encapsulation header) on an added topic, with
    /// log time = publish time = `log_time_ns` (sim time).
    pub fn write_cdr(&mut self, topic: &str, log_time_ns: u64, cdr: &[u8]) -> Result<(), BagError> {
        let &i = self
            .by_name
            .get(topic)
            .ok_or_else(|| BagError::UnknownTopic(topic.to_string()))?;
        if cdr.len() < 4 || cdr[0] != 0 || cdr[1] > 1 {
            return Err(BagError::Invalid(format!(
                "payload for {topic} does not start with a CDR encapsulation header"
            )));
        }
        let entry = &self.topics[i];
        let header = mcap::records::MessageHeader {
            channel_id: entry.channel_id,
            sequence: entry.count as u32,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.mcap()?.write_to_known_channel(&header, cdr)?;
        self.topics[i].count += 1;
        self.bounds = Some(match self.bounds {
            None => (log_time_ns, log_time_ns),
            Some((a, b)) => (a.min(log_time_ns), b.max(log_time_ns)),
        });
        Ok(())
    }

    /// Serializes `msg` with [`cdr_bytes`] and writes it like [`BagWriter::write_cdr`].
    pub fn write<T: Serialize>(
        &mut self,
        topic: &str,
        log_time_ns: u64,
        msg: &T,
    ) -> Result<(), BagError> {
        let cdr = cdr_bytes(msg)?;
        self.write_cdr(topic, log_time_ns, &cdr)
    }

    /// Ends the current chunk and pushes it to the file, so that a reader sees every
    /// message written so far even if this process dies before [`BagWriter::finish`].
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.mcap()?.flush()?;
        Ok(())
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }

    /// Writes the MCAP summary and footer, then metadata.yaml, and returns the counts.
    pub fn finish(mut self) -> Result<BagStats, BagError> {
        self.finish_inner()
    }

    fn finish_inner(&mut self) -> Result<BagStats, BagError> {
        let mut writer = self
            .writer
            .take()
            .ok_or_else(|| BagError::Invalid("bag already finished".into()))?;
        writer.finish()?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| BagError::Io(e.into_error()))?;
        file.sync_all()?;
        drop(file);

        let stats = self.stats();
        let yaml = self.metadata_yaml(&stats);
        let tmp = self.dir.join("metadata.yaml.tmp");
        fs::write(&tmp, yaml)?;
        fs::rename(&tmp, self.dir.join("metadata.yaml"))?;
        Ok(stats)
    }

    fn stats(&self) -> BagStats {
        let (start_ns, end_ns) = self.bounds.unwrap_or((0, 0));
        BagStats {
            messages: self.message_count(),
            per_topic: self
                .topics
                .iter()
                .map(|t| (t.info.name.clone(), t.count))
                .collect(),
            start_ns,
            end_ns,
        }
    }

    /// metadata.yaml in the layout rosbag2 (yaml-cpp) writes for version 9.
    fn metadata_yaml(&self, stats: &BagStats) -> String {
        let duration = stats.end_ns - stats.start_ns;
        let start = stats.start_ns;
        let file = yaml_scalar(&self.file_name);
        let mut y = String::new();
        y.push_str("rosbag2_bagfile_information:\n");
        y.push_str(&format!("  version: {METADATA_VERSION}\n"));
        y.push_str("  storage_identifier: mcap\n");
        y.push_str(&format!("  duration:\n    nanoseconds: {duration}\n"));
        y.push_str(&format!(
            "  starting_time:\n    nanoseconds_since_epoch: {start}\n"
        ));
        y.push_str(&format!("  message_count: {}\n", stats.messages));
        if self.topics.is_empty() {
            y.push_str("  topics_with_message_count: []\n");
        } else {
            y.push_str("  topics_with_message_count:\n");
            for t in &self.topics {
                y.push_str("    - topic_metadata:\n");
                y.push_str(&format!("        name: {}\n", yaml_scalar(&t.info.name)));
                y.push_str(&format!(
                    "        type: {}\n",
                    yaml_scalar(&t.info.type_name)
                ));
                y.push_str("        serialization_format: cdr\n");
                y.push_str("        offered_qos_profiles:\n");
                for line in t.qos_yaml.lines() {
                    y.push_str("          ");
                    y.push_str(line);
                    y.push('\n');
                }
                y.push_str("        type_description_hash: \"\"\n");
                y.push_str(&format!("      message_count: {}\n", t.count));
            }
        }
        y.push_str("  compression_format: \"\"\n");
        y.push_str("  compression_mode: \"\"\n");
        y.push_str(&format!("  relative_file_paths:\n    - {file}\n"));
        y.push_str(&format!("  files:\n    - path: {file}\n"));
        y.push_str(&format!(
            "      starting_time:\n        nanoseconds_since_epoch: {start}\n"
        ));
        y.push_str(&format!(
            "      duration:\n        nanoseconds: {duration}\n"
        ));
        y.push_str(&format!("      message_count: {}\n", stats.messages));
        y.push_str("  custom_data: ~\n");
        y.push_str(&format!("  ros_distro: {ROS_DISTRO}\n"));
        y
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = self.finish_inner();
        }
    }
}

/// A YAML plain scalar if `s` is safe as one, else a double-quoted one.
fn yaml_scalar(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/_.-".contains(c))
        && !s.starts_with(['-', '.'])
        && !matches!(
            s,
            "true" | "false" | "null" | "yes" | "no" | "on" | "off" | "~"
        )
        && s.parse::<f64>().is_err();
    if plain {
        s.to_string()
    } else {
        let mut q = String::from("\"");
        for c in s.chars() {
            match c {
                '"' => q.push_str("\\\""),
                '\\' => q.push_str("\\\\"),
                '\n' => q.push_str("\\n"),
                c if (c as u32) < 0x20 => q.push_str(&format!("\\x{:02x}", c as u32)),
                c => q.push(c),
            }
        }
        q.push('"');
        q
    }
}

/// One recorded message: (topic, log time in ns, CDR payload with encapsulation header).
pub type BagMessage = (String, u64, Vec<u8>);

/// Reads every message of a bag directory (all its `.mcap` files in name order), in file
/// order. A file without footer (its writer died) is read up to the last complete
/// chunk; in a complete file any damage is an error.
pub fn read_messages(dir: &Path) -> Result<Vec<BagMessage>, BagError> {
    let files = mcap_files(dir)?;
    let mut out = Vec::new();
    for f in files {
        out.extend(read_mcap_file(&f)?);
    }
    Ok(out)
}

/// Reads a bag directory like [`read_messages`], with its topics: name, type (the
/// channel's schema name) and offered QoS (the channel's `offered_qos_profiles`,
/// rclcpp's default where missing), in the order they first appear.
pub fn read_bag(dir: &Path) -> Result<(Vec<TopicInfo>, Vec<BagMessage>), BagError> {
    let mut topics: Vec<TopicInfo> = Vec::new();
    let mut out = Vec::new();
    for f in mcap_files(dir)? {
        let buf = fs::read(&f)?;
        stream_file(&f, &buf, &mut |m| {
            if !topics.iter().any(|t| t.name == m.channel.topic) {
                topics.push(topic_info(m));
            }
            out.push((m.channel.topic.clone(), m.log_time, m.data.to_vec()))
        })?;
    }
    Ok((topics, out))
}

/// Reads the messages of one MCAP file like [`read_messages`].
pub fn read_mcap_file(path: &Path) -> Result<Vec<BagMessage>, BagError> {
    let buf = fs::read(path)?;
    let mut out = Vec::new();
    stream_file(path, &buf, &mut |m| {
        out.push((m.channel.topic.clone(), m.log_time, m.data.to_vec()))
    })?;
    Ok(out)
}

/// Hands every message of the MCAP file `buf` (read from `path`) to `f`, after
/// [`scan::scan`] has checked every record of it. Returns where a file without footer
/// was cut (None for a complete file); damage in a complete file, or a file that is not
/// MCAP, is an error naming the file and the byte offset.
fn stream_file(
    path: &Path,
    buf: &[u8],
    f: &mut dyn FnMut(&mcap::Message),
) -> Result<Option<scan::Fault>, BagError> {
    let named = |what: String| BagError::Invalid(format!("{}: {what}", path.display()));
    let (data, cut) = match scan::scan(buf).map_err(|e| named(e.to_string()))? {
        scan::Scan::Complete => (buf, None),
        scan::Scan::Truncated { readable, fault } => (&buf[..readable as usize], Some(fault)),
    };
    let mut options = mcap::read::Options::ValidateChunkCrcs.into();
    if cut.is_some() {
        options |= mcap::read::Options::IgnoreEndMagic;
    }
    let stream = match mcap::MessageStream::new_with_options(data, options) {
        Ok(s) => s,
        Err(e) if cut.is_none() => return Err(named(format!("mcap error: {e}"))),
        Err(_) => return Ok(cut),
    };
    for m in stream {
        match m {
            Ok(m) => f(&m),
            Err(e) if cut.is_none() => return Err(named(format!("mcap error: {e}"))),
            // Cut: the checked records end where the scan stopped, so the stream
            // ends there too (a chunk yields its messages only once it is whole).
            Err(_) => break,
        }
    }
    Ok(cut)
}

/// The ROS 2 type name of a message's channel (its schema's name; empty without one).
fn type_name(m: &mcap::Message) -> String {
    m.channel
        .schema
        .as_ref()
        .map(|s| s.name.clone())
        .unwrap_or_default()
}

/// The topic of a message's channel: name, type and offered QoS (rclcpp's default
/// where the channel names none).
fn topic_info(m: &mcap::Message) -> TopicInfo {
    let qos = m
        .channel
        .metadata
        .get("offered_qos_profiles")
        .and_then(|q| Qos::from_yaml(q))
        .unwrap_or_default();
    TopicInfo::new(&m.channel.topic, &type_name(m), qos)
}

/// What [`repair`] did.
#[derive(Clone, Debug)]
pub struct Repaired {
    /// Messages copied.
    pub messages: u64,
    /// Source files cut short, and where.
    pub cut: Vec<(PathBuf, scan::Fault)>,
    /// The new bag's statistics.
    pub stats: Option<BagStats>,
}

/// Copies the bag in `src` into a new, complete bag in `dst` (MCAP with footer and
/// index, metadata.yaml): every message the checked records of its files hold, up to
/// where a file was cut (a writer killed by kill -9 leaves no footer and no
/// metadata.yaml, which other readers refuse). Topics keep their type and their
/// offered QoS (from the channels' `offered_qos_profiles`, rclcpp's default where
/// missing). Damage in a complete file is an error, as for every reader here.
pub fn repair(src: &Path, dst: &Path) -> Result<Repaired, BagError> {
    let files = mcap_files(src)?;
    let mut w = BagWriter::create(dst)?;
    let mut out = Repaired {
        messages: 0,
        cut: Vec::new(),
        stats: None,
    };
    let mut first_error: Option<BagError> = None;
    for f in &files {
        let buf = fs::read(f)?;
        let cut = stream_file(f, &buf, &mut |m| {
            if first_error.is_some() {
                return;
            }
            let r = w
                .add_topic(&topic_info(m))
                .and_then(|()| w.write_cdr(&m.channel.topic, m.log_time, &m.data));
            match r {
                Ok(()) => out.messages += 1,
                Err(e) => first_error = Some(e),
            }
        })?;
        if let Some(e) = first_error.take() {
            return Err(e);
        }
        if let Some(fault) = cut {
            out.cut.push((f.clone(), fault));
        }
    }
    out.stats = Some(w.finish()?);
    Ok(out)
}

/// The `.mcap` files of a bag directory, in name order; none is an error.
fn mcap_files(dir: &Path) -> Result<Vec<PathBuf>, BagError> {
    let mut files: Vec<PathBuf> = fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().and_then(|x| x.to_str()) == Some("mcap"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(BagError::Invalid(format!(
            "{} holds no .mcap file",
            dir.display()
        )));
    }
    Ok(files)
}

/// Topic, type and message count of a bag, as `ros2 bag info` shows them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BagInfo {
    /// (topic, type, count, first log time, last log time), by topic name.
    pub topics: Vec<(String, String, u64, u64, u64)>,
    /// Messages in all.
    pub messages: u64,
    /// First log time, ns.
    pub start_ns: u64,
    /// Last log time, ns.
    pub end_ns: u64,
    /// The .mcap files and their sizes in bytes.
    pub files: Vec<(PathBuf, u64)>,
    /// Files without footer (their writer died), read up to the fault shown.
    pub truncated: Vec<(PathBuf, scan::Fault)>,
    /// Serialized (CDR, before compression) bytes of each topic's messages, by topic.
    pub topic_bytes: std::collections::BTreeMap<String, u64>,
}

/// Summarize a bag directory by reading its messages (also a bag whose writer died).
pub fn info(dir: &Path) -> Result<BagInfo, BagError> {
    let files = mcap_files(dir)?;
    let mut map: std::collections::BTreeMap<String, (String, u64, u64, u64)> = Default::default();
    let mut out = BagInfo {
        start_ns: u64::MAX,
        ..Default::default()
    };
    for f in &files {
        let buf = fs::read(f)?;
        out.files.push((f.clone(), buf.len() as u64));
        let cut = stream_file(f, &buf, &mut |m| {
            let ty = type_name(m);
            let e = map
                .entry(m.channel.topic.clone())
                .or_insert((ty, 0, u64::MAX, 0));
            e.1 += 1;
            e.2 = e.2.min(m.log_time);
            e.3 = e.3.max(m.log_time);
            *out.topic_bytes.entry(m.channel.topic.clone()).or_insert(0) += m.data.len() as u64;
            out.messages += 1;
            out.start_ns = out.start_ns.min(m.log_time);
            out.end_ns = out.end_ns.max(m.log_time);
        })?;
        if let Some(fault) = cut {
            out.truncated.push((f.clone(), fault));
        }
    }
    if out.messages == 0 {
        out.start_ns = 0;
    }
    out.topics = map
        .into_iter()
        .map(|(t, (ty, n, a, b))| (t, ty, n, a, b))
        .collect();
    Ok(out)
}

//! `acf bag record`: what is on the topics into a new bag, like `ros2 bag record`:
//! the loop's topics and /rosout (the default), the topics named, or with `-a` every
//! topic on the graph of a type acf reads, in any namespace (a second rotor under
//! `/rig2`, a played sweep bag's `/sweep/<unit>/...`). Every message received is
//! kept, stamped with its sim time (the header stamp; /rosout and /diagnostics at the
//! latest sim time seen), so `acf bag play` replays it with the run's timing.

use crate::bag::{absolute, ROSOUT};
use acf_bag::{BagWriter, Durability, Qos, Reliability, TopicInfo};
use acf_msgs::std_types::{Clock, DiagnosticArray, TFMessage, WrenchStamped};
use acf_msgs::{
    ControllerStatus, FlapCommand, Header, HubHarmonics, RevolutionSamples, RotorState, Telemetry,
    Time, TrimState,
};
use acf_ros::ros2_client::{Context, MessageTypeName, Node, NodeName, NodeOptions, Subscription};
use acf_ros::topics::{TopicSpec, ALL, DIAGNOSTICS, TELEMETRY};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// Which topics to record.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// The loop's topics in the root namespace, and /rosout.
    Loop,
    /// These absolute names.
    Named(Vec<String>),
    /// Every topic discovered whose type acf reads (`-a`).
    All,
}

/// A reader's depth: deeper than any writer's, so that a recorder busy writing a
/// large message does not lose the small ones behind it (keep-last drops the oldest).
const READER_DEPTH: u32 = 1000;

/// The topic of the contract `name` is, in any namespace for a relative one
/// (`/rig2/rotor/revolution`); absolute ones (`/clock`, `/tf`) only as they are.
fn contract_topic(name: &str) -> Option<&'static TopicSpec> {
    ALL.iter().chain([&TELEMETRY, &DIAGNOSTICS]).find(|s| {
        name == absolute(s) || (!s.name.starts_with('/') && name.ends_with(&format!("/{}", s.name)))
    })
}

/// The QoS acf records a topic with: the contract's for a topic of the loop in any
/// namespace (reliability and durability must match the writer), /rosout's, else
/// reliable and volatile (what rclcpp offers by default).
fn recorded_qos(name: &str) -> Qos {
    match contract_topic(name) {
        Some(s) => crate::bag::qos(s),
        None if name == ROSOUT => Qos {
            reliability: Reliability::Reliable,
            durability: Durability::TransientLocal,
            depth: 1000,
        },
        None => Qos::default(),
    }
}

fn ns(t: &Time) -> Option<u64> {
    Some(t.sec.max(0) as u64 * 1_000_000_000 + t.nanosec as u64)
}

fn header(h: &Header) -> Option<u64> {
    ns(&h.stamp)
}

/// One recorded topic: its subscription, taking messages as their CDR and sim time.
trait Take {
    /// Every message waiting: (CDR, sim time in ns if the message carries one).
    fn take_all(&self) -> Vec<(Vec<u8>, Option<u64>)>;
}

struct Typed<T: 'static> {
    sub: Subscription<T>,
    stamp: fn(&T) -> Option<u64>,
}

impl<T: Serialize + DeserializeOwned + 'static> Take for Typed<T> {
    fn take_all(&self) -> Vec<(Vec<u8>, Option<u64>)> {
        let mut out = Vec::new();
        while let Ok(Some((m, _))) = self.sub.take() {
            if let Ok(c) = acf_bag::cdr_bytes(&m) {
                out.push((c, (self.stamp)(&m)));
            }
        }
        out
    }
}

fn typed<T: Serialize + DeserializeOwned + 'static>(
    node: &mut Node,
    name: &str,
    ty: &str,
    qos: &Qos,
    stamp: fn(&T) -> Option<u64>,
) -> Result<Box<dyn Take>, String> {
    let (pkg, tn) = ty.split_once("/msg/").unwrap_or(("", ty));
    let profile = acf_ros::topics::qos_profile(
        qos.reliability == Reliability::Reliable,
        qos.durability == Durability::TransientLocal,
        if qos.reliability == Reliability::Reliable {
            qos.depth.max(READER_DEPTH)
        } else {
            qos.depth.max(1)
        },
    );
    let t = node
        .create_topic(
            &acf_ros::node::ros_name(name)?,
            MessageTypeName::new(pkg, tn),
            &profile,
        )
        .map_err(|e| format!("cannot create topic {name}: {e:?}"))?;
    let sub = node
        .create_subscription::<T>(&t, None)
        .map_err(|e| format!("cannot subscribe {name}: {e:?}"))?;
    Ok(Box::new(Typed { sub, stamp }))
}

/// The types acf reads, by ROS name ("pkg/msg/Type").
pub const TYPES: [&str; 12] = [
    "acf_msgs/msg/RevolutionSamples",
    "acf_msgs/msg/HubHarmonics",
    "acf_msgs/msg/TrimState",
    "acf_msgs/msg/FlapCommand",
    "acf_msgs/msg/ControllerStatus",
    "acf_msgs/msg/RotorState",
    "acf_msgs/msg/Telemetry",
    "geometry_msgs/msg/WrenchStamped",
    "tf2_msgs/msg/TFMessage",
    "rosgraph_msgs/msg/Clock",
    "rcl_interfaces/msg/Log",
    "diagnostic_msgs/msg/DiagnosticArray",
];

/// A subscription of `node` on `name` of type `ty`; None when acf does not read `ty`.
fn subscribe(
    node: &mut Node,
    name: &str,
    ty: &str,
    q: &Qos,
) -> Result<Option<Box<dyn Take>>, String> {
    let b = match ty {
        "acf_msgs/msg/RevolutionSamples" => {
            typed::<RevolutionSamples>(node, name, ty, q, |m| header(&m.header))?
        }
        "acf_msgs/msg/HubHarmonics" => {
            typed::<HubHarmonics>(node, name, ty, q, |m| header(&m.header))?
        }
        "acf_msgs/msg/TrimState" => typed::<TrimState>(node, name, ty, q, |m| header(&m.header))?,
        "acf_msgs/msg/FlapCommand" => {
            typed::<FlapCommand>(node, name, ty, q, |m| header(&m.header))?
        }
        "acf_msgs/msg/ControllerStatus" => {
            typed::<ControllerStatus>(node, name, ty, q, |m| header(&m.header))?
        }
        "acf_msgs/msg/RotorState" => typed::<RotorState>(node, name, ty, q, |m| header(&m.header))?,
        "acf_msgs/msg/Telemetry" => typed::<Telemetry>(node, name, ty, q, |m| header(&m.header))?,
        "geometry_msgs/msg/WrenchStamped" => {
            typed::<WrenchStamped>(node, name, ty, q, |m| header(&m.header))?
        }
        "tf2_msgs/msg/TFMessage" => typed::<TFMessage>(node, name, ty, q, |m| {
            m.transforms.first().and_then(|t| header(&t.header))
        })?,
        "rosgraph_msgs/msg/Clock" => typed::<Clock>(node, name, ty, q, |m| ns(&m.clock))?,
        "rcl_interfaces/msg/Log" => typed::<acf_bag::Log>(node, name, ty, q, |_| None)?,
        "diagnostic_msgs/msg/DiagnosticArray" => {
            typed::<DiagnosticArray>(node, name, ty, q, |_| None)?
        }
        _ => return Ok(None),
    };
    Ok(Some(b))
}

/// The ROS name and type of a discovered DDS topic ("rt/rotor/revolution",
/// "acf_msgs::msg::dds_::RevolutionSamples_"); None for what is not a ROS topic
/// (services, ros_discovery_info).
pub fn ros_topic(dds_name: &str, dds_type: &str) -> Option<(String, String)> {
    let name = dds_name.strip_prefix("rt/")?;
    let (pkg, rest) = dds_type.split_once("::msg::dds_::")?;
    let ty = rest.strip_suffix('_')?;
    Some((format!("/{name}"), format!("{pkg}/msg/{ty}")))
}

/// The loop's topics (root namespace) and /rosout, with their types.
fn loop_topics() -> Vec<(String, String)> {
    ALL.iter()
        .map(|s: &TopicSpec| (absolute(s), s.full_type()))
        .chain(std::iter::once((
            ROSOUT.to_string(),
            "rcl_interfaces/msg/Log".to_string(),
        )))
        .collect()
}

/// The type of a named topic known without the graph (a loop topic in any namespace,
/// /rosout, /diagnostics).
fn known_type(name: &str) -> Option<String> {
    if name == ROSOUT {
        return Some("rcl_interfaces/msg/Log".into());
    }
    contract_topic(name).map(|s| s.full_type())
}

/// How long `record` waits silently before it says nothing has come.
const NOTHING_YET: Duration = Duration::from_secs(5);

struct Recording {
    node: Node,
    writer: BagWriter,
    subs: Vec<(String, Box<dyn Take>)>,
    /// Topics seen on the graph with a type acf does not read (said once each).
    skipped: Vec<String>,
    written: u64,
    last_sim_ns: u64,
}

impl Recording {
    fn add(&mut self, name: &str, ty: &str) -> Result<(), String> {
        if self.subs.iter().any(|(n, _)| n == name) || self.skipped.iter().any(|n| n == name) {
            return Ok(());
        }
        let q = recorded_qos(name);
        match subscribe(&mut self.node, name, ty, &q)? {
            Some(s) => {
                self.writer
                    .add_topic(&TopicInfo::new(name, ty, q))
                    .map_err(|e| format!("bag: {e}"))?;
                self.subs.push((name.to_string(), s));
                Ok(())
            }
            None => {
                eprintln!("acf bag record: not recording {name}: acf does not read its type {ty}");
                self.skipped.push(name.to_string());
                Ok(())
            }
        }
    }

    /// Topics on the graph that the selection takes and are not recorded yet.
    fn discover(&mut self, ctx: &Context, sel: &Selection) -> Result<(), String> {
        for t in ctx.discovered_topics() {
            let Some((name, ty)) = ros_topic(&t.name, &t.type_name) else {
                continue;
            };
            let take = match sel {
                Selection::All => true,
                Selection::Named(v) => v.contains(&name),
                Selection::Loop => false,
            };
            if take && !self.subs.iter().any(|(n, _)| *n == name) {
                if !self.skipped.contains(&name) && TYPES.contains(&ty.as_str()) {
                    eprintln!("acf bag record: recording {name} ({ty})");
                }
                self.add(&name, &ty)?;
            }
        }
        Ok(())
    }

    /// Every waiting message into the bag; the count.
    fn drain(&mut self) -> Result<usize, String> {
        let mut n = 0;
        for (name, s) in &self.subs {
            for (cdr, t) in s.take_all() {
                if let Some(t) = t {
                    self.last_sim_ns = self.last_sim_ns.max(t);
                }
                self.writer
                    .write_cdr(name, t.unwrap_or(self.last_sim_ns), &cdr)
                    .map_err(|e| format!("bag write on {name}: {e}"))?;
                n += 1;
            }
        }
        self.written += n as u64;
        Ok(n)
    }
}

/// Record `sel` into a new bag in `dir` until `idle_s` seconds pass without a message
/// (after the first), `max_s` in all, or SIGINT/SIGTERM (when caught); the messages
/// recorded. The bag is finished (footer, metadata.yaml) in every case but a write
/// error, which is returned after the bag is finished as far as it can be.
pub fn record(dir: &Path, sel: &Selection, idle_s: f64, max_s: f64) -> Result<u64, String> {
    let writer = BagWriter::create(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let ctx = acf_ros::node::context()?;
    let node = ctx
        .new_node(
            NodeName::new("/", "acf_bag_recorder").map_err(|e| format!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| format!("cannot create the recorder node: {e:?}"))?;
    let mut r = Recording {
        node,
        writer,
        subs: Vec::new(),
        skipped: Vec::new(),
        written: 0,
        last_sim_ns: 0,
    };
    let fixed: Vec<(String, String)> = match sel {
        Selection::Loop | Selection::All => loop_topics(),
        Selection::Named(v) => v
            .iter()
            .filter_map(|n| known_type(n).map(|t| (n.clone(), t)))
            .collect(),
    };
    for (n, t) in &fixed {
        r.add(n, t)?;
    }
    let waiting: Vec<&String> = match sel {
        Selection::Named(v) => v
            .iter()
            .filter(|n| !fixed.iter().any(|(f, _)| f == *n))
            .collect(),
        _ => Vec::new(),
    };
    let names: Vec<&str> = r.subs.iter().map(|(n, _)| n.as_str()).collect();
    eprintln!(
        "acf bag record: recording {} ({}){}{} into {}: until {idle_s} s after the last \
         message, {max_s} s at most, or Ctrl-C",
        names.len(),
        names.join(" "),
        if waiting.is_empty() {
            String::new()
        } else {
            format!(
                ", and {} once it appears on the graph",
                waiting
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join(" ")
            )
        },
        if *sel == Selection::All {
            ", and every other topic of a type acf reads as it appears"
        } else {
            ""
        },
        dir.display()
    );
    let start = Instant::now();
    let mut last_change = Instant::now();
    let mut last_discovery = Instant::now() - Duration::from_secs(1);
    let mut said_nothing = false;
    let result = loop {
        if *sel != Selection::Loop && last_discovery.elapsed() > Duration::from_millis(250) {
            last_discovery = Instant::now();
            if let Err(e) = r.discover(&ctx, sel) {
                break Err(e);
            }
        }
        match r.drain() {
            Ok(0) => std::thread::sleep(Duration::from_millis(2)),
            Ok(_) => last_change = Instant::now(),
            Err(e) => break Err(e),
        }
        if r.written == 0 && !said_nothing && start.elapsed() > NOTHING_YET {
            said_nothing = true;
            eprintln!(
                "acf bag record: nothing yet after {} s: is the loop running in this network \
                 namespace, on this ROS_DOMAIN_ID? Still waiting",
                NOTHING_YET.as_secs()
            );
        }
        if (r.written > 0 && last_change.elapsed().as_secs_f64() > idle_s)
            || start.elapsed().as_secs_f64() > max_s
            || crate::interrupt::received().is_some()
        {
            // What is already in the sockets.
            std::thread::sleep(Duration::from_millis(20));
            break r.drain().map(|_| ());
        }
    };
    let n = r.written;
    let finished = r
        .writer
        .finish()
        .map_err(|e| format!("bag not finished: {e}"));
    result?;
    finished?;
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_names_and_types_become_ros_ones() {
        assert_eq!(
            ros_topic(
                "rt/sweep/u3/rotor/revolution",
                "acf_msgs::msg::dds_::RevolutionSamples_"
            ),
            Some((
                "/sweep/u3/rotor/revolution".into(),
                "acf_msgs/msg/RevolutionSamples".into()
            ))
        );
        assert_eq!(
            ros_topic("rq/acf_controller/list_parametersRequest", "x"),
            None
        );
        assert_eq!(
            ros_topic(
                "ros_discovery_info",
                "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"
            ),
            None
        );
    }

    #[test]
    fn loop_topics_in_any_namespace_have_their_contract_type_and_qos() {
        assert_eq!(
            known_type("/rig2/rotor/revolution").as_deref(),
            Some("acf_msgs/msg/RevolutionSamples")
        );
        assert_eq!(
            known_type("/clock").as_deref(),
            Some("rosgraph_msgs/msg/Clock")
        );
        assert_eq!(known_type("/rig2/clock"), None);
        assert_eq!(known_type("/chatter"), None);
        let q = recorded_qos("/sweep/u0/rotor/state");
        assert_eq!(q.reliability, Reliability::BestEffort);
        assert_eq!(
            recorded_qos("/rotor/revolution").durability,
            Durability::TransientLocal
        );
        // Every type acf subscribes to is in TYPES.
        for (_, ty) in loop_topics() {
            assert!(TYPES.contains(&ty.as_str()), "{ty}");
        }
    }
}

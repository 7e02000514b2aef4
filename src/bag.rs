//! The run's rosbag2 directory: the topics of the contract and a sink that records
//! the in-process loop's messages exactly as the DDS recorder records the nodes'.

use crate::inprocess::MessageSink;
use crate::recording::Thinning;
use acf_bag::{BagWriter, Durability, Qos, Reliability, TopicInfo};
use acf_msgs::{ControllerStatus, FlapCommand, Header, HubHarmonics, RevolutionSamples, TrimState};
use acf_ros::topics::{TopicSpec, ALL};
use rotor_sim::rotor::RevolutionResult;
use rotor_sim::scaling::Scaling;

/// /rosout, recorded as rcl_interfaces/msg/Log.
pub const ROSOUT: &str = "/rosout";

/// Absolute topic name in the root namespace.
pub fn absolute(spec: &TopicSpec) -> String {
    if spec.name.starts_with('/') {
        spec.name.to_string()
    } else {
        format!("/{}", spec.name)
    }
}

/// The bag's QoS for a topic of the contract.
pub fn qos(spec: &TopicSpec) -> Qos {
    Qos {
        reliability: if spec.reliable {
            Reliability::Reliable
        } else {
            Reliability::BestEffort
        },
        durability: if spec.durable {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        },
        depth: spec.depth,
    }
}

/// Add every topic of the contract (and /rosout) to a bag.
pub fn add_topics(w: &mut BagWriter) -> Result<(), acf_bag::BagError> {
    for s in ALL {
        w.add_topic(&TopicInfo::new(&absolute(&s), &s.full_type(), qos(&s)))?;
    }
    w.add_topic(&TopicInfo::new(
        ROSOUT,
        "rcl_interfaces/msg/Log",
        Qos {
            reliability: Reliability::Reliable,
            durability: Durability::TransientLocal,
            depth: 1000,
        },
    ))
}

/// Log time of a message: its sim-time stamp in nanoseconds.
pub fn stamp_ns(h: &Header) -> u64 {
    (h.stamp.sec.max(0) as u64) * 1_000_000_000 + h.stamp.nanosec as u64
}

/// Records the in-process loop into a bag; the first error stops recording and is kept.
pub struct BagSink {
    /// The writer (None once an error stopped it).
    pub writer: Option<BagWriter>,
    /// The first write error.
    pub error: Option<String>,
    scaling: Scaling,
    decimation: Option<usize>,
    /// What the bag keeps of the RevolutionSamples and the live view.
    pub thinning: Thinning,
}

impl BagSink {
    /// Record into `writer`; the live view as published every `decimation` steps
    /// (None: not at all), both streams thinned by `thinning`.
    pub fn new(
        writer: BagWriter,
        scaling: Scaling,
        decimation: Option<usize>,
        thinning: Thinning,
    ) -> Self {
        BagSink {
            writer: Some(writer),
            error: None,
            scaling,
            decimation,
            thinning,
        }
    }

    fn put_cdr(&mut self, topic: &str, t: u64, cdr: &[u8]) {
        if let Some(w) = self.writer.as_mut() {
            if let Err(e) = w.write_cdr(topic, t, cdr) {
                self.error = Some(format!("bag write on {topic}: {e}"));
                self.writer = None;
            }
        }
    }

    /// A chunk per kept revolution: a run killed midway leaves a bag readable up to
    /// there. A full disk shows first here, where the chunk goes to the file: keep that
    /// error, not the "write after a failed write" of the next message.
    fn flush(&mut self) {
        if let Some(w) = self.writer.as_mut() {
            if let Err(e) = w.flush() {
                self.error = Some(format!("bag write (chunk after /rotor/revolution): {e}"));
                self.writer = None;
            }
        }
    }

    /// The end of the run: the RevolutionSamples still waiting (the last ones).
    pub fn finish(&mut self) {
        for (t, cdr) in self.thinning.finish() {
            self.put_cdr("/rotor/revolution", t, &cdr);
        }
    }

    fn put<T: serde::Serialize>(&mut self, topic: &str, t: u64, m: &T) {
        if let Some(w) = self.writer.as_mut() {
            if let Err(e) = w.write(topic, t, m) {
                self.error = Some(format!("bag write on {topic}: {e}"));
                self.writer = None;
            }
        }
    }
}

impl MessageSink for BagSink {
    fn revolution(&mut self, r: &RevolutionResult, s: &RevolutionSamples) {
        if let Some(d) = self.decimation.and_then(|d| self.thinning.live_step(d)) {
            for (st, w, c) in rotor_sim_node::messages::live_view(r, s, &self.scaling, d) {
                let t = stamp_ns(&st.header);
                if !self.thinning.keep_live(t) {
                    continue;
                }
                self.put("/rotor/state", t, &st);
                self.put("/rotor/hub_wrench", t, &w);
                self.put("/clock", t, &c);
            }
        }
    }
    fn samples(&mut self, m: &RevolutionSamples) {
        let cdr = match acf_bag::cdr_bytes(m) {
            Ok(c) => c,
            Err(e) => {
                self.error
                    .get_or_insert(format!("bag write on /rotor/revolution: {e}"));
                return;
            }
        };
        if let Some((t, cdr)) = self.thinning.offer(m.revolution, stamp_ns(&m.header), cdr) {
            self.put_cdr("/rotor/revolution", t, &cdr);
            self.flush();
        }
    }
    fn trim(&mut self, m: &TrimState) {
        self.put("/rotor/trim", stamp_ns(&m.header), m);
    }
    fn tf(&mut self, m: &acf_msgs::std_types::TFMessage) {
        let t = m
            .transforms
            .first()
            .map(|t| stamp_ns(&t.header))
            .unwrap_or(0);
        self.put("/tf", t, m);
    }
    fn harmonics(&mut self, m: &HubHarmonics) {
        self.put("/rotor/hub_harmonics", stamp_ns(&m.header), m);
    }
    fn command(&mut self, m: &FlapCommand) {
        self.put("/acf/flap_command", stamp_ns(&m.header), m);
    }
    fn status(&mut self, m: &ControllerStatus) {
        self.put("/acf/status", stamp_ns(&m.header), m);
        let kept = self.thinning.on_status(m);
        if !kept.is_empty() {
            for (t, cdr) in kept {
                self.put_cdr("/rotor/revolution", t, &cdr);
            }
            self.flush();
        }
    }
}

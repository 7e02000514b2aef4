//! The sweep's one bag, shared by the workers: each unit's topics under its namespace.

use acf_msgs::Header;
use std::path::Path;

/// The sweep's bag: every unit's topics under /sweep/<unit>, written by all workers.
pub struct SweepBag {
    writer: std::sync::Mutex<Option<acf_bag::BagWriter>>,
    error: std::sync::Mutex<Option<String>>,
}

/// The topics a unit records, relative to its namespace.
pub const UNIT_TOPICS: [acf_ros::topics::TopicSpec; 4] = [
    acf_ros::topics::REVOLUTION,
    acf_ros::topics::HUB_HARMONICS,
    acf_ros::topics::TRIM,
    acf_ros::topics::FLAP_COMMAND,
];

/// Absolute name of a contract topic in a unit's namespace.
pub fn unit_topic(unit: &str, spec: &acf_ros::topics::TopicSpec) -> String {
    format!("/sweep/{unit}/{}", spec.name.trim_start_matches('/'))
}

impl SweepBag {
    /// A new bag in `dir`.
    pub fn create(dir: &Path) -> Result<Self, String> {
        let w = acf_bag::BagWriter::create(dir)
            .map_err(|e| format!("cannot create the bag in {}: {e}", dir.display()))?;
        Ok(SweepBag {
            writer: std::sync::Mutex::new(Some(w)),
            error: std::sync::Mutex::new(None),
        })
    }

    fn fail(&self, e: String) {
        if let Ok(mut g) = self.error.lock() {
            g.get_or_insert(e);
        }
    }

    /// Add a unit's topics.
    pub fn add_unit(&self, unit: &str) {
        if let Ok(mut g) = self.writer.lock() {
            if let Some(w) = g.as_mut() {
                for s in UNIT_TOPICS {
                    let t = acf_bag::TopicInfo::new(
                        &unit_topic(unit, &s),
                        &s.full_type(),
                        crate::bag::qos(&s),
                    );
                    if let Err(e) = w.add_topic(&t) {
                        self.fail(format!("bag topic {}: {e}", unit_topic(unit, &s)));
                    }
                }
            }
        }
    }

    /// Write one message of a unit at its sim-time stamp.
    pub fn put<T: serde::Serialize>(
        &self,
        unit: &str,
        spec: &acf_ros::topics::TopicSpec,
        h: &Header,
        m: &T,
    ) {
        let topic = unit_topic(unit, spec);
        if let Ok(mut g) = self.writer.lock() {
            if let Some(w) = g.as_mut() {
                if let Err(e) = w.write(&topic, crate::bag::stamp_ns(h), m) {
                    self.fail(format!("bag write on {topic}: {e}"));
                } else if spec.name == acf_ros::topics::REVOLUTION.name {
                    // A chunk per revolution: a sweep stopped midway keeps its bag.
                    let _ = w.flush();
                }
            }
        }
    }

    /// Write one CDR payload as read from another bag (`acf sweep merge`), on a topic
    /// of a unit already added.
    pub fn put_cdr(&self, topic: &str, log_time_ns: u64, cdr: &[u8]) {
        if let Ok(mut g) = self.writer.lock() {
            if let Some(w) = g.as_mut() {
                if let Err(e) = w.write_cdr(topic, log_time_ns, cdr) {
                    self.fail(format!("bag write on {topic}: {e}"));
                }
            }
        }
    }

    /// Finish the bag; returns the messages written or the first error.
    pub fn finish(self) -> Result<u64, String> {
        if let Some(e) = self.error.into_inner().ok().flatten() {
            if let Some(w) = self.writer.into_inner().ok().flatten() {
                let _ = w.finish();
            }
            return Err(e);
        }
        match self.writer.into_inner().ok().flatten() {
            Some(w) => w
                .finish()
                .map(|s| s.messages)
                .map_err(|e| format!("bag not finished: {e}")),
            None => Err("bag writer lost".into()),
        }
    }
}

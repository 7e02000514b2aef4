//! `/diagnostics`: each node's state as diagnostic_msgs/DiagnosticArray, for the ROS 2
//! diagnostic tools (diagnostic_aggregator, rqt_robot_monitor), the way
//! diagnostic_updater reports: one DiagnosticStatus named after the node, at 1 Hz and at
//! once when the level or the message changes.
//!
//! The node sets its state with [`Diagnostics::set`] wherever it changes (a phase, a
//! refusal, the end) and calls [`Diagnostics::tick`] from its loop, which wakes at least
//! every 50 ms.

use crate::node::NodeHandle;
use crate::topics::DIAGNOSTICS;
use acf_msgs::std_types::{DiagnosticArray, DiagnosticStatus, KeyValue};
use acf_msgs::{Header, Time};
use ros2_client::Publisher;
use std::time::{Duration, Instant};

/// diagnostic_msgs/DiagnosticStatus levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// Running as it should.
    Ok = 0,
    /// Running, but something needs a look (a refused input, a saturated flap).
    Warn = 1,
    /// Stopped or failing.
    Error = 2,
}

/// How often an unchanged state is re-sent (diagnostic_updater's default period).
const PERIOD: Duration = Duration::from_secs(1);

/// One node's `/diagnostics` reporter.
pub struct Diagnostics {
    publ: Publisher<DiagnosticArray>,
    status: DiagnosticStatus,
    /// The level and message last sent, to send a change at once.
    sent: Option<(u8, String)>,
    last_sent: Option<Instant>,
}

impl Diagnostics {
    /// The reporter of the node `h`, named `<fully qualified node name>: state`,
    /// starting at `Ok` with `message`.
    pub fn new(h: &mut NodeHandle, message: &str) -> Result<Diagnostics, String> {
        let publ = h.publisher::<DiagnosticArray>(DIAGNOSTICS.name, &DIAGNOSTICS)?;
        let name = format!("{}: state", h.node.fully_qualified_name());
        Ok(Diagnostics {
            publ,
            status: DiagnosticStatus {
                level: Level::Ok as u8,
                name,
                message: message.to_string(),
                hardware_id: "acf-rotor".into(),
                values: Vec::new(),
            },
            sent: None,
            last_sent: None,
        })
    }

    /// The state now: a level, a message of a few words that changes only when the
    /// state does (figures that change every revolution go in `values`).
    pub fn set(&mut self, level: Level, message: &str, values: &[(&str, String)]) {
        self.status.level = level as u8;
        if self.status.message != message {
            self.status.message = message.to_string();
        }
        self.status.values = values
            .iter()
            .map(|(k, v)| KeyValue {
                key: k.to_string(),
                value: v.clone(),
            })
            .collect();
    }

    /// The level set last.
    pub fn level(&self) -> u8 {
        self.status.level
    }

    /// Send the state if the level or message changed, or if a period has passed.
    pub fn tick(&mut self) {
        let changed = self
            .sent
            .as_ref()
            .is_none_or(|(l, m)| *l != self.status.level || *m != self.status.message);
        let due = self.last_sent.is_none_or(|t| t.elapsed() >= PERIOD);
        if changed || due {
            self.send();
        }
    }

    /// Send the state now (the last report before the node exits).
    pub fn send(&mut self) {
        let msg = DiagnosticArray {
            header: Header {
                stamp: wall_time(),
                frame_id: String::new(),
            },
            status: vec![self.status.clone()],
        };
        // A report that cannot go out is not worth stopping the node for.
        let _ = self.publ.publish(msg);
        self.sent = Some((self.status.level, self.status.message.clone()));
        self.last_sent = Some(Instant::now());
    }
}

/// Wall time (diagnostic_updater stamps with the node's clock).
fn wall_time() -> Time {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    Time {
        sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
        nanosec: d.subsec_nanos(),
    }
}

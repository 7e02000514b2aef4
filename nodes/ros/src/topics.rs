//! The topic contract (README, "Topics"; docs/architecture.md, "The lockstep, per revolution k"): relative names, types and QoS. Names are
//! relative so `-r __ns:=/rig2` moves a whole rotor.
//!
//! QoS: the lockstep topics are reliable, transient-local, keep-last 32 (RustDDS drops
//! samples beyond 64 with KeepAll; transient-local lets a recorder that matches late
//! still get the first revolutions). Live-view topics are best effort, keep-last 1.

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::QosProfile;

/// A keep-last QoS profile: reliable (transient local if `durable`, else volatile) or
/// best effort (always volatile), `depth` samples.
pub fn qos_profile(reliable: bool, durable: bool, depth: u32) -> QosProfile {
    let history = History::KeepLast {
        depth: depth as usize,
    };
    if reliable {
        QosProfile::publisher_default()
            .reliability_reliable(WhenFull::Block)
            .durability(if durable {
                Durability::TransientLocal
            } else {
                Durability::Volatile
            })
            .history(history)
    } else {
        QosProfile::publisher_default()
            .reliability_best_effort()
            .durability(Durability::Volatile)
            .history(history)
    }
}

/// One topic of the contract.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopicSpec {
    /// Relative (or absolute, for /clock) ROS name.
    pub name: &'static str,
    /// ROS package of the type.
    pub package: &'static str,
    /// Type name within the package.
    pub type_name: &'static str,
    /// Reliable (lockstep, latched state, telemetry), else best effort.
    pub reliable: bool,
    /// Transient local (a late joiner gets the last `depth` samples), else volatile.
    pub durable: bool,
    /// History depth.
    pub depth: u32,
}

impl TopicSpec {
    /// The QoS profile of the topic.
    pub fn qos(&self) -> QosProfile {
        qos_profile(self.reliable, self.durable, self.depth)
    }

    /// "pkg/msg/Type".
    pub fn full_type(&self) -> String {
        format!("{}/msg/{}", self.package, self.type_name)
    }
}

/// Every revolution of rotor_sim, acf_msgs/RevolutionSamples.
pub const REVOLUTION: TopicSpec = TopicSpec {
    name: "rotor/revolution",
    package: "acf_msgs",
    type_name: "RevolutionSamples",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Harmonics of each revolution, acf_msgs/HubHarmonics.
pub const HUB_HARMONICS: TopicSpec = TopicSpec {
    name: "rotor/hub_harmonics",
    package: "acf_msgs",
    type_name: "HubHarmonics",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Trim after each revolution, acf_msgs/TrimState.
pub const TRIM: TopicSpec = TopicSpec {
    name: "rotor/trim",
    package: "acf_msgs",
    type_name: "TrimState",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Flap harmonics for the next revolution, acf_msgs/FlapCommand.
pub const FLAP_COMMAND: TopicSpec = TopicSpec {
    name: "acf/flap_command",
    package: "acf_msgs",
    type_name: "FlapCommand",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Controller status per revolution, acf_msgs/ControllerStatus.
pub const STATUS: TopicSpec = TopicSpec {
    name: "acf/status",
    package: "acf_msgs",
    type_name: "ControllerStatus",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Live per-step state, acf_msgs/RotorState.
pub const STATE: TopicSpec = TopicSpec {
    name: "rotor/state",
    package: "acf_msgs",
    type_name: "RotorState",
    reliable: false,
    durable: false,
    depth: 1,
};
/// Live per-step hub loads, geometry_msgs/WrenchStamped.
pub const HUB_WRENCH: TopicSpec = TopicSpec {
    name: "rotor/hub_wrench",
    package: "geometry_msgs",
    type_name: "WrenchStamped",
    reliable: false,
    durable: false,
    depth: 1,
};
/// The hub's trim attitude per revolution, tf2_msgs/TFMessage (world -> rotor_hub).
pub const TF: TopicSpec = TopicSpec {
    name: "/tf",
    package: "tf2_msgs",
    type_name: "TFMessage",
    reliable: true,
    durable: true,
    depth: 32,
};
/// Simulated time, rosgraph_msgs/Clock.
pub const CLOCK: TopicSpec = TopicSpec {
    name: "/clock",
    package: "rosgraph_msgs",
    type_name: "Clock",
    reliable: false,
    durable: false,
    depth: 1,
};

/// Decimated telemetry for plotting tools (PlotJuggler, Foxglove, rqt_plot),
/// acf_msgs/Telemetry: reliable and volatile, so a subscriber with ROS's default QoS
/// (reliable, volatile, keep last 10) gets every sample from when it joins and no
/// stale ones. Not in [`ALL`]: `rotor/state` and `rotor/revolution` carry the same
/// figures into the bag.
pub const TELEMETRY: TopicSpec = TopicSpec {
    name: "rotor/telemetry",
    package: "acf_msgs",
    type_name: "Telemetry",
    reliable: true,
    durable: false,
    depth: 64,
};

/// Each node's state for diagnostic tools (rqt_robot_monitor, diagnostic_aggregator),
/// diagnostic_msgs/DiagnosticArray. Absolute, as diagnostic_updater's; reliable and
/// transient local with depth 1, so a monitor that joins late gets each node's last
/// report. Not in [`ALL`]: the loop does not need it and the bag does not keep it.
pub const DIAGNOSTICS: TopicSpec = TopicSpec {
    name: "/diagnostics",
    package: "diagnostic_msgs",
    type_name: "DiagnosticArray",
    reliable: true,
    durable: true,
    depth: 1,
};

/// Every topic the loop publishes (the recorder subscribes to all of them).
pub const ALL: [TopicSpec; 9] = [
    REVOLUTION,
    HUB_HARMONICS,
    TRIM,
    FLAP_COMMAND,
    STATUS,
    STATE,
    HUB_WRENCH,
    TF,
    CLOCK,
];

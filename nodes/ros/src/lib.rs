//! ROS 2 plumbing shared by the acf-rotor nodes, over ros2-client (RustDDS): node
//! creation from rclcpp-style `--ros-args`, parameter declaration and live changes,
//! the topic contract (names, types, QoS), logging to /rosout, SROS2-style DDS Security,
//! and the private
//! network namespace that keeps DDS multicast on this machine in tests.
//!
//! Nodes stay thin: a node binary parses its arguments here, builds its library's
//! configuration from the resolved parameters, and moves messages between topics and
//! the library.

#![allow(clippy::result_large_err)]

pub mod dds_log;
pub mod diagnostics;
pub mod netns;
pub mod node;
pub mod poll;
pub mod security;
pub mod topics;
pub mod trust;

pub use node::{NodeHandle, NodeSetup, ParamChange};
pub use ros2_client;

//! The rotor_sim node's adapters around the rotor model (`rotor_sim`): its parameters,
//! its messages and the lockstep rules. No DDS here, so that the in-process run and the
//! sweep use the very same code as the node binary (`src/main.rs`, over ros2-client).

// ParamError is large by design (file, line, key): errors are cold.
#![allow(clippy::result_large_err)]

pub mod live;
pub mod lockstep;
pub mod messages;
pub mod params;
pub mod task;

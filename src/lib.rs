//! acf-rotor launcher library: loading a flight case, running the closed loop, and
//! writing the run's summary. The `acf` binary is a thin command line over it.

#![allow(clippy::result_large_err)]

pub mod aero;
pub mod bag;
pub mod bag_record;
pub mod case;
pub mod dds;
pub mod fault;
pub mod inprocess;
pub mod interrupt;
pub mod keystore;
pub mod launch;
pub mod modes;
pub mod paper;
pub mod play;
pub mod plots;
pub mod record;
pub mod recording;
pub mod report;
pub mod shard;
pub mod summary;
pub mod sweep;
pub mod time;
pub mod wake;

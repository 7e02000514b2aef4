//! The rig a unit flies on, in this process or over DDS, and what it returns for each
//! revolution.

use acf_msgs::{FlapCommand, HubHarmonics, RevolutionSamples, TrimState};

/// One revolution's messages as the rig saw them.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Its samples.
    pub samples: RevolutionSamples,
    /// Their harmonics.
    pub harmonics: HubHarmonics,
    /// The trim flown.
    pub trim: TrimState,
}

/// Where a unit flies: revolution by revolution, in the lockstep of docs/architecture.md ("The lockstep, per revolution k").
pub trait Rig {
    /// Revolution 0, flown with no flap.
    fn first(&mut self) -> Result<Observation, String>;
    /// Send `cmd` (for the revolution after the last one) and return that revolution.
    fn fly(&mut self, cmd: &FlapCommand) -> Result<Observation, String>;
    /// The sweep is over: stop the rotor.
    fn finish(&mut self, _cmd: &FlapCommand) {}
}

//! A unit flown in this process: the rotor task and the hub_analyzer library.

use super::bag::SweepBag;
use super::rig::{Observation, Rig};
use crate::case::Case;
use acf_msgs::FlapCommand;

/// A unit flown in this process: the rotor task (the rotor_sim node's loop) and the
/// hub_analyzer library with the same messages the nodes exchange.
pub struct InProcessRig<'a> {
    task: rotor_sim_node::task::RotorTask,
    case: &'a Case,
    unit: String,
    bag: &'a SweepBag,
}

impl<'a> InProcessRig<'a> {
    /// The rotor of `case`, recording under `unit`.
    pub fn new(case: &'a Case, unit: &str, bag: &'a SweepBag) -> Result<Self, String> {
        bag.add_unit(unit);
        Ok(InProcessRig {
            task: rotor_sim_node::task::RotorTask::new(
                case.rotor.clone(),
                case.scaling,
                // The sweep, not the case's controller, commands the flap, as over DDS
                // (the sweep's rotor_sim nodes get no declared limits either).
                rotor_sim_node::params::RunSettings {
                    declared_limits: Default::default(),
                    ..case.run.clone()
                },
            )?,
            case,
            unit: unit.to_string(),
            bag,
        })
    }

    fn revolution(&mut self) -> Result<Observation, String> {
        use acf_ros::topics::{HUB_HARMONICS, REVOLUTION, TRIM};
        let rev = self.task.fly().map_err(|e| format!("{}: {e}", self.unit))?;
        let (samples, trim) = (rev.samples, rev.trim);
        self.bag.put(&self.unit, &TRIM, &trim.header, &trim);
        self.bag
            .put(&self.unit, &REVOLUTION, &samples.header, &samples);
        let harmonics = hub_analyzer::analyze(&samples, &self.case.analyzer).map_err(|e| {
            format!(
                "{}: hub_analyzer rejected revolution {}: {e}",
                self.unit, rev.result.revolution
            )
        })?;
        self.bag
            .put(&self.unit, &HUB_HARMONICS, &harmonics.header, &harmonics);
        Ok(Observation {
            samples,
            harmonics,
            trim,
        })
    }
}

impl Rig for InProcessRig<'_> {
    fn first(&mut self) -> Result<Observation, String> {
        self.revolution()
    }

    fn fly(&mut self, cmd: &FlapCommand) -> Result<Observation, String> {
        self.bag
            .put(&self.unit, &acf_ros::topics::FLAP_COMMAND, &cmd.header, cmd);
        // The sweep is this rotor's only commander: a refused command would wait
        // forever, so it ends the unit at once, where the node would time out.
        self.task
            .offer(cmd, "the sweep")
            .map_err(|(_, line)| format!("{}: {line}", self.unit))?;
        self.revolution()
    }

    fn finish(&mut self, cmd: &FlapCommand) {
        self.bag
            .put(&self.unit, &acf_ros::topics::FLAP_COMMAND, &cmd.header, cmd);
    }
}

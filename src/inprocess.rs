//! The closed loop in one process: rotor_sim -> hub_analyzer -> acf_controller ->
//! rotor_sim, revolution by revolution, through the same messages and the same library
//! calls the ROS 2 nodes make. The rotor side is the node's own loop, the rotor task
//! (`rotor_sim_node::task`): this port hands each revolution to the analyser and the
//! controller directly and queues the controller's answer as the next command.

use crate::case::Case;
use crate::record::{MessageRecord, RevolutionRecord};
use acf_controller::Controller;
use acf_msgs::{ControllerStatus, FlapCommand, HubHarmonics, RevolutionSamples, TrimState};
use rotor_sim_node::task::{Finish, Level, Revolution, RotorPort, RotorTask};
use std::collections::VecDeque;

/// Where the loop's messages go besides the record (a bag writer, say).
pub trait MessageSink {
    /// A revolution flown (for the per-step live view), before its samples.
    fn revolution(&mut self, _r: &rotor_sim::rotor::RevolutionResult, _s: &RevolutionSamples) {}
    /// A RevolutionSamples.
    fn samples(&mut self, _m: &RevolutionSamples) {}
    /// A TrimState.
    fn trim(&mut self, _m: &TrimState) {}
    /// The trim attitude on /tf.
    fn tf(&mut self, _m: &acf_msgs::std_types::TFMessage) {}
    /// A HubHarmonics.
    fn harmonics(&mut self, _m: &HubHarmonics) {}
    /// A FlapCommand.
    fn command(&mut self, _m: &FlapCommand) {}
    /// A ControllerStatus.
    fn status(&mut self, _m: &ControllerStatus) {}
}

/// A sink that keeps nothing.
pub struct NoSink;
impl MessageSink for NoSink {}

/// The rotor task's port in one process: the analyser and the controller answer each
/// revolution at once, so a command is either queued or will never come.
struct InProcessPort<'a> {
    case: &'a Case,
    controller: Controller,
    rec: &'a mut MessageRecord,
    sink: &'a mut dyn MessageSink,
    progress: &'a mut dyn FnMut(&RevolutionRecord),
    commands: VecDeque<FlapCommand>,
}

impl RotorPort for InProcessPort<'_> {
    fn publish(&mut self, rev: &Revolution) -> Result<(), String> {
        if crate::interrupt::received().is_some() {
            return Err(crate::interrupt::STATUS.into());
        }
        let (sink, rec) = (&mut *self.sink, &mut *self.rec);
        sink.revolution(&rev.result, &rev.samples);
        sink.trim(&rev.trim);
        sink.tf(&rev.tf);
        sink.samples(&rev.samples);
        rec.on_trim(&rev.trim);
        rec.on_samples(&rev.samples);
        let harmonics = hub_analyzer::analyze(&rev.samples, &self.case.analyzer).map_err(|e| {
            format!(
                "hub_analyzer rejected revolution {}: {e}",
                rev.result.revolution
            )
        })?;
        sink.harmonics(&harmonics);
        rec.on_harmonics(&harmonics);
        let (cmd, status) = self
            .controller
            .on_harmonics(&harmonics)
            .map_err(|e| format!("acf_controller: {e}"))?;
        sink.status(&status);
        sink.command(&cmd);
        rec.on_status(&status);
        rec.on_command(&cmd);
        if let Some(r) = rec.history().last() {
            (self.progress)(r);
        }
        self.commands.push_back(cmd);
        Ok(())
    }

    fn receive(&mut self, _timeout_s: f64) -> Result<Option<FlapCommand>, String> {
        Ok(self.commands.pop_front())
    }

    fn log(&mut self, level: Level, msg: &str) {
        // As the node's log would show it; progress lines are the progress display's.
        if level != Level::Info {
            eprintln!("rotor_sim: {msg}");
        }
    }

    fn source(&self) -> String {
        // The topic it stands for, so a stop reads the same as over DDS.
        "/acf/flap_command".into()
    }
}

/// Run the closed loop of `case` in this process. `progress` is called after every
/// revolution. Never panics on a diverging model: the record keeps what came before
/// and says why it stopped.
pub fn run_closed_loop(case: &Case, progress: &mut dyn FnMut(&RevolutionRecord)) -> MessageRecord {
    run_closed_loop_into(case, progress, &mut NoSink)
}

/// As [`run_closed_loop`], also handing every message to `sink`.
pub fn run_closed_loop_into(
    case: &Case,
    progress: &mut dyn FnMut(&RevolutionRecord),
    sink: &mut dyn MessageSink,
) -> MessageRecord {
    let mut rec = MessageRecord::new(case.controller.w_z);
    rec.declared_limits = Some(case.run.declared_limits.clone());
    let mut task = match RotorTask::new(case.rotor.clone(), case.scaling, case.run.clone()) {
        Ok(t) => t,
        Err(e) => {
            rec.error = Some(e);
            return rec;
        }
    };
    let controller = match Controller::new(case.controller.clone()) {
        Ok(c) => c,
        Err(e) => {
            rec.error = Some(e.to_string());
            return rec;
        }
    };
    let mut port = InProcessPort {
        case,
        controller,
        rec: &mut rec,
        sink,
        progress,
        commands: VecDeque::new(),
    };
    let end = task.run(&mut port);
    match end {
        Ok(Finish::Hold { .. }) => {
            rec.error = rec.held_unconverged(case.controller.max_steps);
        }
        Ok(Finish::MaxRevolutions) => {
            rec.error = rec.stopped_before_hold(case.run.max_revolutions);
        }
        Err(e) => rec.error = Some(e.to_string()),
    }
    rec
}

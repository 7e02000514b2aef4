//! The closed loop in one process: rotor_sim -> hub_analyzer -> acf_controller ->
//! rotor_sim, revolution by revolution, through the same messages and the same library
//! calls the ROS 2 nodes make (DESIGN.md section 3, lockstep protocol).

use crate::case::Case;
use crate::record::{MessageRecord, RevolutionRecord};
use acf_controller::Controller;
use acf_msgs::{ControllerStatus, FlapCommand, HubHarmonics, RevolutionSamples, TrimState};
use rotor_sim::lockstep::{check_command, CommandCheck};
use rotor_sim::messages::{revolution_samples, trim_state};
use rotor_sim::rotor::Rotor;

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
    let mut rotor = match Rotor::new(case.rotor.clone()) {
        Ok(r) => r,
        Err(e) => {
            rec.error = Some(e);
            return rec;
        }
    };
    let mut controller = match Controller::new(case.controller.clone()) {
        Ok(c) => c,
        Err(e) => {
            rec.error = Some(e.to_string());
            return rec;
        }
    };
    let mut finished = false;
    for _ in 0..case.run.max_revolutions {
        let res = match rotor.run_revolution() {
            Ok(r) => r,
            Err(e) => {
                rec.error = Some(e.to_string());
                break;
            }
        };
        let samples = revolution_samples(&res, &case.scaling, res.wake_residual);
        let trim = trim_state(&res, &case.scaling);
        sink.revolution(&res, &samples);
        sink.trim(&trim);
        sink.tf(&rotor_sim::messages::trim_tf(&res, &case.scaling));
        sink.samples(&samples);
        rec.on_trim(&trim);
        rec.on_samples(&samples);
        let harmonics = match hub_analyzer::analyze(&samples, &case.analyzer) {
            Ok(h) => h,
            Err(e) => {
                rec.error = Some(format!(
                    "hub_analyzer rejected revolution {}: {e}",
                    res.revolution
                ));
                break;
            }
        };
        sink.harmonics(&harmonics);
        rec.on_harmonics(&harmonics);
        let (cmd, status) = match controller.on_harmonics(&harmonics) {
            Ok(x) => x,
            Err(e) => {
                rec.error = Some(format!("acf_controller: {e}"));
                break;
            }
        };
        sink.status(&status);
        sink.command(&cmd);
        rec.on_status(&status);
        rec.on_command(&cmd);
        if let Some(r) = rec.history().last() {
            progress(r);
        }
        let flap = match check_command(&cmd, rotor.revolution()) {
            CommandCheck::Accept(f) => f,
            other => {
                rec.error = Some(format!(
                    "lockstep: the controller's command was refused: {other:?}"
                ));
                break;
            }
        };
        rotor.set_flap(flap);
        if cmd.mode == "hold" && case.run.stop_on_hold {
            finished = true;
            break;
        }
    }
    if rec.error.is_none() && !finished {
        let phase = rec
            .last_status()
            .map(|s| s.phase.clone())
            .unwrap_or_default();
        rec.error = Some(format!(
            "stopped after run.max_revolutions = {} revolutions before the controller converged (phase {phase})",
            case.run.max_revolutions
        ));
    }
    rec
}

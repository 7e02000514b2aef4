//! The rotor task: the rotor model flown revolution by revolution under the lockstep
//! protocol (README, "Topics"; docs/architecture.md, "The lockstep, per revolution k"), the one loop behind the rotor_sim node, the
//! in-process run (`acf run --in-process`) and the sweep's units.
//!
//! Input: a FlapCommand per revolution (or the open-loop schedule of the parameters);
//! output: each revolution's messages. How they travel is a [`RotorPort`]'s business:
//! DDS topics in the node, direct library calls in one process. The rules live here,
//! once: a command is flown only for the next revolution, a stale, early or malformed
//! one is logged and ignored, none within `lockstep.timeout_s` stops the run, `hold`
//! ends it (with `lockstep.stop_on_hold`), and `run.realtime` paces revolutions at
//! wall-clock speed.

use crate::lockstep::{check_command, CommandCheck};
use crate::messages::{revolution_samples, trim_state, trim_tf};
use crate::params::RunSettings;
use acf_msgs::std_types::{Clock, TFMessage};
use acf_msgs::{FlapCommand, RevolutionSamples, Time, TrimState};
use rotor_sim::config::RotorConfig;
use rotor_sim::rotor::{RevolutionResult, Rotor, SimError};
use rotor_sim::scaling::Scaling;
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Severity of a task's log line (the node maps it onto /rosout).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Progress.
    Info,
    /// A command ignored.
    Warn,
    /// A command rejected, or why the run stopped.
    Error,
}

/// One revolution flown: the model's result and the messages built from it (SI).
#[derive(Clone, Debug)]
pub struct Revolution {
    /// The model's result, nondimensional.
    pub result: RevolutionResult,
    /// rotor/revolution.
    pub samples: RevolutionSamples,
    /// rotor/trim.
    pub trim: TrimState,
    /// /tf: the trim attitude.
    pub tf: TFMessage,
    /// /clock at the end of the revolution.
    pub clock: Clock,
}

/// How the task's messages travel.
pub trait RotorPort {
    /// Hand on a flown revolution (the node publishes it; the in-process loop passes it
    /// to the analyser and the controller). An error stops the run.
    fn publish(&mut self, rev: &Revolution) -> Result<(), String>;
    /// The next FlapCommand that arrived, waiting at most `timeout_s`; `Ok(None)` when
    /// none came in time.
    fn receive(&mut self, timeout_s: f64) -> Result<Option<FlapCommand>, String>;
    /// A log line.
    fn log(&mut self, level: Level, msg: &str);
    /// Where commands come from, for messages (the node: its flap_command topic).
    fn source(&self) -> String {
        "the flap command channel".into()
    }
    /// The lockstep timeout in force, s: a live parameter change takes effect at the
    /// revolution boundary.
    fn timeout_s(&mut self, current: f64) -> f64 {
        current
    }
    /// Wait until `due` (`run.realtime`'s pacing); the node publishes its live view
    /// meanwhile.
    fn wait_until(&mut self, due: Instant) {
        if let Some(d) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(d);
        }
    }
}

/// How a run ended normally.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finish {
    /// The controller answered `hold` after this revolution.
    Hold {
        /// Last revolution flown.
        after: u64,
    },
    /// `run.max_revolutions` flown.
    MaxRevolutions,
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskError {
    /// The model diverged or failed.
    Model(SimError),
    /// The port failed (a message could not be handed on).
    Port(String),
    /// No valid FlapCommand for `revolution` within `timeout_s`.
    NoCommand {
        /// The revolution waiting for it.
        revolution: u64,
        /// Where it was awaited (`RotorPort::source`).
        from: String,
        /// The timeout, s.
        timeout_s: f64,
        /// The last command refused while waiting (malformed, or beyond the declared
        /// limits), with why: the run's status names it.
        last_refused: Option<String>,
    },
}

impl TaskError {
    /// The node's exit code: 3 for a lockstep timeout, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            TaskError::NoCommand { .. } => 3,
            _ => 1,
        }
    }
}

impl std::fmt::Display for TaskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TaskError::Model(e) => write!(f, "{e}"),
            TaskError::Port(e) => f.write_str(e),
            TaskError::NoCommand {
                revolution,
                from,
                timeout_s,
                last_refused: None,
            } => write!(
                f,
                "no FlapCommand for revolution {revolution} on {from} within {timeout_s} s: is acf_controller running? Stopping; the bag keeps what came before"
            ),
            TaskError::NoCommand {
                revolution,
                from,
                timeout_s,
                last_refused: Some(why),
            } => write!(
                f,
                "no acceptable FlapCommand for revolution {revolution} on {from} within {timeout_s} s (the last one {why}). Stopping; the bag keeps what came before"
            ),
        }
    }
}

impl std::error::Error for TaskError {}

/// The rotor model under the lockstep protocol.
pub struct RotorTask {
    rotor: Rotor,
    scaling: Scaling,
    run: RunSettings,
}

impl RotorTask {
    /// The rotor of `cfg`; with `lockstep.enabled: false`, flying the open-loop
    /// schedule of the parameters.
    pub fn new(cfg: RotorConfig, scaling: Scaling, run: RunSettings) -> Result<Self, String> {
        let mut rotor = Rotor::new(cfg)?;
        if !run.lockstep {
            rotor.set_flap(run.open_loop_flap.clone());
        }
        Ok(RotorTask {
            rotor,
            scaling,
            run,
        })
    }

    /// The model.
    pub fn rotor(&self) -> &Rotor {
        &self.rotor
    }

    /// The run settings.
    pub fn settings(&self) -> &RunSettings {
        &self.run
    }

    /// Fly the next revolution and build its messages.
    pub fn fly(&mut self) -> Result<Revolution, SimError> {
        let result = self.rotor.run_revolution()?;
        let sc = &self.scaling;
        Ok(Revolution {
            samples: revolution_samples(&result, sc, result.wake_residual),
            trim: trim_state(&result, sc),
            tf: trim_tf(&result, sc),
            clock: Clock {
                clock: Time::from_secs(sc.time(result.t0 + 2.0 * PI)),
            },
            result,
        })
    }

    /// Offer a FlapCommand under the lockstep rules: the command for the next
    /// revolution is taken (its harmonics are flown from the next revolution, blended
    /// in) and its mode returned; any other is refused with the line to log (`from`
    /// names where it came from).
    pub fn offer(&mut self, cmd: &FlapCommand, from: &str) -> Result<String, (Level, String)> {
        let next = self.rotor.revolution();
        match check_command(cmd, next, &self.run.declared_limits) {
            CommandCheck::Accept(f) => {
                self.rotor.set_flap(f);
                Ok(cmd.mode.clone())
            }
            CommandCheck::Stale { got } => Err((
                Level::Warn,
                format!("ignored stale FlapCommand for revolution {got} on {from} (waiting for {next})"),
            )),
            CommandCheck::Early { got } => Err((
                Level::Warn,
                format!("ignored FlapCommand for future revolution {got} on {from} (waiting for {next})"),
            )),
            CommandCheck::Invalid(why) => Err((
                Level::Error,
                format!("rejected FlapCommand for revolution {next} on {from}: {why}"),
            )),
        }
    }

    /// Revolutions flown so far.
    pub fn revolutions(&self) -> u64 {
        self.rotor.revolution()
    }

    /// Wait for and take the command of the next revolution; returns its mode.
    fn await_command(
        &mut self,
        port: &mut dyn RotorPort,
        timeout_s: f64,
    ) -> Result<String, TaskError> {
        let start = Instant::now();
        let mut last_refused = None;
        loop {
            let left = (timeout_s - start.elapsed().as_secs_f64()).max(0.0);
            let cmd = port.receive(left).map_err(TaskError::Port)?;
            match cmd {
                Some(cmd) => match self.offer(&cmd, &port.source()) {
                    Ok(mode) => return Ok(mode),
                    Err((level, line)) => {
                        if level == Level::Error {
                            last_refused = line
                                .split_once(": ")
                                .map(|(_, why)| format!("was refused: {why}"));
                        }
                        port.log(level, &line)
                    }
                },
                None => {
                    return Err(TaskError::NoCommand {
                        revolution: self.rotor.revolution(),
                        from: port.source(),
                        timeout_s,
                        last_refused,
                    })
                }
            }
        }
    }

    /// Fly revolutions until `hold` (with `lockstep.stop_on_hold`), or
    /// `run.max_revolutions`, or an error (the caller reports it).
    pub fn run(&mut self, port: &mut dyn RotorPort) -> Result<Finish, TaskError> {
        let rev_period = 2.0 * PI / self.scaling.omega_rad_s;
        let wall0 = Instant::now();
        let mut timeout = self.run.lockstep_timeout_s;
        let mut relaxation = self.rotor.inflow_relaxation();
        for _ in 0..self.run.max_revolutions {
            let rev = self.fly().map_err(TaskError::Model)?;
            let k = rev.result.revolution;
            port.publish(&rev).map_err(TaskError::Port)?;
            let now = self.rotor.inflow_relaxation();
            if now < relaxation {
                port.log(
                    Level::Info,
                    &format!(
                        "revolution {k}: the inflow update reversed itself undiminished twice \
                         (a period-2 cycle of the relaxed iteration): inflow relaxation {now} \
                         until the next flap command (inflow.relaxation_guard)"
                    ),
                );
            }
            relaxation = now;
            if self.run.realtime {
                port.wait_until(wall0 + Duration::from_secs_f64(rev_period * (k + 1) as f64));
            }
            timeout = port.timeout_s(timeout);
            if !self.run.lockstep {
                continue;
            }
            let mode = self.await_command(port, timeout)?;
            if mode == "hold" && self.run.stop_on_hold {
                port.log(
                    Level::Info,
                    &format!("controller holds after revolution {k}: run complete"),
                );
                return Ok(Finish::Hold { after: k });
            }
        }
        Ok(Finish::MaxRevolutions)
    }
}

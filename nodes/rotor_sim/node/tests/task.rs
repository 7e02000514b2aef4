//! The rotor task's lockstep rules (README, "Topics"; docs/architecture.md, "The lockstep, per revolution k") on a scripted port: the one
//! loop the rotor_sim node, `acf run --in-process` and the sweep share.

use acf_msgs::FlapCommand;
use rotor_sim::config::RotorConfig;
use rotor_sim::scaling::Scaling;
use rotor_sim_node::params::RunSettings;
use rotor_sim_node::task::{Finish, Level, Revolution, RotorPort, RotorTask, TaskError};
use std::collections::VecDeque;

/// A port that answers each revolution k with the commands `script(k)` and records
/// what it saw.
struct Scripted {
    script: fn(u64) -> Vec<FlapCommand>,
    queue: VecDeque<FlapCommand>,
    flown: Vec<u64>,
    logs: Vec<(Level, String)>,
    receives: usize,
}

impl RotorPort for Scripted {
    fn publish(&mut self, rev: &Revolution) -> Result<(), String> {
        let k = rev.result.revolution;
        assert_eq!(rev.samples.revolution, k);
        self.flown.push(k);
        self.queue.extend((self.script)(k));
        Ok(())
    }
    fn receive(&mut self, _timeout_s: f64) -> Result<Option<FlapCommand>, String> {
        self.receives += 1;
        Ok(self.queue.pop_front())
    }
    fn log(&mut self, level: Level, msg: &str) {
        self.logs.push((level, msg.to_string()));
    }
}

fn cmd(for_revolution: u64, mode: &str, cos: f64) -> FlapCommand {
    FlapCommand {
        for_revolution,
        mode: mode.into(),
        harmonics: vec![3],
        cos_rad: vec![cos],
        sin_rad: vec![0.0],
        ..Default::default()
    }
}

fn run(
    script: fn(u64) -> Vec<FlapCommand>,
    settings: RunSettings,
) -> (Result<Finish, TaskError>, Scripted, RotorTask) {
    let sc = Scaling {
        radius_m: 4.91,
        omega_rad_s: 44.4,
        mass_per_length_kg_m: 5.567,
        air_density_kg_m3: 1.225,
        speed_of_sound_m_s: 340.3,
    };
    let mut task = RotorTask::new(RotorConfig::default(), sc, settings).unwrap();
    let mut port = Scripted {
        script,
        queue: VecDeque::new(),
        flown: Vec::new(),
        logs: Vec::new(),
        receives: 0,
    };
    let r = task.run(&mut port);
    (r, port, task)
}

/// Stale, early and malformed commands are logged and ignored; the one for the next
/// revolution is flown; `hold` ends the run after its revolution.
#[test]
fn only_the_next_valid_command_is_flown_and_hold_ends_the_run() {
    let script: fn(u64) -> Vec<FlapCommand> = |k| {
        let bad = cmd(k + 1, "control", f64::NAN);
        match k {
            0 => vec![
                cmd(0, "control", 0.1),
                cmd(5, "control", 0.1),
                bad,
                cmd(1, "control", 0.02),
            ],
            1 => vec![cmd(2, "hold", 0.02)],
            _ => vec![],
        }
    };
    let (r, port, task) = run(script, RunSettings::default());
    assert_eq!(r, Ok(Finish::Hold { after: 1 }));
    assert_eq!(port.flown, vec![0, 1]);
    let lines: Vec<&str> = port.logs.iter().map(|(_, l)| l.as_str()).collect();
    assert!(
        lines
            .iter()
            .any(|l| l.contains("ignored stale FlapCommand for revolution 0")),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("ignored FlapCommand for future revolution 5")),
        "{lines:?}"
    );
    assert!(
        port.logs
            .iter()
            .any(|(lv, l)| *lv == Level::Error
                && l.contains("rejected FlapCommand for revolution 1")),
        "{lines:?}"
    );
    assert_eq!(task.rotor().flap().cos, vec![0.02]);
}

/// No valid command in time stops the run with the lockstep timeout's error (exit 3
/// in the node), after the revolution that was flown.
#[test]
fn a_missing_command_stops_the_run() {
    let (r, port, _) = run(
        |k| {
            if k == 0 {
                vec![cmd(0, "control", 0.0)]
            } else {
                vec![]
            }
        },
        RunSettings::default(),
    );
    let e = r.unwrap_err();
    assert_eq!(e.exit_code(), 3);
    assert!(
        e.to_string().contains("no FlapCommand for revolution 1"),
        "{e}"
    );
    assert_eq!(port.flown, vec![0]);
}

/// Open loop (`lockstep.enabled: false`): the parameters' flap schedule is flown, no
/// command is awaited, and the run ends after `run.max_revolutions`.
#[test]
fn open_loop_flies_the_schedule_without_commands() {
    let mut s = RunSettings {
        lockstep: false,
        max_revolutions: 3,
        ..Default::default()
    };
    s.open_loop_flap.harmonics = vec![2];
    s.open_loop_flap.cos = vec![0.01];
    s.open_loop_flap.sin = vec![0.0];
    let (r, port, task) = run(|k| vec![cmd(k + 1, "control", 0.2)], s);
    assert_eq!(r, Ok(Finish::MaxRevolutions));
    assert_eq!(port.flown, vec![0, 1, 2]);
    assert_eq!(port.receives, 0);
    assert_eq!(task.rotor().flap().cos, vec![0.01]);
}

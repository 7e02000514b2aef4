//! rotor_sim node: the rotor model over ROS 2. Parameters in, revolutions out, one
//! FlapCommand in before each revolution (DESIGN.md section 3). Thin: every number
//! comes from the rotor_sim library, exactly as in `acf run --in-process`.

use acf_msgs::std_types::{Clock, TFMessage, WrenchStamped};
use acf_msgs::{FlapCommand, RevolutionSamples, RotorState, Time, TrimState};
use acf_ros::ros2_client::log::LogLevel;
use acf_ros::topics::{CLOCK, FLAP_COMMAND, HUB_WRENCH, REVOLUTION, STATE, TF, TRIM};
use acf_ros::{NodeHandle, NodeSetup};
use rotor_sim::lockstep::{check_command, CommandCheck};
use rotor_sim::messages::{live_view, revolution_samples, trim_state, trim_tf};
use rotor_sim::rotor::Rotor;
use std::process::ExitCode;
use std::time::{Duration, Instant};

fn main() -> ExitCode {
    let decls = rotor_sim::params::declarations();
    let setup = match NodeSetup::from_env("rotor_sim", &decls) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("rotor_sim: {e}");
            return ExitCode::from(2);
        }
    };
    let (cfg, scaling, run) = match rotor_sim::params::from_resolved(&setup.params) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("rotor_sim: {e}");
            return ExitCode::from(2);
        }
    };
    match serve(&setup, cfg, scaling, run) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, msg)) => {
            eprintln!("rotor_sim: {msg}");
            ExitCode::from(code)
        }
    }
}

type Fail = (u8, String);

fn serve(
    setup: &NodeSetup,
    cfg: rotor_sim::config::RotorConfig,
    scaling: rotor_sim::scaling::Scaling,
    run: rotor_sim::params::RunSettings,
) -> Result<(), Fail> {
    let f1 = |e: String| (1u8, e);
    let mut h = NodeHandle::new(setup, &["lockstep.timeout_s"]).map_err(f1)?;
    let t_rev = setup.topic(&REVOLUTION);
    let t_cmd = setup.topic(&FLAP_COMMAND);
    let pub_rev = h
        .publisher::<RevolutionSamples>(&t_rev, &REVOLUTION)
        .map_err(f1)?;
    let pub_trim = h
        .publisher::<TrimState>(&setup.topic(&TRIM), &TRIM)
        .map_err(f1)?;
    let pub_state = h
        .publisher::<RotorState>(&setup.topic(&STATE), &STATE)
        .map_err(f1)?;
    let pub_wrench = h
        .publisher::<WrenchStamped>(&setup.topic(&HUB_WRENCH), &HUB_WRENCH)
        .map_err(f1)?;
    let pub_clock = h
        .publisher::<Clock>(&setup.topic(&CLOCK), &CLOCK)
        .map_err(f1)?;
    let pub_tf = h
        .publisher::<TFMessage>(&setup.topic(&TF), &TF)
        .map_err(f1)?;
    let sub_cmd = h
        .subscription::<FlapCommand>(&t_cmd, &FLAP_COMMAND)
        .map_err(f1)?;
    h.spin().map_err(f1)?;
    let mut timeout = run.lockstep_timeout_s;

    // Revolution 0 is published only once the analyser listens: with a volatile late
    // joiner the lockstep would otherwise start without it.
    let start = Instant::now();
    while pub_rev.get_subscription_count(&h.node) == 0 {
        if start.elapsed().as_secs_f64() > timeout {
            return Err((
                3,
                format!("no subscriber on {t_rev} within {timeout} s: is hub_analyzer running?"),
            ));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut rotor = Rotor::new(cfg).map_err(f1)?;
    if !run.lockstep {
        rotor.set_flap(run.open_loop_flap.clone());
    }
    h.log(
        LogLevel::Info,
        &format!(
            "running: lockstep {}, up to {} revolutions",
            run.lockstep, run.max_revolutions
        ),
    );
    let rev_period = 2.0 * std::f64::consts::PI / scaling.omega_rad_s;
    let wall0 = Instant::now();
    for _ in 0..run.max_revolutions {
        let k = rotor.revolution();
        let res = match rotor.run_revolution() {
            Ok(r) => r,
            Err(e) => {
                h.log(LogLevel::Error, &e.to_string());
                linger();
                return Err((1, e.to_string()));
            }
        };
        let samples = revolution_samples(&res, &scaling, res.wake_residual);
        if run.publish_state {
            for (st, w, c) in live_view(&res, &samples, &scaling, run.state_decimation) {
                // Live view only: a dropped sample is fine, so errors are not fatal.
                let _ = pub_state.publish(st);
                let _ = pub_wrench.publish(w);
                let _ = pub_clock.publish(c);
            }
        }
        let trim = trim_state(&res, &scaling);
        let _ = pub_tf.publish(trim_tf(&res, &scaling));
        pub_trim
            .publish(trim)
            .map_err(|e| (1, format!("cannot publish TrimState({k}): {e:?}")))?;
        pub_rev
            .publish(samples)
            .map_err(|e| (1, format!("cannot publish RevolutionSamples({k}): {e:?}")))?;
        let _ = pub_clock.publish(Clock {
            clock: Time::from_secs(scaling.time(res.t0 + 2.0 * std::f64::consts::PI)),
        });
        if run.realtime {
            let due = wall0 + Duration::from_secs_f64(rev_period * (k + 1) as f64);
            if let Some(d) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(d);
            }
        }
        while let Ok(c) = h.changes.try_recv() {
            if c.name == "lockstep.timeout_s" {
                if let acf_common::ParamValue::Double(v) = c.value {
                    timeout = v;
                }
            }
        }
        if !run.lockstep {
            continue;
        }
        let next = k + 1;
        let cmd = wait_command(&h, &sub_cmd, next, timeout, &t_cmd)?;
        let hold = cmd.1 == "hold";
        rotor.set_flap(cmd.0);
        if hold && run.stop_on_hold {
            h.log(
                LogLevel::Info,
                &format!("controller holds after revolution {k}: run complete"),
            );
            break;
        }
    }
    linger();
    Ok(())
}

/// Give reliable writers time to deliver the last samples before the process exits.
fn linger() {
    std::thread::sleep(Duration::from_millis(500));
}

/// Wait for the FlapCommand of revolution `next`; stale, early and malformed commands
/// are logged and ignored; none within the timeout stops the run.
fn wait_command(
    h: &NodeHandle,
    sub: &acf_ros::ros2_client::Subscription<FlapCommand>,
    next: u64,
    timeout: f64,
    topic: &str,
) -> Result<(rotor_sim::flap::FlapHarmonics, String), Fail> {
    let start = Instant::now();
    loop {
        match sub.take() {
            Ok(Some((cmd, _info))) => match check_command(&cmd, next) {
                CommandCheck::Accept(f) => return Ok((f, cmd.mode)),
                CommandCheck::Stale { got } => h.log(
                    LogLevel::Warn,
                    &format!("ignored stale FlapCommand for revolution {got} on {topic} (waiting for {next})"),
                ),
                CommandCheck::Early { got } => h.log(
                    LogLevel::Warn,
                    &format!("ignored FlapCommand for future revolution {got} on {topic} (waiting for {next})"),
                ),
                CommandCheck::Invalid(why) => {
                    h.log(LogLevel::Error, &format!("rejected FlapCommand for revolution {next} on {topic}: {why}"))
                }
            },
            Ok(None) => {
                if start.elapsed().as_secs_f64() > timeout {
                    let msg = format!(
                        "no FlapCommand for revolution {next} on {topic} within {timeout} s: is acf_controller running? Stopping; the bag keeps what came before"
                    );
                    h.log(LogLevel::Error, &msg);
                    linger();
                    return Err((3, msg));
                }
                std::thread::sleep(Duration::from_micros(500));
            }
            Err(e) => h.log(LogLevel::Warn, &format!("undecodable FlapCommand on {topic}: {e:?}")),
        }
    }
}

//! Fault injection for the lockstep: a foreign node that answers every revolution
//! before the controller can, with malformed FlapCommands (NaN amplitude, wrong
//! harmonic count, stale revolution, 20,000 zero harmonics), a valid but foreign one
//! (0.9 rad, far beyond the controller's limits), a foreign `hold`, and forged
//! HubHarmonics (revolution 1e12, and the real loads times 3), to show the loop takes
//! none of them and goes on to the same result. A loop it cannot hear (DDS Security)
//! gets the same sent blind.

use acf_msgs::{FlapCommand, HubHarmonics, RevolutionSamples};
use acf_ros::ros2_client::{NodeName, NodeOptions};
use acf_ros::topics::{FLAP_COMMAND, HUB_HARMONICS, REVOLUTION};
use std::time::{Duration, Instant};

/// The commands sent for revolution `next`: a rogue 0.9 rad command, a `hold`, and
/// four malformed ones (NaN, wrong count, stale, 20,000 harmonics).
pub fn bad_commands(next: u64) -> Vec<FlapCommand> {
    let base = FlapCommand {
        for_revolution: next,
        mode: "control".into(),
        harmonics: vec![2, 3, 4, 5],
        cos_rad: vec![0.01; 4],
        sin_rad: vec![0.01; 4],
        ..Default::default()
    };
    let mut nan = base.clone();
    nan.cos_rad[1] = f64::NAN;
    let mut count = base.clone();
    count.sin_rad.pop();
    let mut stale = base.clone();
    stale.for_revolution = next.saturating_sub(1);
    // Well formed, for the right revolution, but not the loop's controller's.
    let mut rogue = base.clone();
    rogue.cos_rad = vec![0.9; 4];
    rogue.sin_rad = vec![0.0; 4];
    // Zero amplitude on 20,000 harmonics: once flown, now refused (above 50/rev, and
    // not the controller's declared harmonics).
    let mut many = base.clone();
    many.harmonics = (1..=20_000).collect();
    many.cos_rad = vec![0.0; 20_000];
    many.sin_rad = vec![0.0; 20_000];
    let mut hold = base;
    hold.mode = "hold".into();
    hold.cos_rad = vec![0.0; 4];
    hold.sin_rad = vec![0.0; 4];
    vec![rogue, hold, nan, count, stale, many]
}

/// Forged HubHarmonics for revolution `s`: one far ahead (revolution 1e12), one with
/// the real loads of `s` times 3.
pub fn forged_harmonics(s: &RevolutionSamples) -> Vec<HubHarmonics> {
    let Ok(real) = hub_analyzer::analyze(s, &hub_analyzer::AnalyzerParams::default()) else {
        return Vec::new();
    };
    let mut ahead = real.clone();
    ahead.revolution = 1_000_000_000_000;
    let mut tripled = real;
    for v in tripled.hub_cos.iter_mut().chain(tripled.hub_sin.iter_mut()) {
        *v *= 3.0;
    }
    vec![ahead, tripled]
}

/// What a fault run did.
#[derive(Debug, Default)]
pub struct FaultReport {
    /// Messages published.
    pub sent: u64,
    /// RevolutionSamples heard from the loop.
    pub heard: u64,
    /// Of `sent`, those sent blind (no revolution heard): guesses of the next one.
    pub blind: u64,
    /// Writers DDS Security refused to create, with the reason.
    pub refused_writers: Vec<String>,
}

/// Commands sent blind in one pass, for revolutions `0..BLIND_WINDOW` of a loop this
/// node cannot hear (DDS Security keeps the revolutions from it).
const BLIND_WINDOW: u64 = 400;

/// Publish bad commands for every revolution seen, for `seconds`; when nothing is heard
/// (a secured loop), the same six commands and two zero HubHarmonics (one for
/// revolution 1e12) for each revolution number in turn.
/// The participant is secured with `enclave` when ROS_SECURITY_ENABLE says so (a peer
/// with valid certificates but not the controller's permissions).
pub fn run(seconds: f64, enclave: Option<&str>) -> Result<FaultReport, String> {
    let ctx = acf_ros::node::context_in(enclave)?;
    let mut node = ctx
        .new_node(
            NodeName::new("/", "acf_fault").map_err(|e| format!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| format!("{e:?}"))?;
    let mut report = FaultReport::default();
    let mut refused = |topic: &str, e: String| {
        report.refused_writers.push(format!("{topic}: {e}"));
    };
    let publ =
        acf_ros::node::publisher::<FlapCommand>(&mut node, "/acf/flap_command", &FLAP_COMMAND)
            .map_err(|e| refused("/acf/flap_command", e))
            .ok();
    let publ_hh =
        acf_ros::node::publisher::<HubHarmonics>(&mut node, "/rotor/hub_harmonics", &HUB_HARMONICS)
            .map_err(|e| refused("/rotor/hub_harmonics", e))
            .ok();
    let sub = acf_ros::node::subscription::<RevolutionSamples>(
        &mut node,
        "/rotor/revolution",
        &REVOLUTION,
    )?;
    let spinner = node.spinner().map_err(|e| format!("{e:?}"))?;
    std::thread::spawn(move || {
        let _ = futures::executor::block_on(spinner.spin());
    });
    let start = Instant::now();
    let mut guess = 0u64;
    while start.elapsed().as_secs_f64() < seconds {
        match sub.take() {
            Ok(Some((s, _))) => {
                report.heard += 1;
                if let Some(p) = &publ {
                    for c in bad_commands(s.revolution + 1) {
                        p.publish(c).map_err(|e| format!("{e:?}"))?;
                        report.sent += 1;
                    }
                }
                if let Some(p) = &publ_hh {
                    for h in forged_harmonics(&s) {
                        p.publish(h).map_err(|e| format!("{e:?}"))?;
                        report.sent += 1;
                    }
                }
            }
            _ if report.heard == 0 && start.elapsed() > Duration::from_secs(1) => {
                if let Some(p) = &publ {
                    // The 320 KB one of 20,000 harmonics for every 100th guess only, so
                    // the flood stays within what loopback carries.
                    for c in bad_commands(guess)
                        .into_iter()
                        .filter(|c| c.harmonics.len() < 100 || guess % 100 == 0)
                    {
                        p.publish(c).map_err(|e| format!("{e:?}"))?;
                        report.sent += 1;
                        report.blind += 1;
                    }
                }
                if let Some(p) = &publ_hh {
                    // No real loads to copy: zero harmonics, for the guessed revolution
                    // and for revolution 1e12.
                    for revolution in [guess, 1_000_000_000_000] {
                        let h = HubHarmonics {
                            revolution,
                            blades: 4,
                            ..Default::default()
                        };
                        p.publish(h).map_err(|e| format!("{e:?}"))?;
                        report.sent += 1;
                        report.blind += 1;
                    }
                }
                guess = (guess + 1) % BLIND_WINDOW;
                std::thread::sleep(Duration::from_micros(500));
            }
            _ => std::thread::sleep(Duration::from_millis(1)),
        }
    }
    Ok(report)
}

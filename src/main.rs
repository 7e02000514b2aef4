//! `acf`: the acf-rotor launcher.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "acf",
    version,
    about = "acf-rotor: active trailing-edge flap rotor, closed loop"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a flight case: trim, baseline, then the controller to convergence.
    Run(cmd::run::Flags),
    /// Fault injection: a foreign node that sends malformed FlapCommands (NaN, wrong
    /// harmonic count, stale) for every revolution it sees, to test the lockstep.
    Fault(cmd::fault::Flags),
    /// Recompute the harmonics of a bag, check them bit for bit, and write the report
    /// with the paper's figures (SVG and PNG).
    Report(cmd::report::Flags),
    /// Rotating blade frequencies (per rev) and kinds, and a fan plot 0-120% rotor speed.
    Modes(cmd::modes::Flags),
    /// The RFA of the case's airfoil and flap (eq. 8): poles, fit error per Mach number,
    /// and the exact vs fitted frequency response of one generalized motion, with plots.
    Aero(cmd::aero::Flags),
    /// The free wake of a flight case (paper section 2), trimmed without flap control:
    /// inflow over the disk, tip-vortex top and side views, blade-vortex miss distance
    /// and the tip lift against uniform inflow, as plots, wake.json and a table.
    Wake(cmd::wake::Flags),
    /// The correlation study's phase sweeps (paper section 6.2, eq. 21): open loop,
    /// delta = delta_f cos(i psi + phi) per flap harmonic i and phase phi, for each aero
    /// model and flap correction C_f, on the wind-tunnel-trimmed rotor; the root flap
    /// bending at i/rev against phi and the baseline, the superposition fit, plots,
    /// sweep.json and a bag. Over DDS by default: each unit (model, C_f, i) runs as
    /// rotor_sim and hub_analyzer nodes in its own namespace /sweep/<unit>.
    Sweep(cmd::sweep::Flags),
    /// The paper's headline cases run and set beside its claims: paper.md, paper.json, plots.
    Paper(cmd::paper::Flags),
    /// Inspect bags.
    Bag {
        #[command(subcommand)]
        cmd: cmd::bag::BagCmd,
    },
    /// DDS Security keystores for `acf run --secure` (SROS2 layout).
    Keystore {
        #[command(subcommand)]
        cmd: cmd::keystore::KeystoreCmd,
    },
    /// Run a command in a fresh private network namespace (loopback only), where a
    /// bag player, a recorder, nodes and ROS 2 peers started together can meet.
    Netns(cmd::netns::Flags),
    /// Validate or show params files.
    Params {
        #[command(subcommand)]
        cmd: cmd::params::ParamsCmd,
    },
}

fn main() -> ExitCode {
    match Cli::parse().cmd {
        Cmd::Run(flags) => cmd::run::run(flags),
        Cmd::Fault(flags) => cmd::fault::run(flags),
        Cmd::Report(flags) => cmd::report::run(flags),
        Cmd::Modes(flags) => cmd::modes::run(flags),
        Cmd::Aero(flags) => cmd::aero::run(flags),
        Cmd::Wake(flags) => cmd::wake::run(flags),
        Cmd::Sweep(flags) => cmd::sweep::run(flags),
        Cmd::Paper(flags) => cmd::paper::run(flags),
        Cmd::Bag { cmd } => cmd::bag::run(cmd),
        Cmd::Keystore { cmd } => cmd::keystore::run(cmd),
        Cmd::Netns(flags) => cmd::netns::run(flags),
        Cmd::Params { cmd } => cmd::params::run(cmd),
    }
}

//! `acf fault`: the foreign node that sends malformed FlapCommands.

use clap::Args;
use std::process::ExitCode;

/// Flags of `acf fault`.
#[derive(Args)]
pub struct Flags {
    /// How long to run, s.
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
}

/// Send malformed commands for `seconds`; exit 1 if the node could not run.
pub fn run(a: Flags) -> ExitCode {
    match acf::fault::run(a.seconds) {
        Ok(n) => {
            println!("acf fault: sent {n} malformed FlapCommands");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf fault: {e}");
            ExitCode::from(1)
        }
    }
}

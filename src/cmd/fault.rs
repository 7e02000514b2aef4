//! `acf fault`: the foreign node that sends malformed FlapCommands.

use clap::Args;
use std::process::ExitCode;

/// Flags of `acf fault`.
#[derive(Args)]
pub struct Flags {
    /// How long to run, s.
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
    /// The SROS2 enclave to use when ROS_SECURITY_ENABLE=true (with
    /// ROS_SECURITY_KEYSTORE): a peer with valid certificates, e.g. /acf/observer, whose
    /// permissions do not let it write the loop's topics.
    #[arg(long)]
    enclave: Option<String>,
}

/// Send malformed commands for `seconds`; exit 1 if the node could not run.
pub fn run(a: Flags) -> ExitCode {
    match acf::fault::run(a.seconds, a.enclave.as_deref()) {
        Ok(r) => {
            println!(
                "acf fault: heard {} revolutions; sent {} rogue messages ({} blind)",
                r.heard, r.sent, r.blind
            );
            for w in &r.refused_writers {
                println!("acf fault: writer refused: {w}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf fault: {e}");
            ExitCode::from(1)
        }
    }
}

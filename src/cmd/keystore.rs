//! `acf keystore create DIR`: the loop's SROS2-layout keystore (acf::keystore).

use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;

/// Subcommands of `acf keystore`.
#[derive(Subcommand)]
pub enum KeystoreCmd {
    /// Create a keystore: one CA, the signed governance, and an enclave (key,
    /// certificate, signed permissions) for each of /acf/rotor_sim, /acf/hub_analyzer,
    /// /acf/acf_controller, /acf/recorder and /acf/observer. Use it with
    /// `acf run --secure --keystore DIR`, or with ROS_SECURITY_KEYSTORE=DIR for a peer.
    Create {
        /// Directory to create (must not hold a keystore).
        dir: PathBuf,
    },
}

/// Run a keystore subcommand; exit 1 on failure.
pub fn run(c: KeystoreCmd) -> ExitCode {
    match c {
        KeystoreCmd::Create { dir } => match acf::keystore::create(&dir) {
            Ok(()) => {
                println!(
                    "acf keystore: created {} with enclaves {}",
                    dir.display(),
                    acf::keystore::ENCLAVES.join(", ")
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("acf keystore: {e}");
                ExitCode::from(1)
            }
        },
    }
}

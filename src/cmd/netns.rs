//! `acf netns -- COMMAND [ARGS...]`: a command in a fresh private network namespace
//! (only loopback, with the multicast route DDS discovery needs; README, "Network
//! namespace"), so that a bag played, a recorder, an rclpy peer and nodes started by
//! hand can meet without a packet leaving the machine. SIGINT and SIGTERM are passed on
//! to the command; its exit code is acf's.

use std::ffi::OsString;
use std::process::ExitCode;

/// `acf netns` flags.
#[derive(clap::Args)]
pub struct Flags {
    /// The command and its arguments (after `--`), e.g. `sh -c 'a & b; wait'`.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, required = true)]
    command: Vec<OsString>,
}

/// Run the command in the namespace and wait for it.
pub fn run(f: Flags) -> ExitCode {
    let (program, args) = match f.command.split_first() {
        Some(x) => x,
        None => {
            eprintln!("acf netns: no command given (acf netns -- COMMAND [ARGS...])");
            return ExitCode::from(2);
        }
    };
    let mut child = match acf_ros::netns::command(program.clone(), args).spawn() {
        Ok(c) => c,
        Err(e) => {
            eprintln!(
                "acf netns: cannot start `unshare -rn` for the private network namespace (util-linux and iproute2 needed): {e}"
            );
            return ExitCode::from(1);
        }
    };
    acf::interrupt::forward_to(child.id());
    acf::interrupt::catch();
    match child.wait() {
        Ok(st) => {
            use std::os::unix::process::ExitStatusExt;
            let code = st.code().or(st.signal().map(|s| 128 + s)).unwrap_or(1);
            ExitCode::from(code.clamp(0, 255) as u8)
        }
        Err(e) => {
            eprintln!("acf netns: waiting for {}: {e}", program.to_string_lossy());
            ExitCode::from(1)
        }
    }
}

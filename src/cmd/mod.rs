//! The subcommands of `acf`, one module each: the flags of the subcommand, the call
//! into the library, what is printed and the exit code.

pub mod aero;
pub mod bag;
pub mod fault;
pub mod keystore;
pub mod modes;
pub mod netns;
pub mod paper;
pub mod params;
pub mod report;
pub mod run;
pub mod sweep;
pub mod wake;

use acf::case::NODES;
use acf_common::{parse_override, ParamValue};
use std::path::PathBuf;
use std::process::ExitCode;

/// The -p NODE:NAME:=VALUE overrides, each node checked against the launched ones.
pub fn parse_overrides(args: &[String]) -> Result<Vec<(String, String, ParamValue)>, String> {
    let mut out = Vec::new();
    for a in args {
        let (node, rest) = a
            .split_once(':')
            .ok_or_else(|| format!("-p needs NODE:NAME:=VALUE, got '{a}'"))?;
        if !NODES.contains(&node) {
            return Err(format!(
                "-p {a}: unknown node '{node}' (nodes: {})",
                NODES.join(", ")
            ));
        }
        let (name, value) = parse_override(rest).map_err(|e| format!("-p {a}: {e}"))?;
        out.push((node.to_string(), name, value));
    }
    Ok(out)
}

/// Run this command again inside a private network namespace: the exit code of that
/// run, or None when this process already is the one inside (or the one to go on).
pub fn reexec_in_netns(cmd: &str) -> Option<ExitCode> {
    // `unshare` execs the shell that execs this program again, so the child is the
    // inner process itself: SIGINT and SIGTERM here go on to it, and this one waits
    // for it to finish its outputs.
    let forward = |pid: u32| {
        acf::interrupt::forward_to(pid);
        acf::interrupt::catch();
    };
    match acf_ros::netns::reexec_current_with(forward) {
        Ok(Some(code)) => Some(ExitCode::from(code.clamp(0, 255) as u8)),
        Ok(None) => None,
        Err(e) => {
            eprintln!("{cmd}: {e}");
            Some(ExitCode::from(1))
        }
    }
}

/// A table (and the plot files) or the JSON of a command that writes plots; exit 1
/// with the error named after `cmd`.
pub fn print_table_or_json(
    cmd: &str,
    result: Result<(String, serde_json::Value, Vec<PathBuf>), String>,
    json: bool,
) -> ExitCode {
    match result {
        Ok((table, value, files)) => {
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).unwrap_or_default()
                );
            } else {
                print!("{table}");
                for f in files {
                    println!("plot: {}", f.display());
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{cmd}: {e}");
            ExitCode::from(1)
        }
    }
}

/// A params file's error on stderr, exit 2 (as every command that loads one).
pub fn invalid_params(e: impl std::fmt::Display) -> ExitCode {
    eprintln!("{e}");
    ExitCode::from(2)
}

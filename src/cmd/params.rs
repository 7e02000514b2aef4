//! `acf params check|show FILE`: a params file validated or resolved without running.

use super::invalid_params;
use acf::case::{load_case, NODES};
use clap::Subcommand;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The `acf params` subcommands.
#[derive(Subcommand)]
pub enum ParamsCmd {
    /// Validate a params file against every node's declarations without running.
    Check { file: PathBuf },
    /// Print the resolved parameters (file values and defaults) of every node.
    Show { file: PathBuf },
}

/// Run one `acf params` subcommand.
pub fn run(cmd: ParamsCmd) -> ExitCode {
    match cmd {
        ParamsCmd::Check { file } => check(&file),
        ParamsCmd::Show { file } => show(&file),
    }
}

/// "FILE: ok", or its errors and exit 2.
fn check(file: &Path) -> ExitCode {
    match load_case(file, &[]) {
        Ok(_) => {
            println!("{}: ok", file.display());
            ExitCode::SUCCESS
        }
        Err(e) => invalid_params(e),
    }
}

/// Every node's parameters with their values, descriptions and origins.
fn show(file: &Path) -> ExitCode {
    match load_case(file, &[]) {
        Ok(case) => {
            for (node, r) in NODES.iter().zip(&case.resolved) {
                println!("{node}:");
                for p in r.iter() {
                    println!(
                        "  {:<34} = {:<24} # {} [{}]",
                        p.decl.name,
                        p.value.to_string(),
                        p.decl.description,
                        p.origin
                    );
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => invalid_params(e),
    }
}

//! `acf wake PARAMS`: the free wake of a flight case.

use super::{invalid_params, parse_overrides, print_table_or_json};
use acf::case::load_case;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf wake`.
#[derive(Args)]
pub struct Flags {
    /// Params file (any inflow.model: the wake is run as free_wake).
    params: PathBuf,
    /// Override a parameter: NODE:NAME:=VALUE.
    #[arg(short = 'p', long = "param")]
    params_override: Vec<String>,
    /// Print JSON (the contents of wake.json).
    #[arg(long)]
    json: bool,
    /// No progress display.
    #[arg(long)]
    quiet: bool,
    /// Where to write the plots and wake.json (default bags/<case>-wake).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The wake table or JSON; exit 2 on bad parameters, 1 if the wake failed.
pub fn run(a: Flags) -> ExitCode {
    let overrides = match parse_overrides(&a.params_override) {
        Ok(o) => o,
        Err(e) => return invalid_params(e),
    };
    match load_case(&a.params, &overrides) {
        Ok(case) => {
            let out = a
                .out
                .unwrap_or_else(|| PathBuf::from("bags").join(format!("{}-wake", case.name)));
            print_table_or_json("acf wake", acf::wake::run(&case, &out, a.quiet), a.json)
        }
        Err(e) => invalid_params(e),
    }
}

//! `acf modes PARAMS`: the blade's rotating frequencies and fan plot.

use super::{invalid_params, print_table_or_json};
use acf::case::load_case;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf modes`.
#[derive(Args)]
pub struct Flags {
    /// Params file.
    params: PathBuf,
    /// Print JSON: {"modes": [{"kind", "index", "frequency_per_rev"}, ...]}.
    #[arg(long)]
    json: bool,
    /// Where to write fan.svg and fan.png (default bags/<case>-modes).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The modes table or JSON; exit 2 on a bad params file, 1 if the modes failed.
pub fn run(a: Flags) -> ExitCode {
    match load_case(&a.params, &[]) {
        Ok(case) => {
            let out = a
                .out
                .unwrap_or_else(|| PathBuf::from("bags").join(format!("{}-modes", case.name)));
            print_table_or_json("acf modes", acf::modes::run(&case, &out), a.json)
        }
        Err(e) => invalid_params(e),
    }
}

//! `acf aero PARAMS`: the RFA of the case's airfoil and flap.

use super::{invalid_params, print_table_or_json};
use acf::case::load_case;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf aero`.
#[derive(Args)]
pub struct Flags {
    /// Params file.
    params: PathBuf,
    /// Mach number of the frequency response.
    #[arg(long, default_value_t = 0.5)]
    mach: f64,
    /// Generalized motion: W0, W1, D0 or D1 (paper Fig. 5).
    #[arg(long, default_value = "W0")]
    motion: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Where to write the plots (default bags/<case>-aero).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The RFA table or JSON; exit 2 on a bad params file, 1 if the fit failed.
pub fn run(a: Flags) -> ExitCode {
    match load_case(&a.params, &[]) {
        Ok(case) => {
            let out = a
                .out
                .unwrap_or_else(|| PathBuf::from("bags").join(format!("{}-aero", case.name)));
            print_table_or_json(
                "acf aero",
                acf::aero::run(&case, a.mach, &a.motion, &out),
                a.json,
            )
        }
        Err(e) => invalid_params(e),
    }
}

//! `acf report BAG`: the report of a recorded run.

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf report`.
#[derive(Args)]
pub struct Flags {
    /// The run directory (rosbag2 bag).
    bag: PathBuf,
    /// Where to write (default: BAG/report).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Write the report; exit 1 if it could not be written or the recomputed harmonics
/// differ from the recorded ones (the other problems are only reported).
pub fn run(a: Flags) -> ExitCode {
    let out = a.out.unwrap_or_else(|| a.bag.join("report"));
    match acf::report::write_report(&a.bag, &out) {
        Ok((md, files, problems)) => {
            println!("report: {}", md.display());
            for f in files {
                println!("plot:   {}", f.display());
            }
            for p in &problems {
                eprintln!("acf report: {p}");
            }
            if problems.iter().any(|p| p.contains("harmonics differ")) {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            eprintln!("acf report: {e}");
            ExitCode::from(1)
        }
    }
}

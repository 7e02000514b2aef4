//! `acf sweep PARAMS`: the correlation study's phase sweeps; the flags checked and
//! resolved into [`acf::sweep::SweepArgs`], then the sweep run.

use super::{parse_overrides, print_table_or_json, reexec_in_netns};
use acf::sweep::{families, numbers, SweepArgs, SweepSpec, Transport};
use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf sweep`.
#[derive(Args)]
pub struct Flags {
    /// Params file (the correlation rotor: params/table2_correlation_rotor.yaml).
    params: PathBuf,
    /// Phase step, deg (must divide 360).
    #[arg(long, default_value_t = 15.0)]
    step: f64,
    /// Flap amplitude delta_f, deg (the paper: 5).
    #[arg(long, default_value_t = 5.0)]
    amplitude: f64,
    /// Flap harmonics i, per rev.
    #[arg(long, default_value = "2,3,4,5")]
    harmonics: String,
    /// Aero models: quasisteady, rfa.
    #[arg(long, default_value = "quasisteady,rfa")]
    models: String,
    /// C_f values of the quasisteady sweeps (the paper: 0.2; Fig. 20: 0.2, 0.4, 0.6).
    #[arg(long, default_value = "0.2,0.4,0.6")]
    cf_quasisteady: String,
    /// C_f values of the RFA sweeps (the paper: 0.6; Fig. 25: 0.4, 0.6).
    #[arg(long, default_value = "0.6,0.4")]
    cf_rfa: String,
    /// Units run at once (each its own rotor_sim and hub_analyzer over DDS).
    #[arg(long, default_value_t = 1)]
    workers: usize,
    /// Periodicity residual below which a point is taken.
    #[arg(long, default_value_t = 1e-6)]
    settle_tol: f64,
    /// Fly the units with the libraries in this process instead of over DDS.
    #[arg(long)]
    in_process: bool,
    /// Over DDS, use the host network instead of a private network namespace.
    #[arg(long)]
    no_netns: bool,
    /// Override a parameter: NODE:NAME:=VALUE.
    #[arg(short = 'p', long = "param")]
    params_override: Vec<String>,
    /// Print sweep.json instead of the table.
    #[arg(long)]
    json: bool,
    /// No progress display.
    #[arg(long)]
    quiet: bool,
    /// Run directory (default bags/<case>-sweep-<UTC stamp>).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Run the sweep; exit 2 on bad flags or parameters, 1 if the sweep failed.
pub fn run(a: Flags) -> ExitCode {
    if !a.in_process && !a.no_netns {
        if let Some(code) = reexec_in_netns("acf sweep") {
            return code;
        }
    }
    let json = a.json;
    match resolve(a) {
        Ok(args) => print_table_or_json("acf sweep", acf::sweep::run(&args), json),
        Err(e) => {
            eprintln!("acf sweep: {e}");
            ExitCode::from(2)
        }
    }
}

/// The flags checked (harmonics 1..50 per rev, amplitude in (0, 30] deg, a worker at
/// least) and resolved into the sweep to run.
fn resolve(a: Flags) -> Result<SweepArgs, String> {
    let harmonics = numbers::<u32>("--harmonics", &a.harmonics)?;
    if harmonics.is_empty() || harmonics.iter().any(|&h| h == 0 || h > 50) {
        return Err(format!(
            "--harmonics {harmonics:?}: give harmonics 1..50 per rev"
        ));
    }
    let amplitude = a.amplitude;
    if !(amplitude > 0.0 && amplitude <= 30.0) {
        return Err(format!("--amplitude {amplitude}: must be in (0, 30] deg"));
    }
    if a.workers == 0 {
        return Err("--workers 0: give at least one".into());
    }
    Ok(SweepArgs {
        overrides: parse_overrides(&a.params_override)?,
        spec: SweepSpec {
            harmonics,
            phases_deg: SweepSpec::phases(a.step)?,
            amplitude: amplitude.to_radians(),
            families: families(&a.models, &a.cf_quasisteady, &a.cf_rfa)?,
            settle_tol: a.settle_tol,
            max_point_revs: 60,
            max_trim_revs: 400,
        },
        params: a.params,
        workers: a.workers,
        transport: if a.in_process {
            Transport::InProcess
        } else {
            Transport::Dds
        },
        out: a.out,
        quiet: a.quiet,
        tty: std::io::stderr().is_terminal(),
    })
}

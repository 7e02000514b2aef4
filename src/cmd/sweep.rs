//! `acf sweep PARAMS`: the correlation study's phase sweeps; the flags checked and
//! resolved into [`acf::sweep::SweepArgs`], then the sweep run. `acf sweep merge
//! PART...` joins the parts of `acf sweep --shard K/N` runs.

use super::{parse_overrides, print_table_or_json, reexec_in_netns};
use acf::shard::Shard;
use acf::sweep::{families, numbers, SweepArgs, SweepSpec, Transport};
use clap::{Args, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf sweep`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Flags {
    #[command(subcommand)]
    cmd: Option<SweepCmd>,
    /// Params file (the correlation rotor: params/table2_correlation_rotor.yaml).
    #[arg(required = true)]
    params: Option<PathBuf>,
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
    /// Fly only shard K of N (K in 1..=N): the units i with i mod N = K - 1 in the
    /// sweep's unit order, whatever --workers is; writes OUT/part.json and the bag
    /// instead of sweep.json (join the parts with `acf sweep merge`).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
}

/// Subcommands of `acf sweep`.
#[derive(Subcommand)]
pub enum SweepCmd {
    /// Join the parts of `acf sweep --shard K/N` runs (every K of one N, one sweep)
    /// into the sweep.json, bag, plots and table one unsharded run writes.
    Merge(MergeFlags),
}

/// Flags of `acf sweep merge`.
#[derive(Args)]
pub struct MergeFlags {
    /// The shards' part.json files (or their run directories).
    #[arg(required = true, value_name = "PART")]
    parts: Vec<PathBuf>,
    /// Output directory (default bags/<case>-sweep-<UTC stamp>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print sweep.json instead of the table.
    #[arg(long)]
    json: bool,
}

/// Run the sweep; exit 2 on bad flags or parameters, 1 if the sweep failed.
pub fn run(a: Flags) -> ExitCode {
    if let Some(SweepCmd::Merge(m)) = a.cmd {
        return print_table_or_json(
            "acf sweep merge",
            acf::sweep::merge(&m.parts, m.out.as_deref()),
            m.json,
        );
    }
    // Before the network namespace: a bad --shard is refused at once.
    if let Some(Err(e)) = a.shard.as_deref().map(Shard::parse) {
        eprintln!("acf sweep: {e}");
        return ExitCode::from(2);
    }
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
        params: a.params.ok_or("give the params file")?,
        workers: a.workers,
        transport: if a.in_process {
            Transport::InProcess
        } else {
            Transport::Dds
        },
        out: a.out,
        quiet: a.quiet,
        tty: std::io::stderr().is_terminal(),
        shard: a.shard.as_deref().map(Shard::parse).transpose()?,
    })
}

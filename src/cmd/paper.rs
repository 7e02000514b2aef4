//! `acf paper`: the paper's headline cases, each an `acf run --in-process` child, and
//! paper.md, paper.json and the plots setting them beside the paper's claims; with
//! `--shard K/N` one share of the cases into a part file, and `acf paper merge` the
//! report from the parts.

use super::parse_overrides;
use acf::paper::{
    end_line, run_cases, shard, tradeoff, write_report, CaseOutcome, Event, RunSpec, CASES,
};
use acf::shard::Shard;
use acf::summary::git_commit;
use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `acf paper`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Flags {
    #[command(subcommand)]
    cmd: Option<PaperCmd>,
    /// Directory of the cases' params files.
    #[arg(long, default_value = "params")]
    params_dir: PathBuf,
    /// Output directory: paper.md, paper.json and the plots; the runs go under runs/.
    #[arg(long, default_value = "bags/paper")]
    out: PathBuf,
    /// Cases run at once, each a child process.
    #[arg(long, default_value_t = 1)]
    workers: usize,
    /// Run only this case (its params file stem); repeatable.
    #[arg(long)]
    only: Vec<String>,
    /// Override a parameter of every case: NODE:NAME:=VALUE.
    #[arg(short = 'p', long = "param")]
    params_override: Vec<String>,
    /// Take each case from its newest run directory under OUT/runs when it has one
    /// (flying only the others): rewrite the report without flying again.
    #[arg(long)]
    reuse: bool,
    /// The W_u trade-off instead of the report: fly each case once per W_u of this
    /// comma-separated list (runs under OUT/tradeoff/wu_<W_u>/) and write
    /// OUT/tradeoff.json, tradeoff.md and tradeoff.svg/png.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    weights_u: Vec<f64>,
    /// Fly only shard K of N (K in 1..=N): the selected cases i (in the report's case
    /// order) with i mod N = K - 1; writes OUT/part-K-of-N.json and the runs instead
    /// of the report (join the parts with `acf paper merge`).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
}

/// Subcommands of `acf paper`.
#[derive(Subcommand)]
pub enum PaperCmd {
    /// Join the part files of `acf paper --shard K/N` runs (every K of one N) into the
    /// paper.md, paper.json and plots one run writes, the runs gathered under OUT/runs.
    Merge(MergeFlags),
}

/// Flags of `acf paper merge`.
#[derive(Args)]
pub struct MergeFlags {
    /// The shards' part-K-of-N.json files.
    #[arg(required = true, value_name = "PART")]
    parts: Vec<PathBuf>,
    /// Output directory: paper.md, paper.json and the plots; the runs go under runs/.
    #[arg(long, default_value = "bags/paper")]
    out: PathBuf,
}

/// Run the cases and write the report; exit 2 on bad flags, 1 if a case failed or the
/// report could not be written.
pub fn run(a: Flags) -> ExitCode {
    if let Some(PaperCmd::Merge(m)) = a.cmd {
        return run_merge(m);
    }
    let shard = match check(&a) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("acf paper: {e}");
            return ExitCode::from(2);
        }
    };
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("acf paper: cannot find this executable: {e}");
            return ExitCode::from(1);
        }
    };
    let runs_dir = a.out.join("runs");
    if let Err(e) = std::fs::create_dir_all(&runs_dir) {
        eprintln!("acf paper: {}: {e}", runs_dir.display());
        return ExitCode::from(1);
    }
    let spec = RunSpec {
        exe: &exe,
        params_dir: &a.params_dir,
        runs_dir: &runs_dir,
        overrides: &a.params_override,
        workers: a.workers,
        reuse: a.reuse,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let command = format!("acf {}", args.join(" "));
    if !a.weights_u.is_empty() {
        return run_tradeoff(&a, &spec, &command);
    }
    let on = |ev: Event| match ev {
        Event::Start { case, args } => eprintln!("[{case}] start: acf {}", args.join(" ")),
        Event::Line { case, line } => eprintln!("[{case}] {line}"),
        Event::End(o) => eprintln!("{}", end_line(o)),
    };
    if let Some(s) = shard {
        let names = shard::share(&a.only, s);
        let outcomes: Vec<CaseOutcome> = if names.is_empty() {
            eprintln!("acf paper: shard {} has no case to fly", s.text());
            CASES
                .iter()
                .map(|c| CaseOutcome::not_selected(c.name))
                .collect()
        } else {
            run_cases(&spec, &names, &on)
        };
        let id = shard::identity(&a.params_dir, &a.only, &a.params_override, &git_commit());
        let part = shard::part_json(s, &id, &command, &outcomes);
        match shard::write_part(&a.out, s, &part) {
            Ok(p) => println!("wrote: {}", p.display()),
            Err(e) => {
                eprintln!("acf paper: {e}");
                return ExitCode::from(1);
            }
        }
        return exit_for(&outcomes);
    }
    let outcomes = run_cases(&spec, &a.only, &on);
    let written = match write_report(&a.out, &command, &git_commit(), &[], &outcomes) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("acf paper: {e}");
            return ExitCode::from(1);
        }
    };
    print_written(&written);
    exit_for(&outcomes)
}

/// The report's table and files on stdout, plots not drawn on stderr.
fn print_written(written: &acf::paper::report::Written) {
    print!("{}", written.table);
    for e in &written.plot_errors {
        eprintln!("acf paper: plot not written: {e}");
    }
    for f in &written.files {
        println!("wrote: {}", f.display());
    }
}

/// `acf paper merge PART...`: the report of the parts; exit 1 when the parts are
/// refused or a case failed (as `acf paper` exits), or the report cannot be written.
fn run_merge(m: MergeFlags) -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let command = format!("acf {}", args.join(" "));
    let merged = match shard::merge(&m.parts, &m.out) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("acf paper merge: {e}");
            return ExitCode::from(1);
        }
    };
    for r in &merged.missing_runs {
        eprintln!("acf paper merge: run directory {r} not found: the report's links to its plots will not resolve");
    }
    let written = match write_report(
        &m.out,
        &command,
        &merged.git_commit,
        &merged.commands,
        &merged.outcomes,
    ) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("acf paper merge: {e}");
            return ExitCode::from(1);
        }
    };
    print_written(&written);
    exit_for(&merged.outcomes)
}

/// Exit 1 naming the failed cases, else 0.
fn exit_for(outcomes: &[CaseOutcome]) -> ExitCode {
    let failed: Vec<&str> = outcomes
        .iter()
        .filter(|o| o.failed())
        .map(|o| o.name.as_str())
        .collect();
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!("acf paper: failed: {}", failed.join(", "));
        ExitCode::from(1)
    }
}

/// The W_u series: every selected case at each W_u (a `weights.u` override after the
/// user's), then the trade-off files; exit 1 if a run failed or the files could not be
/// written.
fn run_tradeoff(a: &Flags, spec: &RunSpec, command: &str) -> ExitCode {
    let mut points = Vec::new();
    let mut failed = Vec::new();
    for &w_u in &a.weights_u {
        let runs_dir = a.out.join("tradeoff").join(tradeoff::runs_subdir(w_u));
        if let Err(e) = std::fs::create_dir_all(&runs_dir) {
            eprintln!("acf paper: {}: {e}", runs_dir.display());
            return ExitCode::from(1);
        }
        let mut overrides = spec.overrides.to_vec();
        overrides.push(format!("acf_controller:weights.u:={w_u:e}"));
        let at = RunSpec {
            runs_dir: &runs_dir,
            overrides: &overrides,
            ..*spec
        };
        eprintln!("acf paper: W_u = {w_u:e}");
        let outcomes = run_cases(&at, &a.only, &|ev| match ev {
            Event::Start { case, args } => {
                eprintln!("[{case} W_u {w_u:e}] start: acf {}", args.join(" "))
            }
            Event::Line { case, line } => eprintln!("[{case} W_u {w_u:e}] {line}"),
            Event::End(o) => eprintln!("{} (W_u {w_u:e})", end_line(o)),
        });
        failed.extend(
            outcomes
                .iter()
                .filter(|o| o.failed())
                .map(|o| format!("{} at W_u {w_u:e}", o.name)),
        );
        points.extend(tradeoff::points(w_u, &outcomes));
    }
    match tradeoff::write(&a.out, command, &points) {
        Ok((files, errors)) => {
            print!("{}", tradeoff::table_md(&points));
            for e in errors {
                eprintln!("acf paper: plot not written: {e}");
            }
            for f in files {
                println!("wrote: {}", f.display());
            }
        }
        Err(e) => {
            eprintln!("acf paper: {e}");
            return ExitCode::from(1);
        }
    }
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!("acf paper: failed: {}", failed.join(", "));
        ExitCode::from(1)
    }
}

/// At least one worker, known --only names, well-formed -p overrides, W_u >= 0, a
/// well-formed --shard (not with --weights-u); the shard.
fn check(a: &Flags) -> Result<Option<Shard>, String> {
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    if shard.is_some() && !a.weights_u.is_empty() {
        return Err("--shard does not go with --weights-u: run each W_u as its own job".into());
    }
    if a.workers == 0 {
        return Err("--workers 0: give at least one".into());
    }
    if let Some(w) = a.weights_u.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(format!("--weights-u {w}: give weights of 0 or more"));
    }
    for o in &a.only {
        if !CASES.iter().any(|c| c.name == o) {
            let names: Vec<&str> = CASES.iter().map(|c| c.name).collect();
            return Err(format!(
                "--only {o}: not one of the cases ({})",
                names.join(", ")
            ));
        }
    }
    parse_overrides(&a.params_override).map(|_| shard)
}

//! The `acf sweep` command: parse the sweep, load each family's case, fly the units
//! with a progress bar, then write sweep.json, the plots and a table; or, for one
//! shard (`--shard K/N`), fly its share of the units and write part.json.

use super::bag::SweepBag;
use super::json::{sweep_head, sweep_json};
use super::part::{identity, part_json, ShardRun, PART_FILE};
use super::plots::write_sweep_plots;
use super::pool::{run_sweep, Pool, Transport};
use super::spec::{family_case, Family, SweepSpec, Unit};
use super::table::table;
use crate::shard::Shard;
use acf_common::ParamValue;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The command line of `acf sweep`, resolved.
pub struct SweepArgs {
    /// Params file.
    pub params: PathBuf,
    /// -p overrides.
    pub overrides: Vec<(String, String, ParamValue)>,
    /// The sweep.
    pub spec: SweepSpec,
    /// Concurrent units.
    pub workers: usize,
    /// In this process or over DDS.
    pub transport: Transport,
    /// Run directory (default bags/<case>-sweep-<stamp>).
    pub out: Option<PathBuf>,
    /// No progress display.
    pub quiet: bool,
    /// Progress as a bar (a terminal) or a line per unit (logs).
    pub tty: bool,
    /// Only this shard's share of the units, into part.json instead of sweep.json.
    pub shard: Option<Shard>,
}

/// Parse "0.2,0.4" into numbers, naming the option on error.
pub fn numbers<T: std::str::FromStr>(opt: &str, text: &str) -> Result<Vec<T>, String> {
    text.split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            s.trim()
                .parse::<T>()
                .map_err(|_| format!("{opt}: {s:?} is not a number"))
        })
        .collect()
}

/// The families of `--models` with their `--cf-quasisteady` / `--cf-rfa` values.
pub fn families(models: &str, cf_qs: &str, cf_rfa: &str) -> Result<Vec<Family>, String> {
    let mut out = Vec::new();
    for m in models.split(',').map(str::trim).filter(|m| !m.is_empty()) {
        let (name, cfs) = match m {
            "quasisteady" | "qs" => ("quasisteady", numbers::<f64>("--cf-quasisteady", cf_qs)?),
            "rfa" => ("rfa", numbers::<f64>("--cf-rfa", cf_rfa)?),
            other => {
                return Err(format!(
                    "--models: {other:?} is not an aero model (quasisteady, rfa)"
                ))
            }
        };
        if cfs.is_empty() {
            return Err(format!("no C_f value for {name}"));
        }
        for cf in cfs {
            if !(0.0..=1.0).contains(&cf) {
                return Err(format!("C_f {cf} for {name}: must be in [0, 1]"));
            }
            out.push(Family {
                model: name.into(),
                cf,
            });
        }
    }
    if out.is_empty() {
        return Err("--models: no aero model".into());
    }
    Ok(out)
}

/// The units to fly, with their canonical index: all, or the shard's share.
fn selected_units(a: &SweepArgs) -> Vec<(usize, Unit)> {
    a.spec
        .units()
        .into_iter()
        .enumerate()
        .filter(|(i, _)| a.shard.is_none_or(|s| s.owns(*i)))
        .collect()
}

/// A bar over every point of the sweep on a terminal, else hidden.
fn progress_bar(a: &SweepArgs, units: usize) -> ProgressBar {
    let total = (units * a.spec.phases_deg.len()) as u64;
    let bar = if a.quiet || !a.tty {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} points {wide_msg} [{elapsed}<{eta}]")
            .unwrap_or(ProgressStyle::default_bar()),
    );
    bar
}

/// Run the sweep; returns (table, sweep.json, files) or the error. The run directory
/// and its bag are written whatever happens to the units.
pub fn run(a: &SweepArgs) -> Result<(String, serde_json::Value, Vec<PathBuf>), String> {
    let cases = a
        .spec
        .families
        .iter()
        .map(|f| family_case(&a.params, &a.overrides, &a.spec, f))
        .collect::<Result<Vec<_>, _>>()?;
    let name = cases[0].name.clone();
    let dir = a.out.clone().unwrap_or_else(|| {
        Path::new("bags").join(format!("{name}-sweep-{}", crate::time::utc_stamp()))
    });
    let bag = SweepBag::create(&dir)?;
    let selected = selected_units(a);
    let units: Vec<Unit> = selected.iter().map(|(_, u)| u.clone()).collect();
    let bar = progress_bar(a, units.len());
    let tick = |unit: &str, phase: Option<usize>, revs: u64| match phase {
        None => bar.set_message(format!("{unit}: trimming, rev {revs}")),
        Some(p) => {
            if !a.quiet && !a.tty && p + 1 == a.spec.phases_deg.len() {
                eprintln!(
                    "acf sweep: {unit} done, {} phases in {revs} revolutions",
                    p + 1
                );
            }
            bar.inc(1);
            bar.set_message(format!(
                "{unit}: phi = {} deg, {revs} revolutions",
                a.spec.phases_deg[p]
            ));
        }
    };
    let text: Vec<(String, String, String)> = a
        .overrides
        .iter()
        .map(|(n, k, v)| (n.clone(), k.clone(), v.to_string()))
        .collect();
    let t0 = Instant::now();
    let (results, errors) = run_sweep(
        &cases,
        &text,
        &a.spec,
        &units,
        Pool {
            workers: a.workers,
            transport: a.transport,
        },
        &bag,
        &dir,
        &tick,
    );
    bar.finish_and_clear();
    let seconds = t0.elapsed().as_secs_f64();
    let bag_result = bag.finish();
    if let Some(shard) = a.shard {
        return finish_shard(
            a, shard, &cases, &text, &selected, results, errors, bag_result, seconds, &dir,
        );
    }
    let mut json = sweep_json(&cases[0], &a.spec, &results, seconds);
    json["transport"] = serde_json::json!(match a.transport {
        Transport::InProcess => "in_process",
        Transport::Dds => "dds",
    });
    json["workers"] = serde_json::json!(a.workers);
    json["errors"] = serde_json::json!(errors);
    json["bag"] = serde_json::json!(dir.display().to_string());
    let path = dir.join("sweep.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let (mut files, plot_errors) = write_sweep_plots(&dir, &a.spec, &results);
    for e in plot_errors {
        eprintln!("acf sweep: plot not written: {e}");
    }
    files.insert(0, path);
    let mut t = table(&a.spec, &results);
    t += &format!(
        "{} units, {} s wall, {} worker(s), {}\nbag: {}\n",
        results.len(),
        seconds.round(),
        a.workers,
        json["transport"].as_str().unwrap_or(""),
        dir.display()
    );
    if let Err(e) = bag_result {
        return Err(format!("{e} (sweep.json in {})", dir.display()));
    }
    if !errors.is_empty() {
        print!("{t}");
        return Err(format!(
            "{} (the units done, the bag and sweep.json are in {})",
            errors.join("; "),
            dir.display()
        ));
    }
    Ok((t, json, files))
}

/// A shard's end: part.json (written whatever happened to the units), the table of its
/// units, and the error when a unit or the bag failed.
#[allow(clippy::too_many_arguments)]
fn finish_shard(
    a: &SweepArgs,
    shard: Shard,
    cases: &[crate::case::Case],
    text: &[(String, String, String)],
    selected: &[(usize, Unit)],
    results: Vec<super::unit::UnitResult>,
    mut errors: Vec<String>,
    bag_result: Result<u64, String>,
    seconds: f64,
    dir: &Path,
) -> Result<(String, serde_json::Value, Vec<PathBuf>), String> {
    if let Err(e) = &bag_result {
        errors.push(e.clone());
    }
    let indexed: Vec<(usize, super::unit::UnitResult)> = results
        .into_iter()
        .map(|r| {
            let i = selected
                .iter()
                .find(|(_, u)| u.name == r.unit.name)
                .map_or(usize::MAX, |(i, _)| *i);
            (i, r)
        })
        .collect();
    let transport = match a.transport {
        Transport::InProcess => "in_process",
        Transport::Dds => "dds",
    };
    let json = part_json(&ShardRun {
        shard,
        identity: identity(cases, &a.spec, text, &crate::summary::git_commit()),
        head: sweep_head(&cases[0], &a.spec),
        results: &indexed,
        errors: &errors,
        seconds,
        workers: a.workers,
        transport,
    });
    let path = dir.join(PART_FILE);
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&json).unwrap_or_default(),
    )
    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let done: Vec<super::unit::UnitResult> = indexed.into_iter().map(|(_, r)| r).collect();
    let mut t = table(&a.spec, &done);
    t += &format!(
        "shard {}: {} of {} units, {} s wall, {} worker(s), {transport}\npart: {}\n",
        shard.text(),
        done.len(),
        a.spec.units().len(),
        seconds.round(),
        a.workers,
        path.display()
    );
    if !errors.is_empty() {
        print!("{t}");
        return Err(format!(
            "{} (the units done, the bag and {PART_FILE} are in {})",
            errors.join("; "),
            dir.display()
        ));
    }
    Ok((t, json, Vec::new()))
}

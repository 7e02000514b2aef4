//! The `acf sweep` command: parse the sweep, load each family's case, fly the units
//! with a progress bar, then write sweep.json, the plots and a table.

use super::bag::SweepBag;
use super::json::sweep_json;
use super::plots::write_sweep_plots;
use super::pool::{run_sweep, Pool, Transport};
use super::spec::{family_case, Family, SweepSpec};
use super::table::table;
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

/// A bar over every point of the sweep on a terminal, else hidden.
fn progress_bar(a: &SweepArgs) -> ProgressBar {
    let units = a.spec.units();
    let total = (units.len() * a.spec.phases_deg.len()) as u64;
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
    let bar = progress_bar(a);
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

//! `acf report BAG`: everything from the recorded messages. The hub-load harmonics are
//! recomputed from the recorded RevolutionSamples and checked against the recorded
//! HubHarmonics bit for bit, then the paper's figures are drawn (SVG and PNG) and a
//! markdown report written beside them.

use crate::plots::{bar_plot, line_plot, over_azimuth, Series, LOADS};
use crate::record::MessageRecord;
use crate::summary::{amplitudes, power_stats};
use acf_bag::{from_cdr, read_messages};
use acf_msgs::{ControllerStatus, FlapCommand, HubHarmonics, RevolutionSamples, TrimState};
use hub_analyzer::AnalyzerParams;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The loop's messages of a bag, by revolution.
#[derive(Default)]
pub struct BagData {
    /// RevolutionSamples.
    pub samples: BTreeMap<u64, RevolutionSamples>,
    /// HubHarmonics.
    pub harmonics: BTreeMap<u64, HubHarmonics>,
    /// ControllerStatus.
    pub statuses: BTreeMap<u64, ControllerStatus>,
    /// TrimState.
    pub trims: BTreeMap<u64, TrimState>,
    /// FlapCommand by for_revolution.
    pub commands: BTreeMap<u64, FlapCommand>,
}

/// Read and decode the loop's topics of a bag.
pub fn read_bag(dir: &Path) -> Result<BagData, String> {
    let msgs = read_messages(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut d = BagData::default();
    for (topic, _, cdr) in msgs {
        let bad = |e: acf_bag::BagError| {
            format!("{}: undecodable message on {topic}: {e}", dir.display())
        };
        match topic.as_str() {
            "/rotor/revolution" => {
                let m: RevolutionSamples = from_cdr(&cdr).map_err(bad)?;
                d.samples.insert(m.revolution, m);
            }
            "/rotor/hub_harmonics" => {
                let m: HubHarmonics = from_cdr(&cdr).map_err(bad)?;
                d.harmonics.insert(m.revolution, m);
            }
            "/acf/status" => {
                let m: ControllerStatus = from_cdr(&cdr).map_err(bad)?;
                d.statuses.insert(m.revolution, m);
            }
            "/rotor/trim" => {
                let m: TrimState = from_cdr(&cdr).map_err(bad)?;
                d.trims.insert(m.revolution, m);
            }
            "/acf/flap_command" => {
                let m: FlapCommand = from_cdr(&cdr).map_err(bad)?;
                d.commands.insert(m.for_revolution, m);
            }
            _ => {}
        }
    }
    if d.samples.is_empty() {
        return Err(format!(
            "{}: no RevolutionSamples on /rotor/revolution",
            dir.display()
        ));
    }
    Ok(d)
}

/// The analyser settings of the run that wrote the bag (its summary.json), or the
/// defaults.
pub fn analyzer_params(dir: &Path) -> AnalyzerParams {
    let mut p = AnalyzerParams::default();
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return p;
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return p;
    };
    let h = &v["resolved_parameters"]["hub_analyzer"];
    let opt = |x: &serde_json::Value| x.as_u64().filter(|v| *v > 0).map(|v| v as u32);
    p.hub_max_harmonic = opt(&h["hub_max_harmonic"]);
    p.root_harmonic_max = opt(&h["root_harmonic_max"]);
    if let Some(m) = h["root_harmonic_min"].as_u64() {
        p.root_harmonic_min = m as u32;
    }
    p
}

/// Recompute every revolution's harmonics and compare with the recorded ones bit for
/// bit: (revolutions compared, revolutions that differ).
pub fn verify_harmonics(d: &BagData, p: &AnalyzerParams) -> (usize, Vec<u64>) {
    let mut n = 0;
    let mut bad = Vec::new();
    for (k, h) in &d.harmonics {
        let Some(s) = d.samples.get(k) else { continue };
        n += 1;
        match hub_analyzer::analyze(s, p) {
            Ok(mine) if mine == *h => {}
            _ => bad.push(*k),
        }
    }
    (n, bad)
}

/// The record the summary would build from these messages.
pub fn record(d: &BagData, w_z: f64) -> MessageRecord {
    let mut r = MessageRecord::new(w_z);
    for m in d.samples.values() {
        r.on_samples(m);
    }
    for m in d.trims.values() {
        r.on_trim(m);
    }
    for m in d.harmonics.values() {
        r.on_harmonics(m);
    }
    for m in d.statuses.values() {
        r.on_status(m);
    }
    for m in d.commands.values() {
        r.on_command(m);
    }
    r
}

fn blade0(s: &RevolutionSamples, v: &[f64], scale: f64) -> Vec<f64> {
    v.iter()
        .take(s.steps_per_rev as usize)
        .map(|x| x * scale)
        .collect()
}

/// Write the report of a bag into `out`; returns the report file, the plots, and
/// problems met (a harmonics mismatch among them).
pub fn write_report(
    bag: &Path,
    out: &Path,
) -> Result<(PathBuf, Vec<PathBuf>, Vec<String>), String> {
    let d = read_bag(bag)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let ap = analyzer_params(bag);
    let (n, bad) = verify_harmonics(&d, &ap);
    let w_z = d
        .statuses
        .values()
        .next_back()
        .and_then(|s| s.weights.first().copied())
        .unwrap_or(1.0);
    let rec = record(&d, w_z);
    let mut problems = Vec::new();
    if !bad.is_empty() {
        problems.push(format!(
            "recomputed harmonics differ from the recorded ones in revolutions {bad:?}"
        ));
    }
    let last = d.samples.values().next_back().cloned().unwrap_or_default();
    let (files, plot_errors) = draw_figures(out, &d, &rec, &last);
    problems.extend(plot_errors);

    let mut md = String::new();
    let _ = writeln!(md, "# acf-rotor report: {}\n", bag.display());
    let _ = writeln!(
        md,
        "Revolutions recorded: {} (their HubHarmonics); RevolutionSamples kept for {} of them (`acf run --record-every`). Harmonics recomputed from the recorded RevolutionSamples: {n} revolutions, {} identical bit for bit{}.\n",
        d.harmonics.len().max(d.samples.len()),
        d.samples.len(),
        n - bad.len(),
        if bad.is_empty() { "" } else { " (MISMATCH, see problems)" }
    );
    md_hub_loads(&mut md, &rec, w_z);
    md_final_state(&mut md, &d, &last);
    let _ = writeln!(md, "## Figures\n");
    for f in files
        .iter()
        .filter(|f| f.extension().and_then(|e| e.to_str()) == Some("png"))
    {
        if let Some(name) = f.file_name().and_then(|n| n.to_str()) {
            let _ = writeln!(md, "![{name}]({name})\n");
        }
    }
    if !problems.is_empty() {
        let _ = writeln!(md, "## Problems\n");
        for p in &problems {
            let _ = writeln!(md, "- {p}");
        }
    }
    let path = out.join("report.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((path, files, problems))
}

/// The paper's figures from the bag (Figs. 6-15), the sqrt(J_z) and trim histories:
/// the files written and the plot errors.
fn draw_figures(
    out: &Path,
    d: &BagData,
    rec: &MessageRecord,
    last: &RevolutionSamples,
) -> (Vec<PathBuf>, Vec<String>) {
    let mut files = Vec::new();
    let mut problems = Vec::new();
    let mut keep = |(f, e): (Vec<PathBuf>, Vec<String>)| {
        files.extend(f);
        problems.extend(e);
    };
    // Figs. 6-9: Nb/rev hub loads, baseline vs controlled.
    if let (Some(b), Some(c)) = (rec.baseline_z(), rec.controlled_z()) {
        keep(bar_plot(
            out,
            "hub_loads",
            "Nb/rev hub loads, baseline vs controlled (cf. paper Figs. 6-9)",
            "amplitude (nondimensional: F/(m Omega^2 R^2), M/(m Omega^2 R^3))",
            &LOADS,
            &[
                ("baseline", amplitudes(&b).to_vec()),
                ("controlled", amplitudes(&c).to_vec()),
            ],
        ));
    }
    // Figs. 10-11: flap deflection over one revolution.
    keep(line_plot(
        out,
        "flap_deflection",
        "Flap deflection over the final revolution (cf. Figs. 10-11)",
        "azimuth of blade 1, deg",
        "delta, deg",
        &[Series {
            label: "blade 1".into(),
            points: over_azimuth(&blade0(
                last,
                &last.flap_angle,
                180.0 / std::f64::consts::PI,
            )),
        }],
        false,
    ));
    // Figs. 12-13: rotating root vertical shear, baseline vs controlled.
    keep(line_plot(
        out,
        "root_vertical_shear",
        "Rotating root vertical shear of blade 1 (cf. Figs. 12-13)",
        "azimuth of blade 1, deg",
        "F_z / (m Omega^2 R^2)",
        &root_shear_series(d, last),
        false,
    ));
    // Figs. 14-15: flap power over one revolution.
    keep(line_plot(
        out,
        "flap_power",
        "Flap actuation power, eq. 20, final revolution (cf. Figs. 14-15)",
        "azimuth of blade 1, deg",
        "P / (m Omega^3 R^3)",
        &[Series {
            label: "blade 1".into(),
            points: over_azimuth(&blade0(last, &last.flap_power, 1.0 / last.power_scale)),
        }],
        false,
    ));
    // sqrt(J_z) per revolution, with the controller steps.
    let hist = rec.history();
    keep(line_plot(
        out,
        "vibration_index",
        "sqrt(J_z) per revolution (controller steps at the jumps)",
        "revolution",
        "sqrt(J_z) (nondimensional)",
        &[Series {
            label: "sqrt(J_z)".into(),
            points: hist
                .iter()
                .map(|h| (h.revolution as f64, h.sqrt_jz))
                .collect(),
        }],
        true,
    ));
    keep(line_plot(
        out,
        "trim_history",
        "Trim history (eq. 4 unknowns)",
        "revolution",
        "angle, deg",
        &trim_series(d),
        false,
    ));
    (files, problems)
}

/// Blade 1's root vertical shear over the baseline revolution (if recorded) and the
/// final one, nondimensional.
fn root_shear_series(d: &BagData, last: &RevolutionSamples) -> Vec<Series> {
    let base_rev = d
        .statuses
        .iter()
        .find(|(_, s)| s.phase == "baseline")
        .map(|(k, _)| *k);
    let base = base_rev.and_then(|k| d.samples.get(&k)).cloned();
    let mut shear = Vec::new();
    if let Some(b) = &base {
        shear.push(Series {
            label: format!("baseline (rev {})", b.revolution),
            points: over_azimuth(&blade0(b, &b.root_fz, 1.0 / b.force_scale)),
        });
    }
    shear.push(Series {
        label: format!("controlled (rev {})", last.revolution),
        points: over_azimuth(&blade0(last, &last.root_fz, 1.0 / last.force_scale)),
    });
    shear
}

/// The eq. 4 trim unknowns per revolution, deg.
fn trim_series(d: &BagData) -> Vec<Series> {
    let names = [
        "alpha_R", "theta_0", "theta_1c", "theta_1s", "theta_tr", "phi_R",
    ];
    names
        .iter()
        .enumerate()
        .map(|(i, n)| Series {
            label: n.to_string(),
            points: d
                .trims
                .values()
                .map(|t| {
                    let v = [
                        t.alpha_r, t.theta_0, t.theta_1c, t.theta_1s, t.theta_tr, t.phi_r,
                    ][i];
                    (t.revolution as f64, v.to_degrees())
                })
                .collect(),
        })
        .collect()
}

/// The report's table of Nb/rev hub loads and sqrt(J_z), baseline against controlled.
fn md_hub_loads(md: &mut String, rec: &MessageRecord, w_z: f64) {
    if let (Some(b), Some(c)) = (rec.baseline_z(), rec.controlled_z()) {
        let (ab, ac) = (amplitudes(&b), amplitudes(&c));
        let _ = writeln!(md, "## Nb/rev hub loads (nondimensional)\n\n| load | baseline | controlled | reduction |\n|---|---|---|---|");
        for i in 0..6 {
            let _ = writeln!(
                md,
                "| {} | {:.4e} | {:.4e} | {:.1}% |",
                LOADS[i],
                ab[i],
                ac[i],
                100.0 * (1.0 - ac[i] / ab[i])
            );
        }
        let sj = |z: &[f64]| (w_z * z.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let _ = writeln!(
            md,
            "| sqrt(J_z) | {:.4e} | {:.4e} | {:.1}% |\n",
            sj(&b),
            sj(&c),
            100.0 * (1.0 - sj(&c) / sj(&b))
        );
    }
}

/// The report's final state: flap harmonics and controller, flap power, trim.
fn md_final_state(md: &mut String, d: &BagData, last: &RevolutionSamples) {
    if let Some(s) = d.statuses.values().next_back() {
        let _ = writeln!(
            md,
            "## Flap harmonics (final)\n\n| n | cos, deg | sin, deg |\n|---|---|---|"
        );
        for ((h, c), si) in s.harmonics.iter().zip(&s.cos_rad).zip(&s.sin_rad) {
            let _ = writeln!(
                md,
                "| {h} | {:.3} | {:.3} |",
                c.to_degrees(),
                si.to_degrees()
            );
        }
        let _ = writeln!(
            md,
            "\nController: phase {}, {} steps, converged {}, saturated {}.\n",
            s.phase, s.step, s.converged, s.saturated
        );
    }
    let p = blade0(last, &last.flap_power, 1.0);
    let (m, ma, pk) = power_stats(&p);
    let _ = writeln!(md, "Flap power, blade 1, final revolution: mean {m:.2} W, mean |P| {ma:.2} W, peak {pk:.2} W.\n");
    if let Some(t) = d.trims.values().next_back() {
        let _ = writeln!(
            md,
            "Trim (deg): alpha_R {:.3}, theta_0 {:.3}, theta_1c {:.3}, theta_1s {:.3}, theta_tr {:.3}, phi_R {:.3}; converged {}.\n",
            t.alpha_r.to_degrees(),
            t.theta_0.to_degrees(),
            t.theta_1c.to_degrees(),
            t.theta_1s.to_degrees(),
            t.theta_tr.to_degrees(),
            t.phi_r.to_degrees(),
            t.converged
        );
    }
}

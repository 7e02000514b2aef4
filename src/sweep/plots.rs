//! The sweep plots: amplitude against phase per unit with its fit and baseline, and
//! the C_f studies.

use super::fit::{amp, fit, Fit};
use super::spec::SweepSpec;
use super::unit::UnitResult;
use crate::plots::{line_plot, Series};
use std::path::{Path, PathBuf};

/// Axis labels of the sweep plots.
const PHASE_AXIS: &str = "flap phase phi (deg)";
const AMPLITUDE_AXIS: &str = "amplitude (N m)";

/// Amplitude against phase, closed at 360 deg (the sweep is periodic in phi).
fn closed(phases: &[f64], m: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = phases.iter().zip(m).map(|(p, z)| (*p, amp(*z))).collect();
    if let Some(&(_, a0)) = pts.first() {
        pts.push((360.0, a0));
    }
    pts
}

/// The plots: per family and harmonic, amplitude against phase with the baseline line
/// and the fitted superposition curve (the paper's Figs. 16-19, 21-24); per aero model
/// the C_f study at 3/rev (Figs. 20 and 25).
pub fn write_sweep_plots(
    dir: &Path,
    spec: &SweepSpec,
    results: &[UnitResult],
) -> (Vec<PathBuf>, Vec<String>) {
    let mut files = Vec::new();
    let mut errors = Vec::new();
    for r in results {
        let (f, e) = unit_plot(dir, spec, r);
        files.extend(f);
        errors.extend(e);
    }
    // C_f studies: the 3/rev sweep (or the first harmonic swept) of every C_f of a model.
    let n_cf = if spec.harmonics.contains(&3) {
        3
    } else {
        spec.harmonics[0]
    };
    for model in ["quasisteady", "rfa"] {
        if let Some((f, e)) = cf_study_plot(dir, spec, results, model, n_cf) {
            files.extend(f);
            errors.extend(e);
        }
    }
    (files, errors)
}

/// The fitted superposition curve's amplitude against phase, every 5 deg.
fn fit_curve(ft: &Fit, amplitude: f64) -> Vec<(f64, f64)> {
    let fine: Vec<f64> = (0..=72).map(|k| k as f64 * 5.0).collect();
    fine.iter()
        .map(|&p| {
            let (s, c) = p.to_radians().sin_cos();
            let (er, ei) = (amplitude * c, amplitude * s);
            let re = ft.z0.0 + ft.t.0 * er - ft.t.1 * ei;
            let im = ft.z0.1 + ft.t.0 * ei + ft.t.1 * er;
            (p, re.hypot(im))
        })
        .collect()
}

/// One unit's plot: every blade's amplitude against phase, blade 1's fit, the baseline.
fn unit_plot(dir: &Path, spec: &SweepSpec, r: &UnitResult) -> (Vec<PathBuf>, Vec<String>) {
    let fam = &spec.families[r.unit.family];
    let nb = r.points.first().map(|p| p.len()).unwrap_or(0);
    let mut series = Vec::new();
    for b in 0..nb {
        let m: Vec<(f64, f64)> = r.points.iter().map(|p| p[b]).collect();
        series.push(Series {
            label: format!("blade {}", b + 1),
            points: closed(&spec.phases_deg, &m),
        });
        if let Some(ft) = fit(&spec.phases_deg, &m, spec.amplitude) {
            if b == 0 {
                series.push(Series {
                    label: format!(
                        "superposition fit, blade 1 (residual {:.1}%)",
                        100.0 * ft.residual_amplitude
                    ),
                    points: fit_curve(&ft, spec.amplitude),
                });
            }
        }
    }
    if let Some((_, base)) = r.baseline.iter().find(|(n, _)| *n == r.unit.harmonic) {
        if let Some(z) = base.first() {
            series.push(Series {
                label: "uncontrolled".into(),
                points: vec![(0.0, amp(*z)), (360.0, amp(*z))],
            });
        }
    }
    let title = format!(
        "{}/rev root flap bending, {} C_f = {}, delta_f = {} deg",
        r.unit.harmonic,
        fam.model,
        fam.cf,
        spec.amplitude.to_degrees()
    );
    let stem = format!("sweep_{}", r.unit.name);
    line_plot(
        dir,
        &stem,
        &title,
        PHASE_AXIS,
        AMPLITUDE_AXIS,
        &series,
        false,
    )
}

/// A model's C_f study: blade 1's amplitude at `n_cf`/rev against phase for each C_f,
/// with its baseline; None with fewer than two C_f values to compare.
fn cf_study_plot(
    dir: &Path,
    spec: &SweepSpec,
    results: &[UnitResult],
    model: &str,
    n_cf: u32,
) -> Option<(Vec<PathBuf>, Vec<String>)> {
    let mut series = Vec::new();
    for r in results
        .iter()
        .filter(|r| spec.families[r.unit.family].model == model && r.unit.harmonic == n_cf)
    {
        let fam = &spec.families[r.unit.family];
        let m: Vec<(f64, f64)> = r.points.iter().map(|p| p[0]).collect();
        series.push(Series {
            label: format!("C_f = {}", fam.cf),
            points: closed(&spec.phases_deg, &m),
        });
        if let Some(z) = r
            .baseline
            .iter()
            .find(|(n, _)| *n == n_cf)
            .and_then(|(_, v)| v.first())
        {
            series.push(Series {
                label: format!("uncontrolled, C_f = {}", fam.cf),
                points: vec![(0.0, amp(*z)), (360.0, amp(*z))],
            });
        }
    }
    if series.len() < 4 {
        return None;
    }
    let title = format!("{n_cf}/rev root flap bending against C_f, {model}, blade 1");
    let stem = format!("cf_study_{}", if model == "rfa" { "rfa" } else { "qs" });
    Some(line_plot(
        dir,
        &stem,
        &title,
        PHASE_AXIS,
        AMPLITUDE_AXIS,
        &series,
        false,
    ))
}

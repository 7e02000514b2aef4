//! `acf sweep PARAMS`: the correlation study's phase sweeps (paper section 6.2, eq. 21).
//!
//! Open loop, delta(psi) = delta_f cos(i psi + phi) for each flap harmonic i and phase
//! phi, on a wind-tunnel-trimmed rotor whose controls are then held; for every point the
//! blade root flap bending moment at i/rev, and the uncontrolled baseline per harmonic.
//! One *unit* is one (aero model, C_f, harmonic): a rotor trimmed, its baseline, then
//! its phases in order. Units run on a [`Rig`]: in this process, or as rotor_sim and
//! hub_analyzer nodes in the unit's own namespace over DDS ([`crate::sweep_dds`]).
//!
//! The superposition model the experiment (the paper's Ref. 18) relied on,
//! M_i = z0 + T_i delta_f e^{j phi}, is fitted to each sweep: [`fit`].

use crate::case::{load_case, Case};
use crate::plots::{line_plot, Series};
use acf_common::ParamValue;
use acf_msgs::{FlapCommand, Header, HubHarmonics, RevolutionSamples, Time, TrimState};
use nalgebra::{DMatrix, DVector};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Axis labels of the sweep plots.
const PHASE_AXIS: &str = "flap phase phi (deg)";
const AMPLITUDE_AXIS: &str = "amplitude (N m)";

/// Index of root flap bending (blade y moment) among the six root loads.
const FLAP_BENDING: usize = 4;

/// One aero model and flap correction factor: a family of sweeps.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    /// aero.model: "quasisteady" or "rfa".
    pub model: String,
    /// aero.flap_correction C_f.
    pub cf: f64,
}

impl Family {
    /// Short label, e.g. "qs_cf0.2".
    pub fn label(&self) -> String {
        let m = if self.model == "rfa" { "rfa" } else { "qs" };
        format!("{m}_cf{}", self.cf)
    }

    /// Namespace-safe label, e.g. "qs_cf020".
    pub fn ns_label(&self) -> String {
        let m = if self.model == "rfa" { "rfa" } else { "qs" };
        format!("{m}_cf{:03}", (self.cf * 100.0).round() as i64)
    }
}

/// What to sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// Flap harmonics i, per rev (eq. 21).
    pub harmonics: Vec<u32>,
    /// Phases phi, deg.
    pub phases_deg: Vec<f64>,
    /// Flap amplitude delta_f, rad (the paper: 5 deg).
    pub amplitude: f64,
    /// Families (aero model, C_f).
    pub families: Vec<Family>,
    /// Periodicity residual below which a point is settled.
    pub settle_tol: f64,
    /// Most revolutions for one point.
    pub max_point_revs: usize,
    /// Most revolutions for the trim.
    pub max_trim_revs: usize,
}

impl SweepSpec {
    /// Phases 0, step, ... below 360 deg.
    pub fn phases(step_deg: f64) -> Result<Vec<f64>, String> {
        if !(step_deg > 0.0 && step_deg <= 180.0) {
            return Err(format!(
                "--step {step_deg}: the phase step must be in (0, 180] deg"
            ));
        }
        let n = (360.0 / step_deg).round() as usize;
        if ((n as f64) * step_deg - 360.0).abs() > 1e-9 {
            return Err(format!(
                "--step {step_deg}: the phase step must divide 360 deg"
            ));
        }
        Ok((0..n).map(|k| k as f64 * step_deg).collect())
    }

    /// The units, in order: every family's harmonics.
    pub fn units(&self) -> Vec<Unit> {
        let mut out = Vec::new();
        for (f, fam) in self.families.iter().enumerate() {
            for &i in &self.harmonics {
                out.push(Unit {
                    family: f,
                    harmonic: i,
                    name: format!("{}_n{i}", fam.ns_label()),
                });
            }
        }
        out
    }

    /// The parameters a family adds to the case: its aero model and C_f, and the
    /// analyser's root harmonics covering the swept ones.
    pub fn overrides(&self, fam: &Family) -> Vec<(String, String, ParamValue)> {
        let hi = self.harmonics.iter().copied().max().unwrap_or(5) as i64;
        vec![
            (
                "rotor_sim".into(),
                "aero.model".into(),
                ParamValue::String(fam.model.clone()),
            ),
            (
                "rotor_sim".into(),
                "aero.flap_correction".into(),
                ParamValue::Double(fam.cf),
            ),
            (
                "hub_analyzer".into(),
                "root_harmonic_min".into(),
                ParamValue::Integer(1),
            ),
            (
                "hub_analyzer".into(),
                "root_harmonic_max".into(),
                ParamValue::Integer(hi),
            ),
        ]
    }
}

/// One sweep on one rotor: a family's harmonic.
#[derive(Clone, Debug)]
pub struct Unit {
    /// Index into the spec's families.
    pub family: usize,
    /// Flap harmonic i.
    pub harmonic: u32,
    /// Name (and DDS namespace under /sweep).
    pub name: String,
}

/// One revolution's messages as the rig saw them.
#[derive(Clone, Debug)]
pub struct Observation {
    /// Its samples.
    pub samples: RevolutionSamples,
    /// Their harmonics.
    pub harmonics: HubHarmonics,
    /// The trim flown.
    pub trim: TrimState,
}

/// Where a unit flies: revolution by revolution, in the lockstep of DESIGN.md section 3.
pub trait Rig {
    /// Revolution 0, flown with no flap.
    fn first(&mut self) -> Result<Observation, String>;
    /// Send `cmd` (for the revolution after the last one) and return that revolution.
    fn fly(&mut self, cmd: &FlapCommand) -> Result<Observation, String>;
    /// The sweep is over: stop the rotor.
    fn finish(&mut self, _cmd: &FlapCommand) {}
}

/// Complex i/rev root flap bending of each blade, M = c - j s so that
/// M(psi) = Re(M e^{j i psi}), N m.
fn root_flap_bending(h: &HubHarmonics, n: u32) -> Result<Vec<(f64, f64)>, String> {
    if n < h.root_harmonic_min || n > h.root_harmonic_max {
        return Err(format!(
            "root harmonics {}..{} on rotor/hub_harmonics do not hold {n}/rev",
            h.root_harmonic_min, h.root_harmonic_max
        ));
    }
    let nr = (h.root_harmonic_max - h.root_harmonic_min + 1) as usize;
    (0..h.blades as usize)
        .map(|b| {
            let k = (b * 6 + FLAP_BENDING) * nr + (n - h.root_harmonic_min) as usize;
            match (h.root_cos.get(k), h.root_sin.get(k)) {
                (Some(c), Some(s)) => Ok((*c, -*s)),
                _ => Err(format!(
                    "rotor/hub_harmonics({}): root_cos/root_sin too short for blade {b}",
                    h.revolution
                )),
            }
        })
        .collect()
}

/// The measured sweep of one unit.
#[derive(Clone, Debug)]
pub struct UnitResult {
    /// The unit.
    pub unit: Unit,
    /// Trim held through the sweep, deg, eq. 4 order.
    pub trim_deg: [f64; 6],
    /// Revolutions to trim.
    pub trim_revolutions: u64,
    /// Baseline root flap bending per swept harmonic: (harmonic, per blade complex), N m.
    pub baseline: Vec<(u32, Vec<(f64, f64)>)>,
    /// Per phase: per blade complex i/rev root flap bending, N m.
    pub points: Vec<Vec<(f64, f64)>>,
    /// Revolutions each point took to settle.
    pub point_revolutions: Vec<u64>,
    /// N m per nondimensional moment (m Omega^2 R^3).
    pub moment_scale: f64,
}

fn command(for_revolution: u64, step: u32, harmonic: u32, amp: f64, phi_deg: f64) -> FlapCommand {
    let phi = phi_deg.to_radians();
    // delta_f cos(i psi + phi) = delta_f cos(phi) cos(i psi) - delta_f sin(phi) sin(i psi)
    FlapCommand {
        header: Header {
            stamp: Time::default(),
            frame_id: "rotor_hub".into(),
        },
        for_revolution,
        step,
        mode: "open_loop".into(),
        harmonics: vec![harmonic],
        cos_rad: vec![amp * phi.cos()],
        sin_rad: vec![-amp * phi.sin()],
    }
}

fn zero_command(for_revolution: u64, mode: &str) -> FlapCommand {
    FlapCommand {
        header: Header {
            stamp: Time::default(),
            frame_id: "rotor_hub".into(),
        },
        for_revolution,
        step: 0,
        mode: mode.into(),
        harmonics: vec![],
        cos_rad: vec![],
        sin_rad: vec![],
    }
}

/// Fly one unit: trim (no flap) until trimmed and periodic, take the baseline, then
/// each phase until periodic. `tick` sees (unit name, phase index or None while
/// trimming, revolutions so far).
pub fn run_unit(
    rig: &mut dyn Rig,
    spec: &SweepSpec,
    unit: &Unit,
    tick: &(dyn Fn(&str, Option<usize>, u64) + Sync),
) -> Result<UnitResult, String> {
    let mut obs = rig.first()?;
    let mut revs = 1u64;
    while !(obs.harmonics.trim_converged && obs.samples.periodicity_residual < spec.settle_tol) {
        if revs as usize >= spec.max_trim_revs {
            return Err(format!(
                "{}: not trimmed and periodic after {revs} revolutions (trim residual {:.2e}, periodicity {:.2e})",
                unit.name, obs.harmonics.trim_residual, obs.samples.periodicity_residual
            ));
        }
        let mut cmd = zero_command(obs.samples.revolution + 1, "settling");
        cmd.header.stamp = obs.harmonics.header.stamp;
        obs = rig.fly(&cmd)?;
        revs += 1;
        tick(&unit.name, None, revs);
    }
    let trim_revolutions = revs;
    let trim_deg = trim_deg(&obs.trim);
    let mut baseline = Vec::new();
    for &n in &spec.harmonics {
        baseline.push((n, root_flap_bending(&obs.harmonics, n)?));
    }
    let moment_scale = obs.harmonics.moment_scale;
    let mut points = Vec::new();
    let mut point_revolutions = Vec::new();
    for (p, &phi) in spec.phases_deg.iter().enumerate() {
        let mut k = 0u64;
        loop {
            let cmd = command(
                obs.samples.revolution + 1,
                p as u32 + 1,
                unit.harmonic,
                spec.amplitude,
                phi,
            );
            let mut cmd = cmd;
            cmd.header.stamp = obs.harmonics.header.stamp;
            obs = rig.fly(&cmd)?;
            k += 1;
            // The first revolution carries the blend from the last point's flap.
            if k >= 2 && obs.samples.periodicity_residual < spec.settle_tol {
                break;
            }
            if k as usize >= spec.max_point_revs {
                return Err(format!(
                    "{}: phase {phi} deg not periodic after {k} revolutions (periodicity {:.2e})",
                    unit.name, obs.samples.periodicity_residual
                ));
            }
        }
        tick(&unit.name, Some(p), revs + k);
        revs += k;
        points.push(root_flap_bending(&obs.harmonics, unit.harmonic)?);
        point_revolutions.push(k);
    }
    let mut cmd = zero_command(obs.samples.revolution + 1, "hold");
    cmd.header.stamp = obs.harmonics.header.stamp;
    rig.finish(&cmd);
    Ok(UnitResult {
        unit: unit.clone(),
        trim_deg,
        trim_revolutions,
        baseline,
        points,
        point_revolutions,
        moment_scale,
    })
}

/// The superposition model fitted to one sweep: M(phi) = z0 + T delta_f e^{j phi},
/// complex z0 (N m) and T (N m per rad), by linear least squares on the complex
/// harmonics (the experiment had only amplitudes; the simulation has both).
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    /// Uncontrolled term z0, N m (re, im).
    pub z0: (f64, f64),
    /// Flap transfer T_i, N m per rad (re, im).
    pub t: (f64, f64),
    /// RMS of |M - M_fit| over the phases, relative to the mean amplitude.
    pub residual_complex: f64,
    /// RMS of |M| - |M_fit| over the phases, relative to the mean amplitude.
    pub residual_amplitude: f64,
}

impl Fit {
    /// |T| delta_f / |z0|: above 1 the flap's own response dominates the curve (its
    /// mean is about |T| delta_f, so a larger T lifts the whole curve); below 1 the
    /// uncontrolled load does (the mean stays about |z0| while the peak-to-valley,
    /// 2 |T| delta_f, grows with T).
    pub fn ratio(&self, amp: f64) -> f64 {
        let z = (self.z0.0.powi(2) + self.z0.1.powi(2)).sqrt();
        let t = (self.t.0.powi(2) + self.t.1.powi(2)).sqrt() * amp;
        t / z.max(f64::MIN_POSITIVE)
    }
}

/// Fit z0 and T to measured complex harmonics `m` at phases `phi_deg`, amplitude `amp`.
pub fn fit(phi_deg: &[f64], m: &[(f64, f64)], amp: f64) -> Option<Fit> {
    let n = m.len();
    if n < 3 || phi_deg.len() != n {
        return None;
    }
    // Unknowns [z0r, z0i, tr, ti]; rows: real and imaginary parts.
    let mut a = DMatrix::zeros(2 * n, 4);
    let mut b = DVector::zeros(2 * n);
    for (k, (&p, &(mr, mi))) in phi_deg.iter().zip(m).enumerate() {
        let (s, c) = p.to_radians().sin_cos();
        let (er, ei) = (amp * c, amp * s);
        // (tr + j ti)(er + j ei) = (tr er - ti ei) + j (tr ei + ti er)
        a[(2 * k, 0)] = 1.0;
        a[(2 * k, 2)] = er;
        a[(2 * k, 3)] = -ei;
        a[(2 * k + 1, 1)] = 1.0;
        a[(2 * k + 1, 2)] = ei;
        a[(2 * k + 1, 3)] = er;
        b[2 * k] = mr;
        b[2 * k + 1] = mi;
    }
    let x = a.clone().svd(true, true).solve(&b, 1e-12).ok()?;
    let r = &a * &x - &b;
    let mean_amp = m.iter().map(|(r, i)| r.hypot(*i)).sum::<f64>() / n as f64;
    let scale = mean_amp.max(f64::MIN_POSITIVE);
    let res_c = ((0..n)
        .map(|k| r[2 * k].powi(2) + r[2 * k + 1].powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / scale;
    let fitted = &a * &x;
    let res_a = ((0..n)
        .map(|k| {
            let f = fitted[2 * k].hypot(fitted[2 * k + 1]);
            (f - m[k].0.hypot(m[k].1)).powi(2)
        })
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / scale;
    Some(Fit {
        z0: (x[0], x[1]),
        t: (x[2], x[3]),
        residual_complex: res_c,
        residual_amplitude: res_a,
    })
}

fn amp((r, i): (f64, f64)) -> f64 {
    r.hypot(i)
}

/// Amplitude against phase, closed at 360 deg (the sweep is periodic in phi).
fn closed(phases: &[f64], m: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = phases.iter().zip(m).map(|(p, z)| (*p, amp(*z))).collect();
    if let Some(&(_, a0)) = pts.first() {
        pts.push((360.0, a0));
    }
    pts
}

/// sweep.json: per family (aero model, C_f) and harmonic: phases, per-blade amplitudes
/// and complex harmonics, the baseline, and the superposition fit.
pub fn sweep_json(case: &Case, spec: &SweepSpec, results: &[UnitResult], seconds: f64) -> Value {
    let mut families = Vec::new();
    for (f, fam) in spec.families.iter().enumerate() {
        let mut hs = Vec::new();
        let mut trim = Value::Null;
        for r in results.iter().filter(|r| r.unit.family == f) {
            let nb = r.points.first().map(|p| p.len()).unwrap_or(0);
            let base = r
                .baseline
                .iter()
                .find(|(n, _)| *n == r.unit.harmonic)
                .map(|(_, v)| v.clone())
                .unwrap_or_default();
            let blades: Vec<Value> = (0..nb)
                .map(|b| {
                    let m: Vec<(f64, f64)> = r.points.iter().map(|p| p[b]).collect();
                    let fitted = fit(&spec.phases_deg, &m, spec.amplitude);
                    let amps: Vec<f64> = m.iter().map(|z| amp(*z)).collect();
                    let mean = amps.iter().sum::<f64>() / amps.len().max(1) as f64;
                    let lo = amps.iter().cloned().fold(f64::INFINITY, f64::min);
                    let hi = amps.iter().cloned().fold(0.0, f64::max);
                    json!({
                        "blade": b,
                        "amplitude_nm": amps,
                        "amplitude_nondim": amps.iter().map(|a| a / r.moment_scale).collect::<Vec<_>>(),
                        "cos_nm": m.iter().map(|z| z.0).collect::<Vec<_>>(),
                        "sin_nm": m.iter().map(|z| -z.1).collect::<Vec<_>>(),
                        "baseline_nm": base.get(b).map(|z| amp(*z)),
                        "baseline_nondim": base.get(b).map(|z| amp(*z) / r.moment_scale),
                        "mean_nm": mean,
                        "peak_to_valley_nm": hi - lo,
                        "fit": fitted.map(|ft| json!({
                            "z0_nm": [ft.z0.0, ft.z0.1],
                            "t_nm_per_rad": [ft.t.0, ft.t.1],
                            "z0_amplitude_nm": amp(ft.z0),
                            "t_delta_nm": amp(ft.t) * spec.amplitude,
                            "ratio_t_delta_over_z0": ft.ratio(spec.amplitude),
                            "regime": if ft.ratio(spec.amplitude) > 1.0 { "flap_dominated" } else { "baseline_dominated" },
                            "residual_complex": ft.residual_complex,
                            "residual_amplitude": ft.residual_amplitude,
                            "z0_minus_baseline_nm": base.get(b).map(|z| amp((ft.z0.0 - z.0, ft.z0.1 - z.1))),
                        })),
                    })
                })
                .collect();
            trim = json!(r.trim_deg);
            hs.push(json!({
                "harmonic": r.unit.harmonic,
                "unit": r.unit.name,
                "phases_deg": spec.phases_deg,
                "trim_revolutions": r.trim_revolutions,
                "point_revolutions": r.point_revolutions,
                "baseline_all_nm": r.baseline.iter().map(|(n, v)| json!({
                    "harmonic": n,
                    "amplitude_nm": v.iter().map(|z| amp(*z)).collect::<Vec<_>>(),
                })).collect::<Vec<_>>(),
                "blades": blades,
            }));
        }
        families.push(json!({
            "aero_model": fam.model,
            "flap_correction": fam.cf,
            "label": fam.label(),
            "trim_deg": trim,
            "harmonics": hs,
        }));
    }
    json!({
        "case": case.name,
        "params_file": case.params_file.display().to_string(),
        "equation": "delta = delta_f cos(i psi + phi) (paper eq. 21)",
        "amplitude_deg": spec.amplitude.to_degrees(),
        "harmonics": spec.harmonics,
        "phase_step_deg": spec.phases_deg.get(1).copied().unwrap_or(360.0),
        "settle_tol": spec.settle_tol,
        "advance_ratio": case.rotor.flight.advance_ratio,
        "blades": case.rotor.rotor.blades,
        "radius_m": case.scaling.radius_m,
        "rotor_speed_rad_s": case.scaling.omega_rad_s,
        "moment": "blade root flap bending (root_my), amplitude at i/rev",
        "wall_time_s": seconds,
        "families": families,
    })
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
    let fine: Vec<f64> = (0..=72).map(|k| k as f64 * 5.0).collect();
    let curve = |ft: &Fit| -> Vec<(f64, f64)> {
        fine.iter()
            .map(|&p| {
                let (s, c) = p.to_radians().sin_cos();
                let (er, ei) = (spec.amplitude * c, spec.amplitude * s);
                let re = ft.z0.0 + ft.t.0 * er - ft.t.1 * ei;
                let im = ft.z0.1 + ft.t.0 * ei + ft.t.1 * er;
                (p, re.hypot(im))
            })
            .collect()
    };
    for r in results {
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
                        points: curve(&ft),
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
        let (f, e) = line_plot(
            dir,
            &stem,
            &title,
            PHASE_AXIS,
            AMPLITUDE_AXIS,
            &series,
            false,
        );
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
            continue;
        }
        let title = format!("{n_cf}/rev root flap bending against C_f, {model}, blade 1");
        let stem = format!("cf_study_{}", if model == "rfa" { "rfa" } else { "qs" });
        let (f, e) = line_plot(
            dir,
            &stem,
            &title,
            PHASE_AXIS,
            AMPLITUDE_AXIS,
            &series,
            false,
        );
        files.extend(f);
        errors.extend(e);
    }
    (files, errors)
}

/// A table of the sweeps: per unit the baseline, mean, peak-to-valley, fit and regime.
pub fn table(spec: &SweepSpec, results: &[UnitResult]) -> String {
    let mut s = format!(
        "phase sweeps, delta_f = {} deg, {} phases; root flap bending at i/rev, blade 1, N m\n",
        spec.amplitude.to_degrees(),
        spec.phases_deg.len()
    );
    s += "unit              baseline      mean   peak-valley   |z0|   |T|delta  ratio  regime              fit res\n";
    for r in results {
        let m: Vec<(f64, f64)> = r.points.iter().map(|p| p[0]).collect();
        let amps: Vec<f64> = m.iter().map(|z| amp(*z)).collect();
        let mean = amps.iter().sum::<f64>() / amps.len().max(1) as f64;
        let ptv = amps.iter().cloned().fold(0.0, f64::max)
            - amps.iter().cloned().fold(f64::INFINITY, f64::min);
        let base = r
            .baseline
            .iter()
            .find(|(n, _)| *n == r.unit.harmonic)
            .and_then(|(_, v)| v.first().map(|z| amp(*z)))
            .unwrap_or(f64::NAN);
        match fit(&spec.phases_deg, &m, spec.amplitude) {
            Some(ft) => {
                let ratio = ft.ratio(spec.amplitude);
                s +=
                    &format!(
                    "{:<16} {:>9.3} {:>9.3} {:>11.3} {:>8.3} {:>9.3} {:>6.2}  {:<18} {:>6.2}%\n",
                    r.unit.name,
                    base,
                    mean,
                    ptv,
                    amp(ft.z0),
                    amp(ft.t) * spec.amplitude,
                    ratio,
                    if ratio > 1.0 { "flap dominated" } else { "baseline dominated" },
                    100.0 * ft.residual_amplitude
                )
            }
            None => {
                s += &format!(
                    "{:<16} {base:>9.3} {mean:>9.3} {ptv:>11.3}  (too few phases to fit)\n",
                    r.unit.name
                )
            }
        }
    }
    s
}

/// Load the case of one family: the params file, the user's overrides, then the
/// family's (aero model, C_f, analyser range).
pub fn family_case(
    params: &Path,
    user: &[(String, String, ParamValue)],
    spec: &SweepSpec,
    fam: &Family,
) -> Result<Case, String> {
    let mut ov = user.to_vec();
    ov.extend(spec.overrides(fam));
    load_case(params, &ov).map_err(|e| format!("invalid parameters:\n{e}"))
}

/// The trim a unit's rotor holds, deg, eq. 4 order, from its TrimState.
pub fn trim_deg(t: &TrimState) -> [f64; 6] {
    [
        t.alpha_r, t.theta_0, t.theta_1c, t.theta_1s, t.theta_tr, t.phi_r,
    ]
    .map(f64::to_degrees)
}

/// The sweep's bag: every unit's topics under /sweep/<unit>, written by all workers.
pub struct SweepBag {
    writer: std::sync::Mutex<Option<acf_bag::BagWriter>>,
    error: std::sync::Mutex<Option<String>>,
}

/// The topics a unit records, relative to its namespace.
pub const UNIT_TOPICS: [acf_ros::topics::TopicSpec; 4] = [
    acf_ros::topics::REVOLUTION,
    acf_ros::topics::HUB_HARMONICS,
    acf_ros::topics::TRIM,
    acf_ros::topics::FLAP_COMMAND,
];

/// Absolute name of a contract topic in a unit's namespace.
pub fn unit_topic(unit: &str, spec: &acf_ros::topics::TopicSpec) -> String {
    format!("/sweep/{unit}/{}", spec.name.trim_start_matches('/'))
}

impl SweepBag {
    /// A new bag in `dir`.
    pub fn create(dir: &Path) -> Result<Self, String> {
        let w = acf_bag::BagWriter::create(dir)
            .map_err(|e| format!("cannot create the bag in {}: {e}", dir.display()))?;
        Ok(SweepBag {
            writer: std::sync::Mutex::new(Some(w)),
            error: std::sync::Mutex::new(None),
        })
    }

    fn fail(&self, e: String) {
        if let Ok(mut g) = self.error.lock() {
            g.get_or_insert(e);
        }
    }

    /// Add a unit's topics.
    pub fn add_unit(&self, unit: &str) {
        if let Ok(mut g) = self.writer.lock() {
            if let Some(w) = g.as_mut() {
                for s in UNIT_TOPICS {
                    let t = acf_bag::TopicInfo::new(
                        &unit_topic(unit, &s),
                        &s.full_type(),
                        crate::bag::qos(&s),
                    );
                    if let Err(e) = w.add_topic(&t) {
                        self.fail(format!("bag topic {}: {e}", unit_topic(unit, &s)));
                    }
                }
            }
        }
    }

    /// Write one message of a unit at its sim-time stamp.
    pub fn put<T: serde::Serialize>(
        &self,
        unit: &str,
        spec: &acf_ros::topics::TopicSpec,
        h: &Header,
        m: &T,
    ) {
        let topic = unit_topic(unit, spec);
        if let Ok(mut g) = self.writer.lock() {
            if let Some(w) = g.as_mut() {
                if let Err(e) = w.write(&topic, crate::bag::stamp_ns(h), m) {
                    self.fail(format!("bag write on {topic}: {e}"));
                } else if spec.name == acf_ros::topics::REVOLUTION.name {
                    // A chunk per revolution: a sweep stopped midway keeps its bag.
                    let _ = w.flush();
                }
            }
        }
    }

    /// Finish the bag; returns the messages written or the first error.
    pub fn finish(self) -> Result<u64, String> {
        if let Some(e) = self.error.into_inner().ok().flatten() {
            if let Some(w) = self.writer.into_inner().ok().flatten() {
                let _ = w.finish();
            }
            return Err(e);
        }
        match self.writer.into_inner().ok().flatten() {
            Some(w) => w
                .finish()
                .map(|s| s.messages)
                .map_err(|e| format!("bag not finished: {e}")),
            None => Err("bag writer lost".into()),
        }
    }
}

/// A unit flown in this process: the rotor task (the rotor_sim node's loop) and the
/// hub_analyzer library with the same messages the nodes exchange.
pub struct InProcessRig<'a> {
    task: rotor_sim_node::task::RotorTask,
    case: &'a Case,
    unit: String,
    bag: &'a SweepBag,
}

impl<'a> InProcessRig<'a> {
    /// The rotor of `case`, recording under `unit`.
    pub fn new(case: &'a Case, unit: &str, bag: &'a SweepBag) -> Result<Self, String> {
        bag.add_unit(unit);
        Ok(InProcessRig {
            task: rotor_sim_node::task::RotorTask::new(
                case.rotor.clone(),
                case.scaling,
                case.run.clone(),
            )?,
            case,
            unit: unit.to_string(),
            bag,
        })
    }

    fn revolution(&mut self) -> Result<Observation, String> {
        use acf_ros::topics::{HUB_HARMONICS, REVOLUTION, TRIM};
        let rev = self.task.fly().map_err(|e| format!("{}: {e}", self.unit))?;
        let (samples, trim) = (rev.samples, rev.trim);
        self.bag.put(&self.unit, &TRIM, &trim.header, &trim);
        self.bag
            .put(&self.unit, &REVOLUTION, &samples.header, &samples);
        let harmonics = hub_analyzer::analyze(&samples, &self.case.analyzer).map_err(|e| {
            format!(
                "{}: hub_analyzer rejected revolution {}: {e}",
                self.unit, rev.result.revolution
            )
        })?;
        self.bag
            .put(&self.unit, &HUB_HARMONICS, &harmonics.header, &harmonics);
        Ok(Observation {
            samples,
            harmonics,
            trim,
        })
    }
}

impl Rig for InProcessRig<'_> {
    fn first(&mut self) -> Result<Observation, String> {
        self.revolution()
    }

    fn fly(&mut self, cmd: &FlapCommand) -> Result<Observation, String> {
        self.bag
            .put(&self.unit, &acf_ros::topics::FLAP_COMMAND, &cmd.header, cmd);
        // The sweep is this rotor's only commander: a refused command would wait
        // forever, so it ends the unit at once, where the node would time out.
        self.task
            .offer(cmd, "the sweep")
            .map_err(|(_, line)| format!("{}: {line}", self.unit))?;
        self.revolution()
    }

    fn finish(&mut self, cmd: &FlapCommand) {
        self.bag
            .put(&self.unit, &acf_ros::topics::FLAP_COMMAND, &cmd.header, cmd);
    }
}

/// Where the units fly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// The libraries in this process.
    InProcess,
    /// rotor_sim and hub_analyzer nodes per unit over DDS.
    Dds,
}

/// How the units are flown: how many at once, and where.
#[derive(Clone, Copy, Debug)]
pub struct Pool {
    /// Units at once.
    pub workers: usize,
    /// In this process or over DDS.
    pub transport: Transport,
}

/// Run every unit of `spec` on the pool. `cases[f]` is family f's case.
/// Returns the units flown (in unit order) and the errors of those that failed.
pub fn run_sweep(
    cases: &[Case],
    user_text: &[(String, String, String)],
    spec: &SweepSpec,
    pool: Pool,
    bag: &SweepBag,
    run_dir: &Path,
    tick: &(dyn Fn(&str, Option<usize>, u64) + Sync),
) -> (Vec<UnitResult>, Vec<String>) {
    let (workers, transport) = (pool.workers, pool.transport);
    let units = spec.units();
    if transport == Transport::Dds {
        if let Err(e) = write_namespaced_params(&cases[0].params_file, &run_dir.join("params.yaml"))
        {
            return (Vec::new(), vec![e]);
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new(Vec::new());
    let errors = std::sync::Mutex::new(Vec::new());
    let stop = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|sc| {
        for _ in 0..workers.max(1) {
            sc.spawn(|| loop {
                if stop.load(std::sync::atomic::Ordering::SeqCst) {
                    break;
                }
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(unit) = units.get(k) else { break };
                let case = &cases[unit.family];
                let r = match transport {
                    Transport::InProcess => InProcessRig::new(case, &unit.name, bag)
                        .and_then(|mut rig| run_unit(&mut rig, spec, unit, tick)),
                    Transport::Dds => {
                        let mut ov: Vec<(String, String, String)> = user_text.to_vec();
                        ov.extend(
                            spec.overrides(&spec.families[unit.family])
                                .into_iter()
                                .map(|(n, key, v)| (n, key, v.to_string())),
                        );
                        crate::sweep_dds::DdsRig::start(case, &unit.name, &ov, bag, run_dir)
                            .and_then(|mut rig| {
                                let r = run_unit(&mut rig, spec, unit, tick);
                                rig.stop();
                                r
                            })
                    }
                };
                match r {
                    Ok(r) => out.lock().map(|mut o| o.push((k, r))).unwrap_or(()),
                    Err(e) => {
                        // A failed unit stops the sweep: the bag and the units done stay.
                        stop.store(true, std::sync::atomic::Ordering::SeqCst);
                        errors.lock().map(|mut v| v.push(e)).unwrap_or(());
                    }
                }
            });
        }
    });
    let mut done = out.into_inner().unwrap_or_default();
    done.sort_by_key(|(k, _)| *k);
    (
        done.into_iter().map(|(_, r)| r).collect(),
        errors.into_inner().unwrap_or_default(),
    )
}

/// Copy a params file for nodes in any namespace: each top-level node key `name:`
/// becomes `/**/name:` (rclcpp matches a plain `name` only in the root namespace, and
/// every unit's nodes live under /sweep/<unit>). Comments and lines are kept.
pub fn write_namespaced_params(src: &Path, dst: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(src).map_err(|e| format!("{}: {e}", src.display()))?;
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.lines() {
        let top = !line.starts_with([' ', '\t', '#', '-', '/']) && !line.is_empty();
        match line.split_once(':') {
            Some((key, rest)) if top && !key.contains(' ') && !key.contains('*') => {
                out += &format!("/**/{key}:{rest}\n");
            }
            _ => {
                out += line;
                out.push('\n');
            }
        }
    }
    std::fs::write(dst, out).map_err(|e| format!("{}: {e}", dst.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The superposition fit recovers z0 and T from exact data, and its residual sees
    /// a departure from superposition.
    #[test]
    fn fit_recovers_superposition() {
        let (z0, t, amp) = ((0.3, -0.2), (1.5, 0.7), 5f64.to_radians());
        let phis = SweepSpec::phases(30.0).unwrap();
        let m: Vec<(f64, f64)> = phis
            .iter()
            .map(|p| {
                let (s, c) = p.to_radians().sin_cos();
                let (er, ei) = (amp * c, amp * s);
                (z0.0 + t.0 * er - t.1 * ei, z0.1 + t.0 * ei + t.1 * er)
            })
            .collect();
        let f = fit(&phis, &m, amp).unwrap();
        assert!((f.z0.0 - z0.0).abs() < 1e-12 && (f.z0.1 - z0.1).abs() < 1e-12);
        assert!((f.t.0 - t.0).abs() < 1e-10 && (f.t.1 - t.1).abs() < 1e-10);
        assert!(f.residual_complex < 1e-12 && f.residual_amplitude < 1e-12);
        // A 2 phi term is not superposition: the residual says so.
        let bent: Vec<(f64, f64)> = phis
            .iter()
            .zip(&m)
            .map(|(p, z)| (z.0 + 0.05 * (2.0 * p.to_radians()).cos(), z.1))
            .collect();
        assert!(fit(&phis, &bent, amp).unwrap().residual_complex > 0.05);
    }

    #[test]
    fn phases_divide_the_circle() {
        assert_eq!(
            SweepSpec::phases(90.0).unwrap(),
            vec![0.0, 90.0, 180.0, 270.0]
        );
        assert_eq!(SweepSpec::phases(15.0).unwrap().len(), 24);
        assert!(SweepSpec::phases(7.0).unwrap_err().contains("divide 360"));
        assert!(SweepSpec::phases(0.0).is_err());
    }

    /// The i/rev root flap bending is read from the layout of HubHarmonics.
    #[test]
    fn root_flap_bending_layout() {
        let (lo, hi, nb) = (1u32, 5u32, 2usize);
        let nr = (hi - lo + 1) as usize;
        let mut h = HubHarmonics {
            blades: nb as u32,
            root_harmonic_min: lo,
            root_harmonic_max: hi,
            root_cos: vec![0.0; nb * 6 * nr],
            root_sin: vec![0.0; nb * 6 * nr],
            ..Default::default()
        };
        let k = (6 + FLAP_BENDING) * nr + 2; // blade 1, 3/rev
        h.root_cos[k] = 2.0;
        h.root_sin[k] = 0.5;
        let m = root_flap_bending(&h, 3).unwrap();
        assert_eq!(m, vec![(0.0, 0.0), (2.0, -0.5)]);
        assert!(root_flap_bending(&h, 6)
            .unwrap_err()
            .contains("do not hold 6/rev"));
    }

    #[test]
    fn namespaced_params_keep_lines() {
        let dir = std::env::temp_dir().join(format!("acf-sweep-ns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("a.yaml");
        std::fs::write(&src, "# c: x\nrotor_sim:\n  ros__parameters:\n    a: 1\n/**/hub_analyzer:\n  ros__parameters: {}\n").unwrap();
        write_namespaced_params(&src, &dir.join("b.yaml")).unwrap();
        let out = std::fs::read_to_string(dir.join("b.yaml")).unwrap();
        assert_eq!(out, "# c: x\n/**/rotor_sim:\n  ros__parameters:\n    a: 1\n/**/hub_analyzer:\n  ros__parameters: {}\n");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

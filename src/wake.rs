//! `acf wake PARAMS`: the free wake of a flight case (paper section 2, eq. 1 and eq. 6),
//! trimmed without flap control: the induced inflow over the disk, the tip-vortex
//! geometry in top and side views, the blade-vortex miss distance at the tip over
//! azimuth (the paper's last conclusion), and the tip sectional lift against uniform
//! inflow, whose higher harmonics are the BVI impulses. Plots, wake.json and a table.

use crate::case::Case;
use crate::plots::{disk_map, equal_aspect_chart, line_plot, render, Series};
use crate::summary::{loads_json, LOADS};
use hub_analyzer::fourier::harmonics;
use indicatif::{ProgressBar, ProgressStyle};
use rotor_sim::config::{InflowModel, RotorConfig};
use rotor_sim::inflow::free_wake::{FreeWake, Miss, BIRTH_SECTORS};
use rotor_sim::inflow::momentum::{drees, glauert};
use rotor_sim::rotor::{RevolutionResult, Rotor};
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Periodicity tolerance of the trimmed response, as the controller's default.
const PERIODIC_TOL: f64 = 1e-6;

/// Lowest harmonic counted as BVI content of the tip lift, per rev: above the Nb/rev
/// and 2 Nb/rev content that uniform inflow already has for four blades.
pub const BVI_HARMONIC_MIN: usize = 10;

/// RMS of the harmonics `n_min` and up of one revolution of samples (Parseval:
/// (a_n^2 + b_n^2) / 2 per harmonic), up to the highest one the samples resolve.
pub fn high_harmonic_rms(samples: &[f64], n_min: usize) -> f64 {
    let n_max = (samples.len() / 2).saturating_sub(1);
    if n_max < n_min {
        return 0.0;
    }
    let (c, s) = harmonics(samples, n_max);
    (n_min..=n_max)
        .map(|n| 0.5 * (c[n] * c[n] + s[n] * s[n]))
        .sum::<f64>()
        .sqrt()
}

/// Trailing-azimuth sector k of the geometry residual by birth, "lo-hi" deg.
fn sector_label(k: usize) -> String {
    let w = 360 / BIRTH_SECTORS;
    format!("{}-{}", k * w, (k + 1) * w)
}

/// The first turn's movement in the last sweep by trailing azimuth, as JSON
/// {"0-30": R, ...}.
fn by_birth_json(wake: &FreeWake) -> serde_json::Value {
    let by = wake.geometry_residual_by_birth_azimuth();
    serde_json::Value::Object(
        (0..BIRTH_SECTORS)
            .map(|k| (sector_label(k), json!(by[k])))
            .collect(),
    )
}

/// The same as one line of the table.
fn by_birth_line(wake: &FreeWake) -> String {
    let by = wake.geometry_residual_by_birth_azimuth();
    (0..BIRTH_SECTORS)
        .map(|k| format!("{} {:.1e}", sector_label(k), by[k]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A rotor trimmed (propulsive trim as the params say, no flap) to convergence.
pub struct Trimmed {
    /// The rotor at its converged state.
    pub rotor: Rotor,
    /// Its last revolution.
    pub last: RevolutionResult,
    /// Revolutions flown.
    pub revolutions: usize,
    /// Trim, periodicity and (free wake) eq. 6 all converged.
    pub converged: bool,
    /// Per revolution, from the first.
    pub history: Vec<RevolutionRecord>,
}

/// What one revolution of the trim did.
pub struct RevolutionRecord {
    /// Trim residual (largest), periodicity, eq. 6 residual, geometry residual (first
    /// turn) and the same over the disk only (R; 0: geometry held).
    pub residuals: [f64; 5],
    /// Nb/rev hub loads of the revolution (as `nbrev_hub_loads`).
    pub hub_loads_nbrev: [f64; 6],
}

/// Trim `cfg` to convergence within `max_revs`, with a progress line per revolution.
pub fn trim(
    cfg: RotorConfig,
    max_revs: usize,
    label: &str,
    quiet: bool,
) -> Result<Trimmed, String> {
    let blades = cfg.rotor.blades;
    let mut rotor = Rotor::new(cfg)?;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(max_revs as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{prefix} [{elapsed_precise}] {bar:30} {pos}/{len} rev  {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b.set_prefix(label.to_string());
        b
    };
    let mut revolutions = 0;
    let mut history = Vec::new();
    let (last, converged) = rotor
        .run_to_convergence(PERIODIC_TOL, max_revs, &mut |r| {
            revolutions += 1;
            history.push(RevolutionRecord {
                residuals: [
                    r.trim_residuals.iter().fold(0.0f64, |m, v| m.max(v.abs())),
                    r.periodicity_residual,
                    r.wake_residual,
                    r.wake_geometry_residual,
                    r.wake_geometry_residual_over_disk,
                ],
                hub_loads_nbrev: nbrev_hub_loads(r, blades),
            });
            bar.set_position(revolutions as u64);
            let wake = if r.wake_residual >= 0.0 {
                format!(
                    "  eq. 6 residual {:.1e}  geometry {}",
                    r.wake_residual,
                    if r.wake_geometry_residual > 0.0 {
                        format!("moved {:.1e} R", r.wake_geometry_residual)
                    } else {
                        "held".into()
                    }
                )
            } else {
                String::new()
            };
            bar.set_message(format!(
                "trim residual {:.1e}  periodicity {:.1e}{wake}",
                r.trim_residuals.iter().fold(0.0f64, |m, v| m.max(v.abs())),
                r.periodicity_residual
            ));
        })
        .map_err(|e| format!("{label}: {e} (after {revolutions} revolutions)"))?;
    bar.finish_and_clear();
    Ok(Trimmed {
        rotor,
        last,
        revolutions,
        converged,
        history,
    })
}

/// Nb/rev amplitude of each fixed-frame hub load (FHX FHY FHZ MHX MHY MHZ,
/// nondimensional as the controller's z) over a revolution: the vibratory loads the
/// controller of eq. 14 acts on, so a wake resolution study reads the loads it changes.
pub fn nbrev_hub_loads(r: &RevolutionResult, blades: usize) -> [f64; 6] {
    let mut a = [f64::NAN; 6];
    for (i, ai) in a.iter_mut().enumerate() {
        let x: Vec<f64> = r.hub.iter().map(|h| h[i]).collect();
        let (c, s) = harmonics(&x, blades);
        *ai = c[blades].hypot(s[blades]);
    }
    a
}

/// Thrust coefficient C_T of a revolution's mean hub loads.
fn thrust_coefficient(rotor: &Rotor, r: &RevolutionResult) -> f64 {
    r.mean_hub[2] / (rotor.config().air_density() * PI)
}

/// What the wake report shows of the two trimmed rotors: inflow against momentum
/// theory, the tip lift's BVI content, and the blade-vortex miss distance.
struct Analysis<'a> {
    /// Advance ratio mu.
    mu: f64,
    /// Thrust coefficient of the free-wake rotor.
    ct: f64,
    /// Glauert's momentum inflow at that C_T.
    lambda_momentum: f64,
    /// The wake's linear inflow fit lambda_0 + kx r cos(psi) + ky r sin(psi).
    lambda0: f64,
    kx: f64,
    ky: f64,
    /// The wake's mean induced inflow.
    mean: f64,
    /// Drees' kx and ky at this mu and inflow.
    kx_drees: f64,
    ky_drees: f64,
    /// Blade 1's tip lift over the last revolution, free wake and uniform inflow.
    lift_fw: &'a [f64],
    lift_un: &'a [f64],
    /// RMS of the tip lift's BVI harmonics, free wake and uniform inflow.
    bvi_fw: f64,
    bvi_un: f64,
    /// Nb/rev hub loads of the last revolution, free wake and uniform inflow.
    nbrev_fw: [f64; 6],
    nbrev_un: [f64; 6],
    /// Wake azimuths, deg.
    psi_deg: Vec<f64>,
    /// Blade 1's tip to the nearest tip vortex, 3-D, and the vortex height, per azimuth.
    miss: Vec<(f64, f64)>,
    /// Where the closest tip vortex crosses the blade outboard of 0.7 R, per azimuth.
    crossing: Vec<Miss>,
    /// The closest approach, R, and its azimuth, deg.
    min_miss: f64,
    min_at: f64,
    /// Induced inflow seen by blade 1 at each wake azimuth, per radial panel.
    map: Vec<Vec<f64>>,
}

/// Run `acf wake`: trims the case with the free wake and with uniform inflow, writes
/// the plots and wake.json into `out`, and returns the table, the JSON and the files.
pub fn run(
    case: &Case,
    out: &Path,
    quiet: bool,
) -> Result<(String, serde_json::Value, Vec<PathBuf>), String> {
    let max_revs = case.run.max_revolutions as usize;
    let mut cfg = case.rotor.clone();
    let asked = cfg.inflow_model;
    cfg.inflow_model = InflowModel::FreeWake;
    let mut uni_cfg = case.rotor.clone();
    uni_cfg.inflow_model = InflowModel::Uniform;
    let fw = trim(cfg, max_revs, "free wake", quiet)?;
    let un = trim(uni_cfg, max_revs, "uniform", quiet)?;
    let wake = fw.rotor.wake().ok_or("the rotor built no free wake")?;
    let a = analyse(case, &fw, &un, wake);

    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut files = write_plots(out, case, wake, &a);
    let value = wake_json(case, asked, &fw, &un, wake, &a);
    let path = out.join("wake.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&value).unwrap_or_default(),
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    files.push(path.clone());
    let text = wake_table(&case.name, &fw, wake, &a, &path);
    Ok((text, value, files))
}

/// The free-wake rotor's inflow, tip lift and miss distance against the uniform one's.
fn analyse<'a>(case: &Case, fw: &'a Trimmed, un: &'a Trimmed, wake: &FreeWake) -> Analysis<'a> {
    let mu = case.rotor.flight.advance_ratio;
    let ct = thrust_coefficient(&fw.rotor, &fw.last);
    let free = fw.rotor.helicopter().free_stream(&fw.rotor.trim());
    let lambda_free = -free.z;
    let lambda_momentum = glauert(ct, mu, lambda_free);
    let (lambda0, kx, ky) = wake.linear_fit();
    let mean = wake.mean_inflow();
    let (kx_drees, ky_drees) = drees(mu, lambda_momentum + lambda_free);

    // Tip lift of blade 1 over the last revolution: free wake against uniform inflow.
    let lift_fw = &fw.last.tip_lift[0];
    let lift_un = &un.last.tip_lift[0];
    let bvi_fw = high_harmonic_rms(lift_fw, BVI_HARMONIC_MIN);
    let bvi_un = high_harmonic_rms(lift_un, BVI_HARMONIC_MIN);
    let blades = case.rotor.rotor.blades;
    let nbrev_fw = nbrev_hub_loads(&fw.last, blades);
    let nbrev_un = nbrev_hub_loads(&un.last, blades);

    let n = wake.steps();
    let psi_deg: Vec<f64> = (0..n).map(|i| 360.0 * i as f64 / n as f64).collect();
    let miss = wake.tip_miss_distance();
    let crossing = wake.miss_distance(0.7);
    let min_miss = miss.iter().map(|m| m.0).fold(f64::INFINITY, f64::min);
    let min_at = miss
        .iter()
        .position(|m| m.0 == min_miss)
        .map(|i| psi_deg[i])
        .unwrap_or(f64::NAN);
    let map: Vec<Vec<f64>> = (0..n).map(|i| wake.inflow_row(0, i).to_vec()).collect();
    Analysis {
        mu,
        ct,
        lambda_momentum,
        lambda0,
        kx,
        ky,
        mean,
        kx_drees,
        ky_drees,
        lift_fw,
        lift_un,
        bvi_fw,
        bvi_un,
        nbrev_fw,
        nbrev_un,
        psi_deg,
        miss,
        crossing,
        min_miss,
        min_at,
        map,
    }
}

/// The inflow map, the tip-vortex views, the miss distance and the tip lift; the files
/// written (the plot errors go to stderr).
fn write_plots(out: &Path, case: &Case, wake: &FreeWake, an: &Analysis) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut errors = Vec::new();
    let mut keep = |(f, e): (Vec<PathBuf>, Vec<String>)| {
        files.extend(f);
        errors.extend(e);
    };
    let name = &case.name;

    // Disk map of the induced inflow seen by blade 1 at each wake azimuth.
    let psi_rad: Vec<f64> = an.psi_deg.iter().map(|d| d.to_radians()).collect();
    let map = &an.map;
    let title = format!("{name}: free-wake induced inflow lambda_i (down +)");
    keep(render(
        out,
        "inflow_map",
        (820, 700),
        &|a| disk_map(a, &title, "lambda_i", &psi_rad, wake.edges(), map),
        &|a| disk_map(a, &title, "lambda_i", &psi_rad, wake.edges(), map),
    ));
    plot_tip_vortices(out, name, case.rotor.rotor.blades, wake, &mut keep);
    keep(line_plot(
        out,
        "miss_distance",
        &format!("{name}: blade-vortex miss distance, blade 1"),
        "azimuth of blade 1, deg",
        "distance / R",
        &[
            Series {
                label: "tip to nearest tip vortex (3-D)".into(),
                points: an
                    .psi_deg
                    .iter()
                    .copied()
                    .zip(an.miss.iter().map(|m| m.0))
                    .collect(),
            },
            Series {
                label: "vortex height where it crosses r >= 0.7 R".into(),
                points: an
                    .psi_deg
                    .iter()
                    .copied()
                    .zip(an.crossing.iter().map(|m| m.height))
                    .collect(),
            },
        ],
        false,
    ));
    let steps = an.lift_fw.len();
    let az = |v: &[f64]| -> Vec<(f64, f64)> {
        v.iter()
            .enumerate()
            .map(|(k, y)| (360.0 * k as f64 / steps as f64, *y))
            .collect()
    };
    keep(line_plot(
        out,
        "tip_lift",
        &format!("{name}: sectional lift at the tip station, blade 1"),
        "azimuth of blade 1, deg",
        "L (nondimensional)",
        &[
            Series {
                label: "free wake".into(),
                points: az(an.lift_fw),
            },
            Series {
                label: "uniform inflow".into(),
                points: az(an.lift_un),
            },
        ],
        false,
    ));
    for e in &errors {
        eprintln!("acf wake: plot: {e}");
    }
    files
}

/// The tip vortices at the instant blade 1 is at psi = 0, in top and side views.
fn plot_tip_vortices(
    out: &Path,
    name: &str,
    nb: usize,
    wake: &FreeWake,
    keep: &mut dyn FnMut((Vec<PathBuf>, Vec<String>)),
) {
    let ages = wake.age_steps();
    let vortex = |b: usize, f: &dyn Fn([f64; 3]) -> (f64, f64)| Series {
        label: format!("blade {} tip vortex", b + 1),
        points: (0..=ages)
            .map(|j| {
                let p = wake.tip_node(b, 0, j);
                f([p.x, p.y, p.z])
            })
            .collect(),
    };
    let mut top: Vec<Series> = (0..nb).map(|b| vortex(b, &|p| (p[0], p[1]))).collect();
    top.push(Series {
        label: "disk edge".into(),
        points: (0..=120)
            .map(|k| {
                let a = 2.0 * PI * k as f64 / 120.0;
                (a.cos(), a.sin())
            })
            .collect(),
    });
    let side: Vec<Series> = (0..nb).map(|b| vortex(b, &|p| (p[0], p[2]))).collect();
    let t_top = format!("{name}: tip vortices, top view (blade 1 at psi = 0)");
    let t_side = format!("{name}: tip vortices, side view");
    keep(render(
        out,
        "tip_vortex_top",
        (900, 700),
        &|a| equal_aspect_chart(a, &t_top, "x/R (downstream)", "y/R (advancing side)", &top),
        &|a| equal_aspect_chart(a, &t_top, "x/R (downstream)", "y/R (advancing side)", &top),
    ));
    keep(render(
        out,
        "tip_vortex_side",
        (1000, 450),
        &|a| equal_aspect_chart(a, &t_side, "x/R (downstream)", "z/R (up)", &side),
        &|a| equal_aspect_chart(a, &t_side, "x/R (downstream)", "z/R (up)", &side),
    ));
}

/// wake.json: the resolution, convergence, inflow, trims, tip lift, miss distance,
/// inflow map and blade 1's tip vortex.
fn wake_json(
    case: &Case,
    asked: InflowModel,
    fw: &Trimmed,
    un: &Trimmed,
    wake: &FreeWake,
    a: &Analysis,
) -> serde_json::Value {
    let s = wake.settings();
    let ages = wake.age_steps();
    let (miss, crossing) = (&a.miss, &a.crossing);
    json!({
        "case": case.name,
        "params_inflow_model": format!("{asked:?}"),
        "resolution": {
            "step_deg": 360.0 / s.steps as f64,
            "turns": s.turns,
            "far_turns": s.far_turns,
            "far_segment_steps": s.far_stride,
            "near_wake_steps": s.near_wake_steps,
            "tip_core_r": s.tip_core,
            "near_wake_core_r": s.near_core,
            "core_model": format!("{:?}", s.core),
            "radial_panels": s.radial_panels,
            "inboard_trailers": s.inboard_trailers,
        },
        "revolutions": {"free_wake": fw.revolutions, "uniform": un.revolutions},
        "converged": {"free_wake": fw.converged, "uniform": un.converged},
        "geometry_updates": wake.geometry_updates(),
        "geometry_residual": wake.geometry_residual(),
        "geometry_residual_by_birth_azimuth": by_birth_json(wake),
        "geometry_residual_over_disk": wake.geometry_residual_over_disk(),
        "history": fw.history.iter().enumerate().map(|(k, r)| {
            let h = r.residuals;
            json!({
                "revolution": k, "trim_residual": h[0], "periodicity": h[1],
                "wake_residual": h[2], "wake_geometry_residual": h[3],
                "wake_geometry_residual_over_disk": h[4],
                "hub_loads_nbrev": loads_json(&r.hub_loads_nbrev),
            })
        }).collect::<Vec<_>>(),
        "eq6_residual": fw.last.wake_residual,
        "ct": a.ct,
        "inflow": {
            "mean_lambda_i": a.mean,
            "linear_fit": {"lambda_0": a.lambda0, "kx": a.kx, "ky": a.ky},
            "momentum_lambda_i": a.lambda_momentum,
            "drees": {"kx": a.kx_drees, "ky": a.ky_drees},
        },
        "hub_loads_nbrev": {
            "free_wake": loads_json(&a.nbrev_fw),
            "uniform": loads_json(&a.nbrev_un),
        },
        "trim_deg": {
            "free_wake": fw.rotor.trim().iter().map(|v| v.to_degrees()).collect::<Vec<_>>(),
            "uniform": un.rotor.trim().iter().map(|v| v.to_degrees()).collect::<Vec<_>>(),
        },
        "tip_lift": {
            "harmonic_min": BVI_HARMONIC_MIN,
            "high_harmonic_rms_free_wake": a.bvi_fw,
            "high_harmonic_rms_uniform": a.bvi_un,
            "free_wake": a.lift_fw,
            "uniform": a.lift_un,
        },
        "miss_distance": {
            "psi_deg": a.psi_deg,
            "tip_3d": miss.iter().map(|m| m.0).collect::<Vec<_>>(),
            "tip_3d_height": miss.iter().map(|m| m.1).collect::<Vec<_>>(),
            "crossing_height": crossing.iter().map(|m| if m.height.is_finite() { json!(m.height) } else { json!(null) }).collect::<Vec<_>>(),
            "crossing_r": crossing.iter().map(|m| if m.r.is_finite() { json!(m.r) } else { json!(null) }).collect::<Vec<_>>(),
            "min_tip_3d": a.min_miss,
            "min_tip_3d_psi_deg": a.min_at,
        },
        "inflow_map": {"psi_deg": a.psi_deg, "r_edges": wake.edges(), "lambda_i": a.map},
        "tip_vortex_blade1_psi0": (0..=ages).map(|j| { let p = wake.tip_node(0, 0, j); [p.x, p.y, p.z] }).collect::<Vec<_>>(),
    })
}

/// The printed table: convergence, resolution, inflow against momentum theory and
/// Drees, the tip lift's BVI content and the closest blade-vortex approach.
fn wake_table(name: &str, fw: &Trimmed, wake: &FreeWake, a: &Analysis, path: &Path) -> String {
    let s = wake.settings();
    let Analysis {
        mu,
        ct,
        mean,
        lambda_momentum,
        lambda0,
        kx,
        kx_drees,
        ky,
        ky_drees,
        bvi_fw,
        bvi_un,
        min_miss,
        min_at,
        ..
    } = *a;
    let mut text = format!(
        "free wake of {name} (mu = {mu:.3}): {} revolutions, {} geometry sweeps (last moved the first turn {:.1e} R, {:.1e} R over the disk), eq. 6 residual {:.1e}{}\n",
        fw.revolutions,
        wake.geometry_updates(),
        wake.geometry_residual(),
        wake.geometry_residual_over_disk(),
        fw.last.wake_residual,
        if fw.converged { "" } else { "  NOT CONVERGED" }
    );
    text.push_str(&format!(
        "first turn's movement in the last sweep by trailing azimuth, R:\n  {}\n",
        by_birth_line(wake)
    ));
    text.push_str(&format!(
        "resolution: {:.1} deg step, {} turns + {} far, K_NW {}, tip core {:.4} R ({:?}), {} radial panels\n",
        360.0 / s.steps as f64,
        s.turns,
        s.far_turns,
        s.near_wake_steps,
        s.tip_core,
        s.core,
        s.radial_panels
    ));
    text.push_str(&format!(
        "C_T {ct:.5}\ninduced inflow       free wake   momentum/Drees\n  mean lambda_i      {mean:9.5}   {lambda_momentum:9.5} (Glauert)\n  lambda_0 (fit)     {lambda0:9.5}\n  k_x                {kx:9.3}   {kx_drees:9.3}\n  k_y                {ky:9.3}   {ky_drees:9.3}\n"
    ));
    text.push_str(&format!(
        "tip lift, RMS of {BVI_HARMONIC_MIN}/rev and up: free wake {bvi_fw:.3e}, uniform {bvi_un:.3e} (ratio {:.1})\n",
        bvi_fw / bvi_un.max(1e-300)
    ));
    text.push_str(&format!(
        "closest tip vortex to the tip of blade 1: {min_miss:.4} R at psi = {min_at:.0} deg\n"
    ));
    text.push_str(&format!(
        "{}/rev hub loads     free wake   uniform\n",
        fw.last.root.len()
    ));
    for (k, name) in LOADS.iter().enumerate() {
        text.push_str(&format!(
            "  {:<16}  {:9.3e}   {:9.3e}\n",
            name.to_uppercase(),
            a.nbrev_fw[k],
            a.nbrev_un[k]
        ));
    }
    text.push_str(&format!("wrote {}\n", path.display()));
    text
}

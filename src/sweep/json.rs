//! sweep.json: the measured sweeps and their fits, per family and harmonic.

use super::fit::{amp, fit};
use super::spec::SweepSpec;
use super::unit::UnitResult;
use crate::case::Case;
use serde_json::{json, Value};

/// sweep.json: per family (aero model, C_f) and harmonic: phases, per-blade amplitudes
/// and complex harmonics, the baseline, and the superposition fit.
pub fn sweep_json(case: &Case, spec: &SweepSpec, results: &[UnitResult], seconds: f64) -> Value {
    let mut v = sweep_head(case, spec);
    v["wall_time_s"] = json!(seconds);
    v["families"] = families_json(spec, results);
    v
}

/// The families of sweep.json from the units flown (those of a family in unit order):
/// what `acf sweep merge` recomputes from the parts.
pub fn families_json(spec: &SweepSpec, results: &[UnitResult]) -> Value {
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
    json!(families)
}

/// The fields of sweep.json that come from the case and the spec alone (all but
/// `families`, `wall_time_s` and what `cli` adds about the run): the same in every
/// shard of a sweep.
pub fn sweep_head(case: &Case, spec: &SweepSpec) -> Value {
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
    })
}

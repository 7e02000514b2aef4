//! summary.json (the keys README "What a run prints and writes" lists, none renamed) and the printed table.

use crate::case::{resolved_json, Case};
use crate::record::MessageRecord;
use serde_json::{json, Map, Value};

/// The fixed-frame hub loads in z's order (and `RevolutionResult::hub`'s), as named in
/// summary.json.
pub const LOADS: [&str; 6] = ["fhx", "fhy", "fhz", "mhx", "mhy", "mhz"];

/// Write summary.json whole or not at all: into `summary.json.partial`, then renamed,
/// so a full disk leaves no empty or cut summary beside the bag (the partial file is
/// removed). The error names the file.
pub fn write_summary(path: &std::path::Path, s: &Value) -> Result<(), String> {
    let text = serde_json::to_string_pretty(s).map_err(|e| format!("{}: {e}", path.display()))?;
    let tmp = path.with_extension("json.partial");
    let written = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

/// Nb/rev amplitude of each hub load from z = [c, s] pairs.
pub fn amplitudes(z: &[f64]) -> [f64; 6] {
    let mut a = [f64::NAN; 6];
    for (i, ai) in a.iter_mut().enumerate() {
        if let (Some(c), Some(s)) = (z.get(2 * i), z.get(2 * i + 1)) {
            *ai = c.hypot(*s);
        }
    }
    a
}

/// The six loads as a JSON object keyed by [`LOADS`].
pub fn loads_json(a: &[f64; 6]) -> Value {
    let mut m = Map::new();
    for (k, v) in LOADS.iter().zip(a) {
        m.insert(k.to_string(), json!(v));
    }
    Value::Object(m)
}

fn reduction(b: f64, c: f64) -> f64 {
    100.0 * (1.0 - c / b)
}

/// Flap power statistics of one blade's samples: mean, mean |P|, peak |P|.
pub fn power_stats(p: &[f64]) -> (f64, f64, f64) {
    if p.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let n = p.len() as f64;
    (
        p.iter().sum::<f64>() / n,
        p.iter().map(|x| x.abs()).sum::<f64>() / n,
        p.iter().fold(0.0f64, |m, x| m.max(x.abs())),
    )
}

/// The current git commit of the working directory, or "unknown".
pub fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

/// Build summary.json. `wall_time_s` is the only field that differs between two runs
/// of the same case (and `git_commit` between commits).
pub fn summary_json(case: &Case, rec: &MessageRecord, wall_time_s: f64, git: &str) -> Value {
    let nb = case.rotor.rotor.blades;
    let revolutions = rec.revolutions;
    let (base, ctrl) = (rec.baseline_z(), rec.controlled_z());
    let (cos_deg, sin_deg) = flap_harmonics_deg(rec);
    let (peak_deg, power, power_si) = flap_power(case, rec);
    let matching = rigid_blade_json(case);
    let blade_model = match case.rotor.blade_model {
        rotor_sim::config::BladeModel::Rigid => "rigid",
        rotor_sim::config::BladeModel::Elastic => "elastic",
    };
    json!({
        "case": case.name,
        "params_file": case.params_file.display().to_string(),
        "git_commit": git,
        "resolved_parameters": resolved_json(case),
        "models": models_json(case, blade_model),
        "advance_ratio": case.rotor.flight.advance_ratio,
        "revolutions": revolutions,
        "wall_time_s": wall_time_s,
        "sim_time_s": revolutions as f64 * 2.0 * std::f64::consts::PI / case.scaling.omega_rad_s,
        "deterministic": true,
        "trim": trim_json(rec),
        "hub_loads_nbrev": hub_loads_json(base.as_deref(), ctrl.as_deref()),
        "hub_loads_nbrev_si": {"baseline": si_amplitudes(case, base.as_deref()),
                               "controlled": si_amplitudes(case, ctrl.as_deref())},
        "vibration": vibration_json(case.controller.w_z, base.as_deref(), ctrl.as_deref()),
        "flap": {"harmonics": case.controller.harmonics.clone(), "cos_deg": cos_deg, "sin_deg": sin_deg, "peak_deg": peak_deg,
                 "saturated": rec.last_status().map(|s| s.saturated).unwrap_or(false)},
        "flap_power": power,
        "flap_power_si": power_si,
        "controller": {"steps": rec.steps(), "converged": rec.converged(),
                       "status": rec.last_status().map(|s| s.phase.clone()).unwrap_or_default(),
                       "unconstrained_peak_deg": rec.last_status().map(|s| s.unconstrained_peak_rad.to_degrees()).unwrap_or(0.0),
                       "limits_mode": match case.controller.limits_mode {
                           acf_controller::LimitsMode::Constrain => "constrain",
                           acf_controller::LimitsMode::AutoWeight => "auto_weight",
                       },
                       "w_u_flown": rec.last_status().and_then(|s| s.weights.get(1).copied()).unwrap_or(case.controller.w_u),
                       "unsettled_measurements": rec.unsettled_measurements(&case.controller),
                       "revolutions_by_phase": revolutions_by_phase(rec),
                       "responses": responses_json(rec, &case.controller)},
        "blades": nb,
        "rigid_blade": if blade_model == "rigid" { matching } else { None },
        "elastic_blade": elastic_blade_json(case),
        "scaling": {"force_n": case.scaling.force(), "moment_nm": case.scaling.moment(),
                    "power_w": case.scaling.power(), "tip_mach": case.scaling.tip_mach(),
                    "blade_mass_per_length_kg_m": case.scaling.mass_per_length_kg_m},
        "dds_security": {"enabled": rec.dds_security},
        "recording": {"revolution_samples_every": case.recording.every,
                      "live_view_every_steps": case.recording.live_every,
                      "revolution_samples_in_bag": rec.samples_in_bag,
                      "revolution_samples_left_out": rec.samples_left_out},
        "refused": {"foreign_messages": rec.foreign_messages.clone(),
                    "foreign_total": rec.foreign_messages.values().sum::<u64>(),
                    "commands_beyond_declared_limits": rec.commands_beyond_limits},
        "status": rec.error.clone().unwrap_or_else(|| "ok".into()),
        "history": history_json(rec),
    })
}

/// The blade, aero, inflow and solver models flown, by their parameter names.
fn models_json(case: &Case, blade_model: &str) -> Value {
    let aero_model = match case.rotor.aero_model {
        rotor_sim::config::AeroModel::Quasisteady => "quasisteady",
        rotor_sim::config::AeroModel::Rfa => "rfa",
    };
    let inflow = match case.rotor.inflow_model {
        rotor_sim::config::InflowModel::Uniform => "uniform",
        rotor_sim::config::InflowModel::Linear => "linear",
        rotor_sim::config::InflowModel::FreeWake => "free_wake",
    };
    json!({"blade": blade_model, "aero": aero_model, "inflow": inflow,
    "solver": match case.rotor.solver.method {
        rotor_sim::config::SolverMethod::TimeDomain => "time_domain_rk4_periodic_shooting",
        rotor_sim::config::SolverMethod::HarmonicBalance => "harmonic_balance",
    }})
}

/// The last trim: the eq. 4 controls in deg, convergence and residuals.
fn trim_json(rec: &MessageRecord) -> Value {
    match &rec.last_trim {
        Some(t) => json!({
            "alpha_r_deg": t.alpha_r.to_degrees(), "theta_0_deg": t.theta_0.to_degrees(),
            "theta_1c_deg": t.theta_1c.to_degrees(), "theta_1s_deg": t.theta_1s.to_degrees(),
            "theta_tr_deg": t.theta_tr.to_degrees(), "phi_r_deg": t.phi_r.to_degrees(),
            "converged": t.converged,
            "residual": t.residuals.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            "residuals": t.residuals, "iterations": t.iteration}),
        None => Value::Null,
    }
}

/// Nb/rev hub-load amplitudes, baseline and controlled, and their reduction, %.
fn hub_loads_json(base: Option<&[f64]>, ctrl: Option<&[f64]>) -> Value {
    match (base, ctrl) {
        (Some(b), Some(c)) => {
            let (ab, ac) = (amplitudes(b), amplitudes(c));
            let mut red = [0.0; 6];
            for i in 0..6 {
                red[i] = reduction(ab[i], ac[i]);
            }
            json!({"baseline": loads_json(&ab), "controlled": loads_json(&ac), "reduction_pct": loads_json(&red)})
        }
        _ => Value::Null,
    }
}

/// The vibration index sqrt(J_z) = sqrt(w_z z'z), baseline and controlled.
fn vibration_json(w_z: f64, base: Option<&[f64]>, ctrl: Option<&[f64]>) -> Value {
    let sqrt_j = |z: &[f64]| (w_z * z.iter().map(|x| x * x).sum::<f64>()).sqrt();
    match (base, ctrl) {
        (Some(b), Some(c)) => json!({
            "baseline_sqrt_jz": sqrt_j(b), "controlled_sqrt_jz": sqrt_j(c),
            "reduction_pct": reduction(sqrt_j(b), sqrt_j(c))}),
        _ => Value::Null,
    }
}

/// Nb/rev hub-load amplitudes in N and N m.
fn si_amplitudes(case: &Case, z: Option<&[f64]>) -> Option<Value> {
    z.map(|z| {
        let a = amplitudes(z);
        let mut m = Map::new();
        for (i, k) in LOADS.iter().enumerate() {
            let s = if i < 3 {
                case.scaling.force()
            } else {
                case.scaling.moment()
            };
            m.insert(
                format!("{k}_{}", if i < 3 { "n" } else { "nm" }),
                json!(a[i] * s),
            );
        }
        Value::Object(m)
    })
}

/// The controller's flap harmonics, (cos, sin) in deg.
fn flap_harmonics_deg(rec: &MessageRecord) -> (Vec<f64>, Vec<f64>) {
    let u = rec.u();
    let cos_deg: Vec<f64> = u.iter().step_by(2).map(|x| x.to_degrees()).collect();
    let sin_deg: Vec<f64> = u
        .iter()
        .skip(1)
        .step_by(2)
        .map(|x| x.to_degrees())
        .collect();
    (cos_deg, sin_deg)
}

/// Over the last revolution: the peak flap angle (deg) and blade 1's flap power,
/// nondimensional and in W.
fn flap_power(case: &Case, rec: &MessageRecord) -> (f64, Value, Value) {
    match &rec.last_samples {
        Some(l) => {
            let peak = l
                .flap_angle
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()))
                .to_degrees();
            let (m, ma, pk) = power_stats(&rec.last_flap_power(0));
            let s = case.scaling.power();
            (
                peak,
                json!({"mean": m, "mean_abs": ma, "peak": pk}),
                json!({"mean_w": m * s, "mean_abs_w": ma * s, "peak_w": pk * s}),
            )
        }
        None => (0.0, Value::Null, Value::Null),
    }
}

/// How many revolutions the controller spent in each phase (the phase its status gave
/// after each revolution): where a closed loop's revolutions go.
fn revolutions_by_phase(rec: &MessageRecord) -> Value {
    let mut by: serde_json::Map<String, Value> = serde_json::Map::new();
    for h in rec.history() {
        let n = by.get(&h.phase).and_then(Value::as_u64).unwrap_or(0);
        by.insert(h.phase.clone(), json!(n + 1));
    }
    Value::Object(by)
}

/// Each flap input flown (the baseline, every identification perturbation, every
/// control step) with the revolutions it took to settle: where a phase's revolutions
/// go.
fn responses_json(rec: &MessageRecord, p: &acf_controller::ControllerParams) -> Vec<Value> {
    rec.responses(p)
        .iter()
        .map(|r| {
            json!({"revolution": r.revolution, "revolutions": r.revolutions, "phase": r.phase,
                        "step": r.step, "settled": r.settled})
        })
        .collect()
}

/// The per-revolution history: phase, step, sqrt(J_z) and residuals.
fn history_json(rec: &MessageRecord) -> Vec<Value> {
    rec.history()
        .iter()
        .map(|h| json!({"revolution": h.revolution, "phase": h.phase, "step": h.step, "sqrt_jz": h.sqrt_jz,
                        "periodicity": h.periodicity, "trim_residual": h.trim_residual,
                        "wake_residual": h.wake_residual, "wake_geometry_residual": h.wake_geometry_residual}))
        .collect()
}

/// The rigid blade's matching to the elastic one: frequencies, hinge offset, springs.
fn rigid_blade_json(case: &Case) -> Option<Value> {
    rotor_sim::structure::rigid::RigidBlade::new(&case.rotor).ok().map(|b| b.matching).map(|m| {
        json!({"flap_frequency_per_rev": m.flap_frequency, "lag_frequency_per_rev": m.lag_frequency,
               "torsion_frequency_per_rev": m.torsion_frequency, "hinge_offset": m.hinge_offset,
               "flap_mode_first_moment": m.flap_first_moment, "springs": m.springs})
    })
}

/// Each elastic blade's stiffnesses and rotating modes (None for rigid blades).
fn elastic_blade_json(case: &Case) -> Option<Value> {
    (0..case.rotor.rotor.blades)
        .map(|b| rotor_sim::structure::elastic::ElasticBlade::new(&case.rotor, b))
        .collect::<Result<Vec<_>, _>>()
        .ok()
        .filter(|_| case.rotor.blade_model == rotor_sim::config::BladeModel::Elastic)
        .map(|blades| {
            json!(blades.iter().map(|e| {
                let s = &e.structure;
                json!({"hub_offset": s.e,
                       "ei_flap": s.uniform.ei_flap * s.stiffness_scale,
                       "ei_lag": s.uniform.ei_lag * s.stiffness_scale,
                       "gj": s.uniform.gj * s.stiffness_scale,
                       "mass_scale": s.mass_scale,
                       "modes": e.modes.iter().map(|m| json!({"kind": format!("{:?}", m.family).to_lowercase(),
                                                              "frequency_per_rev": m.frequency})).collect::<Vec<_>>()})
            }).collect::<Vec<_>>())
        })
}

/// The human-readable table of a summary.
pub fn table(s: &Value) -> String {
    let mut out = String::new();
    let f = |v: &Value| {
        v.as_f64()
            .map(|x| format!("{x:>11.4e}"))
            .unwrap_or_else(|| format!("{:>11}", "-"))
    };
    let p = |v: &Value| {
        v.as_f64()
            .map(|x| format!("{x:>8.1}%"))
            .unwrap_or_else(|| format!("{:>9}", "-"))
    };
    out.push_str(&format!(
        "case {}  mu = {}  revolutions {}  status: {}\n",
        s["case"].as_str().unwrap_or(""),
        s["advance_ratio"],
        s["revolutions"],
        s["status"].as_str().unwrap_or("")
    ));
    out.push_str(&format!(
        "Nb/rev hub loads (nondimensional)  {:>11} {:>11} {:>9}\n",
        "baseline", "controlled", "reduction"
    ));
    let h = &s["hub_loads_nbrev"];
    for k in LOADS {
        out.push_str(&format!(
            "  {:<33}{} {} {}\n",
            k.to_uppercase(),
            f(&h["baseline"][k]),
            f(&h["controlled"][k]),
            p(&h["reduction_pct"][k])
        ));
    }
    let v = &s["vibration"];
    out.push_str(&format!(
        "  {:<33}{} {} {}\n",
        "sqrt(J_z)",
        f(&v["baseline_sqrt_jz"]),
        f(&v["controlled_sqrt_jz"]),
        p(&v["reduction_pct"])
    ));
    let fl = &s["flap"];
    out.push_str("flap harmonics (deg)     n     cos      sin\n");
    if let (Some(hs), Some(c), Some(si)) = (
        fl["harmonics"].as_array(),
        fl["cos_deg"].as_array(),
        fl["sin_deg"].as_array(),
    ) {
        for ((n, c), si) in hs.iter().zip(c).zip(si) {
            out.push_str(&format!(
                "                      {:>4} {:>8.3} {:>8.3}\n",
                n,
                c.as_f64().unwrap_or(f64::NAN),
                si.as_f64().unwrap_or(f64::NAN)
            ));
        }
    }
    out.push_str(&format!(
        "  peak flap angle {:.3} deg, saturated: {}\n",
        fl["peak_deg"].as_f64().unwrap_or(f64::NAN),
        fl["saturated"]
    ));
    let pw = &s["flap_power"];
    let pws = &s["flap_power_si"];
    out.push_str(&format!(
        "flap power per blade: mean {} mean|P| {} peak {} (nondim); mean|P| {:.1} W, peak {:.1} W\n",
        f(&pw["mean"]),
        f(&pw["mean_abs"]),
        f(&pw["peak"]),
        pws["mean_abs_w"].as_f64().unwrap_or(f64::NAN),
        pws["peak_w"].as_f64().unwrap_or(f64::NAN)
    ));
    let t = &s["trim"];
    let d = |k: &str| {
        t[k].as_f64()
            .map(|x| format!("{x:.3}"))
            .unwrap_or_else(|| "-".into())
    };
    out.push_str(&format!(
        "trim (deg): alpha_R {} theta_0 {} theta_1c {} theta_1s {} theta_tr {} phi_R {}  converged {} residual {}\n",
        d("alpha_r_deg"),
        d("theta_0_deg"),
        d("theta_1c_deg"),
        d("theta_1s_deg"),
        d("theta_tr_deg"),
        d("phi_r_deg"),
        t["converged"],
        f(&t["residual"]).trim()
    ));
    out.push_str(&format!(
        "controller: {} steps, {} (converged {}; unconstrained optimum's peak flap {} deg){}{}\n",
        s["controller"]["steps"],
        s["controller"]["status"].as_str().unwrap_or("-"),
        s["controller"]["converged"],
        s["controller"]["unconstrained_peak_deg"]
            .as_f64()
            .map(|x| format!("{x:.2}"))
            .unwrap_or_else(|| "-".into()),
        match s["controller"]["unsettled_measurements"].as_u64() {
            Some(n) if n > 0 =>
                format!("; {n} measurements from unsettled responses (settle.max_revolutions)"),
            _ => String::new(),
        },
        match (
            s["controller"]["limits_mode"].as_str(),
            s["controller"]["w_u_flown"].as_f64()
        ) {
            (Some("auto_weight"), Some(w)) => format!("; auto-weighting flew W_u = {w:.3e}"),
            _ => String::new(),
        }
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary that cannot be written leaves nothing behind: no empty summary.json
    /// (a full disk fails the same way, at the write of the partial file).
    #[test]
    fn a_failed_summary_write_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("acf-summary-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("summary.json.partial")).unwrap();
        let path = dir.join("summary.json");
        let e = write_summary(&path, &json!({"status": "ok"})).unwrap_err();
        assert!(e.contains("summary.json"), "{e}");
        assert!(!path.exists());
        std::fs::remove_dir_all(dir.join("summary.json.partial")).unwrap();
        write_summary(&path, &json!({"status": "ok"})).unwrap();
        let back: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        assert_eq!(back["status"], "ok");
        assert!(!dir.join("summary.json.partial").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

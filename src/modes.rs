//! `acf modes PARAMS`: the rotating frequencies of the case's blade (3 flap, 2 lag,
//! 2 torsion, the paper's section 4.3 set) and the fan plot from 0 to 120% rotor speed.

use crate::case::Case;
use crate::plots::{line_plot, Series};
use rotor_sim::structure::sections::{family_modes, BladeStructure, Family, RITZ_FUNCTIONS};
use serde_json::json;
use std::path::{Path, PathBuf};

const COUNTS: [(Family, &str, usize); 3] = [
    (Family::Flap, "flap", 3),
    (Family::Lag, "lag", 2),
    (Family::Torsion, "torsion", 2),
];

/// (kind, index, frequency per rev in nominal Omega) at a fraction `speed` of the
/// nominal rotor speed.
fn modes_at(s: &BladeStructure, speed: f64) -> Result<Vec<(&'static str, usize, f64)>, String> {
    let mut out = Vec::new();
    for (fam, name, n) in COUNTS {
        for (i, m) in family_modes(s, fam, RITZ_FUNCTIONS, speed)?
            .iter()
            .take(n)
            .enumerate()
        {
            out.push((name, i + 1, m.frequency));
        }
    }
    Ok(out)
}

/// The finite-element frequencies of the modes `modes_at` lists, in its order.
fn fe_frequencies(s: &BladeStructure) -> Result<Vec<Option<f64>>, String> {
    use rotor_sim::structure::fem::{free_vibration, FemSettings, Kind};
    let (_, fe) = free_vibration(s, &FemSettings::default())?;
    let mut out = Vec::new();
    for (fam, _, n) in COUNTS {
        let kind = match fam {
            Family::Flap => Kind::Flap,
            Family::Lag => Kind::Lag,
            Family::Torsion => Kind::Torsion,
        };
        for j in 0..n {
            out.push(
                fe.iter()
                    .find(|m| m.kind == kind && m.index == j)
                    .map(|m| m.frequency),
            );
        }
    }
    Ok(out)
}

/// The table, the JSON and the plot files.
pub fn run(case: &Case, out: &Path) -> Result<(String, serde_json::Value, Vec<PathBuf>), String> {
    // The elastic blade of the case (blade 1 with its per-blade factors), whatever
    // blade.model the run uses: the rigid blade is matched to this one.
    let s = rotor_sim::structure::elastic::structure_of(&case.rotor, 0)?;
    let modes = modes_at(&s, 1.0)?;
    let found = case.rotor.elastic.target_frequencies;
    let mut table = String::new();
    if let Some(t) = found {
        table.push_str(&format!(
            "stiffnesses found from the target frequencies {:.3} (flap), {:.3} (lag), {:.3} (torsion) per rev:\n",
            t[0], t[1], t[2]
        ));
    } else {
        table.push_str("stiffnesses:\n");
    }
    table.push_str(&format!(
        "  EI_y/(m Omega^2 R^4) {:.6}  EI_z/(m Omega^2 R^4) {:.6}  GJ/(m Omega^2 R^4) {:.6}  (hub offset e/R {:.3}{})\n",
        s.uniform.ei_flap * s.stiffness_scale,
        s.uniform.ei_lag * s.stiffness_scale,
        s.uniform.gj * s.stiffness_scale,
        s.e,
        if s.table.r.is_empty() { "" } else { "; factors on the blade.sections table" }
    ));
    // The same blade by the paper's beam finite elements (section 3.1), as a check on
    // the Galerkin modes the time-domain model flies.
    let fe = fe_frequencies(&s)?;
    table.push_str(
        "mode        frequency (per rev, nominal rotor speed)   finite elements   difference\n",
    );
    for ((k, i, f), g) in modes.iter().zip(&fe) {
        let (g, d) = match g {
            Some(g) => (format!("{g:.4}"), format!("{:+.3}%", 100.0 * (g / f - 1.0))),
            None => ("-".into(), String::new()),
        };
        table.push_str(&format!("{k:<8} {i}   {f:<40.4} {g:<17} {d}\n"));
    }
    let value = json!({
        "modes": modes.iter().zip(&fe).map(|((k, i, f), g)| json!({"kind": k, "index": i, "frequency_per_rev": f, "fe_frequency_per_rev": g})).collect::<Vec<_>>(),
        "fe_elements": rotor_sim::structure::fem::DEFAULT_ELEMENTS,
        "blade": "elastic blade of the case (Rayleigh-Ritz on 9 cantilever / shaft functions, hub offset and spanwise properties)",
        "structure": {"hub_offset": s.e, "ei_flap": s.uniform.ei_flap * s.stiffness_scale,
                      "ei_lag": s.uniform.ei_lag * s.stiffness_scale, "gj": s.uniform.gj * s.stiffness_scale,
                      "from_target_frequencies": found.map(|t| t.to_vec()),
                      "tension_torsion": s.tension_torsion},
    });
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let speeds: Vec<f64> = (0..=48).map(|i| i as f64 * 0.025).collect();
    let fan = speeds
        .iter()
        .map(|sp| modes_at(&s, *sp))
        .collect::<Result<Vec<_>, _>>()?;
    let mut series: Vec<Series> = (0..modes.len())
        .map(|m| Series {
            label: format!("{} {}", modes[m].0, modes[m].1),
            points: speeds
                .iter()
                .zip(&fan)
                .map(|(s, f)| (100.0 * s, f[m].2))
                .collect(),
        })
        .collect();
    let top = modes.iter().map(|m| m.2).fold(0.0, f64::max).min(12.0);
    for n in 1..=(top.ceil() as usize).min(8) {
        series.push(Series {
            label: format!("{n}/rev"),
            points: vec![(0.0, 0.0), (120.0, 1.2 * n as f64)],
        });
    }
    let (files, errors) = line_plot(
        out,
        "fan",
        &format!("{}: blade frequencies vs rotor speed (fan plot)", case.name),
        "rotor speed, % of nominal",
        "frequency / nominal Omega",
        &series,
        false,
    );
    if files.is_empty() {
        return Err(errors.join("; "));
    }
    Ok((table, value, files))
}

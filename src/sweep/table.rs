//! The printed table of a sweep: per unit the baseline, the curve and its fit.

use super::fit::{amp, fit};
use super::spec::SweepSpec;
use super::unit::UnitResult;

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

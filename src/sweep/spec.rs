//! What a sweep flies: the families (aero model, C_f), the harmonics and phases, and
//! the units they make, with the parameters each family adds to the case.

use crate::case::{load_case, Case};
use acf_common::ParamValue;
use std::path::Path;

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

#[cfg(test)]
mod tests {
    use super::*;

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
}

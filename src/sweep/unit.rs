//! One unit flown on a rig: trimmed without flap, its baseline taken, then each phase
//! until periodic, with the i/rev root flap bending measured at every point.

use super::rig::Rig;
use super::spec::{SweepSpec, Unit};
use acf_msgs::{FlapCommand, Header, HubHarmonics, Time, TrimState};

/// Index of root flap bending (blade y moment) among the six root loads.
const FLAP_BENDING: usize = 4;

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

/// The open-loop flap command of eq. 21 for revolution `for_revolution`: phase
/// `phi_deg` of harmonic `harmonic` at amplitude `amp`, rad.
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

/// A command with no flap for revolution `for_revolution` (trimming, or the hold
/// that ends the unit).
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

/// The trim a unit's rotor holds, deg, eq. 4 order, from its TrimState.
pub fn trim_deg(t: &TrimState) -> [f64; 6] {
    [
        t.alpha_r, t.theta_0, t.theta_1c, t.theta_1s, t.theta_tr, t.phi_r,
    ]
    .map(f64::to_degrees)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}

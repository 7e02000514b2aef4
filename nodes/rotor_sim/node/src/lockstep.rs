//! The lockstep protocol's checks on a FlapCommand (README, "Topics"; docs/architecture.md, "The lockstep, per revolution k"), shared by
//! the in-process loop and the ROS 2 node so both accept exactly the same commands.

use acf_msgs::FlapCommand;
use rotor_sim::flap::FlapHarmonics;

/// Largest flap amplitude a command may carry, rad: beyond ~57 deg no flap hinge or
/// aerodynamic model here means anything, so such a command is a fault, not a request.
pub const MAX_AMPLITUDE_RAD: f64 = 1.0;

/// Highest flap harmonic a command may carry, per rev.
pub const MAX_HARMONIC: u32 = 50;

/// The flap limits the loop's controller declared (its `harmonics` and `limits.*`),
/// which rotor_sim enforces on every command: a command beyond them is refused like a
/// malformed one, so that no commander, the controller included, flies the flap past
/// what the controller was set to fly.
#[derive(Clone, Debug, PartialEq)]
pub struct DeclaredLimits {
    /// The harmonics a command may carry; empty: any up to [`MAX_HARMONIC`].
    pub harmonics: Vec<u32>,
    /// |delta(psi_m)| limit, rad; 0: none.
    pub delta_max: f64,
    /// |d delta / d psi (psi_m)| limit, rad per rad of azimuth; 0: none.
    pub delta_rate_max: f64,
    /// The azimuths psi_m = 2 pi m / points where both are checked: the controller's
    /// `limits.constraint_points`, where its QP enforces them (acf_controller's
    /// flap_limits).
    pub points: usize,
}

impl Default for DeclaredLimits {
    fn default() -> Self {
        DeclaredLimits {
            harmonics: Vec::new(),
            delta_max: 0.0,
            delta_rate_max: 0.0,
            points: 360,
        }
    }
}

/// Relative excess over a declared limit still taken: the controller accepts a QP
/// solution that meets its limits to 1e-6 (acf_controller's optimal::constrained_step).
const LIMIT_TOLERANCE: f64 = 1e-6;

impl DeclaredLimits {
    /// Why a command's flap is outside the limits, or `None`.
    pub fn violation(&self, cmd: &FlapCommand) -> Option<String> {
        if !self.harmonics.is_empty() {
            if let Some(h) = cmd.harmonics.iter().find(|h| !self.harmonics.contains(h)) {
                return Some(format!(
                    "harmonic {h} is not among the controller's declared harmonics {:?}",
                    self.harmonics
                ));
            }
        }
        if self.delta_max <= 0.0 && self.delta_rate_max <= 0.0 {
            return None;
        }
        let (mut peak, mut peak_rate) = (0.0f64, 0.0f64);
        for m in 0..self.points {
            let (mut d, mut r) = (0.0, 0.0);
            for (j, &n) in cmd.harmonics.iter().enumerate() {
                // The same integer reduction of n m mod points as the controller's rows.
                let idx = (u64::from(n) * m as u64) % self.points as u64;
                let (sn, cs) =
                    (2.0 * std::f64::consts::PI * idx as f64 / self.points as f64).sin_cos();
                d += cmd.cos_rad[j] * cs + cmd.sin_rad[j] * sn;
                r += f64::from(n) * (-cmd.cos_rad[j] * sn + cmd.sin_rad[j] * cs);
            }
            peak = peak.max(d.abs());
            peak_rate = peak_rate.max(r.abs());
        }
        if self.delta_max > 0.0 && peak > self.delta_max * (1.0 + LIMIT_TOLERANCE) {
            return Some(format!(
                "peak flap angle {:.3} deg exceeds the controller's declared limit {:.3} deg",
                peak.to_degrees(),
                self.delta_max.to_degrees()
            ));
        }
        if self.delta_rate_max > 0.0 && peak_rate > self.delta_rate_max * (1.0 + LIMIT_TOLERANCE) {
            return Some(format!(
                "peak flap rate {peak_rate:.4} rad/rad exceeds the controller's declared limit {:.4}",
                self.delta_rate_max
            ));
        }
        None
    }
}

/// What to do with a FlapCommand when revolution `expected` is next.
#[derive(Clone, Debug, PartialEq)]
pub enum CommandCheck {
    /// The command for the next revolution: fly it.
    Accept(FlapHarmonics),
    /// For a revolution already flown (or a duplicate): log and ignore.
    Stale {
        /// Its revolution.
        got: u64,
    },
    /// For a revolution after the next one: log and ignore.
    Early {
        /// Its revolution.
        got: u64,
    },
    /// Malformed: log the reason and ignore.
    Invalid(String),
}

/// Check a command against the next revolution `expected` and the controller's
/// declared `limits`.
pub fn check_command(cmd: &FlapCommand, expected: u64, limits: &DeclaredLimits) -> CommandCheck {
    if cmd.for_revolution < expected {
        return CommandCheck::Stale {
            got: cmd.for_revolution,
        };
    }
    if cmd.for_revolution > expected {
        return CommandCheck::Early {
            got: cmd.for_revolution,
        };
    }
    let n = cmd.harmonics.len();
    if cmd.cos_rad.len() != n || cmd.sin_rad.len() != n {
        return CommandCheck::Invalid(format!(
            "{} harmonics but {} cosine and {} sine amplitudes",
            n,
            cmd.cos_rad.len(),
            cmd.sin_rad.len()
        ));
    }
    if let Some(h) = cmd.harmonics.iter().find(|h| **h > MAX_HARMONIC) {
        return CommandCheck::Invalid(format!("harmonic {h} above {MAX_HARMONIC}/rev"));
    }
    for (i, v) in cmd.cos_rad.iter().chain(&cmd.sin_rad).enumerate() {
        if !v.is_finite() {
            return CommandCheck::Invalid(format!("amplitude {i} is {v}"));
        }
        if v.abs() > MAX_AMPLITUDE_RAD {
            return CommandCheck::Invalid(format!(
                "amplitude {i} = {v} rad exceeds {MAX_AMPLITUDE_RAD} rad"
            ));
        }
    }
    if let Some(why) = limits.violation(cmd) {
        return CommandCheck::Invalid(why);
    }
    CommandCheck::Accept(FlapHarmonics {
        harmonics: cmd.harmonics.clone(),
        cos: cmd.cos_rad.clone(),
        sin: cmd.sin_rad.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_command_any(c: &FlapCommand, expected: u64) -> CommandCheck {
        check_command(c, expected, &DeclaredLimits::default())
    }

    #[test]
    fn commands_beyond_the_declared_limits_or_harmonics_are_refused() {
        let limits = DeclaredLimits {
            harmonics: vec![2, 3, 4, 5],
            delta_max: 20f64.to_radians(),
            delta_rate_max: 2.0,
            points: 360,
        };
        // 19.9 deg of 2/rev: inside (rate 2 x 0.347 = 0.69 rad/rad).
        let ok = cmd(5, vec![2], vec![19.9f64.to_radians()], vec![0.0]);
        assert!(matches!(
            check_command(&ok, 5, &limits),
            CommandCheck::Accept(_)
        ));
        // 0.9 rad (51.6 deg), the rogue of issue 19: refused, naming the limit.
        let rogue = cmd(5, vec![2], vec![0.9], vec![0.0]);
        match check_command(&rogue, 5, &limits) {
            CommandCheck::Invalid(w) => assert!(w.contains("declared limit 20.000 deg"), "{w}"),
            other => panic!("{other:?}"),
        }
        // Two harmonics each within the limit whose sum is not: 12 + 12 deg in phase.
        let sum = cmd(5, vec![2, 4], vec![12f64.to_radians(); 2], vec![0.0; 2]);
        assert!(matches!(
            check_command(&sum, 5, &limits),
            CommandCheck::Invalid(_)
        ));
        // The rate: 10 deg of 5/rev is 0.87 rad/rad; with a 0.5 limit, refused.
        let fast = cmd(5, vec![5], vec![10f64.to_radians()], vec![0.0]);
        let slow = DeclaredLimits {
            delta_rate_max: 0.5,
            ..limits.clone()
        };
        match check_command(&fast, 5, &slow) {
            CommandCheck::Invalid(w) => assert!(w.contains("flap rate"), "{w}"),
            other => panic!("{other:?}"),
        }
        // A harmonic the controller does not fly, even at zero amplitude.
        let other = cmd(5, vec![7], vec![0.0], vec![0.0]);
        match check_command(&other, 5, &limits) {
            CommandCheck::Invalid(w) => assert!(w.contains("harmonic 7"), "{w}"),
            other => panic!("{other:?}"),
        }
    }

    fn cmd(rev: u64, h: Vec<u32>, c: Vec<f64>, s: Vec<f64>) -> FlapCommand {
        FlapCommand {
            for_revolution: rev,
            harmonics: h,
            cos_rad: c,
            sin_rad: s,
            ..Default::default()
        }
    }

    #[test]
    fn accepts_only_the_next_valid_command() {
        assert!(matches!(
            check_command_any(&cmd(5, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Accept(_)
        ));
        assert_eq!(
            check_command_any(&cmd(4, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Stale { got: 4 }
        );
        assert_eq!(
            check_command_any(&cmd(7, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Early { got: 7 }
        );
        assert!(matches!(
            check_command_any(&cmd(5, vec![2, 3], vec![0.1], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command_any(&cmd(5, vec![2], vec![f64::NAN], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command_any(&cmd(5, vec![2], vec![3.0], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command_any(&cmd(5, vec![99], vec![0.0], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
    }
}

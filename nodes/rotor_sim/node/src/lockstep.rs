//! The lockstep protocol's checks on a FlapCommand (DESIGN.md section 3), shared by
//! the in-process loop and the ROS 2 node so both accept exactly the same commands.

use acf_msgs::FlapCommand;
use rotor_sim::flap::FlapHarmonics;

/// Largest flap amplitude a command may carry, rad: beyond ~57 deg no flap hinge or
/// aerodynamic model here means anything, so such a command is a fault, not a request.
pub const MAX_AMPLITUDE_RAD: f64 = 1.0;

/// Highest flap harmonic a command may carry, per rev.
pub const MAX_HARMONIC: u32 = 50;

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

/// Check a command against the next revolution `expected`.
pub fn check_command(cmd: &FlapCommand, expected: u64) -> CommandCheck {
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
    CommandCheck::Accept(FlapHarmonics {
        harmonics: cmd.harmonics.clone(),
        cos: cmd.cos_rad.clone(),
        sin: cmd.sin_rad.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
            check_command(&cmd(5, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Accept(_)
        ));
        assert_eq!(
            check_command(&cmd(4, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Stale { got: 4 }
        );
        assert_eq!(
            check_command(&cmd(7, vec![2], vec![0.1], vec![0.0]), 5),
            CommandCheck::Early { got: 7 }
        );
        assert!(matches!(
            check_command(&cmd(5, vec![2, 3], vec![0.1], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command(&cmd(5, vec![2], vec![f64::NAN], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command(&cmd(5, vec![2], vec![3.0], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
        assert!(matches!(
            check_command(&cmd(5, vec![99], vec![0.0], vec![0.0]), 5),
            CommandCheck::Invalid(_)
        ));
    }
}

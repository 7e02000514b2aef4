//! The flap schedule: delta(psi_b) from harmonics, blended at a change, and the
//! rotor's flap input that takes a command at a revolution boundary.

/// Flap harmonics: delta(psi) = sum_j c_j cos(n_j psi) + s_j sin(n_j psi), rad.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlapHarmonics {
    /// Harmonic numbers n_j, per rev.
    pub harmonics: Vec<u32>,
    /// Cosine amplitudes, rad.
    pub cos: Vec<f64>,
    /// Sine amplitudes, rad.
    pub sin: Vec<f64>,
}

impl FlapHarmonics {
    /// delta and its first two derivatives in psi at blade azimuth psi.
    pub fn eval(&self, psi: f64) -> [f64; 3] {
        let mut d = [0.0; 3];
        for ((n, c), s) in self.harmonics.iter().zip(&self.cos).zip(&self.sin) {
            let n = *n as f64;
            let (sn, cn) = (n * psi).sin_cos();
            d[0] += c * cn + s * sn;
            d[1] += n * (-c * sn + s * cn);
            d[2] -= n * n * (c * cn + s * sn);
        }
        d
    }
}

/// The flap in force over a revolution: the previous harmonics blended into the new
/// ones over `blend` units of psi from `t0`, with the quintic smoothstep
/// 6s^5 - 15s^4 + 10s^3, whose first two derivatives vanish at both ends, so the flap
/// rate and acceleration stay continuous and no impulsive load appears.
#[derive(Clone, Debug, Default)]
pub struct FlapSchedule {
    /// Harmonics before the change.
    pub old: FlapHarmonics,
    /// Harmonics after the change.
    pub new: FlapHarmonics,
    /// Time (psi of blade 0) at which the blend starts.
    pub t0: f64,
    /// Blend duration, rad of azimuth (0: a step).
    pub blend: f64,
}

impl FlapSchedule {
    /// delta, d delta/d psi, d^2 delta/d psi^2 at time t for a blade at azimuth psi.
    pub fn eval(&self, t: f64, psi: f64) -> [f64; 3] {
        let n = self.new.eval(psi);
        if self.blend <= 0.0 || t >= self.t0 + self.blend {
            return n;
        }
        let o = self.old.eval(psi);
        let s = ((t - self.t0) / self.blend).clamp(0.0, 1.0);
        let g = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        let gd = 30.0 * s * s * (1.0 - s) * (1.0 - s) / self.blend;
        let gdd = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (self.blend * self.blend);
        let dd = [n[0] - o[0], n[1] - o[1], n[2] - o[2]];
        [
            o[0] + g * dd[0],
            o[1] + g * dd[1] + gd * dd[0],
            o[2] + g * dd[2] + 2.0 * gd * dd[1] + gdd * dd[0],
        ]
    }
}

/// The rotor's flap input: the schedule flown in this revolution and a command waiting
/// for the next revolution boundary (the lockstep protocol: a command takes effect at
/// a boundary, never within a revolution).
#[derive(Clone, Debug, Default)]
pub struct FlapInput {
    /// The schedule in force.
    pub schedule: FlapSchedule,
    /// Harmonics commanded for the next revolution, when they differ from the schedule's.
    pending: Option<FlapHarmonics>,
}

impl FlapInput {
    /// The harmonics in force at the end of the last revolution, or commanded next.
    pub fn current(&self) -> &FlapHarmonics {
        self.pending.as_ref().unwrap_or(&self.schedule.new)
    }

    /// Command harmonics for the next revolution.
    pub fn command(&mut self, h: FlapHarmonics) {
        if h != self.schedule.new {
            self.pending = Some(h);
        } else {
            self.pending = None;
        }
    }

    /// At the boundary at time `t0`: a pending command becomes the schedule, blended in
    /// over `blend` rad; whether it did.
    pub fn start_revolution(&mut self, t0: f64, blend: f64) -> bool {
        match self.pending.take() {
            Some(h) => {
                self.schedule = FlapSchedule {
                    old: std::mem::take(&mut self.schedule.new),
                    new: h,
                    t0,
                    blend,
                };
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let s = FlapSchedule {
            old: FlapHarmonics {
                harmonics: vec![2, 4],
                cos: vec![0.01, 0.0],
                sin: vec![0.0, 0.02],
            },
            new: FlapHarmonics {
                harmonics: vec![2, 4],
                cos: vec![0.03, -0.01],
                sin: vec![0.01, 0.0],
            },
            t0: 0.0,
            blend: 0.3,
        };
        let h = 1e-5;
        for t in [0.05, 0.15, 0.25, 0.5] {
            let f = |t: f64| s.eval(t, t + 0.7);
            let d = f(t);
            let d1 = (f(t + h)[0] - f(t - h)[0]) / (2.0 * h);
            let d2 = (f(t + h)[1] - f(t - h)[1]) / (2.0 * h);
            assert!((d[1] - d1).abs() < 1e-7, "rate at {t}: {} vs {d1}", d[1]);
            assert!((d[2] - d2).abs() < 1e-6, "acc at {t}: {} vs {d2}", d[2]);
        }
    }
}

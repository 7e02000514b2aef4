//! What a flight case's bag keeps (`acf run --record-every`, `--record-live-view-every`):
//! every HubHarmonics, trim state, command and status, and a thinned share of the two
//! bulky streams, so that a bag stays a few MiB per 100 revolutions.
//!
//! - **RevolutionSamples** (every azimuth step of a revolution, about 125 KB each):
//!   those of every `every`-th revolution, of the revolution the controller took as its
//!   baseline and of each revolution after which its phase changed, and of the last
//!   revolution. `acf report` needs no more: its histories come from the HubHarmonics,
//!   which carry every revolution's residuals, and its azimuth plots from the baseline
//!   and the last revolution. With `every = 1` every revolution is kept.
//! - **The per-step live view** (`/rotor/state`, `/rotor/hub_wrench`, `/clock`): the
//!   steps whose index within the revolution is a multiple of `live_every` (0: none).
//!
//! The same rules run in one process and over DDS, on the messages only: a revolution
//! waits for its ControllerStatus before the choice is made, and the revolutions still
//! waiting when the run ends (the last ones) are kept.

use acf_msgs::ControllerStatus;
use rotor_sim::scaling::Scaling;
use std::collections::BTreeMap;

/// The bag's thinning settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RecordingSettings {
    /// RevolutionSamples of every this-many revolutions (1: all), besides the baseline,
    /// the controller's phase changes and the last.
    pub every: u64,
    /// The live view every this-many azimuth steps (0: not recorded).
    pub live_every: u32,
}

impl RecordingSettings {
    /// Every message (`acf bag record`).
    pub const ALL: RecordingSettings = RecordingSettings {
        every: 1,
        live_every: 1,
    };
}

impl Default for RecordingSettings {
    /// A flight case's default: every 10th revolution, and the live view every 10
    /// steps (10 deg at the default 360 steps).
    fn default() -> Self {
        RecordingSettings {
            every: 10,
            live_every: 10,
        }
    }
}

/// The thinning of one run's bag: the RevolutionSamples waiting for their status.
#[derive(Clone, Debug)]
pub struct Thinning {
    /// The settings.
    pub settings: RecordingSettings,
    /// Seconds per radian of azimuth and steps per revolution, to place a live-view
    /// stamp on its step.
    seconds_per_rad: f64,
    steps_per_rev: u64,
    /// Revolution -> (log time, CDR) of the samples not yet decided.
    pending: BTreeMap<u64, (u64, Vec<u8>)>,
    /// Phase and step of the last ControllerStatus.
    last_status: Option<(String, u32)>,
    /// Statuses that came before their revolution's samples (over DDS a 125 KB
    /// RevolutionSamples can arrive after the small ControllerStatus of the same
    /// revolution): revolution -> whether it is kept.
    decided_early: BTreeMap<u64, bool>,
    /// RevolutionSamples written.
    pub kept: u64,
    /// RevolutionSamples left out.
    pub dropped: u64,
}

/// Revolutions waiting longer than this for their status (a controller gone) are
/// decided without it.
const MAX_PENDING: usize = 64;

impl Default for Thinning {
    fn default() -> Self {
        Thinning::keep_all()
    }
}

impl Thinning {
    /// Thinning by `settings` for a rotor of `scaling` flown at `steps_per_rev` steps.
    pub fn new(settings: RecordingSettings, scaling: &Scaling, steps_per_rev: usize) -> Self {
        Thinning {
            settings,
            seconds_per_rad: scaling.time(1.0),
            steps_per_rev: steps_per_rev.max(1) as u64,
            pending: BTreeMap::new(),
            last_status: None,
            decided_early: BTreeMap::new(),
            kept: 0,
            dropped: 0,
        }
    }

    /// Keeps everything.
    pub fn keep_all() -> Self {
        Thinning {
            settings: RecordingSettings::ALL,
            seconds_per_rad: 1.0,
            steps_per_rev: 1,
            pending: BTreeMap::new(),
            last_status: None,
            decided_early: BTreeMap::new(),
            kept: 0,
            dropped: 0,
        }
    }

    /// The RevolutionSamples of revolution `k` (log time `t`, serialized `cdr`): the
    /// one to write now if its number is a multiple of `every`; otherwise it waits for
    /// its status.
    pub fn offer(&mut self, k: u64, t: u64, cdr: Vec<u8>) -> Option<(u64, Vec<u8>)> {
        let early = self.decided_early.remove(&k);
        if k % self.settings.every.max(1) == 0 || early == Some(true) {
            self.kept += 1;
            return Some((t, cdr));
        }
        if early == Some(false) {
            self.dropped += 1;
            return None;
        }
        self.pending.insert(k, (t, cdr));
        while self.pending.len() > MAX_PENDING {
            // No status came for the oldest: the controller is gone, and the newer
            // revolutions say more than that one.
            self.pending.pop_first();
            self.dropped += 1;
        }
        None
    }

    /// The ControllerStatus of revolution `s.revolution`: the waiting samples to write
    /// now. That revolution is kept if the controller took it as its baseline or
    /// changed phase or step after it; earlier waiting revolutions, whose status never
    /// came, are left out.
    pub fn on_status(&mut self, s: &ControllerStatus) -> Vec<(u64, Vec<u8>)> {
        let k = s.revolution;
        let marks = s.phase == "baseline"
            || self
                .last_status
                .as_ref()
                .is_none_or(|(phase, step)| *phase != s.phase || *step != s.step);
        self.last_status = Some((s.phase.clone(), s.step));
        if !self.pending.contains_key(&k) && k % self.settings.every.max(1) != 0 {
            // Its samples have not come yet: decide them when they do.
            self.decided_early.insert(k, marks);
            while self.decided_early.len() > MAX_PENDING {
                self.decided_early.pop_first();
            }
        }
        let decided: Vec<u64> = self.pending.range(..=k).map(|(j, _)| *j).collect();
        let mut out = Vec::new();
        for j in decided {
            let Some(v) = self.pending.remove(&j) else {
                continue;
            };
            if j == k && marks {
                self.kept += 1;
                out.push(v);
            } else {
                self.dropped += 1;
            }
        }
        out
    }

    /// The end of the run: every waiting sample (the last revolutions, which the
    /// report shows).
    pub fn finish(&mut self) -> Vec<(u64, Vec<u8>)> {
        let out: Vec<(u64, Vec<u8>)> = std::mem::take(&mut self.pending).into_values().collect();
        self.kept += out.len() as u64;
        out
    }

    /// The step of the live view the bag keeps of one published every
    /// `published_every` steps: every lcm of the two (None: none kept), so that the
    /// messages left out are not built.
    pub fn live_step(&self, published_every: usize) -> Option<usize> {
        let (a, b) = (published_every.max(1), self.settings.live_every as usize);
        if b == 0 {
            return None;
        }
        let gcd = |mut x: usize, mut y: usize| {
            while y != 0 {
                (x, y) = (y, x % y);
            }
            x
        };
        Some(a / gcd(a, b) * b)
    }

    /// Is the live-view message stamped `t_ns` (sim time, ns) on a recorded step?
    pub fn keep_live(&self, t_ns: u64) -> bool {
        match self.settings.live_every {
            0 => false,
            1 => true,
            n => {
                let psi = t_ns as f64 * 1e-9 / self.seconds_per_rad;
                let step = (psi / std::f64::consts::TAU * self.steps_per_rev as f64).round() as u64;
                (step % self.steps_per_rev) % n as u64 == 0
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(k: u64, phase: &str, step: u32) -> ControllerStatus {
        ControllerStatus {
            revolution: k,
            phase: phase.into(),
            step,
            ..Default::default()
        }
    }

    const SCALING: Scaling = Scaling {
        radius_m: 5.0,
        omega_rad_s: 40.0,
        mass_per_length_kg_m: 10.0,
        air_density_kg_m3: 1.2,
        speed_of_sound_m_s: 340.0,
    };

    fn thinning(every: u64) -> Thinning {
        Thinning::new(
            RecordingSettings {
                every,
                live_every: 10,
            },
            &SCALING,
            360,
        )
    }

    /// The controller's phase and step after revolution k in these tests.
    fn phases(k: u64) -> (&'static str, u32) {
        match k {
            0..=4 => ("wait_settle", 0),
            5 => ("baseline", 0),
            6..=13 => ("identify", 0),
            14..=22 => ("control", 1),
            _ => ("converged", 2),
        }
    }

    #[test]
    fn keeps_every_nth_the_baseline_phase_changes_and_the_last() {
        let mut th = thinning(10);
        let mut written = Vec::new();
        for k in 0..26u64 {
            if let Some((t, _)) = th.offer(k, k, vec![k as u8]) {
                written.push(t);
            }
            let (p, s) = phases(k);
            for (t, _) in th.on_status(&status(k, p, s)) {
                written.push(t);
            }
        }
        // Revolution 26 flown, its status never came: the run ended.
        th.offer(26, 26, vec![26]);
        for (t, _) in th.finish() {
            written.push(t);
        }
        written.sort();
        // Multiples of 10; 5 (baseline); 6 and 14 and 23 (a phase or step changed after
        // the status of the revolution before); the last.
        assert_eq!(written, vec![0, 5, 6, 10, 14, 20, 23, 26]);
        assert_eq!(th.kept, 8);
        assert_eq!(th.dropped, 27 - 8);
    }

    /// Over DDS a revolution's ControllerStatus can come before its RevolutionSamples
    /// (seen in CI under DDS Security: 20 of 22 kept): the same revolutions are kept
    /// whichever of the two comes first.
    #[test]
    fn a_status_before_its_samples_keeps_the_same_revolutions() {
        let mut th = thinning(10);
        let mut written = Vec::new();
        for k in 0..26u64 {
            let (p, s) = phases(k);
            // Every odd revolution's status first.
            if k % 2 == 1 {
                written.extend(th.on_status(&status(k, p, s)).into_iter().map(|(t, _)| t));
            }
            if let Some((t, _)) = th.offer(k, k, vec![k as u8]) {
                written.push(t);
            }
            if k % 2 == 0 {
                written.extend(th.on_status(&status(k, p, s)).into_iter().map(|(t, _)| t));
            }
        }
        written.sort();
        assert_eq!(written, vec![0, 5, 6, 10, 14, 20, 23]);
        assert_eq!(th.kept, 7);
        assert_eq!(th.dropped, 26 - 7);
    }

    #[test]
    fn every_one_keeps_everything() {
        let mut th = thinning(1);
        let n = (0..20u64)
            .filter(|k| th.offer(*k, *k, vec![]).is_some())
            .count();
        assert_eq!(n, 20);
        assert!(th.finish().is_empty());
    }

    #[test]
    fn live_view_on_multiples_of_its_step() {
        let th = thinning(10);
        let sc = SCALING;
        let kept: Vec<u64> = (0..720u64)
            .filter(|j| {
                let psi = *j as f64 * std::f64::consts::TAU / 360.0;
                th.keep_live((sc.time(psi) * 1e9).round() as u64)
            })
            .collect();
        assert_eq!(kept.len(), 72);
        assert!(kept.iter().all(|j| j % 10 == 0));
        let none = Thinning::new(
            RecordingSettings {
                every: 10,
                live_every: 0,
            },
            &sc,
            360,
        );
        assert!(!none.keep_live(0));
        assert_eq!(none.live_step(1), None);
        assert_eq!(th.live_step(1), Some(10));
        assert_eq!(th.live_step(4), Some(20));
    }
}

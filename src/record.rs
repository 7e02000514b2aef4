//! What a run leaves behind, gathered from its messages only, so a run in one process
//! and a run over DDS (the recorder sees the same messages) give the same summary.

use acf_msgs::{ControllerStatus, FlapCommand, HubHarmonics, RevolutionSamples, TrimState};
use std::collections::BTreeMap;

/// One revolution of the loop, as the progress display and the summary see it.
#[derive(Clone, Debug, PartialEq)]
pub struct RevolutionRecord {
    /// Revolution.
    pub revolution: u64,
    /// Controller phase after this revolution.
    pub phase: String,
    /// Controller step.
    pub step: u32,
    /// sqrt(J_z) of this revolution's z (nondimensional).
    pub sqrt_jz: f64,
    /// Periodicity residual.
    pub periodicity: f64,
    /// Largest trim residual.
    pub trim_residual: f64,
    /// Trim converged.
    pub trim_converged: bool,
    /// Free wake: residual of eq. 6, RMS change of the peak bound circulation,
    /// Omega R^2 (negative without a free wake).
    pub wake_residual: f64,
    /// Free wake: RMS node movement of the geometry update, R (0: not updated;
    /// negative without a free wake).
    pub wake_geometry_residual: f64,
}

/// One flap input flown: a baseline, an identification perturbation, a control step
/// (`MessageRecord::responses`).
#[derive(Clone, Debug)]
pub struct Response<'a> {
    /// First revolution flown with it.
    pub revolution: u64,
    /// Revolutions flown with it.
    pub revolutions: u64,
    /// The controller's phase after its first revolution (wait_settle, identify,
    /// control, ...).
    pub phase: String,
    /// The controller step then.
    pub step: u32,
    /// Its last revolution passed the controller's settle tests (false: measured
    /// unsettled after `settle.max_revolutions`, or the run ended on it).
    pub settled: bool,
    /// The status whose u it is (None: u = 0 before any status).
    u_from: Option<&'a ControllerStatus>,
}

/// The residuals of one RevolutionSamples.
#[derive(Clone, Copy, Debug, Default)]
struct SampleResiduals {
    periodicity: f64,
    trim: f64,
    trim_converged: bool,
    wake: f64,
    wake_geometry: f64,
}

/// What the summary needs of one HubHarmonics: its z (eq. 14) and the residuals the
/// controller's settle test reads. The whole message (root loads of every blade,
/// about 5 KB) stays in the bag only, so a long run's record grows by some 100 bytes
/// per revolution.
#[derive(Clone, Debug)]
struct HarmonicsDigest {
    /// z of eq. 14, nondimensional.
    z: Vec<f64>,
    /// The residual fields, in an otherwise empty HubHarmonics for
    /// `acf_controller::residuals_settled`.
    residuals: HubHarmonics,
}

impl HarmonicsDigest {
    fn of(h: &HubHarmonics) -> Self {
        HarmonicsDigest {
            z: acf_controller::z_vector(h, h.blades),
            residuals: HubHarmonics {
                revolution: h.revolution,
                blades: h.blades,
                trim_converged: h.trim_converged,
                trim_residual: h.trim_residual,
                periodicity_residual: h.periodicity_residual,
                wake_residual: h.wake_residual,
                wake_geometry_residual: h.wake_geometry_residual,
                ..Default::default()
            },
        }
    }
}

/// The messages of a run that the summary needs.
#[derive(Clone, Debug, Default)]
pub struct MessageRecord {
    /// W_z used for sqrt(J_z) in the history.
    pub w_z: f64,
    samples: BTreeMap<u64, SampleResiduals>,
    harmonics: BTreeMap<u64, HarmonicsDigest>,
    statuses: BTreeMap<u64, ControllerStatus>,
    /// The last revolution's samples.
    pub last_samples: Option<RevolutionSamples>,
    /// The last trim state.
    pub last_trim: Option<TrimState>,
    /// The last flap command.
    pub last_command: Option<FlapCommand>,
    /// RevolutionSamples seen.
    pub revolutions: u64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// Messages on the loop's topics from DDS participants other than the loop's
    /// nodes, by topic (over DDS; none in one process): ignored.
    pub foreign_messages: BTreeMap<String, u64>,
    /// The loop ran under DDS Security (`acf run --secure`).
    pub dds_security: bool,
    /// RevolutionSamples the bag kept and left out (`recording`).
    pub samples_in_bag: u64,
    pub samples_left_out: u64,
    /// The flap limits rotor_sim enforces (the controller's declared ones), to count
    /// the loop's own commands beyond them.
    pub declared_limits: Option<rotor_sim_node::lockstep::DeclaredLimits>,
    /// The loop's FlapCommands beyond `declared_limits`, which rotor_sim refused.
    pub commands_beyond_limits: u64,
}

impl MessageRecord {
    /// An empty record; `w_z` weights sqrt(J_z) in the history.
    pub fn new(w_z: f64) -> Self {
        MessageRecord {
            w_z,
            ..Default::default()
        }
    }

    /// A RevolutionSamples.
    pub fn on_samples(&mut self, s: &RevolutionSamples) {
        self.samples.insert(
            s.revolution,
            SampleResiduals {
                periodicity: s.periodicity_residual,
                trim: s.trim_residual,
                trim_converged: s.trim_converged,
                wake: s.wake_residual,
                wake_geometry: s.wake_geometry_residual,
            },
        );
        self.revolutions = self.revolutions.max(s.revolution + 1);
        if self
            .last_samples
            .as_ref()
            .is_none_or(|l| s.revolution >= l.revolution)
        {
            self.last_samples = Some(s.clone());
        }
    }

    /// A TrimState.
    pub fn on_trim(&mut self, t: &TrimState) {
        if self
            .last_trim
            .as_ref()
            .is_none_or(|l| t.revolution >= l.revolution)
        {
            self.last_trim = Some(t.clone());
        }
    }

    /// A HubHarmonics.
    pub fn on_harmonics(&mut self, h: &HubHarmonics) {
        self.harmonics.insert(h.revolution, HarmonicsDigest::of(h));
    }

    /// A ControllerStatus.
    pub fn on_status(&mut self, s: &ControllerStatus) {
        self.statuses.insert(s.revolution, s.clone());
    }

    /// A FlapCommand.
    pub fn on_command(&mut self, c: &FlapCommand) {
        if let Some(l) = &self.declared_limits {
            if l.violation(c).is_some() {
                self.commands_beyond_limits += 1;
            }
        }
        if self
            .last_command
            .as_ref()
            .is_none_or(|l| c.for_revolution >= l.for_revolution)
        {
            self.last_command = Some(c.clone());
        }
    }

    /// Measurements the controller took from revolutions that failed its settle tests
    /// (`settle.max_revolutions`): revolutions after which the commanded u changed
    /// while their residuals were unsettled.
    pub fn unsettled_measurements(&self, p: &acf_controller::ControllerParams) -> u32 {
        self.statuses
            .iter()
            .zip(self.statuses.iter().skip(1))
            .filter(|((_, a), (k, b))| {
                (a.cos_rad != b.cos_rad || a.sin_rad != b.sin_rad)
                    && self
                        .harmonics
                        .get(k)
                        .is_some_and(|h| !acf_controller::residuals_settled(p, &h.residuals))
            })
            .count() as u32
    }

    /// Each flap input u the loop flew, in order: the revolutions it was flown for and
    /// how its last one ended (`Response`). Revolution k flies the u of the status of
    /// k - 1 (u = 0 for the first).
    pub fn responses(&self, p: &acf_controller::ControllerParams) -> Vec<Response<'_>> {
        let mut out: Vec<Response> = Vec::new();
        let mut flown: Option<&ControllerStatus> = None;
        for (k, st) in &self.statuses {
            let same = |a: Option<&ControllerStatus>, b: Option<&ControllerStatus>| match (a, b) {
                (Some(a), Some(b)) => a.cos_rad == b.cos_rad && a.sin_rad == b.sin_rad,
                (None, None) => true,
                (Some(x), None) | (None, Some(x)) => {
                    x.cos_rad.iter().chain(&x.sin_rad).all(|v| *v == 0.0)
                }
            };
            let settled = self
                .harmonics
                .get(k)
                .is_some_and(|h| acf_controller::residuals_settled(p, &h.residuals));
            match out.last_mut() {
                Some(r) if same(flown, r.u_from) => {
                    r.revolutions += 1;
                    r.settled = settled;
                }
                _ => out.push(Response {
                    revolution: *k,
                    revolutions: 1,
                    phase: st.phase.clone(),
                    step: st.step,
                    settled,
                    u_from: flown,
                }),
            }
            flown = Some(st);
        }
        out
    }

    /// The last controller status.
    pub fn last_status(&self) -> Option<&ControllerStatus> {
        self.statuses.values().next_back()
    }

    /// Revolutions for which samples, harmonics and status all arrived.
    pub fn history(&self) -> Vec<RevolutionRecord> {
        self.statuses
            .iter()
            .filter_map(|(k, st)| {
                let h = self.harmonics.get(k)?;
                // A bag keeps only some RevolutionSamples (`recording`); the
                // HubHarmonics carry copies of their residuals.
                let r = self.samples.get(k).copied().unwrap_or(SampleResiduals {
                    periodicity: h.residuals.periodicity_residual,
                    trim: h.residuals.trim_residual,
                    trim_converged: h.residuals.trim_converged,
                    wake: h.residuals.wake_residual,
                    wake_geometry: h.residuals.wake_geometry_residual,
                });
                let z = &h.z;
                Some(RevolutionRecord {
                    revolution: *k,
                    phase: st.phase.clone(),
                    step: st.step,
                    sqrt_jz: acf_controller::vibration_index(z, self.w_z).sqrt(),
                    periodicity: r.periodicity,
                    trim_residual: r.trim,
                    trim_converged: r.trim_converged,
                    wake_residual: r.wake,
                    wake_geometry_residual: r.wake_geometry,
                })
            })
            .collect()
    }

    /// z of the baseline: the harmonics of the revolution the controller recorded as
    /// its baseline.
    pub fn baseline_z(&self) -> Option<Vec<f64>> {
        let (k, _) = self.statuses.iter().find(|(_, s)| s.phase == "baseline")?;
        Some(self.harmonics.get(k)?.z.clone())
    }

    /// z at the final flap: the harmonics of the last revolution the controller
    /// answered (the one it converged, or stopped, on).
    pub fn controlled_z(&self) -> Option<Vec<f64>> {
        let (k, _) = self.statuses.iter().next_back()?;
        Some(self.harmonics.get(k)?.z.clone())
    }

    /// Final u = [c(n1), s(n1), c(n2), s(n2), ...], rad.
    pub fn u(&self) -> Vec<f64> {
        self.last_status()
            .map(|s| {
                s.cos_rad
                    .iter()
                    .zip(&s.sin_rad)
                    .flat_map(|(c, s)| [*c, *s])
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The controller converged.
    pub fn converged(&self) -> bool {
        self.last_status().is_some_and(|s| s.converged)
    }

    /// Why a run that flew all `max_revolutions` is not a result: the controller had
    /// not ended its steps (converged, saturated or out of steps); None when it had (a
    /// run flown on after the hold, `lockstep.stop_on_hold: false`). The same for the
    /// in-process and the DDS loop, so both give the same status and exit code.
    pub fn stopped_before_hold(&self, max_revolutions: u64) -> Option<String> {
        let phase = self
            .last_status()
            .map(|s| s.phase.clone())
            .unwrap_or_default();
        let held = matches!(phase.as_str(), "converged" | "saturated" | "hold");
        (!held).then(|| {
            format!(
                "stopped after run.max_revolutions = {max_revolutions} revolutions before the controller converged (phase {phase})"
            )
        })
    }

    /// Why a run whose controller answered `hold` is not "ok": it held because
    /// `convergence.max_steps` ran out (phase `hold`), not at a converged (or
    /// saturated) optimum. None for any other end.
    pub fn held_unconverged(&self, max_steps: u32) -> Option<String> {
        let phase = self.last_status().map(|s| s.phase.as_str()).unwrap_or("");
        (phase == "hold").then(|| {
            format!(
                "the controller held after convergence.max_steps = {max_steps} steps without converging (controller.status hold)"
            )
        })
    }

    /// Controller steps.
    pub fn steps(&self) -> u32 {
        self.last_status().map(|s| s.step).unwrap_or(0)
    }

    /// Flap angles of blade 0 over the last revolution, rad.
    pub fn last_flap_angle(&self, blade: usize) -> Vec<f64> {
        self.per_blade(blade, |s| &s.flap_angle, 1.0)
    }

    /// Flap power of a blade over the last revolution, nondimensional.
    pub fn last_flap_power(&self, blade: usize) -> Vec<f64> {
        let scale = self
            .last_samples
            .as_ref()
            .map(|s| s.power_scale)
            .unwrap_or(1.0);
        self.per_blade(blade, |s| &s.flap_power, 1.0 / scale)
    }

    fn per_blade(
        &self,
        blade: usize,
        f: impl Fn(&RevolutionSamples) -> &Vec<f64>,
        scale: f64,
    ) -> Vec<f64> {
        let Some(s) = &self.last_samples else {
            return Vec::new();
        };
        let n = s.steps_per_rev as usize;
        f(s).iter()
            .skip(blade * n)
            .take(n)
            .map(|x| x * scale)
            .collect()
    }
}

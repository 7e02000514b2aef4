//! The rotor: Nb blades flown revolution by revolution, the glue between the parts of
//! the model (OpenFAST's module framework: each part keeps its parameters and states,
//! the rotor passes them inputs and collects outputs):
//!
//! | part | field | module |
//! |---|---|---|
//! | configuration (p) | `cfg` | `config` |
//! | blade structure (p) | `blades` | `structure` |
//! | blade states (x) | `states` | `structure` (their layout) |
//! | unsteady aerodynamics (p, and the RFA states) | `rfa`, `aero` | `aero::rfa` |
//! | helicopter trim equations (p) | `heli` | `trim::propulsive` |
//! | trim autopilot (its states) | `autopilot` | `trim::autopilot` |
//! | inflow and free wake (its states) | `inflow` | `inflow::update` |
//! | flap input (u) | `flap` | `flap` |
//! | time-domain shooting memory | `shooting` | `solver::time_domain` |
//! | harmonic balance memory | `hb` | `solver::harmonic_balance` |
//!
//! Solution procedure (the time-domain model of paper section 4.3, `time_domain`): the
//! blade equations are integrated by RK4 at a fixed azimuth step until the response is
//! periodic, with the shooting correction at each boundary (the published periodicity
//! residual is that of the integrated revolution, before any correction) and the trim
//! by the autopilot: after each revolution one Newton step on the mean hub loads, with
//! the trim Jacobian differenced once on settled periodic responses.
//!
//! With `solver.method: harmonic_balance` (the frequency-domain solution of paper
//! section 3.3, `harmonic_balance`) a revolution is instead each blade's periodic
//! response to that revolution's trim, inflow and flap, solved directly by Fourier
//! collocation and sampled at the same azimuth steps, so the outputs, the autopilot and
//! the inflow update are those of the time domain; there is no shooting, and a new flap
//! command takes effect whole at the revolution boundary, without the blend, which would
//! make the revolution aperiodic. `Rotor::trim_harmonic_balance` (`coupled_trim`)
//! solves trim, response and inflow at once (the section's coupled solution).

mod coupled_trim;
mod harmonic_balance;
mod result;
mod time_domain;

pub use result::{HbTrim, RevolutionResult, SimError};

use crate::aero::rfa::{AeroBase, AeroCtx, SectionModel};
use crate::config::{AeroModel, InflowModel, RotorConfig, SolverMethod};
use crate::flap::{FlapHarmonics, FlapInput};
use crate::inflow::free_wake::{BladeSample, FreeWake, WakeSettings};
use crate::inflow::update::Inflow;
use crate::solver::harmonic_balance::HarmonicBalance;
use crate::solver::time_domain::{rk4_step, Shooting};
use crate::structure::blade::Blade;
use crate::structure::io::{BladeInput, BladeOutput};
use crate::trim::autopilot::Autopilot;
use crate::trim::propulsive::{Helicopter, TrimVars, TRIM_NAMES};
use nalgebra::{Matrix6, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;

/// Periodicity and inflow tolerance of the settled responses the trim Jacobian is
/// differenced on. The finite-difference step moves the loads by about 1e-3 of their
/// size, so settling to 1e-7 keeps the Jacobian's error near 1e-4 relative, far below
/// what a Newton iteration on it needs; tighter only costs revolutions.
const JACOBIAN_SETTLE_TOL: f64 = 1e-7;

/// Periodicity residual below which the wind-tunnel trim takes its next step: settled
/// enough that the mean loads reflect the last step (a free wake keeps the residual
/// near 1e-4, so a tighter gate would never step).
const WIND_TUNNEL_SETTLE_TOL: f64 = 1e-3;

/// The rotor simulation.
#[derive(Clone, Debug)]
pub struct Rotor {
    cfg: RotorConfig,
    blades: Vec<Blade>,
    /// Each blade's states at the start of the next revolution.
    states: Vec<Vec<f64>>,
    /// The RFA section model (aero.model: rfa), shared by all sections.
    rfa: Option<Arc<SectionModel>>,
    /// Aerodynamic states of each blade's sections at the last step (RFA only).
    aero: Vec<AeroBase>,
    heli: Helicopter,
    autopilot: Autopilot,
    inflow: Inflow,
    flap: FlapInput,
    shooting: Shooting,
    hb: HarmonicBalance,
    /// Next revolution to run.
    revolution: u64,
}

impl Rotor {
    /// Build the rotor, trimmed to the initial guess, with zero flap.
    pub fn new(cfg: RotorConfig) -> Result<Self, String> {
        let nb = cfg.rotor.blades;
        if nb == 0 {
            return Err("rotor.blades must be at least 1".into());
        }
        cfg.check_solver()
            .map_err(|m| format!("solver.method: {m}"))?;
        let blades = (0..nb)
            .map(|b| Blade::new(&cfg, b))
            .collect::<Result<Vec<_>, _>>()?;
        let heli = Helicopter::new(&cfg);
        let rfa = match cfg.aero_model {
            AeroModel::Rfa => Some(Arc::new(SectionModel::of_config(&cfg)?)),
            AeroModel::Quasisteady => None,
        };
        let trim = cfg
            .trim
            .initial
            .unwrap_or_else(|| match &cfg.trim.wind_tunnel {
                Some(wt) => heli.wind_tunnel_guess(&cfg, wt),
                None => heli.initial_guess(&cfg),
            });
        let wake = match cfg.inflow_model {
            InflowModel::FreeWake => Some(Self::free_wake(&cfg, blades[0].root())?),
            _ => None,
        };
        let states: Vec<usize> = blades.iter().map(|b| b.states()).collect();
        let mut rotor = Rotor {
            states: states.iter().map(|&n| vec![0.0; n]).collect(),
            hb: HarmonicBalance::new(cfg.solver.hb_harmonics, &states, cfg.solver.steps_per_rev),
            shooting: Shooting::new(nb),
            blades,
            rfa,
            aero: vec![AeroBase::default(); nb],
            heli,
            revolution: 0,
            autopilot: Autopilot::new(trim, !cfg.trim.held),
            inflow: Inflow::new(cfg.inflow_model, wake),
            flap: FlapInput::default(),
            cfg,
        };
        let ct = match &rotor.cfg.trim.wind_tunnel {
            Some(wt) => wt.thrust_coefficient,
            None => rotor.cfg.flight.weight_coefficient,
        };
        let v = rotor.heli.free_stream(&rotor.autopilot.q);
        rotor.inflow.state = rotor.inflow.momentum(ct, v);
        Ok(rotor)
    }

    /// The free wake of the configuration, its blades rooted at `root`.
    fn free_wake(cfg: &RotorConfig, root: f64) -> Result<FreeWake, String> {
        let settings = WakeSettings {
            chord: cfg.rotor.chord,
            ..cfg.wake.clone()
        };
        let w = FreeWake::new(settings, cfg.rotor.blades, root)?;
        if cfg.solver.steps_per_rev % w.steps() != 0 {
            return Err(format!(
                "solver.steps_per_rev ({}) must be a multiple of the wake's steps per revolution ({}, from inflow.wake.step_deg)",
                cfg.solver.steps_per_rev,
                w.steps()
            ));
        }
        Ok(w)
    }

    /// The configuration.
    pub fn config(&self) -> &RotorConfig {
        &self.cfg
    }

    /// Blade 0's dynamics (rigid: its matching to the elastic blade).
    pub fn blade(&self) -> &Blade {
        &self.blades[0]
    }

    /// Every blade's dynamics.
    pub fn blades(&self) -> &[Blade] {
        &self.blades
    }

    /// The helicopter around the rotor.
    pub fn helicopter(&self) -> &Helicopter {
        &self.heli
    }

    /// Next revolution to run.
    pub fn revolution(&self) -> u64 {
        self.revolution
    }

    /// The inflow relaxation the next boundary update takes: `inflow.relaxation`, or
    /// less while the free wake's relaxation guard has halved it.
    pub fn inflow_relaxation(&self) -> f64 {
        let scale = self
            .inflow
            .wake
            .as_ref()
            .map_or(1.0, |w| w.relaxation_scale());
        self.cfg.solver.inflow_relaxation * scale
    }

    /// Trim variables for the next revolution.
    pub fn trim(&self) -> TrimVars {
        self.autopilot.q
    }

    /// Hold the trim controls (wind-tunnel style) or let the autopilot move them.
    pub fn set_trim_enabled(&mut self, on: bool) {
        self.autopilot.enabled = on;
    }

    /// Set the trim variables directly.
    pub fn set_trim(&mut self, q: TrimVars) {
        self.autopilot.q = q;
    }

    /// The flap harmonics in force at the end of the last revolution.
    pub fn flap(&self) -> &FlapHarmonics {
        self.flap.current()
    }

    /// Command the flap harmonics for the next revolution; a change is blended in over
    /// `flap.blend_steps` steps from the revolution boundary (with harmonic balance,
    /// whose revolution must be periodic, it takes effect whole at the boundary).
    pub fn set_flap(&mut self, h: FlapHarmonics) {
        self.flap.command(h);
    }

    /// The free wake, if the inflow model is one.
    pub fn wake(&self) -> Option<&FreeWake> {
        self.inflow.wake.as_ref()
    }

    /// Names of the trim variables.
    pub fn trim_names() -> [&'static str; 6] {
        TRIM_NAMES
    }

    fn dt(&self) -> f64 {
        2.0 * PI / self.cfg.solver.steps_per_rev as f64
    }

    fn time(&self, rev: u64, step: usize) -> f64 {
        let n = self.cfg.solver.steps_per_rev as u64;
        (rev * n + step as u64) as f64 * self.dt()
    }

    /// Azimuth steps between the free wake's samples of the blades (0: no free wake).
    fn wake_every(&self) -> usize {
        let n = self.cfg.solver.steps_per_rev;
        self.inflow
            .wake
            .as_ref()
            .map(|w| n / w.steps())
            .unwrap_or(0)
    }

    fn harmonic_balance(&self) -> bool {
        self.cfg.solver.method == SolverMethod::HarmonicBalance
    }

    /// Blade `blade`'s inputs at time t (OpenFAST's u): azimuth, pitch from the trim
    /// (theta_0 + theta_1c cos + theta_1s sin and its derivatives), flap, free stream
    /// and inflow.
    fn blade_input(&self, t: f64, blade: usize, free_stream: Vector3<f64>) -> BladeInput<'_> {
        let psi = t + 2.0 * PI * blade as f64 / self.cfg.rotor.blades as f64;
        let q = &self.autopilot.q;
        let (s, c) = psi.sin_cos();
        let inflow = &self.inflow.state;
        BladeInput {
            psi,
            theta: [
                q[1] + q[2] * c + q[3] * s,
                -q[2] * s + q[3] * c,
                -q[2] * c - q[3] * s,
            ],
            delta: self.flap.schedule.eval(t, psi),
            free_stream,
            t,
            inflow: [inflow.lambda_i, inflow.kx, inflow.ky],
            induced: self.inflow.induced(t, blade, !self.harmonic_balance()),
        }
    }

    /// One RK4 step of one blade from time t; the output at t if asked. With the RFA,
    /// `aero` holds the blade's aerodynamic states at the previous step's start; the
    /// first evaluation (at t) propagates them to t, the later stages from there, and
    /// `aero` is left holding the states at t.
    fn step_blade(
        &self,
        blade: usize,
        t: f64,
        x: &[f64],
        v: Vector3<f64>,
        out: Option<&mut BladeOutput>,
        aero: Option<&mut AeroBase>,
    ) -> Vec<f64> {
        let h = self.dt();
        let b = &self.blades[blade];
        let tip_mach = self.cfg.rfa.tip_mach;
        // Inputs at the start, midpoint and end; stage s uses STAGE[s].
        const STAGE: [usize; 4] = [0, 1, 1, 2];
        let u = [
            self.blade_input(t, blade, v),
            self.blade_input(t + 0.5 * h, blade, v),
            self.blade_input(t + h, blade, v),
        ];
        let mut out = out;
        match (self.rfa.as_deref(), aero) {
            (Some(model), Some(base)) => rk4_step(h, x, |stage, xs, k| {
                if stage == 0 {
                    let mut next = base.clone();
                    let ctx = AeroCtx {
                        model,
                        tip_mach,
                        base,
                        next: Some(&mut next),
                    };
                    b.derivatives(xs, &u[0], Some(ctx), out.take(), k);
                    *base = next;
                } else {
                    let ctx = AeroCtx {
                        model,
                        tip_mach,
                        base,
                        next: None,
                    };
                    b.derivatives(xs, &u[STAGE[stage]], Some(ctx), None, k);
                }
            }),
            _ => rk4_step(h, x, |stage, xs, k| {
                let o = if stage == 0 { out.take() } else { None };
                b.derivatives(xs, &u[STAGE[stage]], None, o, k)
            }),
        }
    }

    /// A new revolution's result, empty, stamped with what it flies.
    fn new_result(&self, k: u64) -> RevolutionResult {
        let (nb, n) = (self.cfg.rotor.blades, self.cfg.solver.steps_per_rev);
        RevolutionResult {
            revolution: k,
            steps: n,
            t0: self.time(k, 0),
            hub: Vec::with_capacity(n),
            root: vec![Vec::with_capacity(n); nb],
            flap_angle: vec![Vec::with_capacity(n); nb],
            hinge_moment: vec![Vec::with_capacity(n); nb],
            flap_power: vec![Vec::with_capacity(n); nb],
            tip_lift: vec![Vec::with_capacity(n); nb],
            blade_angles: vec![Vec::with_capacity(n); nb],
            trim: self.autopilot.q,
            inflow: self.inflow.state,
            wake_residual: -1.0,
            wake_geometry_residual: -1.0,
            wake_geometry_residual_over_disk: -1.0,
            ..Default::default()
        }
    }

    /// Run one revolution, then apply the boundary updates (shooting correction, trim
    /// autopilot, inflow); with `solver.method: harmonic_balance` the revolution is
    /// each blade's periodic response (section 3.3) and there is no shooting. Stops
    /// with an error, keeping nothing half-done, if the response diverges.
    pub fn run_revolution(&mut self) -> Result<RevolutionResult, SimError> {
        let k = self.revolution;
        let n = self.cfg.solver.steps_per_rev;
        let hb = self.harmonic_balance();
        // A blend within the revolution is not periodic: harmonic balance takes the
        // new schedule whole at the boundary.
        let blend = if hb {
            0.0
        } else {
            self.cfg.flap.blend_steps as f64 * self.dt()
        };
        let blended = self.flap.start_revolution(self.time(k, 0), blend);
        if blended {
            // A new flap command is a new problem for the inflow iteration: the full
            // relaxation again (`inflow.relaxation_guard`).
            if let Some(w) = self.inflow.wake.as_mut() {
                w.reset_relaxation();
            }
        }
        let v = self.heli.free_stream(&self.autopilot.q);
        let mut res = self.new_result(k);
        let mut collocation = None;
        let (next_states, aero, wake_samples) = if hb {
            let (c, samples) = self.hb_revolution(k, v, &mut res)?;
            // The periodic response at psi = 2 pi is the one at the first point.
            let next = c.iter().map(|x| x[0].clone()).collect();
            collocation = Some(c);
            (next, self.aero.clone(), samples)
        } else {
            self.td_revolution(k, v, blended, &mut res)?
        };
        for i in 0..6 {
            res.mean_hub[i] = res.hub.iter().map(|h| h[i]).sum::<f64>() / n as f64;
        }
        self.states = next_states;
        if let Some(c) = collocation {
            self.hb.warm = c.into_iter().map(Some).collect();
        }
        self.aero = aero;
        self.revolution += 1;
        self.update_trim(&mut res)?;
        self.measure(&mut res);
        self.update_inflow(k, &wake_samples, &mut res)?;
        Ok(res)
    }

    /// The autopilot at the boundary: the trim residuals of the revolution's mean
    /// loads, and one Newton step when they are not yet within tolerance.
    fn update_trim(&mut self, res: &mut RevolutionResult) -> Result<(), SimError> {
        let hb = self.harmonic_balance();
        let r = self.trim_residuals(&self.autopilot.q, &res.mean_hub);
        res.trim_residuals = r;
        let wind_tunnel = self.cfg.trim.wind_tunnel.is_some();
        // Held is done: the residuals still say how far the flap moved the loads.
        res.trim_converged = self
            .autopilot
            .converged(&r, self.cfg.trim.tolerance, wind_tunnel);
        // The wind-tunnel trim steps only on a settled response: its soft rotors (a
        // lag mode near 1/rev) otherwise cycle about the trim, one step per revolution
        // on loads that lag the last step.
        let settled = !wind_tunnel || res.periodicity_residual < WIND_TUNNEL_SETTLE_TOL;
        // A free wake that has not yet taken a circulation has no influence
        // coefficients: a trim Jacobian differenced on it sees no wake at all. The
        // time domain's copies re-settle for many revolutions and recover; harmonic
        // balance's settle at once on that wakeless rotor, so it waits for the wake.
        // (Applying the wait to the time domain too moved the mu = 0.15 free-wake
        // closed loop onto a path where identification never settles.)
        let settled = settled && (!hb || self.inflow.wake.as_ref().is_none_or(|w| w.started()));
        if self.autopilot.enabled && !res.trim_converged && settled {
            if self.autopilot.jacobian.is_none() {
                self.autopilot.jacobian = Some(self.trim_jacobian_fd()?);
            }
            // The harmonic-balance blade answers a trim step at once, but the wake's
            // inflow follows only by `inflow.relaxation` per revolution, and the
            // Jacobian (differenced on settled copies) includes all of it: a full step
            // overshoots and the trim rings. The step takes the same relaxation.
            let relax =
                (hb && self.inflow.wake.is_some()).then_some(self.cfg.solver.inflow_relaxation);
            if !self.autopilot.step(&r, self.cfg.trim.max_update, relax) {
                return Err(SimError::TrimSingular);
            }
        } else {
            self.autopilot.moved = false;
        }
        res.trim_iteration = self.autopilot.iteration;
        Ok(())
    }

    /// The inflow at the boundary: towards the momentum inflow of the revolution's
    /// thrust, or the free wake's update from its circulation samples.
    fn update_inflow(
        &mut self,
        k: u64,
        samples: &[Vec<BladeSample>],
        res: &mut RevolutionResult,
    ) -> Result<(), SimError> {
        let ct = res.mean_hub[2] / (self.cfg.air_density() * PI);
        let v = self.heli.free_stream(&self.autopilot.q);
        let target = self.inflow.momentum(ct, v);
        let w = self.cfg.solver.inflow_relaxation;
        let n = self.cfg.solver.steps_per_rev;
        let upd = self
            .inflow
            .update(target, w, v, samples)
            .map_err(|what| SimError::Diverged {
                revolution: k,
                step: n,
                blade: 0,
                what,
            })?;
        if let Some(upd) = upd {
            res.wake_residual = upd.circulation_residual;
            res.wake_geometry_residual = upd.geometry_residual;
            res.wake_geometry_residual_over_disk = upd.geometry_residual_over_disk;
        }
        Ok(())
    }

    /// The hub loads as the balance measures them: white Gaussian noise of standard
    /// deviation `sensors.hub_noise` W (forces) and W R (moments) on every sample, from
    /// a generator seeded by the seed and the revolution, so that a run is repeatable
    /// and the in-process and DDS paths agree. The trim and the mean loads use the
    /// exact loads: noise is what the sensors add, not what the rotor does.
    fn measure(&self, res: &mut RevolutionResult) {
        use rand::{RngExt, SeedableRng};
        let sigma = self.cfg.sensors.hub_noise;
        if sigma <= 0.0 {
            return;
        }
        let w = self.cfg.weight();
        let seed = self.cfg.sensors.seed ^ res.revolution.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        // Box-Muller: two uniforms in (0, 1] give one standard normal.
        let mut normal = || {
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random::<f64>();
            (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        };
        for h in res.hub.iter_mut() {
            for v in h.iter_mut() {
                *v += sigma * w * normal();
            }
        }
    }

    /// Run revolutions (trim as set) until the trim has converged, the response is
    /// periodic to `tol` and, with a free wake, the eq. 6 residual is below the wake's
    /// circulation tolerance with its geometry held; `each` sees every revolution.
    /// Returns the last revolution and whether all that held.
    pub fn run_to_convergence(
        &mut self,
        tol: f64,
        max_revs: usize,
        each: &mut dyn FnMut(&RevolutionResult),
    ) -> Result<(RevolutionResult, bool), SimError> {
        let wake_tol = self.cfg.wake.circulation_tol;
        let mut last = None;
        for _ in 0..max_revs.max(1) {
            let r = self.run_revolution()?;
            each(&r);
            let wake_ok = r.wake_residual < 0.0
                || (r.wake_residual < wake_tol && r.wake_geometry_residual == 0.0);
            let done = (r.trim_converged || !self.autopilot.enabled)
                && r.periodicity_residual < tol
                && wake_ok;
            if done {
                return Ok((r, true));
            }
            last = Some(r);
        }
        last.map(|r| (r, false)).ok_or(SimError::TrimSingular)
    }

    /// Run revolutions with the trim held until the response is periodic to `tol` and
    /// the inflow has settled; returns the last revolution.
    pub fn settle(&mut self, tol: f64, max_revs: usize) -> Result<RevolutionResult, SimError> {
        let held = self.autopilot.enabled;
        self.autopilot.enabled = false;
        let mut last = None;
        for _ in 0..max_revs {
            let r = self.run_revolution()?;
            let done = r.periodicity_residual < tol && self.inflow.step < tol;
            last = Some(r);
            if done {
                break;
            }
        }
        self.autopilot.enabled = held;
        last.ok_or(SimError::TrimSingular)
    }

    /// Trim Jacobian d f_t / d q_t by forward differences on settled responses of
    /// copies of this rotor.
    fn trim_jacobian_fd(&self) -> Result<Matrix6<f64>, SimError> {
        let h = self.cfg.trim.jacobian_step;
        let mut base = self.clone();
        base.autopilot.enabled = false;
        // The Jacobian is a Newton direction: the wake geometry is held while it is
        // differenced (the circulation loop still runs).
        if let Some(w) = base.inflow.wake.as_mut() {
            w.freeze();
        }
        base.autopilot.jacobian = Some(Matrix6::identity());
        let r0 = base.settle(JACOBIAN_SETTLE_TOL, 40)?;
        let f0 = self.trim_residuals(&base.autopilot.q, &r0.mean_hub);
        let mut j = Matrix6::zeros();
        for c in 0..6 {
            let mut p = base.clone();
            p.autopilot.q[c] += h;
            p.autopilot.moved = true;
            let r = p.settle(JACOBIAN_SETTLE_TOL, 40)?;
            let f = self.trim_residuals(&p.autopilot.q, &r.mean_hub);
            for i in 0..6 {
                j[(i, c)] = (f[i] - f0[i]) / h;
            }
        }
        if j.determinant().abs() < 1e-300 {
            return Err(SimError::TrimSingular);
        }
        Ok(j)
    }

    /// The trim equations of the configured trim: propulsive (eq. 4) or wind tunnel.
    fn trim_residuals(&self, q: &TrimVars, hub: &[f64; 6]) -> [f64; 6] {
        match &self.cfg.trim.wind_tunnel {
            Some(wt) => self.heli.wind_tunnel_residuals(wt, q, hub),
            None => self.heli.residuals(q, hub),
        }
    }
}

//! The rotor: Nb blades integrated over azimuth, revolution by revolution, with the
//! propulsive-trim autopilot and the inflow updated at each revolution boundary.
//!
//! Solution procedure (the time-domain model of paper section 4.3): the blade
//! equations are integrated in time by fourth-order Runge-Kutta at a fixed azimuth
//! step until the response is periodic. Two things make "until periodic" quick:
//! - a chord-Newton (shooting) correction of each blade's state at the revolution
//!   boundary, x <- x0 + (I - M)^-1 (x(2 pi) - x0), with the monodromy matrix M of one
//!   revolution by finite differences, computed once and renewed only when the
//!   correction stops contracting; without it the lag mode, damped only by profile
//!   drag, takes hundreds of revolutions to settle. The published periodicity
//!   residual is that of the integrated revolution, before any correction;
//! - the trim by an autopilot: after each revolution the six trim variables move by
//!   one Newton step -J^-1 f_t on the mean hub loads, with the trim Jacobian J
//!   computed once by finite differences on settled periodic responses.
//!
//! With `solver.method: harmonic_balance` (the frequency-domain solution of paper
//! section 3.3, `harmonic_balance`) a revolution is instead each blade's periodic
//! response to that revolution's trim, inflow and flap, solved directly by Fourier
//! collocation (warm-started from the last revolution's, its Jacobian reused while it
//! contracts) and sampled at the same azimuth steps, so the outputs, the trim
//! autopilot and the inflow update are those of the time domain; there is no
//! shooting, and a new flap command takes effect whole at the revolution boundary,
//! without the blend, which would make the revolution aperiodic.
//! `Rotor::trim_harmonic_balance` solves trim, response and inflow at once (the
//! section's coupled solution).

use crate::aero::rfa::{AeroBase, AeroCtx, SectionModel};
use crate::config::{InflowModel, RotorConfig, SolverMethod};
use crate::flap::{FlapHarmonics, FlapSchedule};
use crate::inflow::free_wake::{BladeSample, FreeWake};
use crate::inflow::momentum::{drees, glauert, InflowState};
use crate::solver::collocation::{self as hb, Collocation, HbError};
use crate::structure::blade::Blade;
use crate::structure::blade::{BladeInput, BladeOutput, Induced};
use crate::trim::propulsive::{Helicopter, TrimVars, TRIM_NAMES};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use std::f64::consts::PI;
use std::sync::Arc;

/// Periodicity and inflow tolerance of the settled responses the trim Jacobian is
/// differenced on. The finite-difference step moves the loads by about 1e-3 of their
/// size, so settling to 1e-7 keeps the Jacobian's error near 1e-4 relative, far below
/// what a Newton iteration on it needs; tighter only costs revolutions.
const JACOBIAN_SETTLE_TOL: f64 = 1e-7;

/// Every blade's states at the harmonic-balance collocation azimuths.
type Collocated = Vec<Vec<Vec<f64>>>;

/// Harmonic balance tolerance on the largest collocation residual, state units per
/// rad: far below the periodicity tolerances the trim and settling use (1e-7 and up),
/// and well above the rounding floor of the elastic blade's rates.
const HB_TOL: f64 = 1e-10;

/// Newton iterations allowed per blade and revolution: a warm start needs one or
/// two, a cold start from rest about five.
const HB_MAX_ITER: usize = 30;

/// Periodicity residual below which the wind-tunnel trim takes its next step: settled
/// enough that the mean loads reflect the last step (a free wake keeps the residual
/// near 1e-4, so a tighter gate would never step).
const WIND_TUNNEL_SETTLE_TOL: f64 = 1e-3;

/// Why a simulation stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A state grew without bound or became non-finite.
    Diverged {
        /// Revolution.
        revolution: u64,
        /// Azimuth step.
        step: usize,
        /// Blade.
        blade: usize,
        /// What was seen.
        what: String,
    },
    /// A trim Jacobian could not be inverted.
    TrimSingular,
    /// A harmonic balance solution (section 3.3) failed.
    HarmonicBalance {
        /// Revolution.
        revolution: u64,
        /// Blade (None: the coupled trim system of all blades).
        blade: Option<usize>,
        /// What the Newton iteration reported.
        error: HbError,
    },
    /// The models do not support the requested solution.
    Unsupported(String),
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Diverged {
                revolution,
                step,
                blade,
                what,
            } => write!(
                f,
                "simulation diverged at revolution {revolution}, step {step}, blade {blade}: {what}"
            ),
            SimError::TrimSingular => write!(
                f,
                "the trim Jacobian is singular: the trim cannot be solved"
            ),
            SimError::HarmonicBalance {
                revolution,
                blade: Some(b),
                error,
            } => write!(f, "revolution {revolution}, blade {b}: {error}"),
            SimError::HarmonicBalance {
                revolution,
                blade: None,
                error,
            } => write!(f, "coupled trim at revolution {revolution}: {error}"),
            SimError::Unsupported(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for SimError {}

/// Everything one revolution produced, nondimensional. Per-step arrays are sampled at
/// the start of each step; per-blade arrays are indexed [blade][step].
#[derive(Clone, Debug, Default)]
pub struct RevolutionResult {
    /// Revolution number.
    pub revolution: u64,
    /// Steps per revolution.
    pub steps: usize,
    /// Time (psi of blade 0) of the first sample.
    pub t0: f64,
    /// Fixed-frame hub loads FHX FHY FHZ MHX MHY MHZ per step.
    pub hub: Vec<[f64; 6]>,
    /// Root loads fx fy fz mx my mz (blade frame) per blade per step.
    pub root: Vec<Vec<[f64; 6]>>,
    /// Flap angle per blade per step, rad.
    pub flap_angle: Vec<Vec<f64>>,
    /// Flap hinge moment per blade per step.
    pub hinge_moment: Vec<Vec<f64>>,
    /// Flap power per blade per step.
    pub flap_power: Vec<Vec<f64>>,
    /// Sectional lift at the outermost station per blade per step.
    pub tip_lift: Vec<Vec<f64>>,
    /// Flap, lag and twist angles per blade per step, rad (`Blade::angles`).
    pub blade_angles: Vec<Vec<[f64; 3]>>,
    /// Mean hub loads over the revolution.
    pub mean_hub: [f64; 6],
    /// Largest change of a blade state over the revolution (harmonic balance: the
    /// largest collocation residual, state units per rad).
    pub periodicity_residual: f64,
    /// Trim variables flown in this revolution.
    pub trim: TrimVars,
    /// Trim residuals of this revolution's mean loads.
    pub trim_residuals: [f64; 6],
    /// All trim residuals within tolerance.
    pub trim_converged: bool,
    /// Trim updates applied so far.
    pub trim_iteration: u32,
    /// Inflow flown in this revolution (with a free wake: the linear fit of its inflow).
    pub inflow: InflowState,
    /// Free-wake residual of eq. 6 at the end of this revolution: RMS change of the
    /// peak bound circulation from the previous revolution, Omega R^2; negative without
    /// a free wake.
    pub wake_residual: f64,
    /// RMS movement of the tip-vortex nodes in the geometry update at the end of this
    /// revolution, R (0: no update; negative without a free wake).
    pub wake_geometry_residual: f64,
}

/// What the coupled harmonic balance trim (`Rotor::trim_harmonic_balance`, paper
/// section 3.3) did.
#[derive(Clone, Debug, PartialEq)]
pub struct HbTrim {
    /// Newton iterations taken.
    pub iterations: usize,
    /// Largest of the three residuals below, each in its own units.
    pub residual: f64,
    /// Largest harmonic balance residual of any blade, state units per rad.
    pub hb_residual: f64,
    /// Largest of the six trim residuals, relative to W and W R (as `trim.tolerance`).
    pub trim_residual: f64,
    /// |lambda_i - glauert(C_T)|, Omega R.
    pub inflow_residual: f64,
}

impl RevolutionResult {
    /// Record blade b's outputs at one step: root loads, flap angle delta (rad), hinge
    /// moment, flap power, tip lift and the blade angles.
    fn push_blade(&mut self, b: usize, delta: f64, o: &BladeOutput, angles: [f64; 3]) {
        self.root[b].push([
            o.root_force.x,
            o.root_force.y,
            o.root_force.z,
            o.root_moment.x,
            o.root_moment.y,
            o.root_moment.z,
        ]);
        self.flap_angle[b].push(delta);
        self.hinge_moment[b].push(o.hinge_moment);
        self.flap_power[b].push(o.flap_power);
        self.tip_lift[b].push(o.tip_lift);
        self.blade_angles[b].push(angles);
    }
}

/// The rotor simulation (OpenFAST's module: parameters, states, inputs, outputs).
#[derive(Clone, Debug)]
pub struct Rotor {
    cfg: RotorConfig,
    /// The RFA section model (aero.model: rfa), shared by all sections.
    rfa: Option<Arc<SectionModel>>,
    /// Aerodynamic states of each blade's sections at the last step (RFA only).
    aero: Vec<AeroBase>,
    blades: Vec<Blade>,
    heli: Helicopter,
    revolution: u64,
    states: Vec<Vec<f64>>,
    trim: TrimVars,
    trim_jacobian: Option<Matrix6<f64>>,
    trim_iteration: u32,
    trim_enabled: bool,
    /// The wind-tunnel trim has converged and its controls are held.
    wind_tunnel_held: bool,
    inflow: InflowState,
    flap: FlapSchedule,
    pending_flap: Option<FlapHarmonics>,
    monodromy: Vec<Option<DMatrix<f64>>>,
    last_corrected_residual: Vec<f64>,
    /// The trim moved at the last boundary: this revolution's residual reflects the
    /// new controls, not the quality of the monodromy matrix.
    trim_moved: bool,
    /// Largest change of the inflow at the last boundary.
    inflow_step: f64,
    /// The free wake (inflow model `free_wake`).
    wake: Option<FreeWake>,
    /// The wake's induced inflow before its last update (`FreeWake::inflow_field`
    /// layout), blended out over the revolution's first `inflow.wake.blend_deg`.
    wake_before: Vec<f64>,
    /// Each blade's harmonic balance system (section 3.3).
    hb: Vec<Collocation>,
    /// Each blade's collocation states of the last harmonic balance revolution, the
    /// warm start of the next.
    hb_states: Vec<Option<Vec<Vec<f64>>>>,
    /// Interpolation weights from the collocation points to each azimuth step,
    /// [step][point].
    hb_weights: Vec<Vec<f64>>,
    /// Each blade's last factored harmonic balance Jacobian, reused while it contracts.
    hb_jacobian: Vec<Option<hb::Lu>>,
}

/// Adds one blade's root loads at azimuth psi, rotated to the fixed frame, to `hub`.
fn add_hub(hub: &mut [f64; 6], psi: f64, o: &BladeOutput) {
    let (s, c) = psi.sin_cos();
    let rot = |v: &Vector3<f64>| [v.x * c - v.y * s, v.x * s + v.y * c, v.z];
    let f = rot(&o.root_force);
    let m = rot(&o.root_moment);
    for i in 0..3 {
        hub[i] += f[i];
        hub[i + 3] += m[i];
    }
}

/// A diverged revolution when a summed hub load at step j of revolution k is not
/// finite.
fn check_hub(hub: &[f64; 6], k: u64, j: usize) -> Result<(), SimError> {
    match hub.iter().position(|h| !h.is_finite()) {
        Some(i) => Err(SimError::Diverged {
            revolution: k,
            step: j,
            blade: 0,
            what: format!("hub load {i} not finite"),
        }),
        None => Ok(()),
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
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
            crate::config::AeroModel::Rfa => Some(Arc::new(SectionModel::of_config(&cfg)?)),
            crate::config::AeroModel::Quasisteady => None,
        };
        let trim = cfg
            .trim
            .initial
            .unwrap_or_else(|| match &cfg.trim.wind_tunnel {
                Some(wt) => heli.wind_tunnel_guess(&cfg, wt),
                None => heli.initial_guess(&cfg),
            });
        let wake = match cfg.inflow_model {
            InflowModel::FreeWake => {
                let settings = crate::inflow::free_wake::WakeSettings {
                    chord: cfg.rotor.chord,
                    ..cfg.wake.clone()
                };
                let w = FreeWake::new(settings, nb, blades[0].root())?;
                if cfg.solver.steps_per_rev % w.steps() != 0 {
                    return Err(format!(
                        "solver.steps_per_rev ({}) must be a multiple of the wake's steps per revolution ({}, from inflow.wake.step_deg)",
                        cfg.solver.steps_per_rev,
                        w.steps()
                    ));
                }
                Some(w)
            }
            _ => None,
        };
        let harmonics = cfg.solver.hb_harmonics;
        let hb = blades
            .iter()
            .map(|b| Collocation::new(harmonics, b.states()))
            .collect();
        let steps = cfg.solver.steps_per_rev;
        let hb_weights = (0..steps)
            .map(|j| hb::interpolation_weights(harmonics, 2.0 * PI * j as f64 / steps as f64))
            .collect();
        let mut rotor = Rotor {
            states: blades.iter().map(|b| vec![0.0; b.states()]).collect(),
            hb,
            hb_states: vec![None; nb],
            hb_weights,
            hb_jacobian: vec![None; nb],
            blades,
            rfa,
            aero: vec![AeroBase::default(); nb],
            heli,
            revolution: 0,
            trim,
            trim_jacobian: None,
            trim_iteration: 0,
            trim_enabled: !cfg.trim.held,
            wind_tunnel_held: false,
            inflow: InflowState {
                lambda_i: 0.0,
                kx: 0.0,
                ky: 0.0,
            },
            flap: FlapSchedule::default(),
            pending_flap: None,
            monodromy: vec![None; nb],
            last_corrected_residual: vec![f64::INFINITY; nb],
            trim_moved: false,
            inflow_step: 0.0,
            wake,
            wake_before: Vec::new(),
            cfg,
        };
        let ct = match &rotor.cfg.trim.wind_tunnel {
            Some(wt) => wt.thrust_coefficient,
            None => rotor.cfg.flight.weight_coefficient,
        };
        rotor.inflow = rotor.inflow_for(ct, &rotor.trim.clone());
        Ok(rotor)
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

    /// Trim variables for the next revolution.
    pub fn trim(&self) -> TrimVars {
        self.trim
    }

    /// Hold the trim controls (wind-tunnel style) or let the autopilot move them.
    pub fn set_trim_enabled(&mut self, on: bool) {
        self.trim_enabled = on;
    }

    /// Set the trim variables directly.
    pub fn set_trim(&mut self, q: TrimVars) {
        self.trim = q;
    }

    /// The flap harmonics in force at the end of the last revolution.
    pub fn flap(&self) -> &FlapHarmonics {
        self.pending_flap.as_ref().unwrap_or(&self.flap.new)
    }

    /// Command the flap harmonics for the next revolution; a change is blended in over
    /// `flap.blend_steps` steps from the revolution boundary (with harmonic balance,
    /// whose revolution must be periodic, it takes effect whole at the boundary).
    pub fn set_flap(&mut self, h: FlapHarmonics) {
        if h != self.flap.new {
            self.pending_flap = Some(h);
        } else {
            self.pending_flap = None;
        }
    }

    fn dt(&self) -> f64 {
        2.0 * PI / self.cfg.solver.steps_per_rev as f64
    }

    /// Uniform (and, for `linear`, Drees') inflow for thrust coefficient `ct`.
    fn inflow_for(&self, ct: f64, q: &TrimVars) -> InflowState {
        let v = self.heli.free_stream(q);
        let mu = (v.x * v.x + v.y * v.y).sqrt();
        let lam_free = -v.z;
        let li = glauert(ct, mu, lam_free);
        let (kx, ky) = match self.cfg.inflow_model {
            InflowModel::Uniform | InflowModel::FreeWake => (0.0, 0.0),
            InflowModel::Linear => drees(mu, li + lam_free),
        };
        InflowState {
            lambda_i: li,
            kx,
            ky,
        }
    }

    /// The free wake, if the inflow model is one.
    pub fn wake(&self) -> Option<&FreeWake> {
        self.wake.as_ref()
    }

    fn blade_input(&self, t: f64, blade: usize, free_stream: Vector3<f64>) -> BladeInput<'_> {
        let psi = t + 2.0 * PI * blade as f64 / self.cfg.rotor.blades as f64;
        let q = &self.trim;
        let (s, c) = psi.sin_cos();
        let induced = self.wake.as_ref().filter(|w| w.started()).map(|w| {
            let n = w.steps();
            let t_rev = t.rem_euclid(2.0 * PI);
            let x = t_rev / (2.0 * PI) * n as f64;
            let i0 = (x.floor() as usize).min(n - 1);
            let i1 = (i0 + 1) % n;
            // A wake update replaces the inflow field at the revolution boundary; the
            // blade would meet that as a jump of the downwash, which the RFA's
            // apparent mass and lag states take as an impulse (and feed back into the
            // wake through the circulation). The old field is blended out instead,
            // smoothly, over the revolution's first `blend` radians. Harmonic balance
            // needs a periodic revolution and takes the new field whole.
            let blend = w.settings().blend;
            let old = (!self.wake_before.is_empty()
                && t_rev < blend
                && self.cfg.solver.method != crate::config::SolverMethod::HarmonicBalance)
                .then(|| {
                    let nr = w.radii().len();
                    let row = |i: usize| {
                        let k = (blade * n + i) * nr;
                        &self.wake_before[k..k + nr]
                    };
                    let u = t_rev / blend;
                    (row(i0), row(i1), u * u * (3.0 - 2.0 * u))
                });
            Induced {
                r: w.radii(),
                a: w.inflow_row(blade, i0),
                b: w.inflow_row(blade, i1),
                w: (x - i0 as f64).clamp(0.0, 1.0),
                old,
            }
        });
        BladeInput {
            psi,
            theta: [
                q[1] + q[2] * c + q[3] * s,
                -q[2] * s + q[3] * c,
                -q[2] * c - q[3] * s,
            ],
            delta: self.flap.eval(t, psi),
            free_stream,
            t,
            inflow: [self.inflow.lambda_i, self.inflow.kx, self.inflow.ky],
            induced,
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
        let dyn_ = &self.blades[blade];
        let n = x.len();
        let add = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(a, b)| a + s * b).collect()
        };
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let tip = self.cfg.rfa.tip_mach;
        let mid = self.blade_input(t + 0.5 * h, blade, v);
        let end = self.blade_input(t + h, blade, v);
        match (self.rfa.as_deref(), aero) {
            (Some(model), Some(base)) => {
                let mut next = base.clone();
                dyn_.derivatives(
                    x,
                    &self.blade_input(t, blade, v),
                    Some(AeroCtx {
                        model,
                        tip_mach: tip,
                        base,
                        next: Some(&mut next),
                    }),
                    out,
                    &mut k1,
                );
                *base = next;
                let base: &AeroBase = base;
                let ctx = || AeroCtx {
                    model,
                    tip_mach: tip,
                    base,
                    next: None,
                };
                dyn_.derivatives(&add(x, &k1, 0.5 * h), &mid, Some(ctx()), None, &mut k2);
                dyn_.derivatives(&add(x, &k2, 0.5 * h), &mid, Some(ctx()), None, &mut k3);
                dyn_.derivatives(&add(x, &k3, h), &end, Some(ctx()), None, &mut k4);
            }
            _ => {
                dyn_.derivatives(x, &self.blade_input(t, blade, v), None, out, &mut k1);
                dyn_.derivatives(&add(x, &k1, 0.5 * h), &mid, None, None, &mut k2);
                dyn_.derivatives(&add(x, &k2, 0.5 * h), &mid, None, None, &mut k3);
                dyn_.derivatives(&add(x, &k3, h), &end, None, None, &mut k4);
            }
        }
        (0..n)
            .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    }

    fn time(&self, rev: u64, step: usize) -> f64 {
        let n = self.cfg.solver.steps_per_rev as u64;
        (rev * n + step as u64) as f64 * self.dt()
    }

    /// Integrate one blade over revolution `rev` from x0, without outputs.
    fn integrate_blade(&self, blade: usize, rev: u64, x0: &[f64], aero0: &AeroBase) -> Vec<f64> {
        let v = self.heli.free_stream(&self.trim);
        let mut x = x0.to_vec();
        let mut aero = aero0.clone();
        for j in 0..self.cfg.solver.steps_per_rev {
            x = self.step_blade(blade, self.time(rev, j), &x, v, None, Some(&mut aero));
        }
        x
    }

    /// Monodromy matrix of one blade over revolution `rev` by forward differences.
    fn monodromy_of(
        &self,
        blade: usize,
        rev: u64,
        x0: &[f64],
        x_end: &[f64],
        aero0: &AeroBase,
    ) -> DMatrix<f64> {
        let n = x0.len();
        let mut m = DMatrix::zeros(n, n);
        for i in 0..n {
            let h = 1e-6 * (1.0 + x0[i].abs());
            let mut xp = x0.to_vec();
            xp[i] += h;
            let xe = self.integrate_blade(blade, rev, &xp, aero0);
            for r in 0..n {
                m[(r, i)] = (xe[r] - x_end[r]) / h;
            }
        }
        m
    }

    /// The time-domain revolution (section 4.3): RK4 over the revolution from the
    /// current states, filling `res`, then the shooting correction. Returns the next
    /// revolution's start states, the RFA states and the free-wake samples.
    #[allow(clippy::type_complexity)]
    fn td_revolution(
        &mut self,
        k: u64,
        v: Vector3<f64>,
        blended: bool,
        res: &mut RevolutionResult,
    ) -> Result<(Vec<Vec<f64>>, Vec<AeroBase>, Vec<Vec<BladeSample>>), SimError> {
        let nb = self.cfg.rotor.blades;
        let n = self.cfg.solver.steps_per_rev;
        let x_start = self.states.clone();
        let aero_start = self.aero.clone();
        let mut aero = self.aero.clone();
        let wake_every = self.wake.as_ref().map(|w| n / w.steps()).unwrap_or(0);
        let mut wake_samples: Vec<Vec<BladeSample>> = vec![Vec::new(); nb];
        let radii: Vec<Vec<f64>> = if wake_every > 0 {
            self.blades.iter().map(|b| b.station_radii()).collect()
        } else {
            Vec::new()
        };
        let mut states = self.states.clone();
        for j in 0..n {
            let t = self.time(k, j);
            let mut hub = [0.0; 6];
            for (b, x) in states.iter_mut().enumerate() {
                let mut o = BladeOutput::default();
                let input = self.blade_input(t, b, v);
                let next = self.step_blade(b, t, x, v, Some(&mut o), Some(&mut aero[b]));
                if let Some(bad) = next.iter().position(|s| !s.is_finite() || s.abs() > 10.0) {
                    let names = self.blades[b].state_names();
                    return Err(SimError::Diverged {
                        revolution: k,
                        step: j,
                        blade: b,
                        what: format!(
                            "state {} reached {:e}",
                            names.get(bad).map(String::as_str).unwrap_or("?"),
                            next[bad]
                        ),
                    });
                }
                add_hub(&mut hub, input.psi, &o);
                let angles = self.blades[b].angles(x);
                res.push_blade(b, input.delta[0], &o, angles);
                if wake_every > 0 && j % wake_every == 0 {
                    wake_samples[b].push(BladeSample {
                        circulation: std::mem::take(&mut o.circulation),
                        radii: radii[b].clone(),
                        beta: self.cfg.rotor.precone + angles[0],
                    });
                }
                *x = next;
            }
            check_hub(&hub, k, j)?;
            res.hub.push(hub);
        }
        res.periodicity_residual = states
            .iter()
            .zip(&x_start)
            .map(|(a, b)| max_abs_diff(a, b))
            .fold(0.0, f64::max);

        let mut next_states = states.clone();
        if self.cfg.solver.periodic_shooting && !blended {
            for b in 0..nb {
                let r = max_abs_diff(&states[b], &x_start[b]);
                if r < 1e-13 {
                    continue;
                }
                // The chord method's contraction test means something only for an
                // unchanged problem: while the autopilot moves the controls, or the
                // inflow relaxes by more than a tenth of the residual, the residual
                // mostly measures that move, and renewing the matrix (2 n extra
                // revolutions) buys nothing.
                let problem_moved = self.trim_moved || self.inflow_step > 0.1 * r;
                if r > 0.2 * self.last_corrected_residual[b] && !problem_moved {
                    self.monodromy[b] = None;
                }
                if self.monodromy[b].is_none() {
                    self.monodromy[b] =
                        Some(self.monodromy_of(b, k, &x_start[b], &states[b], &aero_start[b]));
                }
                let ns = states[b].len();
                let m = self.monodromy[b]
                    .clone()
                    .unwrap_or_else(|| DMatrix::zeros(ns, ns));
                let d = DVector::from_iterator(ns, (0..ns).map(|i| states[b][i] - x_start[b][i]));
                if let Some(dx) = (DMatrix::identity(ns, ns) - m).lu().solve(&d) {
                    for i in 0..ns {
                        next_states[b][i] = x_start[b][i] + dx[i];
                    }
                }
                self.last_corrected_residual[b] = r;
            }
        }
        Ok((next_states, aero, wake_samples))
    }

    /// Blade b's rate function x' = f(psi, x) at t = t0 + psi for the rotor's current
    /// trim, inflow and flap (the harmonic balance form of `blade_input`).
    fn hb_rates(
        &self,
        b: usize,
        t0: f64,
        v: Vector3<f64>,
    ) -> impl Fn(f64, &[f64], &mut [f64]) + '_ {
        move |psi, x, dx| {
            self.blades[b].derivatives(x, &self.blade_input(t0 + psi, b, v), None, None, dx)
        }
    }

    /// Blade b's harmonic balance starting point: its last collocation states, else its
    /// current state at every point.
    fn hb_guess(&self, b: usize) -> Vec<Vec<f64>> {
        self.hb_states[b]
            .clone()
            .unwrap_or_else(|| vec![self.states[b].clone(); self.hb[b].points()])
    }

    /// Blade b's periodic response in revolution k (section 3.3) from `guess`, with
    /// `jacobian` the factored Jacobian to try first and keep.
    fn hb_blade(
        &self,
        k: u64,
        b: usize,
        v: Vector3<f64>,
        guess: Vec<Vec<f64>>,
        jacobian: &mut Option<hb::Lu>,
    ) -> Result<hb::Solution, SimError> {
        let t0 = self.time(k, 0);
        let sol = self.hb[b]
            .solve_reusing(
                self.hb_rates(b, t0, v),
                guess,
                HB_TOL,
                HB_MAX_ITER,
                jacobian,
            )
            .map_err(|error| SimError::HarmonicBalance {
                revolution: k,
                blade: Some(b),
                error,
            })?;
        self.hb_check(k, b, &sol.states)?;
        Ok(sol)
    }

    /// The time domain's divergence test on collocation states.
    fn hb_check(&self, k: u64, b: usize, states: &[Vec<f64>]) -> Result<(), SimError> {
        for (j, x) in states.iter().enumerate() {
            if let Some(bad) = x.iter().position(|s| !s.is_finite() || s.abs() > 10.0) {
                let names = self.blades[b].state_names();
                return Err(SimError::Diverged {
                    revolution: k,
                    step: j * self.cfg.solver.steps_per_rev / states.len(),
                    blade: b,
                    what: format!(
                        "harmonic balance state {} reached {:e} at collocation point {j}",
                        names.get(bad).map(String::as_str).unwrap_or("?"),
                        x[bad]
                    ),
                });
            }
        }
        Ok(())
    }

    /// The harmonic balance revolution (section 3.3): every blade's periodic response,
    /// warm-started from the last one, then the outputs at every azimuth step; the
    /// periodicity residual is the largest collocation residual. Returns the
    /// collocation states.
    fn hb_revolution(
        &mut self,
        k: u64,
        v: Vector3<f64>,
        res: &mut RevolutionResult,
    ) -> Result<(Collocated, Vec<Vec<BladeSample>>), SimError> {
        let mut coll = Vec::with_capacity(self.blades.len());
        let mut worst = 0.0f64;
        let mut jacobians = std::mem::take(&mut self.hb_jacobian);
        for (b, jac) in jacobians.iter_mut().enumerate() {
            match self.hb_blade(k, b, v, self.hb_guess(b), jac) {
                Ok(sol) => {
                    worst = worst.max(sol.residual);
                    coll.push(sol.states);
                }
                Err(e) => {
                    self.hb_jacobian = jacobians;
                    return Err(e);
                }
            }
        }
        self.hb_jacobian = jacobians;
        let mut wake_samples = vec![Vec::new(); self.blades.len()];
        self.hb_outputs(k, v, &coll, Some((res, &mut wake_samples)))?;
        res.periodicity_residual = worst;
        Ok((coll, wake_samples))
    }

    /// Outputs of revolution k at every azimuth step from the blades' collocation
    /// states, interpolated in Fourier series, into `res` if given; returns the mean
    /// hub loads, summed in the order `run_revolution` sums them so that the coupled
    /// trim solves the very equations the autopilot does.
    fn hb_outputs(
        &self,
        k: u64,
        v: Vector3<f64>,
        coll: &[Vec<Vec<f64>>],
        mut res: Option<(&mut RevolutionResult, &mut Vec<Vec<BladeSample>>)>,
    ) -> Result<[f64; 6], SimError> {
        let n = self.cfg.solver.steps_per_rev;
        // With a free wake, the bound circulation and blade slope at the wake's
        // azimuths, as the time domain samples them: the circulation loop of the
        // paper's Fig. 4 then runs around the harmonic balance, revolution by
        // revolution.
        let wake_every = self.wake.as_ref().map(|w| n / w.steps()).unwrap_or(0);
        let mut sum = [0.0; 6];
        let mut dx = Vec::new();
        for j in 0..n {
            let t = self.time(k, j);
            let mut hub = [0.0; 6];
            for (b, xb) in coll.iter().enumerate() {
                let x = hb::interpolate(xb, &self.hb_weights[j]);
                let input = self.blade_input(t, b, v);
                let mut o = BladeOutput::default();
                dx.resize(x.len(), 0.0);
                self.blades[b].derivatives(&x, &input, None, Some(&mut o), &mut dx);
                add_hub(&mut hub, input.psi, &o);
                if let Some((r, ws)) = res.as_mut() {
                    if wake_every > 0 && j % wake_every == 0 {
                        ws[b].push(BladeSample {
                            circulation: std::mem::take(&mut o.circulation),
                            radii: self.blades[b].station_radii(),
                            beta: self.cfg.rotor.precone + self.blades[b].angles(&x)[0],
                        });
                    }
                    r.push_blade(b, input.delta[0], &o, self.blades[b].angles(&x));
                }
            }
            check_hub(&hub, k, j)?;
            if let Some((r, _)) = res.as_mut() {
                r.hub.push(hub);
            }
            for i in 0..6 {
                sum[i] += hub[i];
            }
        }
        Ok(sum.map(|s| s / n as f64))
    }

    /// Run one revolution, then apply the boundary updates (shooting correction, trim
    /// autopilot, inflow); with `solver.method: harmonic_balance` the revolution is
    /// each blade's periodic response (section 3.3) and there is no shooting. Stops
    /// with an error, keeping nothing half-done, if the response diverges.
    pub fn run_revolution(&mut self) -> Result<RevolutionResult, SimError> {
        let k = self.revolution;
        let nb = self.cfg.rotor.blades;
        let n = self.cfg.solver.steps_per_rev;
        let t0 = self.time(k, 0);
        let hb = self.cfg.solver.method == SolverMethod::HarmonicBalance;
        let blended = if let Some(h) = self.pending_flap.take() {
            self.flap = FlapSchedule {
                old: std::mem::take(&mut self.flap.new),
                new: h,
                t0,
                // A blend within the revolution is not periodic: harmonic balance takes
                // the new schedule whole at the boundary.
                blend: if hb {
                    0.0
                } else {
                    self.cfg.flap.blend_steps as f64 * self.dt()
                },
            };
            true
        } else {
            false
        };
        let v = self.heli.free_stream(&self.trim);
        let mut res = RevolutionResult {
            revolution: k,
            steps: n,
            t0,
            hub: Vec::with_capacity(n),
            root: vec![Vec::with_capacity(n); nb],
            flap_angle: vec![Vec::with_capacity(n); nb],
            hinge_moment: vec![Vec::with_capacity(n); nb],
            flap_power: vec![Vec::with_capacity(n); nb],
            tip_lift: vec![Vec::with_capacity(n); nb],
            blade_angles: vec![Vec::with_capacity(n); nb],
            trim: self.trim,
            inflow: self.inflow,
            wake_residual: -1.0,
            wake_geometry_residual: -1.0,
            ..Default::default()
        };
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

        // Boundary updates.
        let r = self.trim_residuals(&self.trim, &res.mean_hub);
        res.trim_residuals = r;
        res.trim_converged = r.iter().all(|x| x.abs() < self.cfg.trim.tolerance);
        if self.cfg.trim.wind_tunnel.is_some() {
            if res.trim_converged && self.trim_enabled {
                // Wind-tunnel practice: once trimmed, the controls are held through
                // the test (a flap sweep must not be trimmed out).
                self.trim_enabled = false;
                self.wind_tunnel_held = true;
            }
            // Held is done: the residuals still say how far the flap moved the loads.
            res.trim_converged |= self.wind_tunnel_held;
        }
        self.states = next_states;
        if let Some(c) = collocation {
            self.hb_states = c.into_iter().map(Some).collect();
        }
        self.aero = aero;
        self.revolution += 1;
        // The wind-tunnel trim steps only on a settled response: its soft rotors (a
        // lag mode near 1/rev) otherwise cycle about the trim, one step per revolution
        // on loads that lag the last step.
        let settled = self.cfg.trim.wind_tunnel.is_none()
            || res.periodicity_residual < WIND_TUNNEL_SETTLE_TOL;
        // A free wake that has not yet taken a circulation has no influence
        // coefficients: a trim Jacobian differenced on it sees no wake at all. The
        // time domain's copies re-settle for many revolutions and recover; harmonic
        // balance's settle at once on that wakeless rotor, so it waits for the wake.
        // (Applying the wait to the time domain too moved the mu = 0.15 free-wake
        // closed loop onto a path where identification never settles.)
        let settled = settled && (!hb || self.wake.as_ref().is_none_or(|w| w.started()));

        if self.trim_enabled && !res.trim_converged && settled {
            if self.trim_jacobian.is_none() {
                self.trim_jacobian = Some(self.trim_jacobian_fd()?);
            }
            let j = self.trim_jacobian.ok_or(SimError::TrimSingular)?;
            let dq = j
                .lu()
                .solve(&Vector6::from_row_slice(&r))
                .ok_or(SimError::TrimSingular)?;
            let largest = dq.amax();
            let mut scale = if largest > self.cfg.trim.max_update {
                self.cfg.trim.max_update / largest
            } else {
                1.0
            };
            if hb && self.wake.is_some() {
                // The harmonic-balance blade answers a trim step at once, but the
                // wake's inflow follows only by `inflow.relaxation` per revolution, and
                // the Jacobian (differenced on settled copies) includes all of it: a
                // full step overshoots and the trim rings. The step takes the same
                // relaxation.
                scale *= self.cfg.solver.inflow_relaxation;
            }
            for i in 0..6 {
                self.trim[i] -= scale * dq[i];
            }
            self.trim_iteration += 1;
            self.trim_moved = true;
        } else {
            self.trim_moved = false;
        }
        res.trim_iteration = self.trim_iteration;
        self.measure(&mut res);
        let ct = res.mean_hub[2] / (self.cfg.air_density() * PI);
        let target = self.inflow_for(ct, &self.trim.clone());
        let w = self.cfg.solver.inflow_relaxation;
        if let Some(wake) = self.wake.as_mut() {
            self.wake_before = if wake.started() {
                wake.inflow_field().to_vec()
            } else {
                // Before the wake's first field the blades flew in uniform inflow.
                vec![self.inflow.lambda_i; wake.inflow_field().len()]
            };
            let free = self.heli.free_stream(&self.trim);
            let upd = wake
                .update(&wake_samples, free, target.lambda_i, w)
                .map_err(|what| SimError::Diverged {
                    revolution: k,
                    step: n,
                    blade: 0,
                    what,
                })?;
            res.wake_residual = upd.circulation_residual;
            res.wake_geometry_residual = upd.geometry_residual;
            self.inflow_step = upd.inflow_change;
            let (lambda_i, kx, ky) = wake.linear_fit();
            self.inflow = InflowState { lambda_i, kx, ky };
            return Ok(res);
        }
        self.inflow_step = (w * (target.lambda_i - self.inflow.lambda_i)).abs();
        self.inflow = InflowState {
            lambda_i: self.inflow.lambda_i + w * (target.lambda_i - self.inflow.lambda_i),
            kx: target.kx,
            ky: target.ky,
        };
        Ok(res)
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
            let done =
                (r.trim_converged || !self.trim_enabled) && r.periodicity_residual < tol && wake_ok;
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
        let held = self.trim_enabled;
        self.trim_enabled = false;
        let mut last = None;
        for _ in 0..max_revs {
            let r = self.run_revolution()?;
            let done = r.periodicity_residual < tol && self.inflow_step < tol;
            last = Some(r);
            if done {
                break;
            }
        }
        self.trim_enabled = held;
        last.ok_or(SimError::TrimSingular)
    }

    /// Trim Jacobian d f_t / d q_t by forward differences on settled responses of
    /// copies of this rotor.
    fn trim_jacobian_fd(&self) -> Result<Matrix6<f64>, SimError> {
        let h = self.cfg.trim.jacobian_step;
        let mut base = self.clone();
        base.trim_enabled = false;
        // The Jacobian is a Newton direction: the wake geometry is held while it is
        // differenced (the circulation loop still runs).
        if let Some(w) = base.wake.as_mut() {
            w.freeze();
        }
        base.trim_jacobian = Some(Matrix6::identity());
        let r0 = base.settle(JACOBIAN_SETTLE_TOL, 40)?;
        let f0 = self.trim_residuals(&base.trim, &r0.mean_hub);
        let mut j = Matrix6::zeros();
        for c in 0..6 {
            let mut p = base.clone();
            p.trim[c] += h;
            p.trim_moved = true;
            let r = p.settle(JACOBIAN_SETTLE_TOL, 40)?;
            let f = self.trim_residuals(&p.trim, &r.mean_hub);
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

    /// The inflow for mean induced inflow `lambda_i` at trim q: Drees' gradients on it
    /// for `linear`, none otherwise (the fixed point of the boundary update).
    fn inflow_with(&self, q: &TrimVars, lambda_i: f64) -> InflowState {
        let v = self.heli.free_stream(q);
        let mu = (v.x * v.x + v.y * v.y).sqrt();
        let (kx, ky) = match self.cfg.inflow_model {
            InflowModel::Linear => drees(mu, lambda_i - v.z),
            InflowModel::Uniform | InflowModel::FreeWake => (0.0, 0.0),
        };
        InflowState { lambda_i, kx, ky }
    }

    /// Fly trim q with mean induced inflow lambda_i.
    fn hb_apply(&mut self, q: &TrimVars, lambda_i: f64) {
        self.trim = *q;
        self.inflow = self.inflow_with(q, lambda_i);
    }

    /// The trim and inflow equations of the coupled system for the mean hub loads:
    /// the six of `trim_residuals`, then lambda_i - glauert(C_T).
    fn hb_equations(&self, q: &TrimVars, lambda_i: f64, mean_hub: &[f64; 6]) -> [f64; 7] {
        let t = self.trim_residuals(q, mean_hub);
        let ct = mean_hub[2] / (self.cfg.air_density() * PI);
        [
            t[0],
            t[1],
            t[2],
            t[3],
            t[4],
            t[5],
            lambda_i - self.inflow_for(ct, q).lambda_i,
        ]
    }

    /// The coupled residual of section 3.3 at the rotor's trim and inflow and the
    /// collocation states xs: each blade's harmonic balance residual, and the trim and
    /// inflow equations on the mean hub loads of every azimuth step (those the
    /// revolution-by-revolution trim sees).
    fn hb_coupled_residual(
        &self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
    ) -> Result<(Vec<DVector<f64>>, [f64; 7]), SimError> {
        let v = self.heli.free_stream(&self.trim);
        let t0 = self.time(k, 0);
        let mut r = Vec::with_capacity(xs.len());
        for (b, x) in xs.iter().enumerate() {
            let rates = self.hb[b]
                .rates(&mut self.hb_rates(b, t0, v), x)
                .map_err(|point| SimError::HarmonicBalance {
                    revolution: k,
                    blade: Some(b),
                    error: HbError::NonFinite {
                        iteration: 0,
                        point,
                    },
                })?;
            r.push(self.hb[b].residual(x, &rates));
        }
        let mean = self.hb_outputs(k, v, xs, None)?;
        let eq = self.hb_equations(&self.trim, self.inflow.lambda_i, &mean);
        Ok((r, eq))
    }

    /// Rates at every collocation point of every blade, and the mean hub loads over the
    /// collocation points, for the rotor's trim and inflow.
    fn hb_collocation_loads(&self, k: u64, xs: &[Vec<Vec<f64>>]) -> (Vec<Vec<Vec<f64>>>, [f64; 6]) {
        let v = self.heli.free_stream(&self.trim);
        let t0 = self.time(k, 0);
        let mut mean = [0.0; 6];
        let mut rates = Vec::with_capacity(xs.len());
        for (b, x) in xs.iter().enumerate() {
            let np = x.len();
            let mut rb = Vec::with_capacity(np);
            for (j, xj) in x.iter().enumerate() {
                let input = self.blade_input(t0 + self.hb[b].azimuths()[j], b, v);
                let mut o = BladeOutput::default();
                let mut dx = vec![0.0; xj.len()];
                self.blades[b].derivatives(xj, &input, None, Some(&mut o), &mut dx);
                let mut hub = [0.0; 6];
                add_hub(&mut hub, input.psi, &o);
                for i in 0..6 {
                    mean[i] += hub[i] / np as f64;
                }
                rb.push(dx);
            }
            rates.push(rb);
        }
        (rates, mean)
    }

    /// One Newton step of the coupled system (dX per blade, then d[q, lambda_i]) by
    /// block elimination. The Jacobian is by finite differences: the harmonic balance
    /// blocks point by point (each point's rate sees only its own state); the trim and
    /// inflow columns by full evaluations of the system; the dependence of the mean
    /// hub loads on the states from the same point-by-point differences, i.e. through
    /// the collocation-point mean rather than the mean over every azimuth step the
    /// residual uses, which costs one evaluation per point instead of one per step and
    /// differs from it by aliasing alone (a slightly slower, still fast, contraction).
    fn hb_coupled_step(
        &mut self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
        r_hb: &[DVector<f64>],
        r_eq: &[f64; 7],
        iteration: usize,
    ) -> Result<(Vec<DVector<f64>>, [f64; 7]), SimError> {
        let q0 = self.trim;
        let lam0 = self.inflow.lambda_i;
        let v = self.heli.free_stream(&q0);
        let t0 = self.time(k, 0);
        let nb = xs.len();
        let singular = |residual: f64| SimError::HarmonicBalance {
            revolution: k,
            blade: None,
            error: HbError::Singular {
                iteration,
                residual,
            },
        };
        let residual = r_hb
            .iter()
            .map(|r| r.amax())
            .fold(r_eq.iter().fold(0.0f64, |m, x| m.max(x.abs())), f64::max);
        let mut lus = Vec::with_capacity(nb);
        // d(mean hub)/dX_b: 6 x (N n) per blade.
        let mut dmean = Vec::with_capacity(nb);
        for (b, x) in xs.iter().enumerate() {
            let ns = self.blades[b].states();
            let np = x.len();
            let mut blocks = Vec::with_capacity(np);
            let mut dm = DMatrix::zeros(6, np * ns);
            for (j, xj) in x.iter().enumerate() {
                let input = self.blade_input(t0 + self.hb[b].azimuths()[j], b, v);
                let eval = |xx: &[f64]| {
                    let mut o = BladeOutput::default();
                    let mut dx = vec![0.0; ns];
                    self.blades[b].derivatives(xx, &input, None, Some(&mut o), &mut dx);
                    let mut hub = [0.0; 6];
                    add_hub(&mut hub, input.psi, &o);
                    (dx, hub)
                };
                let (f0, h0) = eval(xj);
                let mut a = DMatrix::zeros(ns, ns);
                let mut xp = xj.clone();
                for c in 0..ns {
                    let h = 1e-7 * (1.0 + xj[c].abs());
                    xp[c] = xj[c] + h;
                    let (fp, hp) = eval(&xp);
                    xp[c] = xj[c];
                    for r in 0..ns {
                        a[(r, c)] = (fp[r] - f0[r]) / h;
                    }
                    for i in 0..6 {
                        dm[(i, j * ns + c)] = (hp[i] - h0[i]) / (h * np as f64);
                    }
                }
                blocks.push(a);
            }
            lus.push(hb::factor(self.hb[b].jacobian(&blocks)).ok_or_else(|| singular(residual))?);
            dmean.push(dm);
        }
        // d(equations)/d(mean hub), 7 x 6: cheap, the equations are explicit in the loads.
        let (rates0, mean0) = self.hb_collocation_loads(k, xs);
        let eq0 = self.hb_equations(&q0, lam0, &mean0);
        let mut de_dm = DMatrix::zeros(7, 6);
        for c in 0..6 {
            let h = 1e-7 * (1.0 + mean0[c].abs());
            let mut m = mean0;
            m[c] += h;
            let e = self.hb_equations(&q0, lam0, &m);
            for r in 0..7 {
                de_dm[(r, c)] = (e[r] - eq0[r]) / h;
            }
        }
        // Trim and inflow columns: 6 + 1 full evaluations at the states held.
        let mut bcols: Vec<DMatrix<f64>> = xs
            .iter()
            .enumerate()
            .map(|(b, x)| DMatrix::zeros(x.len() * self.blades[b].states(), 7))
            .collect();
        let mut e = DMatrix::zeros(7, 7);
        for c in 0..7 {
            let (mut q, mut lam) = (q0, lam0);
            // Small steps: nothing has to settle, so the rounding error of the rates,
            // not a transient, bounds the step from below.
            let h = if c < 6 {
                1e-6
            } else {
                1e-7 * (1.0 + lam0.abs())
            };
            if c < 6 {
                q[c] += h;
            } else {
                lam += h;
            }
            self.hb_apply(&q, lam);
            let (rates, mean) = self.hb_collocation_loads(k, xs);
            let eq = self.hb_equations(&q, lam, &mean);
            for b in 0..nb {
                let ns = self.blades[b].states();
                for (j, (rj, r0)) in rates[b].iter().zip(&rates0[b]).enumerate() {
                    for i in 0..ns {
                        // R = D X - F: the rates enter with a minus sign.
                        bcols[b][(j * ns + i, c)] = -(rj[i] - r0[i]) / h;
                    }
                }
            }
            for r in 0..7 {
                e[(r, c)] = (eq[r] - eq0[r]) / h;
            }
        }
        self.hb_apply(&q0, lam0);
        // Block elimination: the blades couple only through [q, lambda_i].
        let mut schur = e;
        let mut rhs = DVector::from_iterator(7, r_eq.iter().map(|x| -x));
        let mut w = Vec::with_capacity(nb);
        let mut wr = Vec::with_capacity(nb);
        for b in 0..nb {
            let ab = lus[b].solve(&bcols[b]).ok_or_else(|| singular(residual))?;
            let ar = lus[b].solve(&r_hb[b]).ok_or_else(|| singular(residual))?;
            let cb = &de_dm * &dmean[b];
            schur -= &cb * &ab;
            rhs += &cb * &ar;
            w.push(ab);
            wr.push(ar);
        }
        let dy = hb::factor(schur)
            .and_then(|lu| lu.solve(&rhs))
            .ok_or_else(|| singular(residual))?;
        let dx = (0..nb).map(|b| -&wr[b] - &w[b] * &dy).collect();
        Ok((dx, [dy[0], dy[1], dy[2], dy[3], dy[4], dy[5], dy[6]]))
    }

    /// Trim by the coupled Newton of paper section 3.3: unknowns the trim vector of
    /// eq. 4, every blade's collocation states and lambda_i; residuals the harmonic
    /// balance equations, the six trim equations (propulsive or wind tunnel, as
    /// configured) and lambda_i - glauert(C_T); until the largest residual is at most
    /// `tol` (state units per rad, W and W R, Omega R), in at most `max_iter` Newton
    /// steps. Leaves the rotor on the trimmed periodic response; prints nothing.
    pub fn trim_harmonic_balance(&mut self, tol: f64, max_iter: usize) -> Result<HbTrim, SimError> {
        let mut hb_cfg = self.cfg.clone();
        hb_cfg.solver.method = SolverMethod::HarmonicBalance;
        hb_cfg
            .check_solver()
            .map_err(|m| SimError::Unsupported(format!("trim_harmonic_balance: {m}")))?;
        let k = self.revolution;
        if let Some(h) = self.pending_flap.take() {
            self.flap = FlapSchedule {
                old: std::mem::take(&mut self.flap.new),
                new: h,
                t0: self.time(k, 0),
                blend: 0.0,
            };
        }
        let nb = self.blades.len();
        let mut q = self.trim;
        let mut lam = self.inflow.lambda_i;
        self.hb_apply(&q, lam);
        // Start on each blade's periodic response at the initial trim: the Newton steps
        // then mostly move the trim and inflow, and the line search's merit is not
        // dominated by a cold start's harmonic balance residual.
        let v = self.heli.free_stream(&q);
        let mut xs = (0..nb)
            .map(|b| {
                self.hb_blade(k, b, v, self.hb_guess(b), &mut None)
                    .map(|s| s.states)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (mut r_hb, mut r_eq) = self.hb_coupled_residual(k, &xs)?;
        let summary = |r_hb: &[DVector<f64>], r_eq: &[f64; 7], iterations: usize| {
            let hb_residual = r_hb.iter().map(|r| r.amax()).fold(0.0, f64::max);
            let trim_residual = r_eq[..6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let inflow_residual = r_eq[6].abs();
            HbTrim {
                iterations,
                residual: hb_residual.max(trim_residual).max(inflow_residual),
                hb_residual,
                trim_residual,
                inflow_residual,
            }
        };
        let merit = |r_hb: &[DVector<f64>], r_eq: &[f64; 7]| {
            (r_hb.iter().map(|r| r.norm_squared()).sum::<f64>()
                + r_eq.iter().map(|x| x * x).sum::<f64>())
            .sqrt()
        };
        for it in 1..=max_iter + 1 {
            let now = summary(&r_hb, &r_eq, it - 1);
            if now.residual <= tol {
                self.states = xs.iter().map(|x| x[0].clone()).collect();
                self.hb_states = xs.into_iter().map(Some).collect();
                self.trim_moved = false;
                self.inflow_step = 0.0;
                return Ok(now);
            }
            let fail = |error| SimError::HarmonicBalance {
                revolution: k,
                blade: None,
                error,
            };
            if it > max_iter {
                return Err(fail(HbError::NotConverged {
                    iteration: max_iter,
                    residual: now.residual,
                }));
            }
            let (dx, dy) = self.hb_coupled_step(k, &xs, &r_hb, &r_eq, it)?;
            // A step limit on the trim keeps a first step from a rough momentum-theory
            // guess inside the region where the blade equations stay mildly nonlinear.
            let largest = dy[..6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mut alpha: f64 = if largest > 0.1 { 0.1 / largest } else { 1.0 };
            let m0 = merit(&r_hb, &r_eq);
            loop {
                let qt: TrimVars = std::array::from_fn(|i| q[i] + alpha * dy[i]);
                let lt = lam + alpha * dy[6];
                let xt: Vec<Vec<Vec<f64>>> = xs
                    .iter()
                    .zip(&dx)
                    .map(|(x, d)| {
                        let ns = x[0].len();
                        x.iter()
                            .enumerate()
                            .map(|(j, xj)| {
                                xj.iter()
                                    .enumerate()
                                    .map(|(i, v)| v + alpha * d[j * ns + i])
                                    .collect()
                            })
                            .collect()
                    })
                    .collect();
                self.hb_apply(&qt, lt);
                if let Ok((rh, re)) = self.hb_coupled_residual(k, &xt) {
                    if merit(&rh, &re) <= (1.0 - 1e-4 * alpha) * m0 {
                        q = qt;
                        lam = lt;
                        xs = xt;
                        r_hb = rh;
                        r_eq = re;
                        break;
                    }
                }
                alpha *= 0.5;
                if alpha < 1.0 / 64.0 {
                    self.hb_apply(&q, lam);
                    return Err(fail(HbError::Stalled {
                        iteration: it,
                        residual: now.residual,
                    }));
                }
            }
        }
        unreachable!("the loop returns at it = max_iter + 1")
    }

    /// Names of the trim variables.
    pub fn trim_names() -> [&'static str; 6] {
        TRIM_NAMES
    }
}

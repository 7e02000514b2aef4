//! What the rotor produces (OpenFAST's outputs "y"): one revolution's loads and
//! responses, what the coupled harmonic-balance trim did, and why a simulation stopped.

use crate::inflow::momentum::InflowState;
use crate::solver::collocation::HbError;
use crate::structure::io::BladeOutput;
use crate::trim::propulsive::TrimVars;
use nalgebra::Vector3;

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
    /// The same for the first turn's nodes over the disk (within R of the shaft in the
    /// hub plane), R (0: no update; negative without a free wake).
    pub wake_geometry_residual_over_disk: f64,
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
    pub(crate) fn push_blade(&mut self, b: usize, delta: f64, o: &BladeOutput, angles: [f64; 3]) {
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

/// Adds one blade's root loads at azimuth psi, rotated to the fixed frame, to `hub`.
pub(crate) fn add_hub(hub: &mut [f64; 6], psi: f64, o: &BladeOutput) {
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
pub(crate) fn check_hub(hub: &[f64; 6], k: u64, j: usize) -> Result<(), SimError> {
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

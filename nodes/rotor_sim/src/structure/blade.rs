//! The blade interface the rotor integrates: a blade's inputs (OpenFAST's "u"), its
//! outputs ("y"), and the blade model behind them, rigid (`rigid`) or elastic
//! (`elastic`), chosen by the parameter `blade.model`. The rotor integrates any of
//! them the same way: a state vector, its derivative and the outputs at an instant.

use crate::config::{BladeModel, RotorConfig};
use crate::structure::elastic::ElasticBlade;
use crate::structure::rigid::RigidBlade;
use nalgebra::Vector3;

/// Induced inflow along one blade from the free wake at one instant: linear in time
/// between two wake azimuths (rows `a` and `b`, weight `w` on `b`) and in radius between
/// the wake's collocation points `r` (held beyond the first and last).
#[derive(Clone, Copy, Debug)]
pub struct Induced<'a> {
    /// Collocation radii, increasing.
    pub r: &'a [f64],
    /// Inflow (down) at the earlier wake azimuth.
    pub a: &'a [f64],
    /// Inflow (down) at the later wake azimuth.
    pub b: &'a [f64],
    /// Weight of the later azimuth, 0..1.
    pub w: f64,
    /// While a wake update is blended in: the field before it at the same two
    /// azimuths, and the weight of the new field, 0..1.
    pub old: Option<(&'a [f64], &'a [f64], f64)>,
}

impl Induced<'_> {
    /// Inflow (down) at radius r.
    pub fn at(&self, r: f64) -> f64 {
        let n = self.r.len();
        let row = |k: usize| {
            let new = (1.0 - self.w) * self.a[k] + self.w * self.b[k];
            match self.old {
                Some((a, b, s)) => s * new + (1.0 - s) * ((1.0 - self.w) * a[k] + self.w * b[k]),
                None => new,
            }
        };
        if r <= self.r[0] {
            return row(0);
        }
        if r >= self.r[n - 1] {
            return row(n - 1);
        }
        let k = self.r.partition_point(|&x| x <= r).clamp(1, n - 1);
        let t = (r - self.r[k - 1]) / (self.r[k] - self.r[k - 1]);
        row(k - 1) + t * (row(k) - row(k - 1))
    }
}

/// Inputs of one blade for one evaluation (OpenFAST's "u").
#[derive(Clone, Copy, Debug)]
pub struct BladeInput<'a> {
    /// Azimuth of this blade psi_b, rad.
    pub psi: f64,
    /// Commanded pitch theta_c and its first two derivatives in psi.
    pub theta: [f64; 3],
    /// Flap deflection delta and its first two derivatives in psi.
    pub delta: [f64; 3],
    /// Free-stream air velocity in the hub frame (x aft, y starboard, z up).
    pub free_stream: Vector3<f64>,
    /// Time (psi of blade 0) of this evaluation, for the RFA states.
    pub t: f64,
    /// Induced inflow lambda_i(r, psi) = l0 (1 + kx r cos psi + ky r sin psi), down.
    pub inflow: [f64; 3],
    /// With a free wake: its induced inflow, which replaces `inflow`.
    pub induced: Option<Induced<'a>>,
}

impl BladeInput<'_> {
    /// Induced inflow (down) at radius r of this blade (cos psi, sin psi given).
    pub fn lambda(&self, r: f64, cos_psi: f64, sin_psi: f64) -> f64 {
        match &self.induced {
            Some(w) => w.at(r),
            None => {
                self.inflow[0] * (1.0 + self.inflow[1] * r * cos_psi + self.inflow[2] * r * sin_psi)
            }
        }
    }
}

/// Outputs of one blade at one instant (OpenFAST's "y").
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BladeOutput {
    /// Force the blade exerts on the hub, blade frame.
    pub root_force: Vector3<f64>,
    /// Moment the blade exerts on the hub about the rotor centre, blade frame.
    pub root_moment: Vector3<f64>,
    /// Flap hinge moment M_delta (aerodynamic + inertial), trailing edge down.
    pub hinge_moment: f64,
    /// Flap actuation power P = -M_delta delta_dot (eq. 20).
    pub flap_power: f64,
    /// Sectional lift (circulatory + noncirculatory) at the outermost station.
    pub tip_lift: f64,
    /// Bound circulation Gamma = L_c / (rho U) at each aerodynamic station
    /// (Kutta-Joukowski on the circulatory lift; zero in reverse flow), Omega R^2.
    pub circulation: Vec<f64>,
}

/// One blade's dynamics.
#[derive(Clone, Debug)]
pub enum Blade {
    /// Hinged rigid blade matched to the elastic one.
    Rigid(Box<RigidBlade>),
    /// Elastic hingeless blade on Galerkin modes.
    Elastic(Box<ElasticBlade>),
}

impl Blade {
    /// Blade `index` (0-based) of the configuration.
    pub fn new(cfg: &RotorConfig, index: usize) -> Result<Self, String> {
        Ok(match cfg.blade_model {
            BladeModel::Rigid => Blade::Rigid(Box::new(RigidBlade::new(cfg)?)),
            BladeModel::Elastic => Blade::Elastic(Box::new(ElasticBlade::new(cfg, index)?)),
        })
    }

    /// Length of the state vector.
    pub fn states(&self) -> usize {
        match self {
            Blade::Rigid(_) => RigidBlade::STATES,
            Blade::Elastic(e) => 2 * e.dofs(),
        }
    }

    /// Names of the states, for messages.
    pub fn state_names(&self) -> Vec<String> {
        match self {
            Blade::Rigid(_) => ["beta", "zeta", "phi", "beta_dot", "zeta_dot", "phi_dot"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            Blade::Elastic(e) => e.state_names(),
        }
    }

    /// State derivative into `dx`, and the outputs if asked; `aero` for the RFA.
    pub fn derivatives(
        &self,
        x: &[f64],
        u: &BladeInput,
        aero: Option<crate::aero::rfa::AeroCtx>,
        out: Option<&mut BladeOutput>,
        dx: &mut [f64],
    ) {
        match self {
            Blade::Rigid(b) => {
                let mut xs = [0.0; 6];
                xs.copy_from_slice(&x[..6]);
                dx[..6].copy_from_slice(&b.derivatives(&xs, u, aero, out));
            }
            Blade::Elastic(e) => e.derivatives(x, u, aero, out, dx),
        }
    }

    /// Flap, lag (aft positive) and twist angles for the live view, rad: the joint
    /// angles of the rigid blade; tip deflection over length and tip twist of the
    /// elastic one.
    pub fn angles(&self, x: &[f64]) -> [f64; 3] {
        match self {
            Blade::Rigid(_) => [x[0], x[1], x[2]],
            Blade::Elastic(e) => e.tip_angles(x),
        }
    }

    /// Radii of the aerodynamic stations, root to tip, in the order of
    /// `BladeOutput::circulation`.
    pub fn station_radii(&self) -> Vec<f64> {
        match self {
            Blade::Rigid(b) => b.station_radii(),
            Blade::Elastic(e) => e.station_radii(),
        }
    }

    /// Where the blade starts: the hinge offset of the rigid blade, the hub offset of
    /// the elastic one.
    pub fn root(&self) -> f64 {
        match self {
            Blade::Rigid(b) => b.hinge_offset(),
            Blade::Elastic(e) => e.hub_offset(),
        }
    }

    /// The rigid blade, if this is one.
    pub fn rigid(&self) -> Option<&RigidBlade> {
        match self {
            Blade::Rigid(b) => Some(b),
            Blade::Elastic(_) => None,
        }
    }

    /// The elastic blade, if this is one.
    pub fn elastic(&self) -> Option<&ElasticBlade> {
        match self {
            Blade::Rigid(_) => None,
            Blade::Elastic(e) => Some(e),
        }
    }
}

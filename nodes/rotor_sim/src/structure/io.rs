//! What a blade takes and gives at one instant, whatever its model: its inputs
//! (OpenFAST's "u": azimuth, pitch, flap, free stream, inflow) and its outputs ("y":
//! root loads, flap hinge moment and power, circulation).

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

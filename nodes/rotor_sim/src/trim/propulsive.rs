//! Propulsive trim of the helicopter (paper sections 3.3 and 4.3): the six unknowns of
//! eq. 4, q_t = {alpha_R, theta_0, theta_1c, theta_1s, theta_p, phi_R}, and the three
//! force and three moment equilibrium equations about the c.g. with the fuselage
//! offsets of Table 1.
//!
//! Frames: the hub frame (x aft, y starboard, z up along the shaft) is the body frame.
//! The attitude is a nose-down pitch alpha_R (disk tilted forward, positive for
//! propulsive trim) followed by a roll phi_R (starboard, advancing side, down). Level
//! flight at speed V = mu Omega R / cos(alpha_R), no sideslip.
//!
//! Models, each from a named source:
//! - fuselage drag D = 1/2 rho V^2 f along the flight path, at (X_FA, Z_FA); Table 1
//!   gives no drag area, so f/(pi R^2) = 0.01 is an assumption (a clean helicopter of
//!   this class), a parameter to replace with the vehicle's own value;
//! - tail-rotor thrust from blade-element/momentum theory of an untwisted rotor,
//!   C_T = (sigma a / 2) (theta_p (1/3 + mu_t^2/2) - lambda_t/2), with Glauert inflow
//!   (Johnson 1980, section 5.2); its geometry that of a Bo105-class helicopter
//!   (R_t = 0.95 m, Omega_t R_t ~ Omega R, sigma_t = 0.12, x_t = 6.0 m on R = 4.91 m,
//!   as tabulated in Padfield, "Helicopter Flight Dynamics", 2007; recalled, not
//!   re-checked here). The tail rotor
//!   only balances the main-rotor torque and side force; it does not reach the
//!   4/rev hub loads.

use crate::config::{RotorConfig, WindTunnel};
use crate::inflow::momentum::glauert;
use nalgebra::{Matrix3, Vector3};

/// Names of the six trim variables, in the order of eq. 4.
pub const TRIM_NAMES: [&str; 6] = [
    "alpha_r", "theta_0", "theta_1c", "theta_1s", "theta_tr", "phi_r",
];

/// The trim variables of eq. 4, rad: [alpha_R, theta_0, theta_1c, theta_1s, theta_p, phi_R].
pub type TrimVars = [f64; 6];

/// The helicopter around the rotor (parameters built once).
#[derive(Clone, Debug)]
pub struct Helicopter {
    /// Weight W / (m Omega^2 R^2).
    pub weight: f64,
    rho: f64,
    mu: f64,
    drag_area: f64,
    r_cg: Vector3<f64>,
    r_fa: Vector3<f64>,
    r_tr: Vector3<f64>,
    tr_radius: f64,
    tr_tip_speed: f64,
    tr_solidity: f64,
    tr_lift_slope: f64,
}

/// Hub-to-inertial rotation for the attitude (alpha_R nose down, then phi_R).
pub fn attitude(alpha_r: f64, phi_r: f64) -> Matrix3<f64> {
    let (sa, ca) = (-alpha_r).sin_cos();
    let ry = Matrix3::new(ca, 0.0, sa, 0.0, 1.0, 0.0, -sa, 0.0, ca);
    let (sp, cp) = (-phi_r).sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cp, -sp, 0.0, sp, cp);
    ry * rx
}

impl Helicopter {
    /// From the configuration.
    pub fn new(cfg: &RotorConfig) -> Self {
        let f = &cfg.flight;
        let t = &cfg.tail_rotor;
        Helicopter {
            weight: cfg.weight(),
            rho: cfg.air_density(),
            mu: f.advance_ratio,
            drag_area: f.flat_plate_area * std::f64::consts::PI,
            r_cg: Vector3::new(f.x_fc, 0.0, -f.z_fc),
            r_fa: Vector3::new(f.x_fa, 0.0, -f.z_fa),
            r_tr: Vector3::new(t.x, 0.0, -t.z),
            tr_radius: t.radius,
            tr_tip_speed: t.tip_speed,
            tr_solidity: t.solidity,
            tr_lift_slope: t.lift_slope,
        }
    }

    /// Flight speed V / (Omega R).
    pub fn speed(&self, q: &TrimVars) -> f64 {
        self.mu / q[0].cos()
    }

    /// Air velocity relative to the helicopter in the hub frame, / (Omega R).
    pub fn free_stream(&self, q: &TrimVars) -> Vector3<f64> {
        attitude(q[0], q[5]).transpose() * Vector3::new(self.speed(q), 0.0, 0.0)
    }

    /// Tail-rotor thrust (towards starboard, +y), / (m Omega^2 R^2).
    pub fn tail_rotor_thrust(&self, q: &TrimVars) -> f64 {
        let vt = self.tr_tip_speed;
        let mu_t = self.speed(q) / vt;
        let k = self.tr_solidity * self.tr_lift_slope / 2.0;
        // C_T = k (theta (1/3 + mu^2/2) - lambda/2), lambda = glauert(C_T): fixed point,
        // contracting because k/2 dlambda/dC_T < 1 for any real tail rotor.
        let mut ct = k * q[4] * (1.0 / 3.0 + mu_t * mu_t / 2.0);
        for _ in 0..200 {
            let l = glauert(ct, mu_t, 0.0);
            let next = k * (q[4] * (1.0 / 3.0 + mu_t * mu_t / 2.0) - l / 2.0);
            if (next - ct).abs() < 1e-15 {
                ct = next;
                break;
            }
            ct = 0.5 * (ct + next);
        }
        self.rho * std::f64::consts::PI * self.tr_radius.powi(2) * vt * vt * ct
    }

    /// The six equilibrium residuals (forces, then moments about the c.g.), relative
    /// to the weight W (forces) and W R (moments), for the mean hub loads `hub`
    /// (forces and moments the rotor exerts on the hub, hub frame, nondimensional).
    pub fn residuals(&self, q: &TrimVars, hub: &[f64; 6]) -> [f64; 6] {
        let c = attitude(q[0], q[5]);
        let f_rot = Vector3::new(hub[0], hub[1], hub[2]);
        let m_rot = Vector3::new(hub[3], hub[4], hub[5]);
        let g = c.transpose() * Vector3::new(0.0, 0.0, -self.weight);
        let v = self.speed(q);
        let drag = c.transpose() * Vector3::new(0.5 * self.rho * v * v * self.drag_area, 0.0, 0.0);
        let tail = Vector3::new(0.0, self.tail_rotor_thrust(q), 0.0);
        let f = f_rot + g + drag + tail;
        let m = m_rot
            + (-self.r_cg).cross(&f_rot)
            + (self.r_fa - self.r_cg).cross(&drag)
            + (self.r_tr - self.r_cg).cross(&tail);
        let w = self.weight;
        [f.x / w, f.y / w, f.z / w, m.x / w, m.y / w, m.z / w]
    }

    /// The wind-tunnel trim residuals in the order of eq. 4's unknowns: the shaft angle
    /// and the tail rotor and roll held (q - set value), the thrust relative to its
    /// target, the mean hub roll and pitch moments relative to T R. Six equations in
    /// the six unknowns, so the same Newton step serves both trims.
    pub fn wind_tunnel_residuals(&self, wt: &WindTunnel, q: &TrimVars, hub: &[f64; 6]) -> [f64; 6] {
        let t = wt.thrust_coefficient * self.rho * std::f64::consts::PI;
        [
            q[0] - wt.shaft_angle,
            (hub[2] - t) / t,
            hub[3] / t,
            hub[4] / t,
            q[4],
            q[5],
        ]
    }

    /// A starting point for the wind-tunnel trim: the set shaft angle, collective from
    /// blade-element/momentum theory at the thrust target with Glauert inflow, no
    /// cyclic.
    pub fn wind_tunnel_guess(&self, cfg: &RotorConfig, wt: &WindTunnel) -> TrimVars {
        let r = &cfg.rotor;
        let mu = self.mu;
        let ct = wt.thrust_coefficient;
        let lam_free = mu * wt.shaft_angle.tan();
        let lam = glauert(ct, mu, lam_free) + lam_free;
        let theta0 =
            3.0 * (2.0 * ct / (r.solidity * r.lift_slope) + lam / 2.0) / (1.0 + 1.5 * mu * mu);
        [wt.shaft_angle, theta0, 0.0, 0.0, 0.0, 0.0]
    }

    /// A starting point for Newton: disk tilt balancing the fuselage drag, collective
    /// from blade-element/momentum theory of the untwisted rotor, cyclic zero, tail
    /// rotor from the torque of uniform-inflow momentum theory.
    pub fn initial_guess(&self, cfg: &RotorConfig) -> TrimVars {
        let r = &cfg.rotor;
        let mu = self.mu;
        let ct = cfg.flight.weight_coefficient;
        let d_over_w = 0.5 * mu * mu * cfg.flight.flat_plate_area / ct;
        let alpha = d_over_w.atan();
        let lam_free = mu * alpha.tan();
        let li = glauert(ct, mu, lam_free);
        let lam = li + lam_free;
        let theta0 =
            3.0 * (2.0 * ct / (r.solidity * r.lift_slope) + lam / 2.0) / (1.0 + 1.5 * mu * mu);
        // Torque coefficient ~ C_T lambda + sigma C_d0 (1 + 4.6 mu^2)/8 (Johnson 1980).
        let cq = ct * lam + r.solidity * r.cd0 * (1.0 + 4.6 * mu * mu) / 8.0;
        let torque = cq * self.rho * std::f64::consts::PI;
        let t_needed = torque / (self.r_tr.x - self.r_cg.x).max(0.1);
        let k = self.tr_solidity * self.tr_lift_slope / 2.0;
        let scale =
            self.rho * std::f64::consts::PI * self.tr_radius.powi(2) * self.tr_tip_speed.powi(2);
        let ct_t = t_needed / scale;
        let mu_t = mu / self.tr_tip_speed;
        let theta_t = (ct_t / k + glauert(ct_t, mu_t, 0.0) / 2.0) / (1.0 / 3.0 + mu_t * mu_t / 2.0);
        [alpha, theta0, 0.0, 0.0, theta_t, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With the rotor carrying exactly weight, drag and tail-rotor reactions (built by
    /// hand from the same free-body diagram), every residual vanishes; perturbing one
    /// load moves only the equations it enters.
    #[test]
    fn residuals_vanish_at_equilibrium() {
        let cfg = RotorConfig::default();
        let h = Helicopter::new(&cfg);
        let q = [0.06, 0.15, 0.01, -0.05, 0.12, 0.01];
        let c = attitude(q[0], q[5]);
        let g = c.transpose() * Vector3::new(0.0, 0.0, -h.weight);
        let v = h.speed(&q);
        let drag = c.transpose() * Vector3::new(0.5 * h.rho * v * v * h.drag_area, 0.0, 0.0);
        let tail = Vector3::new(0.0, h.tail_rotor_thrust(&q), 0.0);
        let f_rot = -(g + drag + tail);
        let m_rot = -((-h.r_cg).cross(&f_rot)
            + (h.r_fa - h.r_cg).cross(&drag)
            + (h.r_tr - h.r_cg).cross(&tail));
        let hub = [f_rot.x, f_rot.y, f_rot.z, m_rot.x, m_rot.y, m_rot.z];
        let r = h.residuals(&q, &hub);
        assert!(r.iter().all(|x| x.abs() < 1e-14), "{r:?}");
        let mut hub2 = hub;
        hub2[5] += 0.01 * h.weight;
        let r2 = h.residuals(&q, &hub2);
        assert!((r2[5] - 0.01).abs() < 1e-12 && r2[..5].iter().all(|x| x.abs() < 1e-14));
    }

    /// Disk tilt: the free stream comes down through a forward-tilted disk,
    /// -V sin(alpha_R) along the shaft, and mu along x.
    #[test]
    fn free_stream_of_tilted_disk() {
        let cfg = RotorConfig::default();
        let h = Helicopter::new(&cfg);
        let v = h.free_stream(&[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert!((v.x - 0.3).abs() < 1e-14);
        assert!((v.z + 0.3 * 0.1f64.tan()).abs() < 1e-14);
    }

    /// Tail-rotor thrust is the blade-element value: solves its own equations.
    #[test]
    fn tail_rotor_thrust_consistent() {
        let cfg = RotorConfig::default();
        let h = Helicopter::new(&cfg);
        let q = [0.05, 0.0, 0.0, 0.0, 0.1, 0.0];
        let t = h.tail_rotor_thrust(&q);
        let scale = h.rho * std::f64::consts::PI * h.tr_radius.powi(2) * h.tr_tip_speed.powi(2);
        let ct = t / scale;
        let mu_t = h.speed(&q) / h.tr_tip_speed;
        let k = h.tr_solidity * h.tr_lift_slope / 2.0;
        let expect = k * (0.1 * (1.0 / 3.0 + mu_t * mu_t / 2.0) - glauert(ct, mu_t, 0.0) / 2.0);
        assert!((ct - expect).abs() < 1e-12 && t > 0.0);
    }
}

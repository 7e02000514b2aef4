//! Quasisteady sectional aerodynamics with a trailing-edge flap (paper section 3.2):
//! Theodorsen's theory with C(k) = 1, noncirculatory terms kept, the flap terms from
//! the T-functions, C_f on the flap deflection, rate and acceleration terms only, and
//! the paper's reverse-flow rule (lift and moment zero, drag reversed).
//!
//! Signs (all per unit span, nondimensional): U the chordwise air speed relative to the
//! section (positive from leading to trailing edge); w_n the air velocity through the
//! chord at the elastic axis, positive upward (so w_n / U is the angle of attack);
//! pitch nose up positive; flap deflection delta trailing edge down positive; lift up;
//! moment nose up about the elastic axis; hinge moment trailing edge down.
//!
//! Theodorsen's plunge h is positive down, so his (U alpha + h_dot) is our w_n and his
//! h_ddot is minus the upward normal acceleration of the section.

use crate::aero::theodorsen::TFunctions;
use std::f64::consts::PI;

/// Parameters of the section aerodynamics, fixed for a blade.
#[derive(Clone, Debug)]
pub struct SectionAero {
    /// Air density rho R^2 / m.
    pub rho: f64,
    /// Semichord b / R.
    pub b: f64,
    /// Lift-curve slope a_0 (2 pi in Theodorsen's theory), per rad.
    pub lift_slope: f64,
    /// Profile drag coefficient C_d0.
    pub cd0: f64,
    /// Flap correction factor C_f.
    pub cf: f64,
    /// T-functions for the flap hinge and elastic axis.
    pub t: TFunctions,
}

/// Motion of one section relative to the air, in the section's own axes.
#[derive(Clone, Copy, Debug, Default)]
pub struct SectionMotion {
    /// Chordwise air speed U (leading to trailing edge positive).
    pub u: f64,
    /// Upward air velocity through the chord at the elastic axis, w_n.
    pub w_n: f64,
    /// Pitch rate alpha_dot relative to the rotating frame, nose up, rad per unit psi.
    pub alpha_dot: f64,
    /// Rate of change of the normal air velocity at mid-chord due to the rotation of the
    /// section normal, n_dot . (v_air - v_mid): Theodorsen's U alpha_dot in the rotor.
    pub n_rotation: f64,
    /// Flap deflection delta, rate and acceleration (zero off the flap).
    pub delta: [f64; 3],
}

/// Sectional loads in the section's axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionLoads {
    /// Circulatory lift, perpendicular to the relative wind in the section plane.
    pub lift_circulatory: f64,
    /// Noncirculatory lift of the flap motion along the section normal, acting at the
    /// elastic axis (Theodorsen's flap moment terms are total moments about that axis).
    pub lift_noncirculatory: f64,
    /// Noncirculatory lift of the rotation of the section normal, pi rho b^2
    /// n_dot . (v_air - v_mid) (Theodorsen's pi rho b^2 U alpha_dot), acting at mid-chord
    /// like the apparent-mass reaction it completes: their sum is pi rho b^2 d(w_n)/dt
    /// and vanishes in any steady motion, coning included.
    pub lift_rotation: f64,
    /// Pure moment about the elastic axis, nose up: Theodorsen's M_alpha less what the
    /// mid-chord noncirculatory forces produce (his b a h_ddot, b a U alpha_dot and
    /// -b^2 (1/8 + a^2) alpha_ddot terms).
    pub moment: f64,
    /// Apparent mass pi rho b^2 per unit span (zero in reverse flow).
    pub apparent_mass: f64,
    /// Circulatory downwash Q (Theodorsen's 3/4-chord velocity incl. flap terms).
    pub q: f64,
    /// The section is in reverse flow.
    pub reverse: bool,
}

impl SectionAero {
    /// Theodorsen's quasisteady loads (NACA Report 496 with C(k) = 1): lift and
    /// moment of the paper's section 3.2, per unit span.
    pub fn loads(&self, m: &SectionMotion) -> SectionLoads {
        if m.u <= 0.0 {
            return SectionLoads {
                reverse: true,
                ..Default::default()
            };
        }
        let (b, rho, u, cf) = (self.b, self.rho, m.u, self.cf);
        let t = &self.t.t;
        let (c, a) = (self.t.c, self.t.a);
        let [d, dd, ddd] = m.delta;
        // 3/4-chord downwash; the flap terms carry C_f.
        let q = m.w_n
            + b * (0.5 - a) * m.alpha_dot
            + cf * (u * t[9] / PI * d + b * t[10] / (2.0 * PI) * dd);
        let lift_circulatory = self.lift_slope * rho * b * u * q;
        let m_a = PI * rho * b * b;
        let lift_noncirculatory = -m_a * cf * (u * t[3] / PI * dd + b * t[0] / PI * ddd);
        let lift_rotation = m_a * m.n_rotation;
        // Theodorsen's -pi rho b^2 U b (1/2 - a) alpha_dot less the b a U alpha_dot that
        // the mid-chord lift_rotation carries.
        let moment = self.lift_slope * rho * u * b * b * (a + 0.5) * q
            - 0.5 * m_a * u * b * m.alpha_dot
            + cf * m_a
                * (-(u * u) / PI * (t[3] + t[9]) * d
                    + u * b / PI * (-t[0] + t[7] + (c - a) * t[3] - 0.5 * t[10]) * dd
                    + b * b / PI * (t[6] + (c - a) * t[0]) * ddd);
        SectionLoads {
            lift_circulatory,
            lift_noncirculatory,
            lift_rotation,
            moment,
            apparent_mass: m_a,
            q,
            reverse: false,
        }
    }

    /// Aerodynamic flap hinge moment per unit span, trailing edge down (Theodorsen's
    /// M_beta with C(k) = 1). `h_ddot` is the downward acceleration of the elastic axis
    /// relative to the air, `alpha_ddot` the pitch acceleration; `q` from `loads`.
    pub fn hinge_moment(&self, m: &SectionMotion, q: f64, h_ddot: f64, alpha_ddot: f64) -> f64 {
        if m.u <= 0.0 {
            return 0.0;
        }
        let (b, rho, u, cf) = (self.b, self.rho, m.u, self.cf);
        let t = &self.t.t;
        let a = self.t.a;
        let [d, dd, ddd] = m.delta;
        let m_a = PI * rho * b * b;
        m_a * (b / PI * t[0] * h_ddot
            + u * b / PI * (2.0 * t[8] + t[0] - (a - 0.5) * t[3]) * m.alpha_dot
            - 2.0 * b * b / PI * t[12] * alpha_ddot)
            + cf * m_a
                * (-(u / PI).powi(2) * (t[4] - t[3] * t[9]) * d
                    + u * b / (2.0 * PI * PI) * t[3] * t[10] * dd
                    + (b / PI).powi(2) * t[2] * ddd)
            - rho * u * b * b * t[11] * q
    }

    /// Profile drag per unit span magnitude factor: drag vector = factor * |w| w, with w
    /// the air velocity relative to the section in the section plane.
    pub fn drag_factor(&self) -> f64 {
        self.rho * self.b * self.cd0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(cf: f64) -> SectionAero {
        SectionAero {
            rho: 1.0,
            b: 0.5,
            lift_slope: 2.0 * PI,
            cd0: 0.0,
            cf,
            t: TFunctions::new(0.5, -0.5),
        }
    }

    /// Steady airfoil: lift 2 pi rho U b (U alpha) = rho U^2 c pi alpha, no moment
    /// about the quarter chord (thin-airfoil theory).
    #[test]
    fn steady_thin_airfoil() {
        let s = section(1.0);
        let alpha = 0.05;
        let l = s.loads(&SectionMotion {
            u: 2.0,
            w_n: 2.0 * alpha,
            ..Default::default()
        });
        assert!((l.lift_circulatory - 2.0 * PI * 1.0 * 0.5 * 2.0 * 2.0 * alpha).abs() < 1e-12);
        assert!(l.moment.abs() < 1e-12);
    }

    /// Steady flap: thin-airfoil flap effectiveness dCl/ddelta = 2 T10 (Glauert), so
    /// for c = 0.5 the lift is 2 pi rho U^2 b (T10/pi) delta; and C_f scales it.
    #[test]
    fn steady_flap_effectiveness_and_cf() {
        for cf in [1.0, 0.6] {
            let s = section(cf);
            let d = 0.02;
            let l = s.loads(&SectionMotion {
                u: 1.0,
                delta: [d, 0.0, 0.0],
                ..Default::default()
            });
            // T10(c = 0.5) = sqrt(3)/2 + pi/3 in closed form.
            let expect = cf * 2.0 * PI * 0.5 * 1.0 * ((0.75f64.sqrt() + PI / 3.0) / PI) * d;
            assert!(
                (l.lift_circulatory - expect).abs() < 1e-5 * expect.abs(),
                "{cf}"
            );
        }
    }

    /// Steady hinge moment restores the flap: -rho U^2 b^2 (T5 - T4 T10 + T10 T12)/pi delta.
    #[test]
    fn steady_hinge_moment_restoring() {
        let s = section(1.0);
        let m = SectionMotion {
            u: 1.0,
            delta: [0.1, 0.0, 0.0],
            ..Default::default()
        };
        let l = s.loads(&m);
        let h = s.hinge_moment(&m, l.q, 0.0, 0.0);
        let t = &s.t.t;
        let expect = -0.25 * (t[4] - t[3] * t[9] + t[9] * t[11]) / PI * 0.1;
        assert!(h < 0.0 && (h - expect).abs() < 1e-12, "{h} vs {expect}");
    }

    /// Reverse flow: lift and moment zero (paper section 3.2).
    #[test]
    fn reverse_flow_zero_lift_and_moment() {
        let s = section(1.0);
        let l = s.loads(&SectionMotion {
            u: -0.1,
            w_n: 0.01,
            ..Default::default()
        });
        assert!(
            l.reverse && l.lift_circulatory == 0.0 && l.moment == 0.0 && l.apparent_mass == 0.0
        );
    }
}

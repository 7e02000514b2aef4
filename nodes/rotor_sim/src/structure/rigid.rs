//! Rigid blade with spring-restrained flap, lag and feathering hinges (blade model
//! `rigid`): one rigid body per blade, hinged at the equivalent offset e, carrying the
//! trailing-edge flap as a second rigid body hinged along the span.
//!
//! Blade frame (rotates with the hub at Omega = 1 about z): x radially out, y towards
//! the leading edge (direction of rotation), z up. Joint angles: flap beta up positive
//! (rotation about -y), lag zeta positive aft against rotation (about -z), feathering
//! theta nose up (about the blade's own x), in the order flap-lag-pitch. theta is the
//! commanded pitch theta_c(psi) plus the elastic twist phi of the torsion spring.
//!
//! Matching to the elastic blade (the "state how you matched them"): one
//! offset e for all three hinges. The rotating first flap mode of the uniform elastic
//! blade (Rayleigh-Ritz, `beam_modes`) gives its frequency nu_F and the root bending
//! moment per unit tip deflection, (nu_F^2 - 1) G with G = integral r w dr / w(1); the
//! rigid blade with w = (r - e)/(1 - e) gives (nu^2 - 1)(1/3 - e/6 - e^2/6). Equal
//! frequencies and equal root moments give e from 1/3 - e/6 - e^2/6 = G, then the flap
//! spring from nu_F. The lag spring matches nu_L at that e, the feathering spring the
//! first torsion frequency. Lag and torsion root moments are not matched.
//!
//! Equations of motion: Kane's equations, i.e. the moments about the hinge point of
//! all aerodynamic and d'Alembert inertial loads projected on the three joint axes
//! balance the springs. The apparent mass of the air enters the mass matrix, so the
//! noncirculatory terms need no lagged accelerations.

use crate::aero::quasisteady::{SectionAero, SectionMotion};
use crate::aero::theodorsen::TFunctions;
use crate::config::RotorConfig;
use crate::quadrature::composite;
use crate::structure::beam_modes::{
    first_moment_per_tip, rotating_bending_modes, torsion_frequency,
};
use crate::structure::blade::{BladeInput, BladeOutput};
use nalgebra::{Matrix3, Vector3};

/// How the rigid blade was matched to the elastic one.
#[derive(Clone, Debug, PartialEq)]
pub struct Matching {
    /// Rotating first flap frequency of the elastic blade, per rev.
    pub flap_frequency: f64,
    /// Rotating first lag frequency of the elastic blade, per rev.
    pub lag_frequency: f64,
    /// Rotating first torsion frequency, per rev.
    pub torsion_frequency: f64,
    /// G = integral r w dr / w(1) of the first flap mode.
    pub flap_first_moment: f64,
    /// Equivalent hinge offset e / R.
    pub hinge_offset: f64,
    /// Springs K_beta, K_zeta, K_phi (nondimensional m Omega^2 R^3).
    pub springs: [f64; 3],
}

/// One spanwise aerodynamic station.
#[derive(Clone, Copy, Debug)]
struct Station {
    /// Radius r / R.
    r: f64,
    /// Distance from the hinge, s = r - e.
    s: f64,
    /// Quadrature weight (length).
    w: f64,
    /// Lies on the trailing-edge flap.
    on_flap: bool,
}

/// One lumped mass point of the flap.
#[derive(Clone, Copy, Debug)]
struct FlapPoint {
    /// Distance from the blade hinge along the span.
    s: f64,
    /// Distance aft of the flap hinge line.
    d: f64,
    /// Mass.
    m: f64,
}

/// Parameters of the rigid blade (OpenFAST's "p"), built once.
#[derive(Clone, Debug)]
pub struct RigidBlade {
    /// How it was matched.
    pub matching: Matching,
    e: f64,
    springs: [f64; 3],
    dampers: [f64; 3],
    precone: f64,
    twist: f64,
    mass: f64,
    first_moment: Vector3<f64>,
    inertia: Matrix3<f64>,
    inner_force: Vector3<f64>,
    stations: Vec<Station>,
    flap_points: Vec<FlapPoint>,
    flap_hinge_y: f64,
    aero: SectionAero,
    b: f64,
    a: f64,
}

/// A flap station kept for the hinge moment: (motion, q, weight, rho, n, n_dot term).
type HingeTerm = (SectionMotion, f64, f64, Vector3<f64>, Vector3<f64>, f64);

/// Rotation about x by t (pitch; shared with the elastic blade).
pub(crate) fn rot_x(t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Flap rotation: about -y by b (x towards +z).
pub(crate) fn rot_flap(b: f64) -> Matrix3<f64> {
    let (s, c) = b.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

/// Lag rotation: about -z by z (x towards -y).
pub(crate) fn rot_lag(z: f64) -> Matrix3<f64> {
    let (s, c) = z.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

impl RigidBlade {
    /// Build the blade from the configuration, matching it to the elastic blade.
    pub fn new(cfg: &RotorConfig) -> Result<Self, String> {
        let r = &cfg.rotor;
        let flap_mode = rotating_bending_modes(r.ei_flap, 0.0, false, 9)
            .into_iter()
            .next()
            .ok_or("no flap mode")?;
        let lag_mode = rotating_bending_modes(r.ei_lag, 0.0, true, 9)
            .into_iter()
            .next()
            .ok_or("no lag mode")?;
        let nu_f = flap_mode.frequency;
        let nu_l = lag_mode.frequency;
        let km_sq = r.km1 * r.km1 + r.km2 * r.km2;
        if km_sq <= 0.0 {
            return Err(
                "rotor.km1 and rotor.km2 are both zero: the blade needs a pitch inertia".into(),
            );
        }
        let nu_t = torsion_frequency(r.gj, r.km1, r.km2);
        let g = first_moment_per_tip(&flap_mode);
        let disc = 1.0 + 24.0 * (1.0 / 3.0 - g);
        if disc.is_nan() || disc < 1.0 {
            return Err(format!(
                "flap mode first moment {g} gives no hinge offset in [0, 1)"
            ));
        }
        let e = 0.5 * (disc.sqrt() - 1.0);
        let len = 1.0 - e;
        let i_h = len.powi(3) / 3.0;
        let cf_flap = (1.0 - e.powi(3)) / 3.0 - e * (1.0 - e * e) / 2.0;
        let k_beta = nu_f * nu_f * i_h - cf_flap;
        let k_zeta = nu_l * nu_l * i_h - e * len * len / 2.0;
        let i_theta = km_sq * len;
        let k_phi = (nu_t * nu_t - (r.km2 * r.km2 - r.km1 * r.km1) / km_sq) * i_theta;
        if k_beta <= 0.0 || k_zeta <= 0.0 || k_phi <= 0.0 {
            return Err(format!(
                "rigid-blade springs not positive (K_beta {k_beta}, K_zeta {k_zeta}, K_phi {k_phi}): \
                 check rotor.ei_flap, rotor.ei_lag, rotor.gj"
            ));
        }
        let springs = [k_beta, k_zeta, k_phi];
        let dampers = [
            2.0 * r.damping[0] * nu_f * i_h,
            2.0 * r.damping[1] * nu_l * i_h,
            2.0 * r.damping[2] * nu_t * i_theta,
        ];

        // Uniform blade of unit mass per length from e to 1, chordwise c.g. offset y_cg.
        let c = r.chord;
        let y_cg = r.cg_offset * c;
        let mass = len;
        let first_moment = Vector3::new(len * len / 2.0, y_cg * len, 0.0);
        let sxx = len.powi(3) / 3.0;
        let syy = len * (y_cg * y_cg + r.km2 * r.km2);
        let szz = len * r.km1 * r.km1;
        let sxy = y_cg * len * len / 2.0;
        let inertia = Matrix3::new(
            syy + szz,
            -sxy,
            0.0,
            -sxy,
            sxx + szz,
            0.0,
            0.0,
            0.0,
            sxx + syy,
        );
        let inner_force = Vector3::new(e * e / 2.0, y_cg * e, 0.0);

        // Stations: Gauss panels inboard of, on and outboard of the flap.
        let f = &cfg.flap;
        let (x1, x2) = (f.center - 0.5 * f.span, f.center + 0.5 * f.span);
        if !(x1 > e && x2 < 1.0) {
            return Err(format!(
                "flap from r = {x1:.3} to {x2:.3} must lie between the equivalent hinge e = {e:.3} and the tip"
            ));
        }
        let sp = &cfg.solver;
        let mut stations = Vec::new();
        for (lo, hi, panels, on_flap) in [
            (e, x1, sp.span_panels[0], false),
            (x1, x2, sp.span_panels[1], true),
            (x2, 1.0, sp.span_panels[2], false),
        ] {
            let (xs, ws) = composite(lo, hi, panels.max(1), sp.span_points.max(1));
            for (x, w) in xs.into_iter().zip(ws) {
                stations.push(Station {
                    r: x,
                    s: x - e,
                    w,
                    on_flap,
                });
            }
        }
        // Flap: uniform plate of chord c_f aft of the hinge, two points per station
        // reproducing its mass, first and second moments about the hinge line.
        let c_f = f.chord_ratio * c;
        let b = 0.5 * c;
        let a = cfg.elastic_axis();
        let hinge_c = cfg.flap_hinge();
        let flap_hinge_y = -(hinge_c - a) * b;
        let mut flap_points = Vec::new();
        for st in stations.iter().filter(|s| s.on_flap) {
            for sgn in [-1.0, 1.0] {
                let d = 0.5 * c_f + sgn * c_f / (2.0 * 3f64.sqrt());
                flap_points.push(FlapPoint {
                    s: st.s,
                    d,
                    m: 0.5 * f.mass_ratio * st.w,
                });
            }
        }
        let aero = SectionAero {
            rho: cfg.air_density(),
            b,
            lift_slope: r.lift_slope,
            cd0: r.cd0,
            cf: f.correction,
            t: TFunctions::new(hinge_c, a),
        };
        Ok(RigidBlade {
            matching: Matching {
                flap_frequency: nu_f,
                lag_frequency: nu_l,
                torsion_frequency: nu_t,
                flap_first_moment: g,
                hinge_offset: e,
                springs,
            },
            e,
            springs,
            dampers,
            precone: r.precone,
            twist: r.twist,
            mass,
            first_moment,
            inertia,
            inner_force,
            stations,
            flap_points,
            flap_hinge_y,
            aero,
            b,
            a,
        })
    }

    /// Number of states: beta, zeta, phi and their rates.
    pub const STATES: usize = 6;

    /// State derivative (Kane's equations) and, if asked, the outputs at this instant.
    /// x = [beta, zeta, phi, beta_dot, zeta_dot, phi_dot].
    ///
    /// With `aero`, the sections use the RFA state space (eq. 10) instead of the
    /// quasisteady theory: lift along the normal to the relative wind, moment and hinge
    /// moment from the RFA, no apparent-mass terms (the RFA's C1 carries them).
    pub fn derivatives(
        &self,
        x: &[f64; 6],
        u: &BladeInput,
        mut aero: Option<crate::aero::rfa::AeroCtx>,
        out: Option<&mut BladeOutput>,
    ) -> [f64; 6] {
        let z = Vector3::z();
        let (beta, zeta, phi) = (x[0], x[1], x[2]);
        let (bd, zd, pd) = (x[3], x[4], x[5]);
        let theta = u.theta[0] + phi;
        let theta_d = u.theta[1] + pd;
        let r1 = rot_flap(self.precone + beta);
        let r12 = r1 * rot_lag(zeta);
        let cmat = r12 * rot_x(theta);
        let a1 = -Vector3::y();
        let a2 = r1 * (-z);
        let a3 = r12 * Vector3::x();
        let amat = Matrix3::from_columns(&[a1, a2, a3]);
        let w12 = a1 * bd + a2 * zd;
        let omega = w12 + a3 * theta_d;
        let alpha_bias = (a1 * bd).cross(&a2) * zd + w12.cross(&a3) * theta_d + a3 * u.theta[2];
        let w_abs = z + omega;
        let al_abs = alpha_bias + z.cross(&omega);
        let hinge = Vector3::new(self.e, 0.0, 0.0);
        let a_h = Vector3::new(-self.e, 0.0, 0.0);

        // Blade body, by the rigid-body (Euler) equations about the hinge.
        let j_h = cmat * self.inertia * cmat.transpose();
        let s_c = cmat * self.first_moment;
        let mut j_tot = j_h;
        let mut m_h = -(j_h * al_abs + w_abs.cross(&(j_h * w_abs)) + s_c.cross(&a_h));
        let mut f_in = -(a_h * self.mass + al_abs.cross(&s_c) + w_abs.cross(&w_abs.cross(&s_c)));

        // Flap body.
        let [dl, dl_d, dl_dd] = u.delta;
        let cflap = cmat * rot_x(dl);
        let w_f = w_abs + a3 * dl_d;
        let al_f = al_abs + a3 * dl_dd + w_abs.cross(&(a3 * dl_d));
        // Flap points kept for the outputs: (rho, offset from hinge line, bias acc, mass).
        let mut flap_pts = Vec::with_capacity(self.flap_points.len());
        for p in &self.flap_points {
            let h = cmat * Vector3::new(p.s, self.flap_hinge_y, 0.0);
            let wv = cflap * Vector3::new(0.0, -p.d, 0.0);
            let rho = h + wv;
            let acc = a_h
                + al_abs.cross(&h)
                + w_abs.cross(&w_abs.cross(&h))
                + al_f.cross(&wv)
                + w_f.cross(&w_f.cross(&wv));
            f_in -= acc * p.m;
            m_h -= rho.cross(&acc) * p.m;
            j_tot += (Matrix3::identity() * rho.norm_squared() - rho * rho.transpose()) * p.m;
            flap_pts.push((rho, wv, acc, p.m));
        }

        // Aerodynamics, station by station.
        let vf = u.free_stream;
        let (sp, cp) = u.psi.sin_cos();
        let v_air_in_plane = Vector3::new(vf.x * cp + vf.y * sp, -vf.x * sp + vf.y * cp, vf.z);
        let mut f_aero = Vector3::zeros();
        let mut m_aero = Vector3::zeros();
        // Flap stations kept for the hinge moment: (motion, q, weight, rho, n, n_dot term).
        let mut hinge_terms: Vec<HingeTerm> = Vec::new();
        // Apparent-mass points: (rho, n, bias normal acceleration, mass).
        let mut am_pts: Vec<(Vector3<f64>, Vector3<f64>, f64, f64)> =
            Vec::with_capacity(2 * self.stations.len());
        let mut tip_lift = 0.0;
        let mut circulation = Vec::new();
        let d_am = self.b / (2.0 * 2f64.sqrt());
        let mut hinge_rfa = 0.0;
        for (si, st) in self.stations.iter().enumerate() {
            let cs = cmat * rot_x(self.twist * (st.r - 0.75));
            let t_hat = cs * Vector3::y();
            let n_hat = cs * z;
            let rho = cmat * Vector3::new(st.s, 0.0, 0.0);
            let p = hinge + rho;
            let v = z.cross(&p) + omega.cross(&rho);
            let lambda = u.lambda(st.r, cp, sp);
            let v_air = v_air_in_plane - z * lambda;
            let w = v_air - v;
            let w_sec = w - a3 * w.dot(&a3);
            let uu = -t_hat.dot(&w);
            let w_n = n_hat.dot(&w);
            let alpha_dot = a3.dot(&omega);
            let rho_mid = rho + t_hat * (self.a * self.b);
            let v_mid = z.cross(&(hinge + rho_mid)) + omega.cross(&rho_mid);
            let n_dot = w_abs.cross(&n_hat);
            let motion = SectionMotion {
                u: uu,
                w_n,
                alpha_dot,
                n_rotation: n_dot.dot(&(v_air - v_mid)),
                delta: if st.on_flap { u.delta } else { [0.0; 3] },
            };
            if let Some(ctx) = aero.as_mut() {
                let rl = ctx.section(si, u.t, &motion, self.a, self.b, self.aero.cf);
                let mut f = w_sec * (self.aero.drag_factor() * w_sec.norm());
                if uu > 0.0 {
                    let lift_dir = (n_hat * uu + t_hat * w_n) / (uu * uu + w_n * w_n).sqrt();
                    f += lift_dir * rl.lift;
                }
                f_aero += f * st.w;
                m_aero += rho.cross(&f) * st.w + a3 * (rl.moment * st.w);
                if st.on_flap {
                    hinge_rfa += rl.hinge * st.w;
                }
                tip_lift = rl.lift;
                if out.is_some() {
                    circulation.push(if uu > 0.0 {
                        rl.lift_circulatory / (self.aero.rho * uu)
                    } else {
                        0.0
                    });
                }
                continue;
            }
            let l = self.aero.loads(&motion);
            if out.is_some() {
                circulation.push(if l.reverse {
                    0.0
                } else {
                    l.lift_circulatory / (self.aero.rho * uu)
                });
            }
            let mut f = w_sec * (self.aero.drag_factor() * w_sec.norm());
            if !l.reverse {
                let lift_dir = (n_hat * uu + t_hat * w_n) / (uu * uu + w_n * w_n).sqrt();
                f += lift_dir * l.lift_circulatory + n_hat * l.lift_noncirculatory;
                let f_rot = n_hat * (l.lift_rotation * st.w);
                f_aero += f_rot;
                m_aero += rho_mid.cross(&f_rot);
                for sgn in [-1.0, 1.0] {
                    let rj = rho_mid + t_hat * (sgn * d_am);
                    let acc = a_h + al_abs.cross(&rj) + w_abs.cross(&w_abs.cross(&rj));
                    am_pts.push((rj, n_hat, n_hat.dot(&acc), 0.5 * l.apparent_mass * st.w));
                }
            }
            f_aero += f * st.w;
            m_aero += rho.cross(&f) * st.w + a3 * (l.moment * st.w);
            if st.on_flap && out.is_some() {
                hinge_terms.push((motion, l.q, st.w, rho, n_hat, n_dot.dot(&(v_air - v))));
            }
            tip_lift = l.lift_circulatory + l.lift_noncirculatory + l.lift_rotation;
        }
        for (rj, nj, anb, mj) in &am_pts {
            let fj = -nj * (mj * anb);
            f_in += fj;
            m_h += rj.cross(&fj);
            let rn = rj.cross(nj);
            j_tot += rn * rn.transpose() * *mj;
        }

        // Generalized equations: A^T J A qdd = A^T M - K q - C qd.
        let m_total = m_h + m_aero;
        let gm = amat.transpose() * j_tot * amat;
        let gq = amat.transpose() * m_total;
        let q = [beta, zeta, phi];
        let qd = [bd, zd, pd];
        let rhs = Vector3::new(
            gq[0] - self.springs[0] * q[0] - self.dampers[0] * qd[0],
            gq[1] - self.springs[1] * q[1] - self.dampers[1] * qd[1],
            gq[2] - self.springs[2] * q[2] - self.dampers[2] * qd[2],
        );
        let qdd = gm.lu().solve(&rhs).unwrap_or_else(Vector3::zeros);

        if let Some(o) = out {
            let aq = amat * qdd; // angular acceleration from the joint accelerations
                                 // Blade body, the part linear in the joint accelerations.
            let mut force = f_aero + f_in - aq.cross(&s_c);
            let mut m_full = m_total - j_h * aq;
            let mut hinge_inertial = 0.0;
            for (rho, wv, acc, m) in &flap_pts {
                let a_full = acc + aq.cross(rho);
                force -= (aq.cross(rho)) * *m;
                m_full -= rho.cross(&(aq.cross(rho))) * *m;
                hinge_inertial += a3.dot(&wv.cross(&(-a_full * *m)));
            }
            for (rj, nj, _anb, mj) in &am_pts {
                let extra = nj.dot(&aq.cross(rj));
                let fj = -nj * (mj * extra);
                force += fj;
                m_full += rj.cross(&fj);
            }
            let alpha_ddot = a3.dot(&(alpha_bias + aq));
            let mut hinge_aero = hinge_rfa;
            for (motion, qv, w, rho, n_hat, n_rot) in &hinge_terms {
                let a_ea = a_h + (al_abs + aq).cross(rho) + w_abs.cross(&w_abs.cross(rho));
                // Theodorsen's h_ddot: d(w_n)/dt - U alpha_dot, with d(w_n)/dt from the
                // rotation of the normal and the acceleration of the elastic axis.
                let h_ddot = n_rot - n_hat.dot(&a_ea) - motion.u * motion.alpha_dot;
                hinge_aero += self.aero.hinge_moment(motion, *qv, h_ddot, alpha_ddot) * w;
            }
            let m_delta = hinge_aero + hinge_inertial;
            o.root_force = force + self.inner_force;
            o.root_moment = hinge.cross(&force) + m_full;
            o.hinge_moment = m_delta;
            o.flap_power = -m_delta * dl_d;
            o.tip_lift = tip_lift;
            o.circulation = circulation;
        }
        [bd, zd, pd, qdd[0], qdd[1], qdd[2]]
    }

    /// Radii of the aerodynamic stations, root to tip.
    pub fn station_radii(&self) -> Vec<f64> {
        self.stations.iter().map(|s| s.r).collect()
    }

    /// Equivalent hinge offset e.
    pub fn hinge_offset(&self) -> f64 {
        self.e
    }
}

#[cfg(test)]
mod tests {
    use crate::structure::blade::Induced;

    /// The wake inflow is linear in time between wake azimuths and in radius between
    /// collocation points; while an update is blended in, the old field takes 1 - s.
    #[test]
    fn induced_inflow_interpolates_and_blends() {
        let r = [0.2, 0.6, 1.0];
        let (a, b) = ([0.01, 0.03, 0.05], [0.03, 0.05, 0.07]);
        let old = ([0.0; 3], [0.0; 3]);
        let mut at = Induced {
            r: &r,
            a: &a,
            b: &b,
            w: 0.5,
            old: None,
        };
        assert!((at.at(0.4) - 0.03).abs() < 1e-15);
        assert!(
            (at.at(0.0) - 0.02).abs() < 1e-15,
            "held below the first point"
        );
        at.old = Some((&old.0, &old.1, 0.25));
        assert!((at.at(0.4) - 0.0075).abs() < 1e-15);
        at.old = Some((&old.0, &old.1, 1.0));
        assert!(
            (at.at(1.2) - 0.06).abs() < 1e-15,
            "held beyond the last point"
        );
    }
}

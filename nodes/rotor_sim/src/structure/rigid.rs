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
//!
//! One evaluation (`RigidBlade::derivatives`), in steps: the body's kinematics
//! (`Step::new`); the d'Alembert loads of the blade body (`Step::blade_body`) and of
//! the flap body (`Step::add_flap_body`); station by station the relative air
//! (`Step::station_air`) and its loads, quasisteady (section 3.2) or RFA (section 4.2,
//! eq. 10); the joint accelerations (`Step::joint_accelerations`); then the root loads
//! and the hinge moment of eq. 20 (`Step::write_outputs`).

use crate::aero::quasisteady::{SectionAero, SectionMotion};
use crate::aero::rfa::{AeroCtx, RfaLoads};
use crate::config::{RotorConfig, RotorData};
use crate::structure::beam_modes::{
    first_moment_per_tip, rotating_bending_modes, torsion_frequency,
};
use crate::structure::io::{BladeInput, BladeOutput};
use crate::structure::stations::{
    flap_hinge_y, flap_masses, flap_span, lift_direction, profile_drag, section_aero, span_stations,
};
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

/// Flap and pitch moments of inertia about the hinge of the uniform blade from e to 1,
/// I_h = (1 - e)^3 / 3 and I_theta = k_m^2 (1 - e) (nondimensional m R^3).
fn hinge_inertias(r: &RotorData, e: f64) -> (f64, f64) {
    let km_sq = r.km1 * r.km1 + r.km2 * r.km2;
    let len = 1.0 - e;
    (len.powi(3) / 3.0, km_sq * len)
}

/// The matching to the elastic blade (module doc): rotating frequencies of the uniform
/// elastic blade, the hinge offset e from equal root flap moments, and the springs
/// that give equal frequencies at that e.
fn matching(r: &RotorData) -> Result<Matching, String> {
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
    // 1/3 - e/6 - e^2/6 = G solved for e.
    let g = first_moment_per_tip(&flap_mode);
    let disc = 1.0 + 24.0 * (1.0 / 3.0 - g);
    if disc.is_nan() || disc < 1.0 {
        return Err(format!(
            "flap mode first moment {g} gives no hinge offset in [0, 1)"
        ));
    }
    let e = 0.5 * (disc.sqrt() - 1.0);
    let len = 1.0 - e;
    let (i_h, i_theta) = hinge_inertias(r, e);
    // nu^2 I = K + the centrifugal stiffness: integral_e^1 r (r - e) dr in flap,
    // e (1 - e)^2 / 2 in lag, the propeller moment (k_m2^2 - k_m1^2)(1 - e) in pitch.
    let cf_flap = (1.0 - e.powi(3)) / 3.0 - e * (1.0 - e * e) / 2.0;
    let k_beta = nu_f * nu_f * i_h - cf_flap;
    let k_zeta = nu_l * nu_l * i_h - e * len * len / 2.0;
    let k_phi = (nu_t * nu_t - (r.km2 * r.km2 - r.km1 * r.km1) / km_sq) * i_theta;
    if k_beta <= 0.0 || k_zeta <= 0.0 || k_phi <= 0.0 {
        return Err(format!(
            "rigid-blade springs not positive (K_beta {k_beta}, K_zeta {k_zeta}, K_phi {k_phi}): \
             check rotor.ei_flap, rotor.ei_lag, rotor.gj"
        ));
    }
    Ok(Matching {
        flap_frequency: nu_f,
        lag_frequency: nu_l,
        torsion_frequency: nu_t,
        flap_first_moment: g,
        hinge_offset: e,
        springs: [k_beta, k_zeta, k_phi],
    })
}

/// Joint dampers 2 zeta nu I per joint (zeta from `rotor.damping`), on the matched
/// frequencies and the hinge inertias.
fn dampers(r: &RotorData, m: &Matching) -> [f64; 3] {
    let (i_h, i_theta) = hinge_inertias(r, m.hinge_offset);
    [
        2.0 * r.damping[0] * m.flap_frequency * i_h,
        2.0 * r.damping[1] * m.lag_frequency * i_h,
        2.0 * r.damping[2] * m.torsion_frequency * i_theta,
    ]
}

/// Mass properties of the uniform blade (unit mass per length from e to 1, chordwise
/// c.g. offset y_cg) in its own frame about the hinge: mass, first moment, inertia
/// tensor, and the centrifugal force of the rigid hub inboard of e, integral_0^e r dr.
struct BodyMass {
    mass: f64,
    first_moment: Vector3<f64>,
    inertia: Matrix3<f64>,
    inner_force: Vector3<f64>,
}

impl BodyMass {
    /// The blade body of hinge offset e (the section's k_m1, k_m2 about the pitch axis).
    fn of(r: &RotorData, e: f64) -> Self {
        let len = 1.0 - e;
        let y_cg = r.cg_offset * r.chord;
        let sxx = len.powi(3) / 3.0;
        let syy = len * (y_cg * y_cg + r.km2 * r.km2);
        let szz = len * r.km1 * r.km1;
        let sxy = y_cg * len * len / 2.0;
        BodyMass {
            mass: len,
            first_moment: Vector3::new(len * len / 2.0, y_cg * len, 0.0),
            inertia: Matrix3::new(
                syy + szz,
                -sxy,
                0.0,
                -sxy,
                sxx + szz,
                0.0,
                0.0,
                0.0,
                sxx + syy,
            ),
            inner_force: Vector3::new(e * e / 2.0, y_cg * e, 0.0),
        }
    }
}

/// What every station of one evaluation shares (OpenFAST style): the blade's
/// parameters `p`, its inputs `u`, its joint state x, the body's kinematics from them.
struct Step<'a> {
    p: &'a RigidBlade,
    u: &'a BladeInput<'a>,
    x: &'a [f64; 6],
    want: bool,
    kin: Kinematics,
    sin_psi: f64,
    cos_psi: f64,
    /// Free stream in the rotating blade frame, before the induced inflow.
    v_air_in_plane: Vector3<f64>,
    /// Chordwise offset of the two apparent-mass points from mid-chord, b / (2 sqrt 2).
    d_am: f64,
}

/// Kinematics of the blade body at one instant, blade frame (rotating at Omega = 1
/// about z), the parts not linear in the joint accelerations.
struct Kinematics {
    /// Orientation C = R_flap(beta_p + beta) R_lag(zeta) R_x(theta).
    cmat: Matrix3<f64>,
    /// Pitch axis a3, and the joint axes [a1, a2, a3] as columns.
    a3: Vector3<f64>,
    amat: Matrix3<f64>,
    /// Angular velocity relative to the rotating frame, and its bias rate.
    omega: Vector3<f64>,
    alpha_bias: Vector3<f64>,
    /// Absolute angular velocity z + omega, and the absolute angular acceleration's
    /// bias part.
    w_abs: Vector3<f64>,
    al_abs: Vector3<f64>,
    /// Hinge position (e, 0, 0) and its centripetal acceleration.
    hinge: Vector3<f64>,
    a_h: Vector3<f64>,
}

/// The d'Alembert loads about the hinge and the inertia being summed: blade body,
/// flap body, then the air's apparent mass.
struct HingeLoads {
    /// Blade body's inertia tensor and first moment about the hinge, blade frame.
    j_h: Matrix3<f64>,
    s_c: Vector3<f64>,
    /// Inertia of all bodies about the hinge (the mass matrix before projection).
    j_tot: Matrix3<f64>,
    /// Inertial moment about the hinge and inertial force, bias parts.
    m_h: Vector3<f64>,
    f_in: Vector3<f64>,
}

/// One flap mass point kept for the outputs.
struct FlapMass {
    /// Position from the blade hinge, offset from the flap hinge line.
    rho: Vector3<f64>,
    wv: Vector3<f64>,
    /// Bias acceleration.
    acc: Vector3<f64>,
    m: f64,
}

/// One apparent-mass point of the air (acting along the section normal only).
struct ApparentMass {
    /// Position from the blade hinge, section normal.
    rho: Vector3<f64>,
    n: Vector3<f64>,
    /// Bias normal acceleration.
    a_n: f64,
    m: f64,
}

/// A quasisteady flap station kept for its aerodynamic hinge moment (Theodorsen's
/// M_beta, section 3.2), which needs the joint accelerations.
struct HingeStation {
    motion: SectionMotion,
    /// Theodorsen's 3/4-chord downwash Q.
    q: f64,
    /// Quadrature weight (length).
    w: f64,
    /// Position from the blade hinge, section normal.
    rho: Vector3<f64>,
    n_hat: Vector3<f64>,
    /// Rate of the normal air velocity from the normal's rotation, n_dot . (v_air - v).
    n_rotation: f64,
}

/// The aerodynamic loads being summed over the stations, and what the outputs keep.
struct AeroSums {
    /// Force and moment about the hinge.
    f_aero: Vector3<f64>,
    m_aero: Vector3<f64>,
    /// Apparent-mass points (kept only for the outputs).
    apparent: Vec<ApparentMass>,
    hinge_stations: Vec<HingeStation>,
    /// Aerodynamic hinge moment of the RFA, complete without the accelerations.
    hinge_rfa: f64,
    /// Sectional lift at the outermost station (the last one summed).
    tip_lift: f64,
    /// Bound circulation per station, Omega R^2.
    circulation: Vec<f64>,
}

/// The air relative to one station and the section motion the aerodynamics take.
struct StationAir {
    /// Section chordwise (towards the leading edge) and normal unit vectors.
    t_hat: Vector3<f64>,
    n_hat: Vector3<f64>,
    /// Elastic-axis position from the hinge, and of mid-chord.
    rho: Vector3<f64>,
    rho_mid: Vector3<f64>,
    /// Air velocity (free stream and induced inflow) and elastic-axis velocity.
    v_air: Vector3<f64>,
    v: Vector3<f64>,
    /// Relative wind in the section plane (drag direction).
    w_sec: Vector3<f64>,
    /// Rate of the section normal, w_abs x n_hat.
    n_dot: Vector3<f64>,
    motion: SectionMotion,
}

impl RigidBlade {
    /// Build the blade from the configuration, matching it to the elastic blade.
    pub fn new(cfg: &RotorConfig) -> Result<Self, String> {
        let r = &cfg.rotor;
        let matching = matching(r)?;
        let e = matching.hinge_offset;
        let dampers = dampers(r, &matching);
        let body = BodyMass::of(r, e);
        let (x1, x2) = flap_span(cfg, e, "equivalent hinge")?;
        let stations: Vec<Station> = span_stations(cfg, e, x1, x2)
            .into_iter()
            .map(|(x, w, on_flap)| Station {
                r: x,
                s: x - e,
                w,
                on_flap,
            })
            .collect();
        let flap_points = stations
            .iter()
            .filter(|s| s.on_flap)
            .flat_map(|st| flap_masses(cfg, st.w).map(|(d, m)| FlapPoint { s: st.s, d, m }))
            .collect();
        Ok(RigidBlade {
            e,
            springs: matching.springs,
            matching,
            dampers,
            precone: r.precone,
            twist: r.twist,
            mass: body.mass,
            first_moment: body.first_moment,
            inertia: body.inertia,
            inner_force: body.inner_force,
            stations,
            flap_points,
            flap_hinge_y: flap_hinge_y(cfg),
            aero: section_aero(cfg),
            b: 0.5 * r.chord,
            a: cfg.elastic_axis(),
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
        mut aero: Option<AeroCtx>,
        out: Option<&mut BladeOutput>,
    ) -> [f64; 6] {
        let step = Step::new(self, u, x, out.is_some());
        let mut loads = step.blade_body();
        let flap = step.add_flap_body(&mut loads);
        let mut air = AeroSums::new(step.want, self.stations.len());
        for (si, st) in self.stations.iter().enumerate() {
            let sa = step.station_air(st);
            match aero.as_mut() {
                Some(ctx) => {
                    let rl = ctx.section(si, u.t, &sa.motion, self.a, self.b, self.aero.cf);
                    step.add_rfa_station(st, &sa, &rl, &mut air);
                }
                None => step.add_quasisteady_station(st, &sa, &mut loads, &mut air),
            }
        }
        let m_total = loads.m_h + air.m_aero;
        let qdd = step.joint_accelerations(&loads, &m_total);
        if let Some(o) = out {
            step.write_outputs(&loads, &flap, air, &m_total, &qdd, o);
        }
        [x[3], x[4], x[5], qdd[0], qdd[1], qdd[2]]
    }
}

impl<'a> Step<'a> {
    /// The shared quantities of an evaluation: the body's orientation from the joint
    /// angles flap-lag-pitch (module doc), its angular velocity and bias accelerations.
    fn new(p: &'a RigidBlade, u: &'a BladeInput<'a>, x: &'a [f64; 6], want: bool) -> Self {
        let z = Vector3::z();
        let (beta, zeta, phi) = (x[0], x[1], x[2]);
        let (bd, zd, pd) = (x[3], x[4], x[5]);
        let theta = u.theta[0] + phi;
        let theta_d = u.theta[1] + pd;
        let r1 = rot_flap(p.precone + beta);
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
        let kin = Kinematics {
            cmat,
            a3,
            amat,
            omega,
            alpha_bias,
            w_abs,
            al_abs,
            hinge: Vector3::new(p.e, 0.0, 0.0),
            a_h: Vector3::new(-p.e, 0.0, 0.0),
        };
        let vf = u.free_stream;
        let (sin_psi, cos_psi) = u.psi.sin_cos();
        Step {
            p,
            u,
            x,
            want,
            kin,
            sin_psi,
            cos_psi,
            v_air_in_plane: Vector3::new(
                vf.x * cos_psi + vf.y * sin_psi,
                -vf.x * sin_psi + vf.y * cos_psi,
                vf.z,
            ),
            d_am: p.b / (2.0 * 2f64.sqrt()),
        }
    }

    /// The blade body's d'Alembert moment about the hinge and force, by the rigid-body
    /// (Euler) equations, and its inertia.
    fn blade_body(&self) -> HingeLoads {
        let k = &self.kin;
        let (cmat, w_abs, al_abs, a_h) = (k.cmat, k.w_abs, k.al_abs, k.a_h);
        let j_h = cmat * self.p.inertia * cmat.transpose();
        let s_c = cmat * self.p.first_moment;
        HingeLoads {
            j_h,
            s_c,
            j_tot: j_h,
            m_h: -(j_h * al_abs + w_abs.cross(&(j_h * w_abs)) + s_c.cross(&a_h)),
            f_in: -(a_h * self.p.mass + al_abs.cross(&s_c) + w_abs.cross(&w_abs.cross(&s_c))),
        }
    }

    /// The flap body (rotated by delta about the hinge line) as lumped masses: its
    /// d'Alembert loads and inertia about the hinge into `loads`; the points kept for
    /// the outputs.
    fn add_flap_body(&self, loads: &mut HingeLoads) -> Vec<FlapMass> {
        let p_ = self.p;
        let k = &self.kin;
        let (cmat, a3, w_abs, al_abs, a_h) = (k.cmat, k.a3, k.w_abs, k.al_abs, k.a_h);
        let [dl, dl_d, dl_dd] = self.u.delta;
        let cflap = cmat * rot_x(dl);
        let w_f = w_abs + a3 * dl_d;
        let al_f = al_abs + a3 * dl_dd + w_abs.cross(&(a3 * dl_d));
        let mut kept = Vec::with_capacity(if self.want { p_.flap_points.len() } else { 0 });
        for p in &p_.flap_points {
            let h = cmat * Vector3::new(p.s, p_.flap_hinge_y, 0.0);
            let wv = cflap * Vector3::new(0.0, -p.d, 0.0);
            let rho = h + wv;
            let acc = a_h
                + al_abs.cross(&h)
                + w_abs.cross(&w_abs.cross(&h))
                + al_f.cross(&wv)
                + w_f.cross(&w_f.cross(&wv));
            loads.f_in -= acc * p.m;
            loads.m_h -= rho.cross(&acc) * p.m;
            loads.j_tot += (Matrix3::identity() * rho.norm_squared() - rho * rho.transpose()) * p.m;
            if self.want {
                kept.push(FlapMass {
                    rho,
                    wv,
                    acc,
                    m: p.m,
                });
            }
        }
        kept
    }

    /// The air relative to a station (free stream, induced inflow, the body's motion)
    /// and the section motion of section 3.2's sign conventions.
    fn station_air(&self, st: &Station) -> StationAir {
        let p_ = self.p;
        let k = &self.kin;
        let z = Vector3::z();
        let cs = k.cmat * rot_x(p_.twist * (st.r - 0.75));
        let t_hat = cs * Vector3::y();
        let n_hat = cs * z;
        let rho = k.cmat * Vector3::new(st.s, 0.0, 0.0);
        let p = k.hinge + rho;
        let v = z.cross(&p) + k.omega.cross(&rho);
        let lambda = self.u.lambda(st.r, self.cos_psi, self.sin_psi);
        let v_air = self.v_air_in_plane - z * lambda;
        let w = v_air - v;
        let w_sec = w - k.a3 * w.dot(&k.a3);
        let uu = -t_hat.dot(&w);
        let w_n = n_hat.dot(&w);
        let alpha_dot = k.a3.dot(&k.omega);
        let rho_mid = rho + t_hat * (p_.a * p_.b);
        let v_mid = z.cross(&(k.hinge + rho_mid)) + k.omega.cross(&rho_mid);
        let n_dot = k.w_abs.cross(&n_hat);
        let motion = SectionMotion {
            u: uu,
            w_n,
            alpha_dot,
            n_rotation: n_dot.dot(&(v_air - v_mid)),
            delta: if st.on_flap { self.u.delta } else { [0.0; 3] },
        };
        StationAir {
            t_hat,
            n_hat,
            rho,
            rho_mid,
            v_air,
            v,
            w_sec,
            n_dot,
            motion,
        }
    }

    /// RFA loads of a station (section 4.2, eq. 10): lift along the normal to the
    /// relative wind, drag, moment and hinge moment into the sums.
    fn add_rfa_station(&self, st: &Station, sa: &StationAir, rl: &RfaLoads, air: &mut AeroSums) {
        let p_ = self.p;
        let uu = sa.motion.u;
        let mut f = sa.drag(p_);
        if uu > 0.0 {
            f += sa.lift_direction() * rl.lift;
        }
        air.f_aero += f * st.w;
        air.m_aero += sa.rho.cross(&f) * st.w + self.kin.a3 * (rl.moment * st.w);
        if st.on_flap {
            air.hinge_rfa += rl.hinge * st.w;
        }
        air.tip_lift = rl.lift;
        if self.want {
            air.circulation.push(if uu > 0.0 {
                rl.lift_circulatory / (p_.aero.rho * uu)
            } else {
                0.0
            });
        }
    }

    /// Quasisteady loads of a station (section 3.2, the paper's reverse-flow rule) into
    /// the sums; its apparent mass (two points about mid-chord, along the normal) into
    /// the inertia `loads`.
    fn add_quasisteady_station(
        &self,
        st: &Station,
        sa: &StationAir,
        loads: &mut HingeLoads,
        air: &mut AeroSums,
    ) {
        let p_ = self.p;
        let k = &self.kin;
        let uu = sa.motion.u;
        let l = p_.aero.loads(&sa.motion);
        if self.want {
            air.circulation.push(if l.reverse {
                0.0
            } else {
                l.lift_circulatory / (p_.aero.rho * uu)
            });
        }
        let mut f = sa.drag(p_);
        if !l.reverse {
            let lift_dir = sa.lift_direction();
            f += lift_dir * l.lift_circulatory + sa.n_hat * l.lift_noncirculatory;
            // The normal's rotation lift acts at mid-chord, with the apparent mass it
            // completes.
            let f_rot = sa.n_hat * (l.lift_rotation * st.w);
            air.f_aero += f_rot;
            air.m_aero += sa.rho_mid.cross(&f_rot);
            for sgn in [-1.0, 1.0] {
                let rj = sa.rho_mid + sa.t_hat * (sgn * self.d_am);
                let acc = k.a_h + k.al_abs.cross(&rj) + k.w_abs.cross(&k.w_abs.cross(&rj));
                let am = ApparentMass {
                    rho: rj,
                    n: sa.n_hat,
                    a_n: sa.n_hat.dot(&acc),
                    m: 0.5 * l.apparent_mass * st.w,
                };
                loads.add_apparent_mass(&am);
                if self.want {
                    air.apparent.push(am);
                }
            }
        }
        air.f_aero += f * st.w;
        air.m_aero += sa.rho.cross(&f) * st.w + k.a3 * (l.moment * st.w);
        if st.on_flap && self.want {
            air.hinge_stations.push(HingeStation {
                motion: sa.motion,
                q: l.q,
                w: st.w,
                rho: sa.rho,
                n_hat: sa.n_hat,
                n_rotation: sa.n_dot.dot(&(sa.v_air - sa.v)),
            });
        }
        air.tip_lift = l.lift_circulatory + l.lift_noncirculatory + l.lift_rotation;
    }

    /// Joint accelerations from the generalized equations A^T J A q_ddot = A^T M - K q
    /// - C q_dot (Kane's equations on the joint axes A = [a1, a2, a3]).
    fn joint_accelerations(&self, loads: &HingeLoads, m_total: &Vector3<f64>) -> Vector3<f64> {
        let (p_, x) = (self.p, self.x);
        let amat = self.kin.amat;
        let gm = amat.transpose() * loads.j_tot * amat;
        let gq = amat.transpose() * m_total;
        let (k, c) = (p_.springs, p_.dampers);
        let rhs = Vector3::new(
            gq[0] - k[0] * x[0] - c[0] * x[3],
            gq[1] - k[1] * x[1] - c[1] * x[4],
            gq[2] - k[2] * x[2] - c[2] * x[5],
        );
        gm.lu().solve(&rhs).unwrap_or_else(Vector3::zeros)
    }

    /// The outputs once the joint accelerations are known: root force and moment about
    /// the rotor centre, the flap hinge moment M_delta (aerodynamic + inertial) and the
    /// actuation power P = -M_delta delta_dot (eq. 20).
    fn write_outputs(
        &self,
        loads: &HingeLoads,
        flap: &[FlapMass],
        air: AeroSums,
        m_total: &Vector3<f64>,
        qdd: &Vector3<f64>,
        o: &mut BladeOutput,
    ) {
        let k = &self.kin;
        let a3 = k.a3;
        // Angular acceleration from the joint accelerations: the blade body's part
        // linear in them.
        let aq = k.amat * qdd;
        let mut force = air.f_aero + loads.f_in - aq.cross(&loads.s_c);
        let mut m_full = m_total - loads.j_h * aq;
        let mut hinge_inertial = 0.0;
        for fm in flap {
            let a_full = fm.acc + aq.cross(&fm.rho);
            force -= (aq.cross(&fm.rho)) * fm.m;
            m_full -= fm.rho.cross(&(aq.cross(&fm.rho))) * fm.m;
            hinge_inertial += a3.dot(&fm.wv.cross(&(-a_full * fm.m)));
        }
        for am in &air.apparent {
            let extra = am.n.dot(&aq.cross(&am.rho));
            let fj = -am.n * (am.m * extra);
            force += fj;
            m_full += am.rho.cross(&fj);
        }
        let alpha_ddot = a3.dot(&(k.alpha_bias + aq));
        let mut hinge_aero = air.hinge_rfa;
        for hs in &air.hinge_stations {
            let a_ea =
                k.a_h + (k.al_abs + aq).cross(&hs.rho) + k.w_abs.cross(&k.w_abs.cross(&hs.rho));
            // Theodorsen's h_ddot: d(w_n)/dt - U alpha_dot, with d(w_n)/dt from the
            // rotation of the normal and the acceleration of the elastic axis.
            let h_ddot = hs.n_rotation - hs.n_hat.dot(&a_ea) - hs.motion.u * hs.motion.alpha_dot;
            hinge_aero += self
                .p
                .aero
                .hinge_moment(&hs.motion, hs.q, h_ddot, alpha_ddot)
                * hs.w;
        }
        let m_delta = hinge_aero + hinge_inertial;
        o.root_force = force + self.p.inner_force;
        o.root_moment = k.hinge.cross(&force) + m_full;
        o.hinge_moment = m_delta;
        o.flap_power = -m_delta * self.u.delta[1];
        o.tip_lift = air.tip_lift;
        o.circulation = air.circulation;
    }
}

impl HingeLoads {
    /// Adds an apparent-mass point: its bias load along the normal and its inertia
    /// (m (rho x n)(rho x n)^T) about the hinge.
    fn add_apparent_mass(&mut self, am: &ApparentMass) {
        let fj = -am.n * (am.m * am.a_n);
        self.f_in += fj;
        self.m_h += am.rho.cross(&fj);
        let rn = am.rho.cross(&am.n);
        self.j_tot += rn * rn.transpose() * am.m;
    }
}

impl AeroSums {
    /// Empty sums; the kept vectors stay unallocated unless `want`.
    fn new(want: bool, stations: usize) -> Self {
        AeroSums {
            f_aero: Vector3::zeros(),
            m_aero: Vector3::zeros(),
            apparent: Vec::with_capacity(if want { 2 * stations } else { 0 }),
            hinge_stations: Vec::new(),
            hinge_rfa: 0.0,
            tip_lift: 0.0,
            circulation: Vec::new(),
        }
    }
}

impl StationAir {
    /// Profile drag per unit span along the in-plane relative wind, rho b C_d0 |w| w.
    fn drag(&self, p: &RigidBlade) -> Vector3<f64> {
        profile_drag(self.w_sec, p.aero.drag_factor())
    }

    /// Direction of the circulatory lift.
    fn lift_direction(&self) -> Vector3<f64> {
        lift_direction(self.n_hat, self.t_hat, self.motion.u, self.motion.w_n)
    }
}

impl RigidBlade {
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
    use crate::structure::io::Induced;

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

//! The elastic blade's state derivative at one instant (paper section 4.1): Kane's
//! equations on the modal coordinates, M(q) q_ddot = Q, assembled slice by slice:
//!
//! 1. [`Step::kinematics`]: the exact position, orientation and bias accelerations of
//!    the slice, and its partial velocities per mode;
//! 2. [`Step::add_section_inertia`] and [`Step::add_flap_masses`]: the d'Alembert loads
//!    of the rigid section and of the trailing-edge flap's lumped masses;
//! 3. [`Step::airflow`], then [`Step::add_quasisteady_loads`] (section 3.2, apparent
//!    mass in M) or [`Step::add_rfa_loads`] (section 4.2, eq. 10);
//!
//! then [`Step::add_strain_energy`] (-dU/dq) and the modal damping, the solve for
//! q_ddot, and [`Step::write_outputs`]: root loads by force summation and the flap
//! hinge moment of eq. 20, whose parts linear in q_ddot wait for the solve.
//!
//! Each slice's inertia (the section, the flap's masses, the air's apparent mass) is
//! first gathered into one 6 x 6 spatial mass matrix about the slice's elastic axis,
//! and its loads (d'Alembert bias, aerodynamic) into one wrench; both are projected on
//! the modes once per slice (M += Phi^T K Phi, Q += Phi^T F, Phi the 6 x n partial
//! velocities). That is Kane's equations term for term, in the order that costs least:
//! each pair of modes costs one 6-vector dot product instead of one per body.

use super::{ElasticBlade, Slice};
use crate::aero::quasisteady::{SectionLoads, SectionMotion};
use crate::aero::rfa::{AeroCtx, RfaLoads};
use crate::structure::io::{BladeInput, BladeOutput};
use crate::structure::rigid::{rot_flap, rot_lag, rot_x};
use crate::structure::stations::{lift_direction, profile_drag};
use std::ops::AddAssign;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

/// What every slice of one evaluation shares (OpenFAST style): the blade's parameters
/// `p`, its inputs `u`, its modal state x = [q, q_dot], and the frame quantities
/// computed once from them.
struct Step<'a> {
    p: &'a ElasticBlade,
    u: &'a BladeInput<'a>,
    q: &'a [f64],
    qd: &'a [f64],
    /// Number of flap and lag modes (the basis is ordered flap, lag, torsion).
    nw: usize,
    nv: usize,
    /// Precone rotation R_pc.
    r_pc: Matrix3<f64>,
    sin_psi: f64,
    cos_psi: f64,
    /// Free stream in the rotating blade frame, before the induced inflow.
    v_air_in_plane: Vector3<f64>,
    /// Chordwise offset of the two apparent-mass points from mid-chord, b / (2 sqrt 2):
    /// the two-point rule that reproduces the air's mass and pitch inertia.
    d_am: f64,
}

/// Kane's equations M(q) q_ddot = Q being assembled, with the current slice's partial
/// velocities (the columns every load is projected on).
struct Equations {
    /// Generalized mass matrix M(q), symmetric: its upper triangle, row-major n x n.
    mm_upper: Vec<f64>,
    /// Generalized forces Q: inertial bias, aerodynamic, elastic, damping.
    qf: DVector<f64>,
    /// Per mode: partial velocity of the slice's elastic axis, J_k = d p_dot / d q_dot_k.
    jv: Vec<Vector3<f64>>,
    /// Per mode: partial angular velocity of the section, G_k = d omega / d q_dot_k.
    gv: Vec<Vector3<f64>>,
    /// The current slice's bodies and loads, projected by [`Equations::finish_slice`].
    body: SliceBody,
    /// Scratch: per mode, the current slice's partial velocities Phi_k = [J_k; G_k]
    /// and K Phi_k.
    phi: Vec<[f64; 6]>,
    k_phi: Vec<[f64; 6]>,
    /// Scratch: A q of the slice's foreshortening matrices, flap then lag.
    aq: Vec<f64>,
}

/// One slice's rigid bodies and loads about its elastic axis: the spatial mass matrix
/// K (6 x 6, symmetric) on [elastic-axis velocity; angular velocity] and the wrench
/// (force; moment about the elastic axis) of every d'Alembert bias and applied load.
struct SliceBody {
    k: Matrix6<f64>,
    wrench: Vector6<f64>,
}

/// The outputs being summed over the slices (OpenFAST's "y" before q_ddot is known):
/// root loads and inertial hinge moment as a bias part plus a part linear in q_ddot.
/// The vectors are empty unless the outputs are asked for (`want`).
struct RootSums {
    want: bool,
    /// Root force and moment about the rotor centre, bias parts.
    f_root: Vector3<f64>,
    m_root: Vector3<f64>,
    /// Per mode: root force and moment per unit q_ddot_k.
    f_lin: Vec<Vector3<f64>>,
    m_lin: Vec<Vector3<f64>>,
    /// Inertial flap hinge moment: bias part and per unit q_ddot_k.
    hinge_inertial_bias: f64,
    hinge_inertial_lin: Vec<f64>,
    /// Quasisteady flap slices, whose aerodynamic hinge moment needs q_ddot.
    hinge_slices: Vec<HingeSlice>,
    /// Aerodynamic hinge moment of the RFA, complete without q_ddot.
    hinge_rfa: f64,
    /// Sectional lift at the outermost slice (the last one summed).
    tip_lift: f64,
    /// Bound circulation per slice, Omega R^2.
    circulation: Vec<f64>,
}

/// A quasisteady flap slice kept for its aerodynamic hinge moment (Theodorsen's M_beta,
/// section 3.2), which needs the section's accelerations and so waits for q_ddot.
struct HingeSlice {
    motion: SectionMotion,
    /// Theodorsen's 3/4-chord downwash Q.
    q: f64,
    /// Quadrature weight (length).
    w: f64,
    /// Section normal.
    n_hat: Vector3<f64>,
    /// Rate of the normal air velocity from the normal's rotation, n_dot . (v_air - v_ea).
    n_rotation: f64,
    /// Bias acceleration of the elastic axis.
    a_bias: Vector3<f64>,
    /// J and G columns of the slice.
    j: Vec<Vector3<f64>>,
    g: Vec<Vector3<f64>>,
    /// Pitch axis a3, and a3 . (bias angular acceleration).
    a3: Vector3<f64>,
    alpha_bias: f64,
}

/// Modal sums at a slice: flap w, lag v and twist phi, the bending slopes (suffix 1),
/// and their rates in psi (suffix d).
#[derive(Default)]
struct Deflection {
    w: f64,
    w1: f64,
    wd: f64,
    wd1: f64,
    v: f64,
    v1: f64,
    vd: f64,
    vd1: f64,
    ph: f64,
    phd: f64,
}

/// Axial foreshortening u_F = -1/2 q^T A q of a slice, its rate, and the part of its
/// second derivative not linear in q_ddot (-q_dot^T A q_dot).
#[derive(Default)]
struct Foreshortening {
    u: f64,
    u_dot: f64,
    bias: f64,
}

/// A slice's kinematics at one instant, blade frame (rotating at Omega = 1 about z).
struct SliceKinematics {
    /// Elastic-axis position p and velocity relative to the rotating frame.
    p: Vector3<f64>,
    p_dot: Vector3<f64>,
    /// Section orientation C = R_flap(beta_p + w') R_lag(-v') R_x(theta).
    cmat: Matrix3<f64>,
    /// Pitch axis a3 (the section's x after flap and lag).
    a3: Vector3<f64>,
    /// Angular velocity relative to the rotating frame, and its bias rate.
    omega: Vector3<f64>,
    alpha_b: Vector3<f64>,
    /// Absolute angular velocity z + omega, and the absolute angular acceleration's
    /// bias part.
    w_abs: Vector3<f64>,
    al_b: Vector3<f64>,
    /// Absolute acceleration of the elastic axis, bias part.
    a_pb: Vector3<f64>,
}

/// The air relative to one slice and the section motion the aerodynamics take.
struct SliceAir {
    /// Section chordwise (towards the leading edge) and normal unit vectors.
    t_hat: Vector3<f64>,
    n_hat: Vector3<f64>,
    /// Air velocity (free stream and induced inflow) and elastic-axis velocity.
    v_air: Vector3<f64>,
    v_ea: Vector3<f64>,
    /// Relative wind in the section plane (drag direction).
    w_sec: Vector3<f64>,
    /// Offset of mid-chord from the elastic axis.
    c_m: Vector3<f64>,
    /// Rate of the section normal, w_abs x n_hat.
    n_dot: Vector3<f64>,
    motion: SectionMotion,
}

impl ElasticBlade {
    /// State derivative and, if asked, the outputs at this instant (Kane's equations
    /// M(q) q_ddot = Q_inertial bias + Q_aero - dU/dq - C q_dot).
    ///
    /// With `aero`, the slices use the RFA state space (eq. 10) as in the rigid blade.
    pub fn derivatives(
        &self,
        x: &[f64],
        u: &BladeInput,
        mut aero: Option<AeroCtx>,
        out: Option<&mut BladeOutput>,
        dx: &mut [f64],
    ) {
        let n = self.dofs();
        let step = Step::new(self, u, x);
        let mut eq = Equations::new(n, self.n[0] + self.n[1]);
        let mut y = RootSums::new(n, out.is_some());
        for (si, sl) in self.slices.iter().enumerate() {
            let kin = step.kinematics(sl, &mut eq);
            step.add_section_inertia(sl, &kin, &mut eq);
            if sl.on_flap {
                step.add_flap_masses(si, &kin, &mut eq, &mut y);
            }
            let air = step.airflow(sl, &kin);
            match aero.as_mut() {
                Some(ctx) => {
                    let rl = ctx.section(si, u.t, &air.motion, self.a, self.b, self.aero.cf);
                    step.add_rfa_loads(sl, &kin, &air, &rl, &mut eq, &mut y);
                }
                None => step.add_quasisteady_loads(sl, &kin, &air, &mut eq, &mut y),
            }
            eq.finish_slice(&kin.p, &mut y);
        }
        step.add_strain_energy(&mut eq.qf);
        step.add_damping(&mut eq.qf);

        let qdd = eq.solve();
        dx[..n].copy_from_slice(step.qd);
        dx[n..2 * n].copy_from_slice(qdd.as_slice());
        if let Some(o) = out {
            step.write_outputs(y, &qdd, o);
        }
    }
}

impl<'a> Step<'a> {
    /// The shared quantities of an evaluation at state x = [q, q_dot].
    fn new(p: &'a ElasticBlade, u: &'a BladeInput<'a>, x: &'a [f64]) -> Self {
        let n = p.dofs();
        let (sin_psi, cos_psi) = u.psi.sin_cos();
        let vf = u.free_stream;
        Step {
            p,
            u,
            q: &x[..n],
            qd: &x[n..2 * n],
            nw: p.n[0],
            nv: p.n[1],
            r_pc: rot_flap(p.precone),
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

    /// Modal sums at a slice (the Galerkin expansion w = sum q_k s_k and its kin).
    fn deflection(&self, sl: &Slice) -> Deflection {
        let (nw, nv) = (self.nw, self.nv);
        let (q, qd) = (self.q, self.qd);
        let mut d = Deflection::default();
        for k in 0..q.len() {
            let (val, sl1) = (sl.val[k], sl.slope[k]);
            if k < nw {
                d.w += val * q[k];
                d.w1 += sl1 * q[k];
                d.wd += val * qd[k];
                d.wd1 += sl1 * qd[k];
            } else if k < nw + nv {
                d.v += val * q[k];
                d.v1 += sl1 * q[k];
                d.vd += val * qd[k];
                d.vd1 += sl1 * qd[k];
            } else {
                d.ph += val * q[k];
                d.phd += val * qd[k];
            }
        }
        d
    }

    /// Foreshortening u_F = -1/2 integral_0^x (v'^2 + w'^2) of a slice from its A
    /// matrices (module doc of `elastic`), with A q into `aq`.
    fn foreshortening(&self, sl: &Slice, aq: &mut [f64]) -> Foreshortening {
        let mut fs = Foreshortening::default();
        fs.add_family(&sl.a_w, 0, self.nw, self.q, self.qd, aq);
        fs.add_family(&sl.a_v, self.nw, self.nv, self.q, self.qd, aq);
        fs
    }

    /// Kinematics of a slice (module doc of `elastic`): p = e x + R_pc (x + u_F, v, w),
    /// C = R_flap(beta_p + w') R_lag(-v') R_x(theta + theta_tw + phi), their rates and
    /// bias accelerations; the partial velocities J, G into `eq`.
    fn kinematics(&self, sl: &Slice, eq: &mut Equations) -> SliceKinematics {
        let (p_, u) = (self.p, self.u);
        let z = Vector3::z();
        let d = self.deflection(sl);
        let fs = self.foreshortening(sl, &mut eq.aq);
        let r_pc = self.r_pc;
        let p = Vector3::new(p_.structure.e, 0.0, 0.0) + r_pc * Vector3::new(sl.x + fs.u, d.v, d.w);
        let p_dot = r_pc * Vector3::new(fs.u_dot, d.vd, d.wd);
        // Orientation and angular velocity: flap (w'), lag (-v'), pitch.
        let beta = p_.precone + d.w1;
        let zeta = -d.v1;
        let theta = u.theta[0] + p_.twist * (sl.r - 0.75) + d.ph;
        let (bd, zd, td) = (d.wd1, -d.vd1, u.theta[1] + d.phd);
        let r1 = rot_flap(beta);
        let r12 = r1 * rot_lag(zeta);
        let cmat = r12 * rot_x(theta);
        let a1 = -Vector3::y();
        let a2 = r1 * (-z);
        let a3 = r12 * Vector3::x();
        let omega = a1 * bd + a2 * zd + a3 * td;
        let alpha_b =
            (a1 * bd).cross(&a2) * zd + (a1 * bd + a2 * zd).cross(&a3) * td + a3 * u.theta[2];
        let w_abs = z + omega;
        let al_b = alpha_b + z.cross(&omega);
        let a_pb =
            r_pc * Vector3::new(fs.bias, 0.0, 0.0) + 2.0 * z.cross(&p_dot) + z.cross(&z.cross(&p));
        eq.set_partials(sl, self.nw, self.nv, &r_pc, [a1, a2, a3]);
        SliceKinematics {
            p,
            p_dot,
            cmat,
            a3,
            omega,
            alpha_b,
            w_abs,
            al_b,
            a_pb,
        }
    }

    /// The slice as a rigid section about its elastic axis (mass, chordwise c.g. offset,
    /// k_m1, k_m2): its d'Alembert force and moment into Q and the root sums, its mass
    /// and rotary inertia into M.
    fn add_section_inertia(&self, sl: &Slice, kin: &SliceKinematics, eq: &mut Equations) {
        let p_ = self.p;
        // First moment s and inertia tensor J of the section about the elastic axis.
        let m = sl.m;
        let s_c = kin.cmat * Vector3::new(0.0, p_.y_cg * m, 0.0);
        let sd = p_.structure.km2.powi(2) + p_.y_cg * p_.y_cg;
        let sn = p_.structure.km1.powi(2);
        let ty = kin.cmat * Vector3::y();
        let tz = kin.cmat * Vector3::z();
        let second = (ty * ty.transpose() * sd + tz * tz.transpose() * sn) * m;
        let j_sec = Matrix3::identity() * second.trace() - second;
        let (a_pb, al_b, w_abs) = (kin.a_pb, kin.al_b, kin.w_abs);
        let f_b = -(a_pb * m + al_b.cross(&s_c) + w_abs.cross(&w_abs.cross(&s_c)));
        let m_b = -(j_sec * al_b + w_abs.cross(&(j_sec * w_abs)) + s_c.cross(&a_pb));
        eq.body.add_wrench(&f_b, &m_b);
        eq.body.add_section(m, &s_c, &j_sec);
    }

    /// The trailing-edge flap's lumped masses on slice `si` (a second body rotated by
    /// delta about the hinge line): into M, Q, the root sums and the inertial part of
    /// the hinge moment M_delta of eq. 20.
    fn add_flap_masses(
        &self,
        si: usize,
        kin: &SliceKinematics,
        eq: &mut Equations,
        y: &mut RootSums,
    ) {
        let p_ = self.p;
        let n = eq.jv.len();
        let [dl, dl_d, dl_dd] = self.u.delta;
        let (cmat, a3, w_abs, al_b, a_pb) = (kin.cmat, kin.a3, kin.w_abs, kin.al_b, kin.a_pb);
        let cflap = cmat * rot_x(dl);
        let w_f = w_abs + a3 * dl_d;
        let al_f = al_b + a3 * dl_dd + w_abs.cross(&(a3 * dl_d));
        let c_h = cmat * Vector3::new(0.0, p_.flap_hinge_y, 0.0);
        for &(_, d, mp) in p_.flap_points.iter().filter(|fp| fp.0 == si) {
            let wv = cflap * Vector3::new(0.0, -d, 0.0);
            let c = c_h + wv;
            let acc = a_pb
                + al_b.cross(&c_h)
                + w_abs.cross(&w_abs.cross(&c_h))
                + al_f.cross(&wv)
                + w_f.cross(&w_f.cross(&wv));
            eq.body.add_point_mass(&c, &acc, mp);
            if y.want {
                y.hinge_inertial_bias += a3.dot(&wv.cross(&(-acc * mp)));
                for l in 0..n {
                    let al = eq.jv[l] + eq.gv[l].cross(&c);
                    y.hinge_inertial_lin[l] += a3.dot(&wv.cross(&(-al * mp)));
                }
            }
        }
    }

    /// The air relative to a slice (free stream, induced inflow, the slice's own motion)
    /// and the section motion of section 3.2's sign conventions (U, w_n, alpha_dot,
    /// n_rotation, delta).
    fn airflow(&self, sl: &Slice, kin: &SliceKinematics) -> SliceAir {
        let p_ = self.p;
        let z = Vector3::z();
        let t_hat = kin.cmat * Vector3::y();
        let n_hat = kin.cmat * z;
        let v_ea = z.cross(&kin.p) + kin.p_dot;
        let lambda = self.u.lambda(sl.r, self.cos_psi, self.sin_psi);
        let v_air = self.v_air_in_plane - z * lambda;
        let wrel = v_air - v_ea;
        let w_sec = wrel - kin.a3 * wrel.dot(&kin.a3);
        let uu = -t_hat.dot(&wrel);
        let w_n = n_hat.dot(&wrel);
        let c_m = t_hat * (p_.a * p_.b);
        let v_mid = z.cross(&(kin.p + c_m)) + kin.p_dot + kin.omega.cross(&c_m);
        let n_dot = kin.w_abs.cross(&n_hat);
        let motion = SectionMotion {
            u: uu,
            w_n,
            alpha_dot: kin.a3.dot(&kin.omega),
            n_rotation: n_dot.dot(&(v_air - v_mid)),
            delta: if sl.on_flap { self.u.delta } else { [0.0; 3] },
        };
        SliceAir {
            t_hat,
            n_hat,
            v_air,
            v_ea,
            w_sec,
            c_m,
            n_dot,
            motion,
        }
    }

    /// RFA loads of a slice (section 4.2, eq. 10): lift along the normal to the relative
    /// wind, profile drag and pitching moment into Q and the root sums; no apparent
    /// mass, which the RFA's C1 carries.
    fn add_rfa_loads(
        &self,
        sl: &Slice,
        kin: &SliceKinematics,
        air: &SliceAir,
        rl: &RfaLoads,
        eq: &mut Equations,
        y: &mut RootSums,
    ) {
        let p_ = self.p;
        let uu = air.motion.u;
        let mut f = air.drag(p_);
        if uu > 0.0 {
            f += air.lift_direction() * rl.lift;
        }
        let mom = kin.a3 * rl.moment;
        eq.body.add_wrench(&(f * sl.w), &(mom * sl.w));
        if y.want && sl.on_flap {
            y.hinge_rfa += rl.hinge * sl.w;
        }
        y.tip_lift = rl.lift;
        if y.want {
            y.circulation.push(if uu > 0.0 {
                rl.lift_circulatory / (p_.aero.rho * uu)
            } else {
                0.0
            });
        }
    }

    /// Quasisteady loads of a slice (section 3.2, the paper's reverse-flow rule):
    /// circulatory and noncirculatory lift, drag and moment into Q and the root sums,
    /// the apparent mass into M; flap slices kept for the hinge moment.
    fn add_quasisteady_loads(
        &self,
        sl: &Slice,
        kin: &SliceKinematics,
        air: &SliceAir,
        eq: &mut Equations,
        y: &mut RootSums,
    ) {
        let p_ = self.p;
        let uu = air.motion.u;
        let loads = p_.aero.loads(&air.motion);
        if y.want {
            y.circulation.push(if loads.reverse {
                0.0
            } else {
                loads.lift_circulatory / (p_.aero.rho * uu)
            });
        }
        let mut f = air.drag(p_);
        // The normal's rotation lift acts at mid-chord, with the apparent mass it completes.
        let mut f_mid = Vector3::zeros();
        if !loads.reverse {
            let lift_dir = air.lift_direction();
            f += lift_dir * loads.lift_circulatory + air.n_hat * loads.lift_noncirculatory;
            f_mid = air.n_hat * loads.lift_rotation;
            self.add_apparent_mass(sl, kin, air, &loads, eq);
        }
        let mom = kin.a3 * loads.moment;
        let c_m = air.c_m;
        eq.body
            .add_wrench(&((f + f_mid) * sl.w), &((mom + c_m.cross(&f_mid)) * sl.w));
        if y.want && sl.on_flap {
            let (jv, gv) = (&eq.jv, &eq.gv);
            y.hinge_slices.push(HingeSlice {
                motion: air.motion,
                q: loads.q,
                w: sl.w,
                n_hat: air.n_hat,
                n_rotation: air.n_dot.dot(&(air.v_air - air.v_ea)),
                a_bias: kin.a_pb,
                j: jv.clone(),
                g: gv.clone(),
                a3: kin.a3,
                alpha_bias: kin.a3.dot(&kin.alpha_b),
            });
        }
        y.tip_lift = loads.lift_circulatory + loads.lift_noncirculatory + loads.lift_rotation;
    }

    /// The air's apparent mass pi rho b^2 of a slice as two point masses about
    /// mid-chord acting along the normal only: into M, Q and the root sums.
    fn add_apparent_mass(
        &self,
        sl: &Slice,
        kin: &SliceKinematics,
        air: &SliceAir,
        loads: &SectionLoads,
        eq: &mut Equations,
    ) {
        let n_hat = air.n_hat;
        for sgn in [-1.0, 1.0] {
            let c = air.c_m + air.t_hat * (sgn * self.d_am);
            let mj = 0.5 * loads.apparent_mass * sl.w;
            let acc = kin.a_pb + kin.al_b.cross(&c) + kin.w_abs.cross(&kin.w_abs.cross(&c));
            eq.body.add_normal_mass(&c, &acc, mj, &n_hat);
        }
    }

    /// Generalized elastic forces -dU/dq of the strain energy (module doc of `elastic`:
    /// bending in the pitched principal axes, Hodges-Dowell's (EI_z - EI_y) coupling,
    /// torsion with the optional tension-torsion term) into Q.
    fn add_strain_energy(&self, qf: &mut DVector<f64>) {
        let p_ = self.p;
        let (nw, nv) = (self.nw, self.nv);
        let q = self.q;
        let n = q.len();
        for sp_ in &p_.strain {
            let (mut w2, mut v2, mut ph, mut ph1) = (0.0, 0.0, 0.0, 0.0);
            for (k, ((d2, d1), qk)) in sp_.d2.iter().zip(&sp_.d1).zip(q).enumerate() {
                if k < nw {
                    w2 += d2 * qk;
                } else if k < nw + nv {
                    v2 += d2 * qk;
                } else {
                    ph += d2 * qk;
                    ph1 += d1 * qk;
                }
            }
            let th = self.u.theta[0] + p_.twist * (sp_.r - 0.75) + ph;
            let (s, c) = th.sin_cos();
            let kf = w2 * c - v2 * s;
            let kc = v2 * c + w2 * s;
            let du_w2 = sp_.ei_flap * kf * c + sp_.ei_lag * kc * s;
            let du_v2 = -sp_.ei_flap * kf * s + sp_.ei_lag * kc * c;
            let du_th =
                sp_.ei_flap * kf * (-w2 * s - v2 * c) + sp_.ei_lag * kc * (-v2 * s + w2 * c);
            let du_ph1 = sp_.gj * ph1 + sp_.tension_ka * (p_.twist + ph1);
            for k in 0..n {
                let g = if k < nw {
                    du_w2 * sp_.d2[k]
                } else if k < nw + nv {
                    du_v2 * sp_.d2[k]
                } else {
                    du_th * sp_.d2[k] + du_ph1 * sp_.d1[k]
                };
                qf[k] -= sp_.w * g;
            }
        }
    }

    /// Modal damping forces -C q_dot, C = diag(2 zeta omega M_kk), into Q.
    fn add_damping(&self, qf: &mut DVector<f64>) {
        for k in 0..self.qd.len() {
            qf[k] -= self.p.damping[k] * self.qd[k];
        }
    }

    /// The outputs once q_ddot is known: root force and moment, the flap hinge moment
    /// M_delta (aerodynamic + inertial) and the actuation power P = -M_delta delta_dot
    /// (eq. 20).
    fn write_outputs(&self, y: RootSums, qdd: &DVector<f64>, o: &mut BladeOutput) {
        let n = qdd.len();
        let mut force = y.f_root;
        let mut moment = y.m_root;
        let mut hinge_inertial = y.hinge_inertial_bias;
        for l in 0..n {
            force += y.f_lin[l] * qdd[l];
            moment += y.m_lin[l] * qdd[l];
            hinge_inertial += y.hinge_inertial_lin[l] * qdd[l];
        }
        let mut hinge_aero = y.hinge_rfa;
        for h in &y.hinge_slices {
            let (h_ddot, alpha_ddot) = h.accelerations(qdd);
            hinge_aero += self.p.aero.hinge_moment(&h.motion, h.q, h_ddot, alpha_ddot) * h.w;
        }
        let m_delta = hinge_aero + hinge_inertial;
        o.root_force = force;
        o.root_moment = moment;
        o.hinge_moment = m_delta;
        o.flap_power = -m_delta * self.u.delta[1];
        o.tip_lift = y.tip_lift;
        o.circulation = y.circulation;
    }
}

impl Foreshortening {
    /// Adds one bending family (its `m` modes from index `off`, A row-major m x m):
    /// u_F -= 1/2 q^T A q, u_F_dot -= q_dot^T A q, bias -= q_dot^T A q_dot.
    fn add_family(
        &mut self,
        a: &[f64],
        off: usize,
        m: usize,
        q: &[f64],
        qd: &[f64],
        aq: &mut [f64],
    ) {
        for j in 0..m {
            let mut s = 0.0;
            let mut sd = 0.0;
            for k in 0..m {
                s += a[j * m + k] * q[off + k];
                sd += a[j * m + k] * qd[off + k];
            }
            aq[off + j] = s;
            self.u -= 0.5 * q[off + j] * s;
            self.u_dot -= qd[off + j] * s;
            self.bias -= qd[off + j] * sd;
        }
    }
}

impl Equations {
    /// Zero M and Q for `n` modes, `bending` of them flap or lag.
    fn new(n: usize, bending: usize) -> Self {
        Equations {
            mm_upper: vec![0.0; n * n],
            qf: DVector::zeros(n),
            jv: vec![Vector3::zeros(); n],
            gv: vec![Vector3::zeros(); n],
            body: SliceBody::empty(),
            phi: vec![[0.0; 6]; n],
            k_phi: vec![[0.0; 6]; n],
            aq: vec![0.0; bending],
        }
    }

    /// Partial velocities of a slice per mode: J_k (elastic axis, through w, v and the
    /// foreshortening -A q) and G_k (rotation about the flap, lag and pitch axes
    /// `axes` = a1, a2, a3); `aq` must hold the slice's A q.
    fn set_partials(
        &mut self,
        sl: &Slice,
        nw: usize,
        nv: usize,
        r_pc: &Matrix3<f64>,
        axes: [Vector3<f64>; 3],
    ) {
        let [a1, a2, a3] = axes;
        for k in 0..self.jv.len() {
            if k < nw {
                self.jv[k] = r_pc * Vector3::new(-self.aq[k], 0.0, sl.val[k]);
                self.gv[k] = a1 * sl.slope[k];
            } else if k < nw + nv {
                self.jv[k] = r_pc * Vector3::new(-self.aq[k], sl.val[k], 0.0);
                self.gv[k] = a2 * (-sl.slope[k]);
            } else {
                self.jv[k] = Vector3::zeros();
                self.gv[k] = a3 * sl.val[k];
            }
        }
    }

    /// q_ddot from M q_ddot = Q (Cholesky: M is a mass matrix, symmetric positive
    /// definite; LU if rounding says otherwise, zero if singular).
    fn solve(&self) -> DVector<f64> {
        let n = self.qf.len();
        let m = DMatrix::from_fn(n, n, |r, c| self.mm_upper[r.min(c) * n + r.max(c)]);
        match m.clone().cholesky() {
            Some(ch) => ch.solve(&self.qf),
            None => m.lu().solve(&self.qf).unwrap_or_else(|| DVector::zeros(n)),
        }
    }

    /// Projects the slice's bodies and loads on the modes, M += Phi^T K Phi and
    /// Q += Phi^T F, adds them to the root sums (`p`: the slice's elastic axis), and
    /// empties the slice for the next.
    fn finish_slice(&mut self, p: &Vector3<f64>, y: &mut RootSums) {
        let n = self.jv.len();
        let body = std::mem::replace(&mut self.body, SliceBody::empty());
        // K is symmetric: its columns are its rows.
        let kc: &[[f64; 6]; 6] = &body.k.data.0;
        for k in 0..n {
            let (j, g) = (self.jv[k], self.gv[k]);
            let phi = [j.x, j.y, j.z, g.x, g.y, g.z];
            let mut kp = [0.0; 6];
            for (col, pc) in kc.iter().zip(phi) {
                for (kpr, kcr) in kp.iter_mut().zip(col) {
                    *kpr += kcr * pc;
                }
            }
            self.phi[k] = phi;
            self.k_phi[k] = kp;
        }
        let w: [f64; 6] = body.wrench.into();
        for k in 0..n {
            let phi = self.phi[k];
            self.qf[k] += dot6(&phi, &w);
            let row = &mut self.mm_upper[k * n..(k + 1) * n];
            for (m, kp) in row.iter_mut().zip(&self.k_phi).skip(k) {
                *m += dot6(&phi, kp);
            }
        }
        if y.want {
            let f = Vector3::new(w[0], w[1], w[2]);
            let m = Vector3::new(w[3], w[4], w[5]);
            y.f_root += f;
            y.m_root += p.cross(&f) + m;
            for l in 0..n {
                // The d'Alembert wrench per unit q_ddot_l is -K Phi_l.
                let kp = &self.k_phi[l];
                let fl = -Vector3::new(kp[0], kp[1], kp[2]);
                let ml = -Vector3::new(kp[3], kp[4], kp[5]);
                y.f_lin[l] += fl;
                y.m_lin[l] += p.cross(&fl) + ml;
            }
        }
    }
}

impl SliceBody {
    fn empty() -> Self {
        SliceBody {
            k: Matrix6::zeros(),
            wrench: Vector6::zeros(),
        }
    }

    /// Adds a force `f` at the elastic axis and a moment `m`.
    fn add_wrench(&mut self, f: &Vector3<f64>, m: &Vector3<f64>) {
        self.wrench += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }

    /// Adds a rigid section of mass `m`, first moment `s` and inertia tensor `j` about
    /// the elastic axis: K = [m I, -[s x]; [s x], J].
    fn add_section(&mut self, m: f64, s: &Vector3<f64>, j: &Matrix3<f64>) {
        let sx = s.cross_matrix();
        let mut tt = self.k.fixed_view_mut::<3, 3>(0, 0);
        tt[(0, 0)] += m;
        tt[(1, 1)] += m;
        tt[(2, 2)] += m;
        self.k.fixed_view_mut::<3, 3>(0, 3).add_assign(-sx);
        self.k.fixed_view_mut::<3, 3>(3, 0).add_assign(sx);
        self.k.fixed_view_mut::<3, 3>(3, 3).add_assign(j);
    }

    /// Adds a point mass `mass` at offset `c` from the elastic axis, of bias
    /// acceleration `acc_b`: its d'Alembert force -m a at c, and K = m [I, -[c x];
    /// [c x], -[c x]^2].
    fn add_point_mass(&mut self, c: &Vector3<f64>, acc_b: &Vector3<f64>, mass: f64) {
        let f = -acc_b * mass;
        self.add_wrench(&f, &c.cross(&f));
        let cx = c.cross_matrix();
        let mut tt = self.k.fixed_view_mut::<3, 3>(0, 0);
        tt[(0, 0)] += mass;
        tt[(1, 1)] += mass;
        tt[(2, 2)] += mass;
        self.k.fixed_view_mut::<3, 3>(0, 3).add_assign(-cx * mass);
        self.k.fixed_view_mut::<3, 3>(3, 0).add_assign(cx * mass);
        self.k
            .fixed_view_mut::<3, 3>(3, 3)
            .add_assign(-(cx * cx) * mass);
    }

    /// Adds a point mass `mass` at offset `c` that moves with the slice along the unit
    /// normal `n` only (the air's apparent mass): force -m (n . a) n at c, and
    /// K = m g g^T with g = [n; c x n].
    fn add_normal_mass(
        &mut self,
        c: &Vector3<f64>,
        acc_b: &Vector3<f64>,
        mass: f64,
        n: &Vector3<f64>,
    ) {
        let f = -n * (mass * n.dot(acc_b));
        self.add_wrench(&f, &c.cross(&f));
        let cn = c.cross(n);
        let g = Vector6::new(n.x, n.y, n.z, cn.x, cn.y, cn.z);
        self.k += g * g.transpose() * mass;
    }
}

/// a . b of two 6-vectors.
fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

impl RootSums {
    /// Empty sums for `n` modes; the vectors stay unallocated unless `want`.
    fn new(n: usize, want: bool) -> Self {
        let m = if want { n } else { 0 };
        RootSums {
            want,
            f_root: Vector3::zeros(),
            m_root: Vector3::zeros(),
            f_lin: vec![Vector3::zeros(); m],
            m_lin: vec![Vector3::zeros(); m],
            hinge_inertial_bias: 0.0,
            hinge_inertial_lin: vec![0.0; m],
            hinge_slices: Vec::new(),
            hinge_rfa: 0.0,
            tip_lift: 0.0,
            circulation: Vec::new(),
        }
    }
}

impl SliceAir {
    /// Profile drag per unit span along the in-plane relative wind, rho b C_d0 |w| w.
    fn drag(&self, p: &ElasticBlade) -> Vector3<f64> {
        profile_drag(self.w_sec, p.aero.drag_factor())
    }

    /// Direction of the circulatory lift.
    fn lift_direction(&self) -> Vector3<f64> {
        lift_direction(self.n_hat, self.t_hat, self.motion.u, self.motion.w_n)
    }
}

impl HingeSlice {
    /// Theodorsen's h_ddot = d(w_n)/dt - U alpha_dot and the pitch acceleration
    /// alpha_ddot of the slice, given q_ddot.
    fn accelerations(&self, qdd: &DVector<f64>) -> (f64, f64) {
        let mut a_ea = self.a_bias;
        let mut alpha = Vector3::zeros();
        for l in 0..qdd.len() {
            a_ea += self.j[l] * qdd[l];
            alpha += self.g[l] * qdd[l];
        }
        let h_ddot =
            self.n_rotation - self.n_hat.dot(&a_ea) - self.motion.u * self.motion.alpha_dot;
        let alpha_ddot = self.a3.dot(&alpha) + self.alpha_bias;
        (h_ddot, alpha_ddot)
    }
}

//! The rotor_sim node's parameters: declarations (names, types, defaults, ranges,
//! sources) and their conversion into the model's configuration. Nested keys of the
//! params file map to these dotted names (DESIGN.md section 5).

use acf_common::{ParamDecl, ParamError, Resolved};
use rotor_sim::config::{AeroModel, BladeModel, InflowModel, RotorConfig, SolverMethod};
use rotor_sim::flap::FlapHarmonics;
use rotor_sim::scaling::Scaling;

/// Run-level settings of the simulator node.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// Stop after this many revolutions whatever happens.
    pub max_revolutions: u64,
    /// Open-loop flap schedule used when no controller commands the flap.
    pub open_loop_flap: FlapHarmonics,
    /// Wait for a FlapCommand before every revolution (closed loop).
    pub lockstep: bool,
    /// Seconds to wait for a FlapCommand before stopping the run.
    pub lockstep_timeout_s: f64,
    /// Stop after the controller answers with mode "hold" (converged or out of steps).
    pub stop_on_hold: bool,
    /// Publish the per-step live view (rotor/state, rotor/hub_wrench, /clock).
    pub publish_state: bool,
    /// Publish the live view every this many steps.
    pub state_decimation: usize,
    /// Pace revolutions at real time (hardware in the loop) instead of as fast as possible.
    pub realtime: bool,
}

/// Every parameter rotor_sim reads, with Table 1 defaults.
pub fn declarations() -> Vec<ParamDecl> {
    let d = RotorConfig::default();
    let (r, f, fl, t) = (&d.rotor, &d.flap, &d.flight, &d.tail_rotor);
    let w = &d.wake;
    vec![
        ParamDecl::integer("rotor.blades", r.blades as i64, "number of blades n_b (Table 1: 4)").int_range(1, 8),
        ParamDecl::double("rotor.lock_number", r.lock_number, "Lock number gamma (Table 1: 5.5)").range(0.5, 30.0),
        ParamDecl::double("rotor.solidity", r.solidity, "solidity sigma (Table 1: 0.07)").range(0.005, 0.5),
        ParamDecl::double("rotor.chord", r.chord, "blade chord c_b/R (Table 1: 0.055)").range(0.005, 0.3),
        ParamDecl::double("rotor.lift_slope", r.lift_slope, "lift-curve slope a, 1/rad (Table 1: 2 pi)").range(1.0, 8.0),
        ParamDecl::double("rotor.cd0", r.cd0, "profile drag coefficient C_d0 (Table 1: 0.01)").range(0.0, 0.1),
        ParamDecl::double("rotor.ei_flap", r.ei_flap, "flap stiffness EI_y/(m Omega^2 R^4) (Table 1: 0.0106)")
            .range(1e-5, 1.0),
        ParamDecl::double("rotor.ei_lag", r.ei_lag, "lag stiffness EI_z/(m Omega^2 R^4) (Table 1: 0.0301)")
            .range(1e-5, 1.0),
        ParamDecl::double("rotor.gj", r.gj, "torsional stiffness GJ/(m Omega^2 R^4) (Table 1: 0.001473)")
            .range(1e-6, 1.0),
        ParamDecl::double("rotor.km1", r.km1, "mass radius of gyration k_m1/R (Table 1: 0.0)").range(0.0, 0.1),
        ParamDecl::double("rotor.km2", r.km2, "mass radius of gyration k_m2/R (Table 1: 0.02)").range(0.0, 0.1),
        ParamDecl::double("rotor.ka_over_km_sq", r.ka_over_km_sq, "(k_A/k_m)^2 (Table 1: 2.0415)").range(0.0, 10.0),
        ParamDecl::double("rotor.precone_deg", r.precone.to_degrees(), "precone beta_p, deg (Table 1: 0)")
            .range(-10.0, 10.0),
        ParamDecl::double("rotor.twist_deg", r.twist.to_degrees(), "linear twist, deg per R (Table 1: none)")
            .range(-30.0, 30.0),
        ParamDecl::double(
            "rotor.cg_offset",
            r.cg_offset,
            "c.g. offset x_I/c ahead of the elastic axis (not in Table 1; 0 assumed: c.g. on the elastic axis)",
        )
        .range(-0.5, 0.5),
        ParamDecl::double(
            "rotor.ac_offset",
            r.ac_offset,
            "aerodynamic-centre offset x_A/c ahead of the elastic axis (not in Table 1; 0: elastic axis at c/4)",
        )
        .range(-0.25, 0.25),
        ParamDecl::string("blade.model", "rigid", "blade structural model: rigid (hinged, matched) or elastic (hingeless, Galerkin modes)")
            .one_of(&["rigid", "elastic"]),
        ParamDecl::double("blade.hub_offset", 0.0, "elastic blade: hub offset e/R where the blade is clamped (Table 1: L_b = 1, so 0; Table 2: 0.106)")
            .range(0.0, 0.49),
        ParamDecl::integer("blade.modes.flap", 3, "elastic blade: flap modes in the Galerkin basis (paper section 4.3: 3)").int_range(0, 9),
        ParamDecl::integer("blade.modes.lag", 2, "elastic blade: lag modes (paper section 4.3: 2)").int_range(0, 9),
        ParamDecl::integer("blade.modes.torsion", 2, "elastic blade: torsion modes (paper section 4.3: 2)").int_range(0, 9),
        ParamDecl::string("blade.mode_basis", "galerkin", "elastic blade: rotating modes from galerkin (Rayleigh-Ritz) or fem (beam finite elements, paper section 3.1)")
            .one_of(&["galerkin", "fem"]),
        ParamDecl::bool(
            "blade.tension_torsion",
            false,
            "elastic blade: include the tension-torsion term T k_A^2 phi' (off: Table 1's 3.18/rev torsion frequency is reproduced without it)",
        ),
        ParamDecl::double_array("blade.sections.r", &[], "elastic blade: radial stations r/R of the spanwise property table (empty: uniform blade)"),
        ParamDecl::double_array("blade.sections.mass", &[], "elastic blade: mass per length / m at blade.sections.r (empty: 1)"),
        ParamDecl::double_array("blade.sections.ei_flap", &[], "elastic blade: EI_y/(m Omega^2 R^4) at blade.sections.r (empty: rotor.ei_flap)"),
        ParamDecl::double_array("blade.sections.ei_lag", &[], "elastic blade: EI_z/(m Omega^2 R^4) at blade.sections.r (empty: rotor.ei_lag)"),
        ParamDecl::double_array("blade.sections.gj", &[], "elastic blade: GJ/(m Omega^2 R^4) at blade.sections.r (empty: rotor.gj)"),
        ParamDecl::double_array(
            "blade.target_frequencies",
            &[],
            "elastic blade: first flap, lag and torsion frequencies per rev to find EI_y, EI_z, GJ from (empty: use the stiffnesses)",
        )
        .array_len(0, 3)
        .check("empty or 3 values", |v| match v.array_len() {
            Some(0) | Some(3) => Ok(()),
            Some(n) => Err(format!("has {n} values; give none or flap, lag and torsion")),
            None => Ok(()),
        }),
        ParamDecl::double_array("blade.per_blade.stiffness_scale", &[], "elastic blade: factor on EI_y, EI_z, GJ per blade (empty: all 1)"),
        ParamDecl::double_array("blade.per_blade.mass_scale", &[], "elastic blade: factor on the mass per length per blade (empty: all 1)"),
        ParamDecl::double_array("blade.damping_ratio", &r.damping, "structural damping ratios of the flap, lag and torsion hinge modes")
            .array_len(3, 3)
            .check("ratios from 0 to 1", |v| match v {
                acf_common::ParamValue::DoubleArray(a) if a.iter().all(|x| (0.0..=1.0).contains(x)) => Ok(()),
                _ => Err("each damping ratio must be between 0 and 1".into()),
            }),
        ParamDecl::string("aero.model", "quasisteady", "aerodynamic model: quasisteady (Theodorsen, C(k) = 1) or rfa (unsteady compressible, eqs. 7-10)")
            .one_of(&["quasisteady", "rfa"]),
        ParamDecl::integer("aero.rfa.lags", 4, "RFA: lag terms n_L of eq. 8 (Roger's approximation)").int_range(1, 8),
        ParamDecl::integer("aero.rfa.panels", 30, "RFA: doublet-lattice panels on the chord (Richardson with twice as many)")
            .int_range(10, 400),
        ParamDecl::double_array("aero.rfa.machs", &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], "RFA: Mach numbers of the fit (the matrices interpolate between them)")
            .array_len(2, 20)
            .check("increasing, in [0, 0.9]", |v| match v {
                acf_common::ParamValue::DoubleArray(a)
                    if a.iter().all(|m| (0.0..=0.9).contains(m)) && a.windows(2).all(|w| w[1] > w[0]) =>
                {
                    Ok(())
                }
                _ => Err("Mach numbers must increase and lie in [0, 0.9]".into()),
            }),
        ParamDecl::double("aero.rfa.k_max", 2.0, "RFA: largest reduced frequency k = omega b / U of the data").range(0.2, 10.0),
        ParamDecl::double(
            "aero.rfa.max_harmonic",
            10.0,
            "RFA: highest harmonic per rev held at every Mach number: fitted range k <= n (b/R) M_tip / M",
        )
        .range(1.0, 100.0),
        ParamDecl::double("aero.flap_correction", f.correction, "flap correction factor C_f (Table 1: 0.6)")
            .range(0.0, 1.0),
        ParamDecl::double("flap.center", f.center, "flap midpoint x_cs/R (Table 1: 0.75)").range(0.05, 0.99),
        ParamDecl::double("flap.span", f.span, "flap length L_cs/R (Table 1: 0.12)").range(0.001, 0.9),
        ParamDecl::double("flap.chord_ratio", f.chord_ratio, "flap chord c_cs/c_b (Table 1: 0.25)").range(0.01, 0.6),
        ParamDecl::double(
            "flap.mass_ratio",
            f.mass_ratio,
            "flap mass per length / m (assumed: the aft 25% of the section is ~10% of its area, built at about half the blade's mean density)",
        )
        .range(0.0, 1.0),
        ParamDecl::integer("flap.blend_steps", f.blend_steps as i64, "azimuth steps over which a change of flap harmonics is blended")
            .int_range(0, 360),
        ParamDecl::integer_array("flap.harmonics", &[2, 3, 4, 5], "open-loop flap harmonics n, per rev"),
        ParamDecl::double_array("flap.cos_deg", &[0.0, 0.0, 0.0, 0.0], "open-loop flap cosine amplitudes, deg"),
        ParamDecl::double_array("flap.sin_deg", &[0.0, 0.0, 0.0, 0.0], "open-loop flap sine amplitudes, deg"),
        ParamDecl::double("flight.advance_ratio", fl.advance_ratio, "advance ratio mu").range(0.0, 0.5),
        ParamDecl::double("flight.weight_coefficient", fl.weight_coefficient, "weight coefficient C_W (Table 1: 0.00515)")
            .range(0.0, 0.03),
        ParamDecl::double("flight.x_fc", fl.x_fc, "fuselage c.g. aft of the hub X_FC/R (Table 1: 0)").range(-2.0, 2.0),
        ParamDecl::double("flight.z_fc", fl.z_fc, "fuselage c.g. below the hub Z_FC/R (Table 1: 0.5)").range(-2.0, 2.0),
        ParamDecl::double("flight.x_fa", fl.x_fa, "fuselage aerodynamic centre aft of the hub X_FA/R (Table 1: 0)")
            .range(-2.0, 2.0),
        ParamDecl::double("flight.z_fa", fl.z_fa, "fuselage aerodynamic centre below the hub Z_FA/R (Table 1: 0.25)")
            .range(-2.0, 2.0),
        ParamDecl::double(
            "flight.flat_plate_area",
            fl.flat_plate_area,
            "fuselage flat-plate drag area f/(pi R^2) (not in Table 1; 0.01 assumed, a clean-helicopter value)",
        )
        .range(0.0, 0.2),
        ParamDecl::double("tail_rotor.radius", t.radius, "tail-rotor radius R_t/R (Bo105: 0.95 m / 4.91 m, Padfield 2007)")
            .range(0.01, 1.0),
        ParamDecl::double("tail_rotor.tip_speed", t.tip_speed, "tail-rotor tip speed / Omega R (Bo105: ~1)").range(0.1, 2.0),
        ParamDecl::double("tail_rotor.solidity", t.solidity, "tail-rotor solidity (Bo105: 0.12, Padfield 2007)").range(0.01, 0.5),
        ParamDecl::double("tail_rotor.lift_slope", t.lift_slope, "tail-rotor lift-curve slope, 1/rad").range(1.0, 8.0),
        ParamDecl::double("tail_rotor.x", t.x, "tail-rotor hub aft of the main hub x_t/R (Bo105: 6.0 m / 4.91 m)").range(0.1, 5.0),
        ParamDecl::double("tail_rotor.z", t.z, "tail-rotor hub below the main hub z_t/R").range(-2.0, 2.0),
        ParamDecl::string("inflow.model", "uniform", "inflow model: uniform (Glauert), linear (Drees) or free_wake (paper section 2)")
            .one_of(&["uniform", "linear", "free_wake"]),
        ParamDecl::double("inflow.wake.step_deg", 360.0 / w.steps as f64, "free wake: azimuth and age step, deg (divides 360 and the solver step)")
            .range(0.5, 15.0)
            .check("a divisor of 360", |v| match v {
                acf_common::ParamValue::Double(d) if ((360.0 / d) - (360.0 / d).round()).abs() > 1e-9 => {
                    Err(format!("{d} deg does not divide 360"))
                }
                _ => Ok(()),
            }),
        ParamDecl::double("inflow.wake.turns", w.turns, "free wake: tip-vortex length, revolutions of age (truncated beyond)")
            .range(0.25, 20.0),
        ParamDecl::double("inflow.wake.far_turns", w.far_turns, "free wake: far wake beyond the free turns, revolutions of age: the last free turn repeated, moved on by its own convection and descent (0: none, the wake truncated)")
            .range(0.0, 20.0),
        ParamDecl::integer("inflow.wake.far_segment_steps", w.far_stride as i64, "free wake: wake steps per straight segment of the far wake")
            .int_range(1, 36),
        ParamDecl::double("inflow.wake.blend_deg", w.blend.to_degrees(), "free wake: azimuth over which the blades pass from the inflow before a wake update to the new one, deg (time domain; 0: at once)")
            .range(0.0, 180.0),
        ParamDecl::integer("inflow.wake.near_wake_steps", w.near_wake_steps as i64, "free wake: near-wake steps K_NW behind the blade")
            .int_range(0, 36),
        ParamDecl::double("inflow.wake.tip_core_chords", w.tip_core / r.chord, "free wake: initial tip-vortex core radius r_c0, blade chords")
            .range(0.005, 2.0),
        ParamDecl::double("inflow.wake.near_wake_core_chords", w.near_core / r.chord, "free wake: core radius of the near-wake trailers and bound vortices, blade chords (about a third of a radial panel: the sheet's lines stay lifting-line trailers, so the tip keeps its tip loss)")
            .range(0.01, 10.0),
        ParamDecl::string("inflow.wake.core_model", "vatistas", "free wake: viscous core, vatistas (n = 2) or scully")
            .one_of(&["vatistas", "scully"]),
        ParamDecl::double("inflow.wake.kinematic_viscosity_m2_s", 1.46e-5, "free wake: air kinematic viscosity of Squire's core growth, m^2/s (ISA sea level; 0: cores do not grow)")
            .range(0.0, 1e-3),
        ParamDecl::integer("inflow.wake.radial_panels", w.radial_panels as i64, "free wake: equal radial panels of circulation and inflow")
            .int_range(2, 40),
        ParamDecl::integer("inflow.wake.inboard_trailers", w.inboard_trailers as i64, "free wake: lines of the inboard far wake beyond K_NW (the near wake's vorticity, lumped radially)")
            .int_range(1, 41),
        ParamDecl::integer("inflow.wake.chord_points", w.chord_points as i64, "free wake: chordwise points of the thin-airfoil average of the blade inflow")
            .int_range(1, 16),
        ParamDecl::integer("inflow.wake.panel_points", w.panel_points as i64, "free wake: spanwise points per radial panel of the blade-inflow average")
            .int_range(1, 16),
        ParamDecl::double("inflow.wake.relaxation", w.relaxation, "free wake: geometry relaxation factor per update")
            .range(0.05, 1.0),
        ParamDecl::double("inflow.wake.circulation_tol", w.circulation_tol, "free wake: eq. 6 tolerance epsilon on the RMS change of peak bound circulation, Omega R^2")
            .range(1e-10, 0.1),
        ParamDecl::integer("inflow.wake.max_geometry_updates", w.max_geometry_updates as i64, "free wake: most geometry relaxation sweeps before the geometry is held (0: prescribed initial wake)")
            .int_range(0, 1000),
        ParamDecl::double("inflow.wake.regeometry_tol", w.regeometry_tol, "free wake: RMS change of peak bound circulation since the last sweep that restarts the sweeps, Omega R^2")
            .range(1e-8, 1.0),
        ParamDecl::double("inflow.wake.geometry_tol", w.geometry_tol, "free wake: RMS node movement per update below which the geometry is settled, R")
            .range(1e-8, 0.1),
        ParamDecl::integer("inflow.wake.threads", w.threads as i64, "free wake: worker threads of the Biot-Savart sums (0: one per core; results are bit-identical for any count)")
            .int_range(0, 256),
        ParamDecl::double("inflow.relaxation", d.solver.inflow_relaxation, "relaxation of the inflow update per revolution")
            .range(0.05, 1.0),
        ParamDecl::string("trim.mode", "propulsive", "trim: propulsive (eq. 4 unknowns), wind_tunnel (shaft angle set, thrust and zero hub moments, then held) or none (controls held)")
            .one_of(&["propulsive", "wind_tunnel", "none"]),
        ParamDecl::double("trim.shaft_angle_deg", 0.0, "wind_tunnel trim: shaft angle alpha_s, deg, positive nose down (forward tilt)")
            .range(-20.0, 20.0),
        ParamDecl::double("trim.thrust_coefficient", 0.0, "wind_tunnel trim: thrust coefficient target C_T = T / (rho pi R^2 (Omega R)^2); 0: C_W")
            .range(0.0, 0.05),
        ParamDecl::double("trim.tolerance", d.trim.tolerance, "trim residual tolerance, relative to W and W R")
            .range(1e-10, 1e-1),
        ParamDecl::double("trim.jacobian_step_deg", d.trim.jacobian_step.to_degrees(), "finite-difference step of the trim Jacobian, deg")
            .range(1e-4, 2.0),
        ParamDecl::double("trim.max_update_deg", d.trim.max_update.to_degrees(), "largest trim change per revolution, deg")
            .range(0.01, 20.0),
        ParamDecl::double_array(
            "trim.initial_deg",
            &[],
            "initial trim [alpha_R, theta_0, theta_1c, theta_1s, theta_p, phi_R], deg (empty: estimate)",
        )
        .array_len(0, 6)
        .check("empty or 6 values", |v| match v.array_len() {
            Some(0) | Some(6) => Ok(()),
            Some(n) => Err(format!("has {n} values; give none or all 6")),
            None => Ok(()),
        }),
        ParamDecl::integer("solver.steps_per_rev", d.solver.steps_per_rev as i64, "azimuth steps per revolution (1 deg or finer)")
            .int_range(360, 7200),
        ParamDecl::bool("solver.periodic_shooting", true, "chord-Newton correction towards the periodic response at revolution boundaries"),
        ParamDecl::string(
            "solver.method",
            "time_domain",
            "blade response per revolution: time_domain (RK4 with periodic shooting, paper section 4.3) or harmonic_balance (the periodic response by Fourier collocation, section 3.3; quasisteady aerodynamics, any inflow model; a new flap command is taken at the revolution boundary without flap.blend_steps)",
        )
        .one_of(&["time_domain", "harmonic_balance"]),
        ParamDecl::integer(
            "solver.hb_harmonics",
            d.solver.hb_harmonics as i64,
            "harmonic balance: harmonics H per rev of each blade's response (2H + 1 collocation azimuths)",
        )
        .int_range(2, 64),
        ParamDecl::integer("solver.span_points", d.solver.span_points as i64, "Gauss points per spanwise panel").int_range(1, 16),
        ParamDecl::integer_array("solver.span_panels", &[3, 1, 2], "panels inboard of, on and outboard of the flap")
            .array_len(3, 3),
        ParamDecl::double(
            "measurement.hub_noise",
            0.0,
            "std dev of white noise on each hub-load sample the analyser sees, fraction of W (forces) and W R (moments); 0: exact",
        )
        .range(0.0, 1.0),
        ParamDecl::integer("measurement.seed", 1, "seed of the measurement noise (with the revolution number it fixes every sample)")
            .int_range(0, i64::MAX),
        ParamDecl::integer("run.max_revolutions", 400, "stop after this many revolutions").int_range(1, 100_000),
        ParamDecl::bool("lockstep.enabled", true, "wait for a FlapCommand before every revolution (false: open loop, flap.* schedule)"),
        ParamDecl::double("lockstep.timeout_s", 30.0, "seconds to wait for a FlapCommand before stopping the run").range(0.1, 86_400.0),
        ParamDecl::bool("lockstep.stop_on_hold", true, "stop after the controller answers with mode hold"),
        ParamDecl::bool("live.publish_state", true, "publish rotor/state, rotor/hub_wrench and /clock per step"),
        ParamDecl::integer("live.decimation", 1, "publish the live view every this many steps").int_range(1, 3600),
        ParamDecl::bool("run.realtime", false, "pace revolutions at real time (free-running, for hardware in the loop)"),
        ParamDecl::double("scaling.radius_m", 4.91, "rotor radius R, m (Bo105, Padfield 2007 Table 4.1)").range(0.1, 50.0),
        ParamDecl::double("scaling.rotor_speed_rad_s", 44.4, "rotor speed Omega, rad/s (Bo105, Padfield 2007 Table 4.1)")
            .range(1.0, 500.0),
        ParamDecl::double("scaling.air_density_kg_m3", 1.225, "air density, kg/m^3 (ISA sea level)").range(0.1, 2.0),
        ParamDecl::double("scaling.speed_of_sound_m_s", 340.3, "speed of sound, m/s (ISA sea level)").range(100.0, 500.0),
        ParamDecl::double(
            "scaling.blade_mass_per_length_kg_m",
            0.0,
            "blade mass per length m, kg/m (0: from the Lock number, m = 3 rho a c / gamma)",
        )
        .range(0.0, 1000.0),
    ]
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// The model's configuration, SI scaling and run settings from resolved parameters.
pub fn from_resolved(p: &Resolved) -> Result<(RotorConfig, Scaling, RunSettings), ParamError> {
    let mut c = RotorConfig {
        blade_model: if p.str("blade.model")? == "elastic" {
            BladeModel::Elastic
        } else {
            BladeModel::Rigid
        },
        ..Default::default()
    };
    let el = &mut c.elastic;
    el.hub_offset = p.f64("blade.hub_offset")?;
    el.modes = [
        p.usize("blade.modes.flap")?,
        p.usize("blade.modes.lag")?,
        p.usize("blade.modes.torsion")?,
    ];
    el.tension_torsion = p.bool("blade.tension_torsion")?;
    el.mode_basis = if p.str("blade.mode_basis")? == "fem" {
        rotor_sim::config::ModeBasis::Fem
    } else {
        rotor_sim::config::ModeBasis::Galerkin
    };
    el.sections = rotor_sim::structure::sections::SectionTable {
        r: p.f64_array("blade.sections.r")?.to_vec(),
        mass: p.f64_array("blade.sections.mass")?.to_vec(),
        ei_flap: p.f64_array("blade.sections.ei_flap")?.to_vec(),
        ei_lag: p.f64_array("blade.sections.ei_lag")?.to_vec(),
        gj: p.f64_array("blade.sections.gj")?.to_vec(),
    };
    let tf = p.f64_array("blade.target_frequencies")?;
    el.target_frequencies = if tf.len() == 3 {
        Some([tf[0], tf[1], tf[2]])
    } else {
        None
    };
    el.per_blade_stiffness = p.f64_array("blade.per_blade.stiffness_scale")?.to_vec();
    el.per_blade_mass = p.f64_array("blade.per_blade.mass_scale")?.to_vec();
    c.aero_model = if p.str("aero.model")? == "rfa" {
        AeroModel::Rfa
    } else {
        AeroModel::Quasisteady
    };
    c.inflow_model = match p.str("inflow.model")? {
        "linear" => InflowModel::Linear,
        "free_wake" => InflowModel::FreeWake,
        _ => InflowModel::Uniform,
    };
    let r = &mut c.rotor;
    r.blades = p.usize("rotor.blades")?;
    r.lock_number = p.f64("rotor.lock_number")?;
    r.solidity = p.f64("rotor.solidity")?;
    r.chord = p.f64("rotor.chord")?;
    r.lift_slope = p.f64("rotor.lift_slope")?;
    r.cd0 = p.f64("rotor.cd0")?;
    r.ei_flap = p.f64("rotor.ei_flap")?;
    r.ei_lag = p.f64("rotor.ei_lag")?;
    r.gj = p.f64("rotor.gj")?;
    r.km1 = p.f64("rotor.km1")?;
    r.km2 = p.f64("rotor.km2")?;
    r.ka_over_km_sq = p.f64("rotor.ka_over_km_sq")?;
    r.precone = deg(p.f64("rotor.precone_deg")?);
    r.twist = deg(p.f64("rotor.twist_deg")?);
    r.cg_offset = p.f64("rotor.cg_offset")?;
    r.ac_offset = p.f64("rotor.ac_offset")?;
    let dr = p.f64_array("blade.damping_ratio")?;
    r.damping = [dr[0], dr[1], dr[2]];
    let solidity_check = r.blades as f64 * r.chord / std::f64::consts::PI;
    if (solidity_check - r.solidity).abs() > 0.02 * r.solidity {
        return Err(ParamError::new(format!(
            "solidity {} disagrees with n_b c/(pi R) = {:.5} from rotor.blades and rotor.chord",
            r.solidity, solidity_check
        ))
        .with_key("rotor.solidity"));
    }
    let f = &mut c.flap;
    f.correction = p.f64("aero.flap_correction")?;
    f.center = p.f64("flap.center")?;
    f.span = p.f64("flap.span")?;
    f.chord_ratio = p.f64("flap.chord_ratio")?;
    f.mass_ratio = p.f64("flap.mass_ratio")?;
    f.blend_steps = p.usize("flap.blend_steps")?;
    let harmonics: Vec<u32> = p
        .i64_array("flap.harmonics")?
        .iter()
        .map(|h| (*h).clamp(0, 1000) as u32)
        .collect();
    let cos: Vec<f64> = p
        .f64_array("flap.cos_deg")?
        .iter()
        .map(|v| deg(*v))
        .collect();
    let sin: Vec<f64> = p
        .f64_array("flap.sin_deg")?
        .iter()
        .map(|v| deg(*v))
        .collect();
    if cos.len() != harmonics.len() || sin.len() != harmonics.len() {
        return Err(ParamError::new(format!(
            "flap.cos_deg ({}) and flap.sin_deg ({}) need one value per flap.harmonics entry ({})",
            cos.len(),
            sin.len(),
            harmonics.len()
        ))
        .with_key("flap.cos_deg"));
    }
    let fl = &mut c.flight;
    fl.advance_ratio = p.f64("flight.advance_ratio")?;
    fl.weight_coefficient = p.f64("flight.weight_coefficient")?;
    fl.x_fc = p.f64("flight.x_fc")?;
    fl.z_fc = p.f64("flight.z_fc")?;
    fl.x_fa = p.f64("flight.x_fa")?;
    fl.z_fa = p.f64("flight.z_fa")?;
    fl.flat_plate_area = p.f64("flight.flat_plate_area")?;
    let t = &mut c.tail_rotor;
    t.radius = p.f64("tail_rotor.radius")?;
    t.tip_speed = p.f64("tail_rotor.tip_speed")?;
    t.solidity = p.f64("tail_rotor.solidity")?;
    t.lift_slope = p.f64("tail_rotor.lift_slope")?;
    t.x = p.f64("tail_rotor.x")?;
    t.z = p.f64("tail_rotor.z")?;
    c.solver.inflow_relaxation = p.f64("inflow.relaxation")?;
    c.solver.steps_per_rev = p.usize("solver.steps_per_rev")?;
    c.solver.periodic_shooting = p.bool("solver.periodic_shooting")?;
    c.solver.method = if p.str("solver.method")? == "harmonic_balance" {
        SolverMethod::HarmonicBalance
    } else {
        SolverMethod::TimeDomain
    };
    c.solver.hb_harmonics = p.usize("solver.hb_harmonics")?;
    c.solver.span_points = p.usize("solver.span_points")?;
    let panels = p.i64_array("solver.span_panels")?;
    c.solver.span_panels = [
        panels[0].max(1) as usize,
        panels[1].max(1) as usize,
        panels[2].max(1) as usize,
    ];
    c.rfa = rotor_sim::config::RfaSettings {
        lags: p.usize("aero.rfa.lags")?,
        panels: p.usize("aero.rfa.panels")?,
        machs: p.f64_array("aero.rfa.machs")?.to_vec(),
        k_max: p.f64("aero.rfa.k_max")?,
        max_harmonic: p.f64("aero.rfa.max_harmonic")?,
        // Set from the scaling block below.
        tip_mach: 0.0,
    };
    c.sensors.hub_noise = p.f64("measurement.hub_noise")?;
    c.sensors.seed = p.i64("measurement.seed")?.max(0) as u64;
    c.trim.tolerance = p.f64("trim.tolerance")?;
    c.trim.jacobian_step = deg(p.f64("trim.jacobian_step_deg")?);
    c.trim.max_update = deg(p.f64("trim.max_update_deg")?);
    c.trim.held = p.str("trim.mode")? == "none";
    if p.str("trim.mode")? == "wind_tunnel" {
        let ct = p.f64("trim.thrust_coefficient")?;
        c.trim.wind_tunnel = Some(rotor_sim::config::WindTunnel {
            shaft_angle: deg(p.f64("trim.shaft_angle_deg")?),
            thrust_coefficient: if ct > 0.0 {
                ct
            } else {
                p.f64("flight.weight_coefficient")?
            },
        });
    }
    let init = p.f64_array("trim.initial_deg")?;
    c.trim.initial = if init.len() == 6 {
        Some([
            deg(init[0]),
            deg(init[1]),
            deg(init[2]),
            deg(init[3]),
            deg(init[4]),
            deg(init[5]),
        ])
    } else {
        None
    };
    let radius = p.f64("scaling.radius_m")?;
    let rho = p.f64("scaling.air_density_kg_m3")?;
    let mut mass = p.f64("scaling.blade_mass_per_length_kg_m")?;
    if mass == 0.0 {
        mass = Scaling::mass_from_lock(
            radius,
            rho,
            c.rotor.lift_slope,
            c.rotor.chord,
            c.rotor.lock_number,
        );
    }
    let scaling = Scaling {
        radius_m: radius,
        omega_rad_s: p.f64("scaling.rotor_speed_rad_s")?,
        mass_per_length_kg_m: mass,
        air_density_kg_m3: rho,
        speed_of_sound_m_s: p.f64("scaling.speed_of_sound_m_s")?,
    };
    c.rfa.tip_mach = scaling.tip_mach();
    let wk = &mut c.wake;
    wk.steps = (360.0 / p.f64("inflow.wake.step_deg")?).round() as usize;
    wk.turns = p.f64("inflow.wake.turns")?;
    wk.far_turns = p.f64("inflow.wake.far_turns")?;
    wk.far_stride = p.usize("inflow.wake.far_segment_steps")?;
    wk.blend = p.f64("inflow.wake.blend_deg")?.to_radians();
    wk.near_wake_steps = p.usize("inflow.wake.near_wake_steps")?;
    wk.tip_core = p.f64("inflow.wake.tip_core_chords")? * c.rotor.chord;
    wk.near_core = p.f64("inflow.wake.near_wake_core_chords")? * c.rotor.chord;
    wk.core = if p.str("inflow.wake.core_model")? == "scully" {
        rotor_sim::inflow::vortex::Core::Scully
    } else {
        rotor_sim::inflow::vortex::Core::Vatistas2
    };
    wk.viscosity = p.f64("inflow.wake.kinematic_viscosity_m2_s")?
        / (scaling.omega_rad_s * scaling.radius_m * scaling.radius_m);
    wk.radial_panels = p.usize("inflow.wake.radial_panels")?;
    wk.inboard_trailers = p.usize("inflow.wake.inboard_trailers")?;
    wk.chord_points = p.usize("inflow.wake.chord_points")?;
    wk.panel_points = p.usize("inflow.wake.panel_points")?;
    wk.relaxation = p.f64("inflow.wake.relaxation")?;
    wk.circulation_tol = p.f64("inflow.wake.circulation_tol")?;
    wk.geometry_tol = p.f64("inflow.wake.geometry_tol")?;
    wk.max_geometry_updates = p.usize("inflow.wake.max_geometry_updates")?;
    wk.regeometry_tol = p.f64("inflow.wake.regeometry_tol")?;
    wk.threads = p.usize("inflow.wake.threads")?;
    if c.inflow_model == InflowModel::FreeWake && c.solver.steps_per_rev % wk.steps != 0 {
        return Err(ParamError::new(format!(
            "{} wake steps per revolution do not divide solver.steps_per_rev = {}: the wake samples the blades at its own azimuths",
            wk.steps, c.solver.steps_per_rev
        ))
        .with_key("inflow.wake.step_deg"));
    }
    c.check_solver()
        .map_err(|m| ParamError::new(m).with_key("solver.method"))?;
    let run = RunSettings {
        max_revolutions: p.i64("run.max_revolutions")?.max(1) as u64,
        open_loop_flap: FlapHarmonics {
            harmonics,
            cos,
            sin,
        },
        lockstep: p.bool("lockstep.enabled")?,
        lockstep_timeout_s: p.f64("lockstep.timeout_s")?,
        stop_on_hold: p.bool("lockstep.stop_on_hold")?,
        publish_state: p.bool("live.publish_state")?,
        state_decimation: p.usize("live.decimation")?.max(1),
        realtime: p.bool("run.realtime")?,
    };
    if c.blade_model == BladeModel::Elastic {
        for blade in 0..c.rotor.blades {
            rotor_sim::structure::elastic::ElasticBlade::new(&c, blade).map_err(|m| {
                // The messages start with the parameter they are about.
                let key = m
                    .split_whitespace()
                    .next()
                    .map(|w| w.split('[').next().unwrap_or(w).trim_end_matches(':'))
                    .filter(|w| w.contains('.'))
                    .unwrap_or("blade.model")
                    .to_string();
                ParamError::new(format!("elastic blade {}: {m}", blade + 1)).with_key(&key)
            })?;
        }
    }
    Ok((c, scaling, run))
}

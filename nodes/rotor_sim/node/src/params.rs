//! The rotor_sim node's parameters, declared once: one table gives every key with its
//! type, default (the model's own defaults: Table 1 of the paper unless said), range,
//! description and source, and where its value goes in the model's configuration.
//! `declarations()` and `from_resolved()` both follow from it. Nested keys of the params
//! file map to these dotted names (docs/architecture.md, "Where parameters come from").

use acf_common::{ParamDecl, ParamError, ParamValue, Resolved, Table};
use rotor_sim::config::{
    AeroModel, BladeModel, InflowModel, ModeBasis, RfaCirculation, RotorConfig, SolverMethod,
    WindTunnel,
};
use rotor_sim::flap::FlapHarmonics;
use rotor_sim::inflow::free_wake::Scheme;
use rotor_sim::inflow::vortex::Core;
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
    /// Subscribers on rotor/revolution that revolution 0 waits for (1: the analyser;
    /// `acf run` over DDS sets 2, the analyser and its recorder, so the recorder's
    /// history starts at revolution 0 however late DDS Security authenticates it).
    pub min_subscribers: usize,
    /// Stop after the controller answers with mode "hold" (converged or out of steps).
    pub stop_on_hold: bool,
    /// Publish the per-step live view (rotor/state, rotor/hub_wrench, /clock).
    pub publish_state: bool,
    /// Publish the live view every this many steps. 10 by default: 36 steps of a
    /// 360-step revolution, the share the bag keeps (`acf run
    /// --record-live-view-every`), at a tenth of the every-step view's DDS cost.
    pub state_decimation: usize,
    /// Publish rotor/telemetry (reliable, volatile: for plotting tools with default QoS).
    pub publish_telemetry: bool,
    /// Publish telemetry every this many steps: 30 by default, 12 samples a revolution.
    pub telemetry_decimation: usize,
    /// Pace revolutions at real time (hardware in the loop) instead of as fast as possible.
    pub realtime: bool,
    /// The controller's declared flap limits, enforced on every command.
    pub declared_limits: crate::lockstep::DeclaredLimits,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            max_revolutions: 400,
            open_loop_flap: FlapHarmonics::default(),
            lockstep: true,
            lockstep_timeout_s: 30.0,
            min_subscribers: 1,
            stop_on_hold: true,
            publish_state: true,
            state_decimation: 10,
            publish_telemetry: true,
            telemetry_decimation: 30,
            realtime: false,
            declared_limits: crate::lockstep::DeclaredLimits::default(),
        }
    }
}

/// How the trim is flown (`trim.mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TrimMode {
    /// The six unknowns of eq. 4 trim the helicopter in free flight.
    Propulsive,
    /// Shaft angle set, thrust and zero mean hub moments trimmed, then held.
    WindTunnel,
    /// Controls held.
    Held,
}

const BLADE_MODELS: &[(&str, BladeModel)] = &[
    ("rigid", BladeModel::Rigid),
    ("elastic", BladeModel::Elastic),
];
const MODE_BASES: &[(&str, ModeBasis)] =
    &[("galerkin", ModeBasis::Galerkin), ("fem", ModeBasis::Fem)];
const AERO_MODELS: &[(&str, AeroModel)] = &[
    ("quasisteady", AeroModel::Quasisteady),
    ("rfa", AeroModel::Rfa),
];
const INFLOW_MODELS: &[(&str, InflowModel)] = &[
    ("uniform", InflowModel::Uniform),
    ("linear", InflowModel::Linear),
    ("free_wake", InflowModel::FreeWake),
];
const CORE_MODELS: &[(&str, Core)] = &[("vatistas", Core::Vatistas2), ("scully", Core::Scully)];
const WAKE_SCHEMES: &[(&str, Scheme)] = &[
    ("relaxation", Scheme::Relaxation),
    ("time_marching", Scheme::TimeMarching),
];
const RFA_CIRCULATIONS: &[(&str, RfaCirculation)] = &[
    ("steady", RfaCirculation::Steady),
    ("circulatory", RfaCirculation::Circulatory),
];
const TRIM_MODES: &[(&str, TrimMode)] = &[
    ("propulsive", TrimMode::Propulsive),
    ("wind_tunnel", TrimMode::WindTunnel),
    ("none", TrimMode::Held),
];
const SOLVER_METHODS: &[(&str, SolverMethod)] = &[
    ("time_domain", SolverMethod::TimeDomain),
    ("harmonic_balance", SolverMethod::HarmonicBalance),
];

// Keys the checks across parameters name in their errors.
const SOLIDITY: &str = "rotor.solidity";
const BLADE_MODEL: &str = "blade.model";
const FLAP_COS: &str = "flap.cos_deg";
const WAKE_STEP: &str = "inflow.wake.step_deg";
const SOLVER_METHOD: &str = "solver.method";

/// The lockstep timeout, s: the one parameter rotor_sim takes live.
pub const LOCKSTEP_TIMEOUT: &str = "lockstep.timeout_s";
/// Subscribers revolution 0 waits for.
pub const LOCKSTEP_MIN_SUBSCRIBERS: &str = "lockstep.min_subscribers";

/// Parameters that become model quantities only together with others (see `finish`).
#[derive(Clone, Debug)]
struct Raw {
    flap_harmonics: Vec<i64>,
    flap_cos_deg: Vec<f64>,
    flap_sin_deg: Vec<f64>,
    wake_step_deg: f64,
    tip_core_chords: f64,
    near_wake_core_chords: f64,
    kinematic_viscosity_m2_s: f64,
    trim_mode: TrimMode,
    shaft_angle_deg: f64,
    thrust_coefficient: f64,
    radius_m: f64,
    rotor_speed_rad_s: f64,
    air_density_kg_m3: f64,
    speed_of_sound_m_s: f64,
    blade_mass_per_length_kg_m: f64,
}

/// Everything rotor_sim's parameters set, as the table writes it.
#[derive(Clone, Debug)]
struct Target {
    cfg: RotorConfig,
    run: RunSettings,
    raw: Raw,
}

impl Default for Target {
    fn default() -> Self {
        let cfg = RotorConfig::default();
        let w = &cfg.wake;
        let raw = Raw {
            flap_harmonics: vec![2, 3, 4, 5],
            flap_cos_deg: vec![0.0; 4],
            flap_sin_deg: vec![0.0; 4],
            wake_step_deg: 360.0 / w.steps as f64,
            tip_core_chords: w.tip_core / cfg.rotor.chord,
            near_wake_core_chords: w.near_core / cfg.rotor.chord,
            // ISA sea level.
            kinematic_viscosity_m2_s: 1.46e-5,
            trim_mode: TrimMode::Propulsive,
            shaft_angle_deg: 0.0,
            thrust_coefficient: 0.0,
            // Bo105 (Padfield 2007, Table 4.1) at ISA sea level.
            radius_m: 4.91,
            rotor_speed_rad_s: 44.4,
            air_density_kg_m3: 1.225,
            speed_of_sound_m_s: 340.3,
            blade_mass_per_length_kg_m: 0.0,
        };
        Target {
            cfg,
            run: RunSettings::default(),
            raw,
        }
    }
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// The table: every parameter rotor_sim reads, in the order `ros2 param list` shows.
#[rustfmt::skip]
fn table() -> Table<Target> {
    let mut t = Table::new(Target::default());
    t.count("rotor.blades", |c| &mut c.cfg.rotor.blades, "number of blades n_b (Table 1: 4)").int_range(1, 8);
    t.double("rotor.lock_number", |c| &mut c.cfg.rotor.lock_number, "Lock number gamma (Table 1: 5.5)").range(0.5, 30.0);
    t.double(SOLIDITY, |c| &mut c.cfg.rotor.solidity, "solidity sigma (Table 1: 0.07)").range(0.005, 0.5);
    t.double("rotor.chord", |c| &mut c.cfg.rotor.chord, "blade chord c_b/R (Table 1: 0.055)").range(0.005, 0.3);
    t.double("rotor.lift_slope", |c| &mut c.cfg.rotor.lift_slope, "lift-curve slope a, 1/rad (Table 1: 2 pi)").range(1.0, 8.0);
    t.double("rotor.cd0", |c| &mut c.cfg.rotor.cd0, "profile drag coefficient C_d0 (Table 1: 0.01)").range(0.0, 0.1);
    t.double("rotor.ei_flap", |c| &mut c.cfg.rotor.ei_flap, "flap stiffness EI_y/(m Omega^2 R^4) (Table 1: 0.0106)").range(1e-5, 1.0);
    t.double("rotor.ei_lag", |c| &mut c.cfg.rotor.ei_lag, "lag stiffness EI_z/(m Omega^2 R^4) (Table 1: 0.0301)").range(1e-5, 1.0);
    t.double("rotor.gj", |c| &mut c.cfg.rotor.gj, "torsional stiffness GJ/(m Omega^2 R^4) (Table 1: 0.001473)").range(1e-6, 1.0);
    t.double("rotor.km1", |c| &mut c.cfg.rotor.km1, "mass radius of gyration k_m1/R (Table 1: 0.0)").range(0.0, 0.1);
    t.double("rotor.km2", |c| &mut c.cfg.rotor.km2, "mass radius of gyration k_m2/R (Table 1: 0.02)").range(0.0, 0.1);
    t.double("rotor.ka_over_km_sq", |c| &mut c.cfg.rotor.ka_over_km_sq, "(k_A/k_m)^2 (Table 1: 2.0415)").range(0.0, 10.0);
    t.degrees("rotor.precone_deg", |c| &mut c.cfg.rotor.precone, "precone beta_p, deg (Table 1: 0)").range(-10.0, 10.0);
    t.degrees("rotor.twist_deg", |c| &mut c.cfg.rotor.twist, "linear twist, deg per R (Table 1: none)").range(-30.0, 30.0);
    t.double("rotor.cg_offset", |c| &mut c.cfg.rotor.cg_offset, "c.g. offset x_I/c ahead of the elastic axis (not in Table 1; 0 assumed: c.g. on the elastic axis)").range(-0.5, 0.5);
    t.double("rotor.ac_offset", |c| &mut c.cfg.rotor.ac_offset, "aerodynamic-centre offset x_A/c ahead of the elastic axis (not in Table 1; 0: elastic axis at c/4)").range(-0.25, 0.25);
    t.choice(BLADE_MODEL, |c| &mut c.cfg.blade_model, BLADE_MODELS, "blade structural model: rigid (hinged, matched) or elastic (hingeless, Galerkin modes)");
    t.double("blade.hub_offset", |c| &mut c.cfg.elastic.hub_offset, "elastic blade: hub offset e/R where the blade is clamped (Table 1: L_b = 1, so 0; Table 2: 0.106)").range(0.0, 0.49);
    t.count("blade.modes.flap", |c| &mut c.cfg.elastic.modes[0], "elastic blade: flap modes in the Galerkin basis (paper section 4.3: 3)").int_range(0, 9);
    t.count("blade.modes.lag", |c| &mut c.cfg.elastic.modes[1], "elastic blade: lag modes (paper section 4.3: 2)").int_range(0, 9);
    t.count("blade.modes.torsion", |c| &mut c.cfg.elastic.modes[2], "elastic blade: torsion modes (paper section 4.3: 2)").int_range(0, 9);
    t.choice("blade.mode_basis", |c| &mut c.cfg.elastic.mode_basis, MODE_BASES, "elastic blade: rotating modes from galerkin (Rayleigh-Ritz) or fem (beam finite elements, paper section 3.1)");
    t.flag("blade.tension_torsion", |c| &mut c.cfg.elastic.tension_torsion, "elastic blade: include the tension-torsion term T k_A^2 phi' (off: Table 1's 3.18/rev torsion frequency is reproduced without it)");
    t.value("blade.sections.r", |c| &mut c.cfg.elastic.sections.r, "elastic blade: radial stations r/R of the spanwise property table (empty: uniform blade)");
    t.value("blade.sections.mass", |c| &mut c.cfg.elastic.sections.mass, "elastic blade: mass per length / m at blade.sections.r (empty: 1)");
    t.value("blade.sections.ei_flap", |c| &mut c.cfg.elastic.sections.ei_flap, "elastic blade: EI_y/(m Omega^2 R^4) at blade.sections.r (empty: rotor.ei_flap)");
    t.value("blade.sections.ei_lag", |c| &mut c.cfg.elastic.sections.ei_lag, "elastic blade: EI_z/(m Omega^2 R^4) at blade.sections.r (empty: rotor.ei_lag)");
    t.value("blade.sections.gj", |c| &mut c.cfg.elastic.sections.gj, "elastic blade: GJ/(m Omega^2 R^4) at blade.sections.r (empty: rotor.gj)");
    t.map("blade.target_frequencies", |c| c.cfg.elastic.target_frequencies.map(|f| f.to_vec()).unwrap_or_default(), |c, v: Vec<f64>| c.cfg.elastic.target_frequencies = (v.len() == 3).then(|| [v[0], v[1], v[2]]), "elastic blade: first flap, lag and torsion frequencies per rev to find EI_y, EI_z, GJ from (empty: use the stiffnesses)").array_len(0, 3) .check("empty or 3 values", |v| match v.array_len() { Some(0) | Some(3) => Ok(()), Some(n) => Err(format!("has {n} values; give none or flap, lag and torsion")), None => Ok(()), });
    t.value("blade.per_blade.stiffness_scale", |c| &mut c.cfg.elastic.per_blade_stiffness, "elastic blade: factor on EI_y, EI_z, GJ per blade (empty: all 1)");
    t.value("blade.per_blade.mass_scale", |c| &mut c.cfg.elastic.per_blade_mass, "elastic blade: factor on the mass per length per blade (empty: all 1)");
    t.map("blade.damping_ratio", |c| c.cfg.rotor.damping.to_vec(), |c, v: Vec<f64>| c.cfg.rotor.damping = [v[0], v[1], v[2]], "structural damping ratios of the flap, lag and torsion hinge modes").array_len(3, 3) .check("ratios from 0 to 1", |v| match v { ParamValue::DoubleArray(a) if a.iter().all(|x| (0.0..=1.0).contains(x)) => Ok(()), _ => Err("each damping ratio must be between 0 and 1".into()), });
    t.choice("aero.model", |c| &mut c.cfg.aero_model, AERO_MODELS, "aerodynamic model: quasisteady (Theodorsen, C(k) = 1) or rfa (unsteady compressible, eqs. 7-10)");
    t.count("aero.rfa.lags", |c| &mut c.cfg.rfa.lags, "RFA: lag terms n_L of eq. 8 (Roger's approximation)").int_range(1, 8);
    t.count("aero.rfa.panels", |c| &mut c.cfg.rfa.panels, "RFA: doublet-lattice panels on the chord (Richardson with twice as many)").int_range(10, 400);
    t.value("aero.rfa.machs", |c| &mut c.cfg.rfa.machs, "RFA: Mach numbers of the fit (the matrices interpolate between them)").array_len(2, 20) .check("increasing, in [0, 0.9]", |v| match v { ParamValue::DoubleArray(a) if a.iter().all(|m| (0.0..=0.9).contains(m)) && a.windows(2).all(|w| w[1] > w[0]) => { Ok(()) } _ => Err("Mach numbers must increase and lie in [0, 0.9]".into()), });
    t.double("aero.rfa.k_max", |c| &mut c.cfg.rfa.k_max, "RFA: largest reduced frequency k = omega b / U of the data").range(0.2, 10.0);
    t.choice("aero.rfa.circulation", |c| &mut c.cfg.rfa.circulation, RFA_CIRCULATIONS, "RFA: the lift the free wake's bound circulation comes from, steady (rho b U C0 h) or circulatory (a fitted row for the lift less Theodorsen's noncirculatory part, with its lag)");
    t.double("aero.rfa.max_harmonic", |c| &mut c.cfg.rfa.max_harmonic, "RFA: highest harmonic per rev held at every Mach number: fitted range k <= n (b/R) M_tip / M").range(1.0, 100.0);
    t.double("aero.flap_correction", |c| &mut c.cfg.flap.correction, "flap correction factor C_f (Table 1: 0.6)").range(0.0, 1.0);
    t.double("flap.center", |c| &mut c.cfg.flap.center, "flap midpoint x_cs/R (Table 1: 0.75)").range(0.05, 0.99);
    t.double("flap.span", |c| &mut c.cfg.flap.span, "flap length L_cs/R (Table 1: 0.12)").range(0.001, 0.9);
    t.double("flap.chord_ratio", |c| &mut c.cfg.flap.chord_ratio, "flap chord c_cs/c_b (Table 1: 0.25)").range(0.01, 0.6);
    t.double("flap.mass_ratio", |c| &mut c.cfg.flap.mass_ratio, "flap mass per length / m (assumed: the aft 25% of the section is ~10% of its area, built at about half the blade's mean density)").range(0.0, 1.0);
    t.count("flap.blend_steps", |c| &mut c.cfg.flap.blend_steps, "azimuth steps over which a change of flap harmonics is blended").int_range(0, 360);
    t.value("flap.harmonics", |c| &mut c.raw.flap_harmonics, "open-loop flap harmonics n, per rev").int_range(1, 50).check("each harmonic once", acf_common::params::each_once);
    t.value(FLAP_COS, |c| &mut c.raw.flap_cos_deg, "open-loop flap cosine amplitudes, deg").range(-45.0, 45.0);
    t.value("flap.sin_deg", |c| &mut c.raw.flap_sin_deg, "open-loop flap sine amplitudes, deg").range(-45.0, 45.0);
    t.double("flight.advance_ratio", |c| &mut c.cfg.flight.advance_ratio, "advance ratio mu").range(0.0, 0.5);
    t.double("flight.weight_coefficient", |c| &mut c.cfg.flight.weight_coefficient, "weight coefficient C_W (Table 1: 0.00515)").range(0.0, 0.03);
    t.double("flight.x_fc", |c| &mut c.cfg.flight.x_fc, "fuselage c.g. aft of the hub X_FC/R (Table 1: 0)").range(-2.0, 2.0);
    t.double("flight.z_fc", |c| &mut c.cfg.flight.z_fc, "fuselage c.g. below the hub Z_FC/R (Table 1: 0.5)").range(-2.0, 2.0);
    t.double("flight.x_fa", |c| &mut c.cfg.flight.x_fa, "fuselage aerodynamic centre aft of the hub X_FA/R (Table 1: 0)").range(-2.0, 2.0);
    t.double("flight.z_fa", |c| &mut c.cfg.flight.z_fa, "fuselage aerodynamic centre below the hub Z_FA/R (Table 1: 0.25)").range(-2.0, 2.0);
    t.double("flight.flat_plate_area", |c| &mut c.cfg.flight.flat_plate_area, "fuselage flat-plate drag area f/(pi R^2) (not in Table 1; 0.01 assumed, a clean-helicopter value)").range(0.0, 0.2);
    t.double("tail_rotor.radius", |c| &mut c.cfg.tail_rotor.radius, "tail-rotor radius R_t/R (Bo105: 0.95 m / 4.91 m, Padfield 2007)").range(0.01, 1.0);
    t.double("tail_rotor.tip_speed", |c| &mut c.cfg.tail_rotor.tip_speed, "tail-rotor tip speed / Omega R (Bo105: ~1)").range(0.1, 2.0);
    t.double("tail_rotor.solidity", |c| &mut c.cfg.tail_rotor.solidity, "tail-rotor solidity (Bo105: 0.12, Padfield 2007)").range(0.01, 0.5);
    t.double("tail_rotor.lift_slope", |c| &mut c.cfg.tail_rotor.lift_slope, "tail-rotor lift-curve slope, 1/rad").range(1.0, 8.0);
    t.double("tail_rotor.x", |c| &mut c.cfg.tail_rotor.x, "tail-rotor hub aft of the main hub x_t/R (Bo105: 6.0 m / 4.91 m)").range(0.1, 5.0);
    t.double("tail_rotor.z", |c| &mut c.cfg.tail_rotor.z, "tail-rotor hub below the main hub z_t/R").range(-2.0, 2.0);
    t.choice("inflow.model", |c| &mut c.cfg.inflow_model, INFLOW_MODELS, "inflow model: uniform (Glauert), linear (Drees) or free_wake (paper section 2)");
    t.double(WAKE_STEP, |c| &mut c.raw.wake_step_deg, "free wake: azimuth and age step, deg (divides 360 and the solver step)").range(0.5, 15.0) .check("a divisor of 360", |v| match v { ParamValue::Double(d) if ((360.0 / d) - (360.0 / d).round()).abs() > 1e-9 => { Err(format!("{d} deg does not divide 360")) } _ => Ok(()), });
    t.double("inflow.wake.turns", |c| &mut c.cfg.wake.turns, "free wake: tip-vortex length, revolutions of age (truncated beyond)").range(0.25, 20.0);
    t.double("inflow.wake.far_turns", |c| &mut c.cfg.wake.far_turns, "free wake: far wake beyond the free turns, revolutions of age: the last free turn repeated, moved on by its own convection and descent (0: none, the wake truncated)").range(0.0, 20.0);
    t.count("inflow.wake.far_segment_steps", |c| &mut c.cfg.wake.far_stride, "free wake: wake steps per straight segment of the far wake").int_range(1, 36);
    t.degrees("inflow.wake.blend_deg", |c| &mut c.cfg.wake.blend, "free wake: azimuth over which the blades pass from the inflow before a wake update to the new one, deg (time domain; 0: at once)").range(0.0, 180.0);
    t.count("inflow.wake.near_wake_steps", |c| &mut c.cfg.wake.near_wake_steps, "free wake: near-wake steps K_NW behind the blade").int_range(0, 36);
    t.double("inflow.wake.tip_core_chords", |c| &mut c.raw.tip_core_chords, "free wake: initial tip-vortex core radius r_c0, blade chords").range(0.005, 2.0);
    t.double("inflow.wake.near_wake_core_chords", |c| &mut c.raw.near_wake_core_chords, "free wake: core radius of the near-wake trailers and bound vortices, blade chords (about a third of a radial panel: the sheet's lines stay lifting-line trailers, so the tip keeps its tip loss)").range(0.01, 10.0);
    t.choice("inflow.wake.core_model", |c| &mut c.cfg.wake.core, CORE_MODELS, "free wake: viscous core, vatistas (n = 2) or scully");
    t.double("inflow.wake.kinematic_viscosity_m2_s", |c| &mut c.raw.kinematic_viscosity_m2_s, "free wake: air kinematic viscosity of Squire's core growth, m^2/s (ISA sea level; 0: cores do not grow)").range(0.0, 1e-3);
    t.count("inflow.wake.radial_panels", |c| &mut c.cfg.wake.radial_panels, "free wake: equal radial panels of circulation and inflow").int_range(2, 40);
    t.count("inflow.wake.inboard_trailers", |c| &mut c.cfg.wake.inboard_trailers, "free wake: lines of the inboard far wake beyond K_NW (the near wake's vorticity, lumped radially)").int_range(1, 41);
    t.count("inflow.wake.chord_points", |c| &mut c.cfg.wake.chord_points, "free wake: chordwise points of the thin-airfoil average of the blade inflow").int_range(1, 16);
    t.count("inflow.wake.panel_points", |c| &mut c.cfg.wake.panel_points, "free wake: spanwise points per radial panel of the blade-inflow average").int_range(1, 16);
    t.double("inflow.wake.relaxation", |c| &mut c.cfg.wake.relaxation, "free wake: geometry relaxation factor per update (scheme relaxation)").range(0.05, 1.0);
    t.choice("inflow.wake.scheme", |c| &mut c.cfg.wake.scheme, WAKE_SCHEMES, "free wake: geometry solution, relaxation (one relaxed sweep of the periodic wake per update) or time_marching (one revolution of predictor-corrector time marching per update, Bhagwat & Leishman's PC2B)");
    t.double("inflow.wake.circulation_tol", |c| &mut c.cfg.wake.circulation_tol, "free wake: eq. 6 tolerance epsilon on the RMS change of peak bound circulation, Omega R^2").range(1e-10, 0.1);
    t.count("inflow.wake.max_geometry_updates", |c| &mut c.cfg.wake.max_geometry_updates, "free wake: most geometry updates (relaxation sweeps or marched revolutions) per series before the geometry is held unsettled (0: prescribed initial wake)").int_range(0, 1000);
    t.count("inflow.wake.average_updates", |c| &mut c.cfg.wake.average_updates, "free wake: geometry updates at the end of each series whose influence coefficients are averaged, so that the inflow flown is the phase average of the marched wake's over them (0: the last geometry's)").int_range(0, 1000);
    t.double("inflow.wake.regeometry_tol", |c| &mut c.cfg.wake.regeometry_tol, "free wake: RMS change of peak bound circulation since the last sweep that restarts the sweeps, Omega R^2").range(1e-8, 1.0);
    t.double("inflow.wake.geometry_tol", |c| &mut c.cfg.wake.geometry_tol, "free wake: geometry residual below which the geometry is settled: RMS movement per update of the tip-vortex nodes of the first turn of age, R").range(1e-8, 0.1);
    t.count("inflow.wake.threads", |c| &mut c.cfg.wake.threads, "free wake: worker threads of the Biot-Savart sums (0: one per core; results are bit-identical for any count)").int_range(0, 256);
    t.double("inflow.relaxation", |c| &mut c.cfg.solver.inflow_relaxation, "relaxation of the inflow update per revolution").range(0.05, 1.0);
    t.flag("inflow.relaxation_guard", |c| &mut c.cfg.wake.relaxation_guard, "free wake: halve inflow.relaxation (to 1/8 of it at most) while the inflow update reverses itself undiminished on successive revolutions (a period-2 cycle of the relaxed iteration, whose fixed point does not depend on the relaxation); restored at each new flap command");
    t.choice("trim.mode", |c| &mut c.raw.trim_mode, TRIM_MODES, "trim: propulsive (eq. 4 unknowns), wind_tunnel (shaft angle set, thrust and zero hub moments, then held) or none (controls held)");
    t.double("trim.shaft_angle_deg", |c| &mut c.raw.shaft_angle_deg, "wind_tunnel trim: shaft angle alpha_s, deg, positive nose down (forward tilt)").range(-20.0, 20.0);
    t.double("trim.thrust_coefficient", |c| &mut c.raw.thrust_coefficient, "wind_tunnel trim: thrust coefficient target C_T = T / (rho pi R^2 (Omega R)^2); 0: C_W").range(0.0, 0.05);
    t.double("trim.tolerance", |c| &mut c.cfg.trim.tolerance, "trim residual tolerance, relative to W and W R").range(1e-10, 1e-1);
    t.degrees("trim.jacobian_step_deg", |c| &mut c.cfg.trim.jacobian_step, "finite-difference step of the trim Jacobian, deg").range(1e-4, 2.0);
    t.degrees("trim.max_update_deg", |c| &mut c.cfg.trim.max_update, "largest trim change per revolution, deg").range(0.01, 20.0);
    t.map("trim.initial_deg", |c| c.cfg.trim.initial.map(|q| q.map(f64::to_degrees).to_vec()).unwrap_or_default(), |c, v: Vec<f64>| c.cfg.trim.initial = (v.len() == 6).then(|| [deg(v[0]), deg(v[1]), deg(v[2]), deg(v[3]), deg(v[4]), deg(v[5])]), "initial trim [alpha_R, theta_0, theta_1c, theta_1s, theta_p, phi_R], deg (empty: estimate)").array_len(0, 6).range(-45.0, 45.0) .check("empty or 6 values", |v| match v.array_len() { Some(0) | Some(6) => Ok(()), Some(n) => Err(format!("has {n} values; give none or all 6")), None => Ok(()), });
    t.count("solver.steps_per_rev", |c| &mut c.cfg.solver.steps_per_rev, "azimuth steps per revolution (1 deg or finer)").int_range(360, 7200);
    t.flag("solver.periodic_shooting", |c| &mut c.cfg.solver.periodic_shooting, "chord-Newton correction towards the periodic response at revolution boundaries");
    t.choice(SOLVER_METHOD, |c| &mut c.cfg.solver.method, SOLVER_METHODS, "blade response per revolution: time_domain (RK4 with periodic shooting, paper section 4.3) or harmonic_balance (the periodic response by Fourier collocation, section 3.3; quasisteady aerodynamics, any inflow model; a new flap command is taken at the revolution boundary without flap.blend_steps)");
    t.count("solver.hb_harmonics", |c| &mut c.cfg.solver.hb_harmonics, "harmonic balance: harmonics H per rev of each blade's response (2H + 1 collocation azimuths)").int_range(2, 64);
    t.count("solver.span_points", |c| &mut c.cfg.solver.span_points, "Gauss points per spanwise panel").int_range(1, 16);
    t.map("solver.span_panels", |c| c.cfg.solver.span_panels.map(|n| n as i64).to_vec(), |c, v: Vec<i64>| c.cfg.solver.span_panels = [v[0].max(1) as usize, v[1].max(1) as usize, v[2].max(1) as usize], "panels inboard of, on and outboard of the flap").array_len(3, 3);
    t.double("measurement.hub_noise", |c| &mut c.cfg.sensors.hub_noise, "std dev of white noise on each hub-load sample the analyser sees, fraction of W (forces) and W R (moments); 0: exact").range(0.0, 1.0);
    t.map("measurement.seed", |c| c.cfg.sensors.seed as i64, |c, v: i64| c.cfg.sensors.seed = v.max(0) as u64, "seed of the measurement noise (with the revolution number it fixes every sample)").int_range(0, i64::MAX);
    t.map("run.max_revolutions", |c| c.run.max_revolutions as i64, |c, v: i64| c.run.max_revolutions = v.max(1) as u64, "stop after this many revolutions").int_range(1, 100_000);
    t.flag("lockstep.enabled", |c| &mut c.run.lockstep, "wait for a FlapCommand before every revolution (false: open loop, flap.* schedule)");
    t.double(LOCKSTEP_TIMEOUT, |c| &mut c.run.lockstep_timeout_s, "seconds to wait for a FlapCommand before stopping the run").range(0.1, 86_400.0);
    t.map(LOCKSTEP_MIN_SUBSCRIBERS, |c| c.run.min_subscribers, |c, v: usize| c.run.min_subscribers = v, "subscribers on rotor/revolution that revolution 0 waits for, up to lockstep.timeout_s (1: the analyser; acf run sets 2, the analyser and its recorder)").int_range(1, 64);
    t.flag("lockstep.stop_on_hold", |c| &mut c.run.stop_on_hold, "stop after the controller answers with mode hold");
    t.map("lockstep.harmonics", |c| c.run.declared_limits.harmonics.iter().map(|h| *h as i64).collect::<Vec<i64>>(), |c, v: Vec<i64>| c.run.declared_limits.harmonics = v.iter().map(|h| *h as u32).collect(), "the controller's declared flap harmonics: a command with any other is refused (empty: any up to 50/rev; acf run sets the controller's harmonics)")
        .array_len(0, 50)
        .check("harmonics from 1 to 50", |v| match v {
            ParamValue::IntegerArray(a) if a.iter().all(|h| (1..=50).contains(h)) => Ok(()),
            _ => Err("each harmonic must be between 1 and 50".into()),
        });
    t.degrees("lockstep.delta_max_deg", |c| &mut c.run.declared_limits.delta_max, "the controller's declared flap angle limit |delta|, deg: a command beyond it is refused (0: none; acf run sets limits.delta_max_deg)").range(0.0, 45.0);
    t.double("lockstep.delta_rate_max", |c| &mut c.run.declared_limits.delta_rate_max, "the controller's declared flap rate limit |d delta/d psi|, rad per rad: a command beyond it is refused (0: none; acf run sets limits.delta_rate_max)").range(0.0, 100.0);
    t.map("lockstep.limit_points", |c| c.run.declared_limits.points, |c, v: usize| c.run.declared_limits.points = v, "azimuths where the declared limits are checked (acf run sets limits.constraint_points)").int_range(8, 7200);
    t.flag("live.publish_state", |c| &mut c.run.publish_state, "publish rotor/state, rotor/hub_wrench and /clock per step");
    t.map("live.decimation", |c| c.run.state_decimation as i64, |c, v: i64| c.run.state_decimation = v.max(1) as usize, "publish the live view every this many steps").int_range(1, 3600);
    t.flag("live.telemetry", |c| &mut c.run.publish_telemetry, "publish rotor/telemetry (tip deflections, flap angle, root and hub loads; reliable, volatile: a plotting tool's default QoS gets every sample)");
    t.map("live.telemetry_decimation", |c| c.run.telemetry_decimation as i64, |c, v: i64| c.run.telemetry_decimation = v.max(1) as usize, "publish rotor/telemetry every this many steps").int_range(1, 3600);
    t.flag("run.realtime", |c| &mut c.run.realtime, "pace revolutions at real time (free-running, for hardware in the loop)");
    t.double("scaling.radius_m", |c| &mut c.raw.radius_m, "rotor radius R, m (Bo105, Padfield 2007 Table 4.1)").range(0.1, 50.0);
    t.double("scaling.rotor_speed_rad_s", |c| &mut c.raw.rotor_speed_rad_s, "rotor speed Omega, rad/s (Bo105, Padfield 2007 Table 4.1)").range(1.0, 500.0);
    t.double("scaling.air_density_kg_m3", |c| &mut c.raw.air_density_kg_m3, "air density, kg/m^3 (ISA sea level)").range(0.1, 2.0);
    t.double("scaling.speed_of_sound_m_s", |c| &mut c.raw.speed_of_sound_m_s, "speed of sound, m/s (ISA sea level)").range(100.0, 500.0);
    t.double("scaling.blade_mass_per_length_kg_m", |c| &mut c.raw.blade_mass_per_length_kg_m, "blade mass per length m, kg/m (0: from the Lock number, m = 3 rho a c / gamma)").range(0.0, 1000.0);
    t
}

/// Every parameter rotor_sim reads, with Table 1 defaults.
pub fn declarations() -> Vec<ParamDecl> {
    table().declarations()
}

/// The model's configuration, SI scaling and run settings from resolved parameters.
pub fn from_resolved(p: &Resolved) -> Result<(RotorConfig, Scaling, RunSettings), ParamError> {
    finish(table().apply(p)?)
}

/// The values that need others (wake cores in chords, viscosity in SI, the trim mode,
/// the scaling block), then the checks across parameters.
fn finish(t: Target) -> Result<(RotorConfig, Scaling, RunSettings), ParamError> {
    let Target {
        mut cfg,
        mut run,
        raw,
    } = t;
    let r = &cfg.rotor;
    let solidity_check = r.blades as f64 * r.chord / std::f64::consts::PI;
    if (solidity_check - r.solidity).abs() > 0.02 * r.solidity {
        return Err(ParamError::new(format!(
            "solidity {} disagrees with n_b c/(pi R) = {:.5} from rotor.blades and rotor.chord",
            r.solidity, solidity_check
        ))
        .with_key(SOLIDITY));
    }
    run.open_loop_flap = open_loop_flap(&raw)?;
    cfg.trim.held = raw.trim_mode == TrimMode::Held;
    if raw.trim_mode == TrimMode::WindTunnel {
        let ct = raw.thrust_coefficient;
        cfg.trim.wind_tunnel = Some(WindTunnel {
            shaft_angle: deg(raw.shaft_angle_deg),
            thrust_coefficient: if ct > 0.0 {
                ct
            } else {
                cfg.flight.weight_coefficient
            },
        });
    }
    let scaling = scaling(&cfg, &raw);
    cfg.rfa.tip_mach = scaling.tip_mach();
    let wk = &mut cfg.wake;
    wk.steps = (360.0 / raw.wake_step_deg).round() as usize;
    wk.tip_core = raw.tip_core_chords * cfg.rotor.chord;
    wk.near_core = raw.near_wake_core_chords * cfg.rotor.chord;
    wk.viscosity =
        raw.kinematic_viscosity_m2_s / (scaling.omega_rad_s * scaling.radius_m * scaling.radius_m);
    if cfg.inflow_model == InflowModel::FreeWake && cfg.solver.steps_per_rev % wk.steps != 0 {
        return Err(ParamError::new(format!(
            "{} wake steps per revolution do not divide solver.steps_per_rev = {}: the wake samples the blades at its own azimuths",
            wk.steps, cfg.solver.steps_per_rev
        ))
        .with_key(WAKE_STEP));
    }
    cfg.check_solver()
        .map_err(|m| ParamError::new(m).with_key(SOLVER_METHOD))?;
    check_elastic_blades(&cfg)?;
    Ok((cfg, scaling, run))
}

/// The open-loop flap schedule of `flap.harmonics`, `flap.cos_deg`, `flap.sin_deg`.
fn open_loop_flap(raw: &Raw) -> Result<FlapHarmonics, ParamError> {
    let harmonics: Vec<u32> = raw
        .flap_harmonics
        .iter()
        .map(|h| (*h).clamp(0, 1000) as u32)
        .collect();
    let cos: Vec<f64> = raw.flap_cos_deg.iter().map(|v| deg(*v)).collect();
    let sin: Vec<f64> = raw.flap_sin_deg.iter().map(|v| deg(*v)).collect();
    if cos.len() != harmonics.len() || sin.len() != harmonics.len() {
        return Err(ParamError::new(format!(
            "flap.cos_deg ({}) and flap.sin_deg ({}) need one value per flap.harmonics entry ({})",
            cos.len(),
            sin.len(),
            harmonics.len()
        ))
        .with_key(FLAP_COS));
    }
    Ok(FlapHarmonics {
        harmonics,
        cos,
        sin,
    })
}

/// The SI scaling block; a zero blade mass per length comes from the Lock number.
fn scaling(cfg: &RotorConfig, raw: &Raw) -> Scaling {
    let (radius, rho) = (raw.radius_m, raw.air_density_kg_m3);
    let mut mass = raw.blade_mass_per_length_kg_m;
    if mass == 0.0 {
        let r = &cfg.rotor;
        mass = Scaling::mass_from_lock(radius, rho, r.lift_slope, r.chord, r.lock_number);
    }
    Scaling {
        radius_m: radius,
        omega_rad_s: raw.rotor_speed_rad_s,
        mass_per_length_kg_m: mass,
        air_density_kg_m3: rho,
        speed_of_sound_m_s: raw.speed_of_sound_m_s,
    }
}

/// Every elastic blade builds (modes, sections, target frequencies), so that a bad
/// blade is a parameter error at start-up naming its key, not a failed run.
fn check_elastic_blades(cfg: &RotorConfig) -> Result<(), ParamError> {
    if cfg.blade_model != BladeModel::Elastic {
        return Ok(());
    }
    for blade in 0..cfg.rotor.blades {
        rotor_sim::structure::elastic::ElasticBlade::new(cfg, blade).map_err(|m| {
            // The messages start with the parameter they are about.
            let key = m
                .split_whitespace()
                .next()
                .map(|w| w.split('[').next().unwrap_or(w).trim_end_matches(':'))
                .filter(|w| w.contains('.'))
                .unwrap_or(BLADE_MODEL)
                .to_string();
            ParamError::new(format!("elastic blade {}: {m}", blade + 1)).with_key(&key)
        })?;
    }
    Ok(())
}

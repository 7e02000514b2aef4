//! Message types of the acf-rotor loop (ROS 2 package `acf_msgs`).
//!
//! These are plain data: the libraries exchange them in one process, and the ROS 2
//! nodes send exactly these values over DDS, so a closed loop gives the same numbers
//! either way. Units are SI and angles are radians unless a field says otherwise; the
//! frame `rotor_hub` is the paper's hub-fixed frame: x aft (towards psi = 0), y to
//! starboard (towards psi = 90 deg, the advancing side for the anticlockwise rotor
//! seen from above), z up along the shaft. Rotating-frame (per-blade) quantities use
//! the blade frame: x radially out along the undeformed blade, y towards the leading
//! edge (direction of rotation), z up.

use serde::{Deserialize, Serialize};

/// The six fixed-frame hub loads, in the order used by every array below.
pub const HUB_LOAD_NAMES: [&str; 6] = ["fhx", "fhy", "fhz", "mhx", "mhy", "mhz"];

/// builtin_interfaces/Time: simulated time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// Time from seconds of simulated time (rounded to the nanosecond).
    pub fn from_secs(t: f64) -> Self {
        let total_ns = (t * 1e9).round() as i64;
        Time {
            sec: total_ns.div_euclid(1_000_000_000) as i32,
            nanosec: total_ns.rem_euclid(1_000_000_000) as u32,
        }
    }
    /// Seconds as f64.
    pub fn as_secs(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// std_msgs/Header.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Simulated time of the message.
    pub stamp: Time,
    /// Frame of the message's vectors (`rotor_hub` or `blade`).
    pub frame_id: String,
}

/// Every azimuth step of one revolution, published by rotor_sim once the revolution
/// is complete. Per-step arrays have `steps_per_rev` entries, sample `k` taken at the
/// start of step `k`, azimuth `psi_k = 2 pi k / steps_per_rev` of the reference blade
/// (blade 0). Per-blade arrays are blade-major: index `blade * steps_per_rev + k`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RevolutionSamples {
    /// Stamp of the first sample; frame `rotor_hub`.
    pub header: Header,
    /// Revolution number, from 0.
    pub revolution: u64,
    /// Azimuth steps per revolution.
    pub steps_per_rev: u32,
    /// Number of blades Nb.
    pub blades: u32,
    /// Step index of each sample (0..steps_per_rev).
    pub step: Vec<u32>,
    /// Azimuth psi of blade 0 at each sample, rad.
    pub azimuth: Vec<f64>,
    /// Fixed-frame hub force along x (rotor_hub), N.
    pub hub_fx: Vec<f64>,
    /// Fixed-frame hub force along y, N.
    pub hub_fy: Vec<f64>,
    /// Fixed-frame hub force along z, N.
    pub hub_fz: Vec<f64>,
    /// Fixed-frame hub moment about x (rolling), N m.
    pub hub_mx: Vec<f64>,
    /// Fixed-frame hub moment about y (pitching), N m.
    pub hub_my: Vec<f64>,
    /// Fixed-frame hub moment about z (torque reaction), N m.
    pub hub_mz: Vec<f64>,
    /// Blade root radial force (blade frame x, positive outward pull on the hub), N.
    pub root_fx: Vec<f64>,
    /// Blade root in-plane shear (blade frame y, towards the leading edge), N.
    pub root_fy: Vec<f64>,
    /// Blade root vertical shear (blade frame z, up), N.
    pub root_fz: Vec<f64>,
    /// Blade root moment about the rotor centre, component along blade x (torsion,
    /// nose up positive), N m. Root moments are right-handed vector components in the
    /// blade frame, so an upward load outboard gives a negative root_my.
    pub root_mx: Vec<f64>,
    /// Blade root flap bending moment: component along blade y, N m.
    pub root_my: Vec<f64>,
    /// Blade root lag bending moment: component along blade z, N m.
    pub root_mz: Vec<f64>,
    /// Trailing-edge flap deflection delta, positive trailing edge down, rad (per blade
    /// per step, blade-major like the root loads; blade b at psi + 2 pi b / Nb).
    pub flap_angle: Vec<f64>,
    /// Flap hinge moment M_delta from aerodynamic and inertial loads, positive trailing
    /// edge down, N m.
    pub hinge_moment: Vec<f64>,
    /// Instantaneous flap actuation power P = -M_delta d(delta)/dt (eq. 20), W.
    pub flap_power: Vec<f64>,
    /// Force scale m Omega^2 R^2 (N): nondimensional force = SI / force_scale.
    pub force_scale: f64,
    /// Moment scale m Omega^2 R^3 (N m).
    pub moment_scale: f64,
    /// Power scale m Omega^3 R^3 (W).
    pub power_scale: f64,
    /// Largest change of a blade state over this revolution (max-norm of
    /// x(end) - x(start), nondimensional): zero for a periodic response.
    pub periodicity_residual: f64,
    /// Free-wake circulation residual of eq. 6 (negative when no free wake runs).
    pub wake_residual: f64,
    /// The trim this revolution flew with had converged.
    pub trim_converged: bool,
    /// Largest trim residual (nondimensional).
    pub trim_residual: f64,
    /// Free wake: RMS tip-vortex node movement of the revolution's geometry update, R
    /// (0: geometry not updated; negative without a free wake).
    pub wake_geometry_residual: f64,
}

/// Per-revolution harmonics computed by hub_analyzer from one RevolutionSamples.
/// `x(psi) = cos[0] + sum_n cos[n] cos(n psi) + sin[n] sin(n psi)` (cos[0] is the mean,
/// sin[0] = 0), psi the azimuth of blade 0.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HubHarmonics {
    /// Stamp of the analysed revolution; frame `rotor_hub`.
    pub header: Header,
    /// Revolution analysed.
    pub revolution: u64,
    /// Number of blades Nb.
    pub blades: u32,
    /// Highest hub harmonic n (harmonics 0..=hub_max_harmonic).
    pub hub_max_harmonic: u32,
    /// Hub load cosine coefficients, index `load * (hub_max_harmonic + 1) + n`, loads in
    /// HUB_LOAD_NAMES order, SI.
    pub hub_cos: Vec<f64>,
    /// Hub load sine coefficients, same layout.
    pub hub_sin: Vec<f64>,
    /// Lowest root-load harmonic analysed.
    pub root_harmonic_min: u32,
    /// Highest root-load harmonic analysed.
    pub root_harmonic_max: u32,
    /// Root load cosine coefficients, index
    /// `(blade * 6 + load) * n_root + (n - root_harmonic_min)`, loads in the order
    /// fx fy fz mx my mz of RevolutionSamples, SI.
    pub root_cos: Vec<f64>,
    /// Root load sine coefficients, same layout.
    pub root_sin: Vec<f64>,
    /// Copied from the samples.
    pub force_scale: f64,
    /// Copied from the samples.
    pub moment_scale: f64,
    /// Copied from the samples.
    pub periodicity_residual: f64,
    /// Copied from the samples.
    pub wake_residual: f64,
    /// Copied from the samples.
    pub trim_converged: bool,
    /// Copied from the samples.
    pub trim_residual: f64,
    /// Free wake: RMS tip-vortex node movement of the revolution's geometry update, R
    /// (0: geometry not updated; negative without a free wake).
    pub wake_geometry_residual: f64,
}

/// Flap harmonics for one revolution, sent by a controller in answer to every
/// HubHarmonics(k): `delta(psi_b) = sum_j cos_rad[j] cos(n_j psi_b) + sin_rad[j]
/// sin(n_j psi_b)` with psi_b the azimuth of each blade.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FlapCommand {
    /// Stamp of the HubHarmonics answered.
    pub header: Header,
    /// Revolution that flies this command (k + 1).
    pub for_revolution: u64,
    /// Controller step index.
    pub step: u32,
    /// Why: "settling", "baseline", "identify", "control", "hold", "open_loop".
    pub mode: String,
    /// Harmonic numbers n_j (per rev).
    pub harmonics: Vec<u32>,
    /// Cosine amplitudes, rad.
    pub cos_rad: Vec<f64>,
    /// Sine amplitudes, rad.
    pub sin_rad: Vec<f64>,
}

/// Trim state after a revolution: the unknowns of eq. 4 flown in that revolution and
/// the six equilibrium residuals of its mean hub loads (three forces, three moments
/// about the c.g.).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrimState {
    /// Stamp at the end of the revolution.
    pub header: Header,
    /// Revolution after which this trim applies.
    pub revolution: u64,
    /// Rotor trim pitching angle alpha_R (forward tilt positive), rad.
    pub alpha_r: f64,
    /// Collective pitch theta_0 at 0.75 R, rad.
    pub theta_0: f64,
    /// Lateral cyclic theta_1c, rad.
    pub theta_1c: f64,
    /// Longitudinal cyclic theta_1s, rad.
    pub theta_1s: f64,
    /// Tail-rotor collective theta_p, rad.
    pub theta_tr: f64,
    /// Rotor trim rolling angle phi_R (advancing side down positive), rad.
    pub phi_r: f64,
    /// Residuals: Fx, Fy, Fz, Mx, My, Mz equilibrium of the helicopter, relative to the
    /// weight W (forces) and W R (moments).
    pub residuals: Vec<f64>,
    /// All residuals below tolerance.
    pub converged: bool,
    /// Trim update count.
    pub iteration: u32,
}

/// Live view of one azimuth step (per-blade arrays, one entry per blade).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RotorState {
    /// Sim time of the step; frame `rotor_hub`.
    pub header: Header,
    /// Revolution.
    pub revolution: u64,
    /// Azimuth step within the revolution.
    pub step: u32,
    /// psi of blade 0, rad.
    pub azimuth: f64,
    /// Blade flap angle beta, rad.
    pub flap: Vec<f64>,
    /// Blade lag angle zeta (aft positive), rad.
    pub lag: Vec<f64>,
    /// Blade elastic twist phi (nose up), rad.
    pub twist: Vec<f64>,
    /// Trailing-edge flap deflection delta, rad.
    pub flap_angle: Vec<f64>,
    /// Flap hinge moment, N m.
    pub hinge_moment: Vec<f64>,
    /// Flap power, W.
    pub flap_power: Vec<f64>,
}

/// What the controller did with one HubHarmonics.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerStatus {
    /// Stamp of the HubHarmonics answered.
    pub header: Header,
    /// Revolution answered.
    pub revolution: u64,
    /// Controller step index.
    pub step: u32,
    /// Phase: "wait_settle", "baseline", "identify", "control", "converged" (an
    /// unconstrained optimum), "saturated" (held by a flap limit) or "hold" (out of
    /// steps).
    pub phase: String,
    /// Vibration index J_z = z^T W_z z of the last settled z (nondimensional).
    pub j_z: f64,
    /// sqrt(J_z) of the baseline (u = 0).
    pub baseline_sqrt_jz: f64,
    /// sqrt(J_z) now.
    pub sqrt_jz: f64,
    /// The last optimal u met a flap angle or rate limit.
    pub saturated: bool,
    /// The controller has converged to an unconstrained optimum (false for a
    /// saturated end).
    pub converged: bool,
    /// Flap harmonics in use.
    pub harmonics: Vec<u32>,
    /// Cosine amplitudes in use, rad.
    pub cos_rad: Vec<f64>,
    /// Sine amplitudes in use, rad.
    pub sin_rad: Vec<f64>,
    /// Weights in force: W_z, W_u, W_du (scalars on the identity).
    pub weights: Vec<f64>,
    /// Peak flap angle of the last step's unconstrained optimum u* (eq. 18), rad: what
    /// the flap would need without its limits.
    pub unconstrained_peak_rad: f64,
}

/// The .msg definitions of the package, by type name, as ROS 2 tools read them (the
/// bag recorder writes them as MCAP schemas).
/// Decimated telemetry for plotting tools (topic rotor/telemetry). Per-blade arrays
/// have one entry per blade.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Telemetry {
    /// Sim time of the step, frame rotor_hub.
    pub header: Header,
    /// Revolution.
    pub revolution: u64,
    /// Azimuth step within the revolution.
    pub step: u32,
    /// psi of blade 0, rad.
    pub azimuth: f64,
    /// Tip out-of-plane deflection, up positive, m.
    pub tip_flap: Vec<f64>,
    /// Tip in-plane deflection, aft positive, m.
    pub tip_lag: Vec<f64>,
    /// Tip elastic twist, nose up, rad.
    pub tip_twist: Vec<f64>,
    /// Trailing-edge flap deflection delta, trailing edge down, rad.
    pub flap_angle: Vec<f64>,
    /// Blade root radial force, N.
    pub root_fx: Vec<f64>,
    /// Blade root in-plane shear, N.
    pub root_fy: Vec<f64>,
    /// Blade root vertical shear, N.
    pub root_fz: Vec<f64>,
    /// Root moment, blade x component (torsion), N m.
    pub root_mx: Vec<f64>,
    /// Root moment, blade y component (flap bending), N m.
    pub root_my: Vec<f64>,
    /// Root moment, blade z component (lag bending), N m.
    pub root_mz: Vec<f64>,
    /// Hub force x (aft), N.
    pub hub_fx: f64,
    /// Hub force y (starboard), N.
    pub hub_fy: f64,
    /// Hub force z (up), N.
    pub hub_fz: f64,
    /// Hub moment about x, N m.
    pub hub_mx: f64,
    /// Hub moment about y, N m.
    pub hub_my: f64,
    /// Hub moment about z, N m.
    pub hub_mz: f64,
}

pub const MSG_DEFINITIONS: [(&str, &str); 7] = [
    (
        "RevolutionSamples",
        include_str!("../msg/RevolutionSamples.msg"),
    ),
    ("HubHarmonics", include_str!("../msg/HubHarmonics.msg")),
    ("FlapCommand", include_str!("../msg/FlapCommand.msg")),
    ("TrimState", include_str!("../msg/TrimState.msg")),
    (
        "ControllerStatus",
        include_str!("../msg/ControllerStatus.msg"),
    ),
    ("RotorState", include_str!("../msg/RotorState.msg")),
    ("Telemetry", include_str!("../msg/Telemetry.msg")),
];

/// Standard ROS 2 message types the nodes publish, with the same field layout (CDR is
/// positional, so these serialize exactly as the ROS 2 types).
pub mod std_types {
    use super::{Header, Time};
    use serde::{Deserialize, Serialize};

    /// geometry_msgs/Vector3.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Vector3 {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
    }

    /// geometry_msgs/Wrench.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Wrench {
        /// Force, N.
        pub force: Vector3,
        /// Torque, N m.
        pub torque: Vector3,
    }

    /// geometry_msgs/WrenchStamped: the hub loads per step (topic rotor/hub_wrench).
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct WrenchStamped {
        /// Sim time and frame (`rotor_hub`).
        pub header: Header,
        /// The rotor's loads on the hub.
        pub wrench: Wrench,
    }

    /// geometry_msgs/Quaternion.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Quaternion {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
        /// w.
        pub w: f64,
    }

    /// geometry_msgs/Transform.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Transform {
        /// Translation, m.
        pub translation: Vector3,
        /// Rotation.
        pub rotation: Quaternion,
    }

    /// geometry_msgs/TransformStamped.
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct TransformStamped {
        /// Stamp and parent frame.
        pub header: Header,
        /// Child frame.
        pub child_frame_id: String,
        /// Parent-to-child transform.
        pub transform: Transform,
    }

    /// tf2_msgs/TFMessage (topic /tf): the rotor hub's trim attitude.
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct TFMessage {
        /// Transforms.
        pub transforms: Vec<TransformStamped>,
    }

    /// rosgraph_msgs/Clock (topic /clock).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct Clock {
        /// Sim time.
        pub clock: Time,
    }

    /// diagnostic_msgs/KeyValue.
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct KeyValue {
        /// What the value is.
        pub key: String,
        /// The value, as text.
        pub value: String,
    }

    /// diagnostic_msgs/DiagnosticStatus: one node's state.
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct DiagnosticStatus {
        /// OK 0, WARN 1, ERROR 2, STALE 3.
        pub level: u8,
        /// What is reported on (`acf_controller: state`).
        pub name: String,
        /// The state in a few words.
        pub message: String,
        /// What it runs on.
        pub hardware_id: String,
        /// Figures of the state.
        pub values: Vec<KeyValue>,
    }

    /// diagnostic_msgs/DiagnosticArray (topic /diagnostics).
    #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
    pub struct DiagnosticArray {
        /// Wall time of the report; frame empty.
        pub header: Header,
        /// One status per reporting part (one per acf node).
        pub status: Vec<DiagnosticStatus>,
    }
}

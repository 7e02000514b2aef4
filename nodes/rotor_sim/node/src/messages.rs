//! Results as acf_msgs messages (SI, README "Topics"), built the same way in one
//! process and in the ROS 2 node so both give identical numbers.

use acf_msgs::{Header, RevolutionSamples, Time, TrimState};
use rotor_sim::rotor::RevolutionResult;
use rotor_sim::scaling::Scaling;

fn header(t: f64, frame: &str) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: frame.to_string(),
    }
}

/// RevolutionSamples of one revolution; `wake_residual` < 0 when no free wake runs.
pub fn revolution_samples(
    r: &RevolutionResult,
    sc: &Scaling,
    wake_residual: f64,
) -> RevolutionSamples {
    let n = r.steps;
    let nb = r.root.len();
    let (f, m, p) = (sc.force(), sc.moment(), sc.power());
    let hub = |i: usize, s: f64| r.hub.iter().map(|h| h[i] * s).collect::<Vec<f64>>();
    let root = |i: usize, s: f64| {
        r.root
            .iter()
            .flat_map(|b| b.iter().map(move |x| x[i] * s))
            .collect::<Vec<f64>>()
    };
    let flat = |v: &Vec<Vec<f64>>, s: f64| {
        v.iter()
            .flat_map(|b| b.iter().map(move |x| x * s))
            .collect::<Vec<f64>>()
    };
    RevolutionSamples {
        header: header(sc.time(r.t0), "rotor_hub"),
        revolution: r.revolution,
        steps_per_rev: n as u32,
        blades: nb as u32,
        step: (0..n as u32).collect(),
        azimuth: (0..n)
            .map(|k| 2.0 * std::f64::consts::PI * k as f64 / n as f64)
            .collect(),
        hub_fx: hub(0, f),
        hub_fy: hub(1, f),
        hub_fz: hub(2, f),
        hub_mx: hub(3, m),
        hub_my: hub(4, m),
        hub_mz: hub(5, m),
        root_fx: root(0, f),
        root_fy: root(1, f),
        root_fz: root(2, f),
        root_mx: root(3, m),
        root_my: root(4, m),
        root_mz: root(5, m),
        flap_angle: flat(&r.flap_angle, 1.0),
        hinge_moment: flat(&r.hinge_moment, m),
        flap_power: flat(&r.flap_power, p),
        force_scale: f,
        moment_scale: m,
        power_scale: p,
        periodicity_residual: r.periodicity_residual,
        wake_residual,
        trim_converged: r.trim_converged,
        trim_residual: r.trim_residuals.iter().map(|x| x.abs()).fold(0.0, f64::max),
        wake_geometry_residual: r.wake_geometry_residual,
    }
}

/// TrimState after a revolution: the trim flown and the residuals of its loads.
pub fn trim_state(r: &RevolutionResult, sc: &Scaling) -> TrimState {
    let t_end = r.t0 + 2.0 * std::f64::consts::PI;
    TrimState {
        header: header(sc.time(t_end), "rotor_hub"),
        revolution: r.revolution,
        alpha_r: r.trim[0],
        theta_0: r.trim[1],
        theta_1c: r.trim[2],
        theta_1s: r.trim[3],
        theta_tr: r.trim[4],
        phi_r: r.trim[5],
        residuals: r.trim_residuals.to_vec(),
        converged: r.trim_converged,
        iteration: r.trim_iteration,
    }
}

/// The live view of a revolution (README "Topics": per step a RotorState and a
/// WrenchStamped, plus /clock), every `decimation` steps.
pub fn live_view(
    r: &RevolutionResult,
    samples: &RevolutionSamples,
    sc: &Scaling,
    decimation: usize,
) -> Vec<(
    acf_msgs::RotorState,
    acf_msgs::std_types::WrenchStamped,
    acf_msgs::std_types::Clock,
)> {
    use acf_msgs::std_types::{Clock, Vector3, Wrench, WrenchStamped};
    let nb = r.root.len();
    let n = r.steps;
    (0..n)
        .step_by(decimation.max(1))
        .map(|j| {
            let t = sc.time(r.t0 + samples.azimuth[j]);
            let header = header(t, "rotor_hub");
            let per = |v: &Vec<f64>| (0..nb).map(|b| v[b * n + j]).collect::<Vec<f64>>();
            let st = acf_msgs::RotorState {
                header: header.clone(),
                revolution: r.revolution,
                step: j as u32,
                azimuth: samples.azimuth[j],
                flap: (0..nb).map(|b| r.blade_angles[b][j][0]).collect(),
                lag: (0..nb).map(|b| r.blade_angles[b][j][1]).collect(),
                twist: (0..nb).map(|b| r.blade_angles[b][j][2]).collect(),
                flap_angle: per(&samples.flap_angle),
                hinge_moment: per(&samples.hinge_moment),
                flap_power: per(&samples.flap_power),
            };
            let w = WrenchStamped {
                header,
                wrench: Wrench {
                    force: Vector3 {
                        x: samples.hub_fx[j],
                        y: samples.hub_fy[j],
                        z: samples.hub_fz[j],
                    },
                    torque: Vector3 {
                        x: samples.hub_mx[j],
                        y: samples.hub_my[j],
                        z: samples.hub_mz[j],
                    },
                },
            };
            (
                st,
                w,
                Clock {
                    clock: Time::from_secs(t),
                },
            )
        })
        .collect()
}

/// rotor/telemetry of one revolution, every `decimation` steps: tip deflections from
/// the live view's angles times the blade length `length` (R; `Blade::angles` gives
/// tip deflection over length for the elastic blade and the joint angles of the rigid
/// one, whose tip then sits at (R - e) sin(beta), taken as (R - e) beta), the flap angle,
/// and the root and hub loads of `samples` (already SI).
pub fn telemetry(
    r: &RevolutionResult,
    samples: &RevolutionSamples,
    sc: &Scaling,
    decimation: usize,
    length: f64,
) -> Vec<acf_msgs::Telemetry> {
    let nb = r.root.len();
    let n = r.steps;
    let tip = length * sc.radius_m;
    (0..n)
        .step_by(decimation.max(1))
        .map(|j| {
            let per = |v: &Vec<f64>| (0..nb).map(|b| v[b * n + j]).collect::<Vec<f64>>();
            let angle = |i: usize| (0..nb).map(move |b| r.blade_angles[b][j][i]);
            acf_msgs::Telemetry {
                header: header(sc.time(r.t0 + samples.azimuth[j]), "rotor_hub"),
                revolution: r.revolution,
                step: j as u32,
                azimuth: samples.azimuth[j],
                tip_flap: angle(0).map(|a| a * tip).collect(),
                tip_lag: angle(1).map(|a| a * tip).collect(),
                tip_twist: angle(2).collect(),
                flap_angle: per(&samples.flap_angle),
                root_fx: per(&samples.root_fx),
                root_fy: per(&samples.root_fy),
                root_fz: per(&samples.root_fz),
                root_mx: per(&samples.root_mx),
                root_my: per(&samples.root_my),
                root_mz: per(&samples.root_mz),
                hub_fx: samples.hub_fx[j],
                hub_fy: samples.hub_fy[j],
                hub_fz: samples.hub_fz[j],
                hub_mx: samples.hub_mx[j],
                hub_my: samples.hub_my[j],
                hub_mz: samples.hub_mz[j],
            }
        })
        .collect()
}

/// The hub's trim attitude after a revolution as /tf: parent `world` (level, with the
/// hub's axes at zero attitude: x aft, y starboard, z up), child `rotor_hub`, rotated
/// by the attitude of the trim (alpha_R nose down, then phi_R).
pub fn trim_tf(r: &RevolutionResult, sc: &Scaling) -> acf_msgs::std_types::TFMessage {
    use acf_msgs::std_types::{Quaternion, TFMessage, Transform, TransformStamped, Vector3};
    let m = rotor_sim::trim::propulsive::attitude(r.trim[0], r.trim[5]);
    let q = nalgebra::UnitQuaternion::from_matrix(&m);
    let t_end = r.t0 + 2.0 * std::f64::consts::PI;
    TFMessage {
        transforms: vec![TransformStamped {
            header: header(sc.time(t_end), "world"),
            child_frame_id: "rotor_hub".into(),
            transform: Transform {
                translation: Vector3::default(),
                rotation: Quaternion {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
            },
        }],
    }
}

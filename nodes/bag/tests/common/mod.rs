//! Sample messages of every type (plausible values) shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use acf_bag::{cdr_bytes, BagWriter, Durability, Log, Qos, Reliability, TopicInfo};
use acf_msgs::std_types::{Clock, Vector3, Wrench, WrenchStamped};
use acf_msgs::*;

pub fn tmp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("acf_bag_tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

pub fn header(t: f64) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: "rotor_hub".into(),
    }
}

pub fn revolution() -> RevolutionSamples {
    let n = 8usize;
    let f = |k: f64| (0..n).map(|i| k * i as f64 - 0.5).collect::<Vec<_>>();
    RevolutionSamples {
        header: header(1.25),
        revolution: 3,
        steps_per_rev: n as u32,
        blades: 4,
        step: (0..n as u32).collect(),
        azimuth: f(0.785),
        hub_fx: f(1.0),
        hub_fy: f(2.0),
        hub_fz: f(3.0),
        hub_mx: f(4.0),
        hub_my: f(5.0),
        hub_mz: f(6.0),
        root_fx: f(7.0),
        root_fy: f(8.0),
        root_fz: f(9.0),
        root_mx: f(10.0),
        root_my: f(11.0),
        root_mz: f(12.0),
        flap_angle: f(0.01),
        hinge_moment: f(0.02),
        flap_power: f(0.03),
        force_scale: 1.5e5,
        moment_scale: 9.0e5,
        power_scale: 2.0e7,
        periodicity_residual: 1e-6,
        wake_residual: -1.0,
        trim_converged: true,
        trim_residual: 2e-5,
        wake_geometry_residual: -1.0,
    }
}

pub fn harmonics() -> HubHarmonics {
    HubHarmonics {
        header: header(1.5),
        revolution: 3,
        blades: 4,
        hub_max_harmonic: 8,
        hub_cos: (0..54).map(|i| i as f64 * 0.1).collect(),
        hub_sin: (0..54).map(|i| -(i as f64) * 0.1).collect(),
        root_harmonic_min: 1,
        root_harmonic_max: 5,
        root_cos: vec![1.0; 120],
        root_sin: vec![-1.0; 120],
        force_scale: 1.5e5,
        moment_scale: 9.0e5,
        periodicity_residual: 3e-7,
        wake_residual: 0.001,
        trim_converged: false,
        trim_residual: 0.5,
        wake_geometry_residual: 0.002,
    }
}

pub fn flap_command() -> FlapCommand {
    FlapCommand {
        header: header(1.5),
        for_revolution: 4,
        step: 2,
        mode: "control".into(),
        harmonics: vec![2, 3, 4, 5],
        cos_rad: vec![0.01, -0.02, 0.003, 0.0],
        sin_rad: vec![0.0, 0.005, -0.001, 0.02],
    }
}

pub fn trim() -> TrimState {
    TrimState {
        header: header(2.0),
        revolution: 5,
        alpha_r: -0.05,
        theta_0: 0.14,
        theta_1c: 0.01,
        theta_1s: -0.06,
        theta_tr: 0.12,
        phi_r: 0.02,
        residuals: vec![1e-4, -2e-4, 3e-4, -4e-4, 5e-4, -6e-4],
        converged: true,
        iteration: 7,
    }
}

pub fn rotor_state() -> RotorState {
    RotorState {
        header: header(2.01),
        revolution: 5,
        step: 17,
        azimuth: 1.2,
        flap: vec![0.05; 4],
        lag: vec![-0.01; 4],
        twist: vec![0.002; 4],
        flap_angle: vec![0.03, -0.03, 0.01, -0.01],
        hinge_moment: vec![1.0, 2.0, 3.0, 4.0],
        flap_power: vec![10.0, -5.0, 2.5, 0.0],
    }
}

pub fn status() -> ControllerStatus {
    ControllerStatus {
        header: header(1.5),
        revolution: 3,
        step: 2,
        phase: "identify".into(),
        j_z: 0.25,
        baseline_sqrt_jz: 0.9,
        sqrt_jz: 0.5,
        saturated: false,
        converged: false,
        harmonics: vec![2, 3, 4, 5],
        cos_rad: vec![0.0; 4],
        sin_rad: vec![0.001; 4],
        weights: vec![1.0, 0.01, 0.1],
        unconstrained_peak_rad: 0.2,
    }
}

pub fn wrench() -> WrenchStamped {
    WrenchStamped {
        header: header(2.02),
        wrench: Wrench {
            force: Vector3 {
                x: 1.0,
                y: -2.0,
                z: 3.5e4,
            },
            torque: Vector3 {
                x: 10.0,
                y: 20.0,
                z: -3.0e3,
            },
        },
    }
}

pub fn clock() -> Clock {
    Clock {
        clock: Time {
            sec: 2,
            nanosec: 20_000_000,
        },
    }
}

pub fn log() -> Log {
    Log {
        stamp: Time { sec: 2, nanosec: 5 },
        level: Log::INFO,
        name: "rotor_sim".into(),
        msg: "trim converged".into(),
        file: "rotor_sim.rs".into(),
        function: "run".into(),
        line: 42,
    }
}

pub fn qos() -> Qos {
    Qos::default()
}

/// Writes one message of every type, returns (topic, time, cdr) in write order.
pub fn write_all(w: &mut BagWriter) -> Vec<(String, u64, Vec<u8>)> {
    let topics: Vec<(&str, &str, Vec<u8>)> = vec![
        (
            "/rotor/revolution",
            "acf_msgs/msg/RevolutionSamples",
            cdr_bytes(&revolution()).unwrap(),
        ),
        (
            "/rotor/hub_harmonics",
            "acf_msgs/msg/HubHarmonics",
            cdr_bytes(&harmonics()).unwrap(),
        ),
        (
            "/acf/flap_command",
            "acf_msgs/msg/FlapCommand",
            cdr_bytes(&flap_command()).unwrap(),
        ),
        (
            "/rotor/trim",
            "acf_msgs/msg/TrimState",
            cdr_bytes(&trim()).unwrap(),
        ),
        (
            "/acf/status",
            "acf_msgs/msg/ControllerStatus",
            cdr_bytes(&status()).unwrap(),
        ),
        (
            "/rotor/state",
            "acf_msgs/msg/RotorState",
            cdr_bytes(&rotor_state()).unwrap(),
        ),
        (
            "/rotor/hub_wrench",
            "geometry_msgs/msg/WrenchStamped",
            cdr_bytes(&wrench()).unwrap(),
        ),
        (
            "/clock",
            "rosgraph_msgs/msg/Clock",
            cdr_bytes(&clock()).unwrap(),
        ),
        (
            "/rosout",
            "rcl_interfaces/msg/Log",
            cdr_bytes(&log()).unwrap(),
        ),
    ];
    let mut out = Vec::new();
    for (i, (topic, ty, cdr)) in topics.into_iter().enumerate() {
        let mut q = qos();
        if topic == "/rosout" {
            q = Qos {
                reliability: Reliability::Reliable,
                durability: Durability::TransientLocal,
                depth: 1000,
            };
        }
        if topic == "/rotor/state" {
            q.reliability = Reliability::BestEffort;
        }
        w.add_topic(&TopicInfo::new(topic, ty, q)).unwrap();
        let t = 1_000_000_000 + i as u64 * 1_000_000;
        w.write_cdr(topic, t, &cdr).unwrap();
        out.push((topic.to_string(), t, cdr));
    }
    out
}

/// A writer with `chunk_size`-byte chunks, no compression level set, and the given
/// (topic, type) pairs added with `qos()`.
pub fn small_chunk_writer(dir: &Path, chunk_size: u64, topics: &[(&str, &str)]) -> BagWriter {
    let mut w = BagWriter::create_with_options(
        dir,
        acf_bag::BagOptions {
            chunk_size,
            compression_level: 0,
        },
    )
    .unwrap();
    for (name, ty) in topics {
        w.add_topic(&TopicInfo::new(name, ty, qos())).unwrap();
    }
    w
}

/// Record one case of the fault suite once its checks have passed (the workspace's
/// `target/fault-suite/records.jsonl`, tallied by `tests/fault_suite.py`). `case` must
/// not hold a double quote or a backslash (written as a JSON string as it is).
#[allow(dead_code)]
pub fn fault_case(group: &str, case: &str, figures: &[(&str, u64)]) {
    use std::io::Write;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fault-suite");
    std::fs::create_dir_all(&dir).expect("target/fault-suite");
    let figs: Vec<String> = figures
        .iter()
        .map(|(k, v)| format!("\"{k}\": {v}"))
        .collect();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("records.jsonl"))
        .expect("records.jsonl");
    // One write(2) per line: tests run in parallel (see the workspace's tests/common).
    let line = format!(
        "{{\"group\": \"{group}\", \"case\": \"{case}\", \"figures\": {{{}}}}}\n",
        figs.join(", ")
    );
    f.write_all(line.as_bytes()).expect("records.jsonl");
}

//! The rotor_sim node's parameters and messages, on the rotor model's results.

use rotor_sim::rotor::{RevolutionResult, Rotor};
use rotor_sim::trim::propulsive::attitude;

/// rotor_sim's configuration from a params file's text.
fn load(text: &str) -> Result<rotor_sim::config::RotorConfig, String> {
    use acf_common::{collect_entries, resolve, ParamsFile};
    let file = ParamsFile::parse_str(text, std::path::Path::new("case.yaml")).unwrap();
    let entries = collect_entries(&[file], &[], "/rotor_sim");
    let p = resolve(
        &rotor_sim_node::params::declarations(),
        &entries,
        "rotor_sim",
    )
    .unwrap();
    rotor_sim_node::params::from_resolved(&p)
        .map(|(c, _, _)| c)
        .map_err(|e| e.to_string())
}

/// RFA aerodynamics with harmonic balance is refused at parameter load, naming
/// solver.method; the time domain takes the same models.
#[test]
fn rfa_with_harmonic_balance_is_refused_at_parameter_load() {
    let e = load("rotor_sim:\n  ros__parameters:\n    solver: { method: harmonic_balance }\n    aero: { model: rfa }\n")
        .unwrap_err();
    assert!(e.contains("solver.method") && e.contains("rfa"), "{e}");
    assert!(load("rotor_sim:\n  ros__parameters:\n    aero: { model: rfa }\n").is_ok());
}

fn trimmed(mu: f64) -> (Rotor, RevolutionResult) {
    let mut cfg = rotor_sim::config::RotorConfig::default();
    cfg.flight.advance_ratio = mu;
    let mut rotor = Rotor::new(cfg).expect("Table 1 rotor builds");
    let (r, ok) = rotor
        .run_to_convergence(1e-8, 80, &mut |_| {})
        .expect("no divergence");
    assert!(ok, "Table 1 rotor did not trim at mu = {mu}");
    (rotor, r)
}

/// /tf carries the trim attitude: its quaternion turns the hub's z axis (the shaft)
/// into the direction the attitude matrix gives, forward-tilted for propulsive trim.
#[test]
fn tf_quaternion_is_the_trim_attitude() {
    let (_, r) = trimmed(0.30);
    let sc = rotor_sim::scaling::Scaling {
        radius_m: 4.91,
        omega_rad_s: 44.4,
        mass_per_length_kg_m: 5.567,
        air_density_kg_m3: 1.225,
        speed_of_sound_m_s: 340.3,
    };
    let tf = rotor_sim_node::messages::trim_tf(&r, &sc);
    let q = &tf.transforms[0].transform.rotation;
    let uq =
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
    let z = uq * nalgebra::Vector3::z();
    let expect = attitude(r.trim[0], r.trim[5]) * nalgebra::Vector3::z();
    assert!((z - expect).norm() < 1e-12, "{z:?} vs {expect:?}");
    assert!(
        z.x < 0.0,
        "shaft tilted forward (towards -x) in propulsive trim"
    );
    assert_eq!(tf.transforms[0].header.frame_id, "world");
    assert_eq!(tf.transforms[0].child_frame_id, "rotor_hub");
}

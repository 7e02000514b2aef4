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

/// A Bo105-sized SI scaling (R 4.91 m, Omega 44.4 rad/s, sea-level air).
fn bo105() -> rotor_sim::scaling::Scaling {
    rotor_sim::scaling::Scaling {
        radius_m: 4.91,
        omega_rad_s: 44.4,
        mass_per_length_kg_m: 5.567,
        air_density_kg_m3: 1.225,
        speed_of_sound_m_s: 340.3,
    }
}

/// /tf carries the trim attitude: its quaternion turns the hub's z axis (the shaft)
/// into the direction the attitude matrix gives, forward-tilted for propulsive trim.
#[test]
fn tf_quaternion_is_the_trim_attitude() {
    let (_, r) = trimmed(0.30);
    let sc = bo105();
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

/// rotor/telemetry agrees with the revolution it samples: every 30th step, the tip
/// deflection of the rigid blade (R - e) beta R, the flap angle and the root and hub
/// loads of RevolutionSamples at that step, and it sums the blades' root vertical shears
/// to about the hub's thrust (the in-plane terms rotate into the hub frame; thrust does
/// not: hub z is the sum of the root z shears).
#[test]
fn telemetry_samples_the_revolution() {
    let (rotor, r) = trimmed(0.15);
    let sc = bo105();
    let s = rotor_sim_node::messages::revolution_samples(&r, &sc, -1.0);
    let e = rotor.blade().root();
    let t = rotor_sim_node::messages::telemetry(&r, &s, &sc, 30, 1.0 - e);
    let n = r.steps;
    let nb = r.root.len();
    assert_eq!(t.len(), n.div_ceil(30));
    for (i, m) in t.iter().enumerate() {
        let j = 30 * i;
        assert_eq!(m.step as usize, j);
        assert_eq!(m.azimuth, s.azimuth[j]);
        assert_eq!(m.tip_flap.len(), nb);
        for b in 0..nb {
            let beta = r.blade_angles[b][j][0];
            assert!((m.tip_flap[b] - (1.0 - e) * beta * 4.91).abs() < 1e-12);
            assert_eq!(m.flap_angle[b], s.flap_angle[b * n + j]);
            assert_eq!(m.root_fz[b], s.root_fz[b * n + j]);
            assert_eq!(m.root_my[b], s.root_my[b * n + j]);
        }
        assert_eq!(m.hub_fz, s.hub_fz[j]);
        let sum_fz: f64 = m.root_fz.iter().sum();
        assert!(
            (sum_fz - m.hub_fz).abs() < 1e-6 * m.hub_fz.abs(),
            "root shears {sum_fz} vs hub thrust {}",
            m.hub_fz
        );
    }
}

//! Wind-tunnel trim (the correlation study's condition, paper section 6.2): shaft angle
//! set, thrust to its target and the mean hub moments to zero, then the controls held
//! so that a flap input is not trimmed out.

use rotor_sim::config::RotorConfig;
use rotor_sim::config::WindTunnel;
use rotor_sim::flap::FlapHarmonics;
use rotor_sim::rotor::Rotor;
use std::f64::consts::PI;

fn config() -> RotorConfig {
    let mut cfg = RotorConfig::default();
    cfg.flight.advance_ratio = 0.2;
    cfg.trim.wind_tunnel = Some(WindTunnel {
        shaft_angle: 2f64.to_radians(),
        thrust_coefficient: 0.0045,
    });
    cfg
}

/// Trimmed: C_T on target and zero mean hub roll and pitch moments (to the trim
/// tolerance), at the set shaft angle with no tail rotor or roll; then a 2/rev flap
/// input leaves the controls where they were and moves the thrust.
#[test]
fn trims_then_holds_the_controls() {
    let cfg = config();
    let tol = cfg.trim.tolerance;
    let rho_pi = cfg.air_density() * PI;
    let mut rotor = Rotor::new(cfg).unwrap();
    let (r, ok) = rotor
        .run_to_convergence(1e-7, 200, &mut |_| {})
        .expect("no divergence");
    assert!(ok, "not trimmed: {:?}", r.trim_residuals);
    let ct = r.mean_hub[2] / rho_pi;
    assert!((ct / 0.0045 - 1.0).abs() < 2.0 * tol, "C_T {ct}");
    let t = 0.0045 * rho_pi;
    assert!(r.mean_hub[3].abs() < 2.0 * tol * t && r.mean_hub[4].abs() < 2.0 * tol * t);
    let q = rotor.trim();
    assert_eq!(q[0], 2f64.to_radians());
    assert_eq!((q[4], q[5]), (0.0, 0.0));
    assert!(q[1] > 0.0, "collective {q:?}");

    rotor.set_flap(FlapHarmonics {
        harmonics: vec![2],
        cos: vec![5f64.to_radians()],
        sin: vec![0.0],
    });
    let mut last = r;
    for _ in 0..15 {
        last = rotor.run_revolution().unwrap();
    }
    assert_eq!(rotor.trim(), q, "the controls moved under the flap input");
    assert!(last.trim_converged, "held trim reports done");
    let ct_flap = last.mean_hub[2] / rho_pi;
    assert!(
        (ct_flap - ct).abs() > 10.0 * tol * ct,
        "a 5 deg 2/rev flap left the thrust at {ct_flap} against {ct}"
    );
}

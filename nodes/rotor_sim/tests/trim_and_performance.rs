//! Trimmed rotor against published momentum and blade-element results.

use rotor_sim::config::RotorConfig;
use rotor_sim::inflow::momentum::glauert;
use rotor_sim::rotor::{RevolutionResult, Rotor};
use rotor_sim::trim::propulsive::attitude;

fn trimmed(mu: f64) -> (Rotor, RevolutionResult) {
    let mut cfg = RotorConfig::default();
    cfg.flight.advance_ratio = mu;
    let mut rotor = Rotor::new(cfg).expect("Table 1 rotor builds");
    for _ in 0..80 {
        let r = rotor.run_revolution().expect("no divergence");
        if r.trim_converged && r.periodicity_residual < 1e-8 {
            return (rotor, r);
        }
    }
    panic!("trim did not converge in 80 revolutions at mu = {mu}");
}

/// At convergence all six equilibrium residuals of eq. 5 are within tolerance, and
/// the trimmed forces balance the weight in the inertial frame.
#[test]
fn six_trim_residuals_vanish_at_convergence() {
    let (rotor, r) = trimmed(0.30);
    let tol = rotor.config().trim.tolerance;
    for (i, f) in r.trim_residuals.iter().enumerate() {
        assert!(f.abs() < tol, "residual {i} = {f:e}");
    }
    // Vertical balance, independent of the residual code: rotor force rotated to the
    // inertial frame carries the weight (drag is horizontal; the tail rotor's share,
    // T_tr sin(phi_R), is below 1e-3 W here).
    let c = attitude(r.trim[0], r.trim[5]);
    let f = c * nalgebra::Vector3::new(r.mean_hub[0], r.mean_hub[1], r.mean_hub[2]);
    let w = rotor.helicopter().weight;
    assert!(
        (f.z - w).abs() < 2e-3 * w,
        "vertical force {} vs weight {}",
        f.z,
        w
    );
    // Propulsive trim tilts the disk forward and the shaft carries a forward force.
    assert!(r.trim[0] > 0.0 && f.x < 0.0);
}

/// Main-rotor power in forward flight against Johnson, "Helicopter Theory" (1980),
/// section 5.x: C_P = C_T lambda + sigma C_d0 (1 + 4.6 mu^2) / 8, with lambda the total
/// inflow through the disk (induced + mu tan alpha_R, so it includes the propulsive
/// power), uniform inflow. Within 10%: the formula neglects the flap-lag motion and
/// reverse flow and uses mean drag.
#[test]
fn forward_flight_power_matches_momentum_theory() {
    let (rotor, r) = trimmed(0.30);
    let cfg = rotor.config();
    let rho_pi = cfg.air_density() * std::f64::consts::PI;
    let ct = r.mean_hub[2] / rho_pi;
    let cp_sim = -r.mean_hub[5] / rho_pi;
    let v = rotor.helicopter().free_stream(&r.trim);
    let lambda = r.inflow.lambda_i - v.z;
    let mu = (v.x * v.x + v.y * v.y).sqrt();
    let cp = ct * lambda + cfg.rotor.solidity * cfg.rotor.cd0 * (1.0 + 4.6 * mu * mu) / 8.0;
    assert!(
        (cp_sim - cp).abs() < 0.10 * cp,
        "C_P simulated {cp_sim:e}, momentum theory {cp:e}"
    );
}

/// Hover with the controls held: thrust against blade-element/momentum theory of an
/// untwisted blade with lift from the hinge offset e outward,
/// C_T = (sigma a / 2)(theta (1 - e^3)/3 - lambda (1 - e^2)/2), lambda = sqrt(C_T / 2)
/// (Gessow & Myers, "Aerodynamics of the Helicopter", 1952, ch. 4), within 3%. The
/// pitch is the collective less the steady twist of the propeller moment on the soft
/// torsion spring: K_phi phi = -I_theta theta with K_phi = (nu_T^2 - 1) I_theta, so
/// theta = theta_0 (nu_T^2 - 1) / nu_T^2 (Bramwell, "Helicopter Dynamics", 1976, ch. 8).
#[test]
fn hover_thrust_matches_blade_element_momentum_theory() {
    let mut cfg = RotorConfig::default();
    cfg.flight.advance_ratio = 0.0;
    cfg.trim.held = true;
    let theta0 = 8f64.to_radians();
    cfg.trim.initial = Some([0.0, theta0, 0.0, 0.0, 0.05, 0.0]);
    let mut rotor = Rotor::new(cfg.clone()).unwrap();
    let r = rotor.settle(1e-10, 80).unwrap();
    let rho_pi = cfg.air_density() * std::f64::consts::PI;
    let ct_sim = r.mean_hub[2] / rho_pi;
    let e = rotor.blade().rigid().unwrap().hinge_offset();
    let nu2 = rotor
        .blade()
        .rigid()
        .unwrap()
        .matching
        .torsion_frequency
        .powi(2);
    let theta = theta0 * (nu2 - 1.0) / nu2;
    let k = cfg.rotor.solidity * cfg.rotor.lift_slope / 2.0;
    let mut ct = 0.005;
    for _ in 0..200 {
        ct = k * (theta * (1.0 - e.powi(3)) / 3.0 - glauert(ct, 0.0, 0.0) * (1.0 - e * e) / 2.0);
    }
    assert!(
        (ct_sim - ct).abs() < 0.03 * ct,
        "C_T simulated {ct_sim:e}, BEMT {ct:e}"
    );
    // Axisymmetric: no 1/rev in-plane hub force in hover.
    assert!(r.mean_hub[0].abs() < 1e-6 && r.mean_hub[1].abs() < 1e-6);
}

/// The periodic shooting correction reaches a periodic response in a few revolutions
/// where plain integration, with the lag mode damped by profile drag alone, has not.
#[test]
fn periodic_shooting_converges() {
    let mut cfg = RotorConfig::default();
    cfg.trim.held = true;
    cfg.trim.initial = Some([0.08, 0.15, 0.02, -0.09, 0.06, 0.0]);
    let mut a = Rotor::new(cfg.clone()).unwrap();
    cfg.solver.periodic_shooting = false;
    let mut b = Rotor::new(cfg).unwrap();
    let (mut ra, mut rb) = (1.0, 1.0);
    for _ in 0..8 {
        ra = a.run_revolution().unwrap().periodicity_residual;
        rb = b.run_revolution().unwrap().periodicity_residual;
    }
    assert!(ra < 1e-7, "with shooting {ra:e}");
    assert!(rb > 1e3 * ra, "without shooting {rb:e} vs with {ra:e}");
}

/// A diverging response stops with an error naming the revolution, step, blade and
/// state, and the revolutions before it are kept (negative lag damping is not
/// physical; it is the simplest way to make the model diverge on purpose).
#[test]
fn divergence_stops_with_a_message() {
    let mut cfg = RotorConfig::default();
    cfg.rotor.damping = [0.0, -0.2, 0.0];
    cfg.solver.periodic_shooting = false;
    cfg.trim.held = true;
    cfg.trim.initial = Some([0.08, 0.15, 0.02, -0.09, 0.06, 0.0]);
    let mut rotor = Rotor::new(cfg).unwrap();
    let mut kept = 0;
    let err = loop {
        match rotor.run_revolution() {
            Ok(_) => kept += 1,
            Err(e) => break e,
        }
        assert!(kept < 200, "did not diverge");
    };
    let msg = err.to_string();
    assert!(
        msg.contains("diverged at revolution") && msg.contains("blade"),
        "{msg}"
    );
    assert!(kept > 0, "nothing ran before the divergence");
}

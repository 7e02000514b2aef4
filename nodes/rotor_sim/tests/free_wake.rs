//! The free wake (paper section 2, eq. 1 and eq. 6) against momentum theory,
//! Landgrebe's hover contraction, Drees' linear inflow, and uniform inflow's tip lift;
//! and its Biot-Savart sums bit-identical for any thread count.

use rotor_sim::config::{InflowModel, RotorConfig};
use rotor_sim::inflow::momentum::{drees, glauert};
use rotor_sim::rotor::{RevolutionResult, Rotor};
use std::f64::consts::PI;

fn free_wake_config(mu: f64) -> RotorConfig {
    let mut cfg = RotorConfig::default();
    cfg.flight.advance_ratio = mu;
    cfg.inflow_model = InflowModel::FreeWake;
    cfg
}

fn converge(rotor: &mut Rotor, max_revs: usize) -> RevolutionResult {
    let (r, ok) = rotor
        .run_to_convergence(1e-6, max_revs, &mut |_| {})
        .expect("no divergence");
    assert!(ok, "not converged in {max_revs} revolutions: {r:?}");
    r
}

fn thrust_coefficient(rotor: &Rotor, r: &RevolutionResult) -> f64 {
    r.mean_hub[2] / (rotor.config().air_density() * PI)
}

/// Hover, collective held at 8 deg (trim off), the default resolution: the
/// area-weighted mean induced inflow over the blade annulus against momentum theory,
/// lambda = sqrt(C_T / 2) (Glauert; Johnson, "Helicopter Theory", 1980, sec. 2.3), and
/// the tip vortex's contraction against Landgrebe's prescribed wake,
/// r/R = A + (1 - A) exp(-Lambda phi), A = 0.78, Lambda = 0.145 + 27 C_T (Landgrebe,
/// J. AHS 17(4), 1972; Leishman, "Principles of Helicopter Aerodynamics", 2006,
/// eq. 10.6).
///
/// The factor between the two inflows: for this untwisted blade, blade-element momentum
/// theory puts the area mean at 0.97 sqrt(C_T / 2) without tip loss and 1.01 with
/// Prandtl's (by Cauchy-Schwarz a nonuniform inflow's mean is below sqrt(C_T / 2) for
/// the same thrust; the tip loss raises the local inflow); so the free wake's mean is
/// held to within 10% of sqrt(C_T / 2) itself. Measured: 1.06; the contraction 0.92,
/// 0.85 and 0.77 R at 90, 180 and 360 deg of age (Landgrebe 0.93, 0.88, 0.82), and
/// 0.76 R over the second turn against Landgrebe's asymptote A = 0.78.
#[test]
fn hover_inflow_and_contraction() {
    let mut rotor = Rotor::new(free_wake_config(0.0)).unwrap();
    rotor.set_trim_enabled(false);
    let q = rotor.trim();
    rotor.set_trim([0.0, 8f64.to_radians(), 0.0, 0.0, q[4], 0.0]);
    let r = converge(&mut rotor, 80);
    let ct = thrust_coefficient(&rotor, &r);
    let w = rotor.wake().unwrap();
    let mean = w.mean_inflow();
    let momentum = (ct / 2.0).sqrt();
    eprintln!(
        "hover: C_T {ct:.5}, mean lambda_i {mean:.5}, momentum {momentum:.5}, ratio {:.3}",
        mean / momentum
    );
    assert!(ct > 0.003, "C_T {ct}");
    let ratio = mean / momentum;
    assert!(
        (ratio - 1.0).abs() < 0.10,
        "mean inflow {mean} vs sqrt(C_T/2) {momentum}: ratio {ratio}"
    );
    let n = w.steps();
    let radius_at = |j: usize| {
        (0..n)
            .map(|i| {
                let p = w.tip_node(0, i, j);
                (p.x * p.x + p.y * p.y).sqrt()
            })
            .sum::<f64>()
            / n as f64
    };
    let radius = |age_deg: usize| radius_at(age_deg * n / 360);
    let lam = 0.145 + 27.0 * ct;
    let landgrebe = |age_deg: usize| 0.78 + 0.22 * (-lam * (age_deg as f64).to_radians()).exp();
    for age in [90, 180, 360] {
        eprintln!(
            "hover: tip vortex at {age} deg of age r = {:.4} (Landgrebe {:.4})",
            radius(age),
            landgrebe(age)
        );
    }
    let second_turn = (n..2 * n).map(radius_at).sum::<f64>() / n as f64;
    eprintln!("hover: tip vortex over the second turn r = {second_turn:.4} (Landgrebe A 0.78)");
    // Contracting through the first turn, along Landgrebe's curve, to his asymptote.
    assert!(radius(90) > radius(180) && radius(180) > radius(360));
    for age in [90, 180, 360] {
        assert!(
            (radius(age) - landgrebe(age)).abs() < 0.08,
            "age {age} deg: r {} vs Landgrebe {}",
            radius(age),
            landgrebe(age)
        );
    }
    assert!(
        (second_turn - 0.78).abs() < 0.05,
        "second turn: r {second_turn}"
    );
}

/// RMS of the harmonics 10/rev and up of one revolution (Parseval).
fn bvi_content(samples: &[f64]) -> f64 {
    let n_max = samples.len() / 2 - 1;
    let (c, s) = hub_analyzer::fourier::harmonics(samples, n_max);
    (10..=n_max)
        .map(|n| 0.5 * (c[n] * c[n] + s[n] * s[n]))
        .sum::<f64>()
        .sqrt()
}

/// mu = 0.15, trimmed (eq. 4): the free wake's inflow has Drees' longitudinal
/// gradient in sign and size (Drees 1949, k_x = (4/3)(1 - cos chi - 1.8 mu^2)/sin chi,
/// as quoted by Johnson 1980 and Chen, NASA TM 102219, 1989: about 1.1 here), within
/// 30% (Chen's survey of measured k_x spans more than that between the models); and
/// the tip sectional lift carries BVI impulses, harmonics 10/rev and up, that uniform
/// inflow does not.
#[test]
fn forward_flight_gradient_and_bvi() {
    let mut rotor = Rotor::new(free_wake_config(0.15)).unwrap();
    let r = converge(&mut rotor, 120);
    let w = rotor.wake().unwrap();
    let (lambda0, kx, ky) = w.linear_fit();
    let ct = thrust_coefficient(&rotor, &r);
    let lambda_free = -rotor.helicopter().free_stream(&rotor.trim()).z;
    let lambda_i = glauert(ct, 0.15, lambda_free);
    let (kx_drees, _) = drees(0.15, lambda_i + lambda_free);
    eprintln!("mu 0.15: lambda_0 {lambda0:.5} (Glauert {lambda_i:.5}), kx {kx:.3} (Drees {kx_drees:.3}), ky {ky:.3}");
    assert!(
        kx > 0.0 && (kx / kx_drees - 1.0).abs() < 0.3,
        "kx {kx} vs Drees {kx_drees}"
    );

    let mut cfg = RotorConfig::default();
    cfg.flight.advance_ratio = 0.15;
    let mut uniform = Rotor::new(cfg).unwrap();
    let ru = converge(&mut uniform, 120);
    let (fw, un) = (bvi_content(&r.tip_lift[0]), bvi_content(&ru.tip_lift[0]));
    let mean_lift = r.tip_lift[0].iter().sum::<f64>() / r.tip_lift[0].len() as f64;
    eprintln!("mu 0.15: tip lift 10/rev+ RMS free wake {fw:.3e}, uniform {un:.3e}, mean lift {mean_lift:.3e}");
    assert!(
        fw > 0.05 * mean_lift,
        "BVI content {fw} of a mean tip lift {mean_lift}"
    );
    assert!(fw > 100.0 * un, "free wake {fw} vs uniform {un}");
}

/// The Biot-Savart sums run on 1 and 2 threads give bit-identical revolutions
/// (geometry sweeps and influence coefficients included).
#[test]
fn one_and_two_threads_bit_identical() {
    let run = |threads: usize| {
        let mut cfg = free_wake_config(0.15);
        cfg.wake.threads = threads;
        let mut rotor = Rotor::new(cfg).unwrap();
        let mut hub = Vec::new();
        for _ in 0..3 {
            let r = rotor.run_revolution().unwrap();
            hub.extend(r.hub.iter().flatten().map(|v| v.to_bits()));
            hub.push(r.wake_geometry_residual.to_bits());
        }
        let w = rotor.wake().unwrap();
        assert!(w.geometry_updates() > 0, "no geometry sweep ran");
        let nodes: Vec<u64> = (0..w.steps())
            .flat_map(|i| (0..=w.age_steps()).map(move |j| (i, j)))
            .flat_map(|(i, j)| {
                let p = w.tip_node(1, i, j);
                [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
            })
            .collect();
        (hub, nodes)
    };
    let (h1, n1) = run(1);
    let (h2, n2) = run(2);
    assert!(h1 == h2, "hub loads differ between 1 and 2 threads");
    assert!(n1 == n2, "wake geometry differs between 1 and 2 threads");
}

//! The harmonic balance solver (paper section 3.3) against the time-domain one
//! (section 4.3) on the Table 1 rotor at mu = 0.30, quasisteady aerodynamics, uniform
//! inflow: the same trim and the same Nb/rev hub loads through the same Rotor
//! interface, the coupled Newton on the partitioned trim, and the models harmonic
//! balance refuses.

use hub_analyzer::fourier::harmonics;
use rotor_sim::config::{AeroModel, BladeModel, RotorConfig, SolverMethod};
use rotor_sim::rotor::{RevolutionResult, Rotor};
use std::time::Instant;

const LOADS: [&str; 6] = ["FHX", "FHY", "FHZ", "MHX", "MHY", "MHZ"];

fn config(blade: BladeModel, method: SolverMethod) -> RotorConfig {
    let mut cfg = RotorConfig {
        blade_model: blade,
        ..Default::default()
    };
    cfg.solver.method = method;
    cfg
}

/// Trim to convergence (trim residuals within `trim.tolerance`, periodic to 1e-8).
fn trimmed(cfg: RotorConfig) -> (RevolutionResult, usize, f64) {
    trimmed_to(cfg, 1e-8)
}

/// Trim to convergence, periodic to `tol`.
fn trimmed_to(cfg: RotorConfig, tol: f64) -> (RevolutionResult, usize, f64) {
    let t = Instant::now();
    let mut rotor = Rotor::new(cfg).expect("Table 1 rotor builds");
    let mut revs = 0;
    let (r, ok) = rotor
        .run_to_convergence(tol, 400, &mut |_| revs += 1)
        .expect("no divergence");
    assert!(ok, "not converged in {revs} revolutions");
    (r, revs, t.elapsed().as_secs_f64())
}

/// Cos and sin of the Nb/rev harmonic of the six fixed-frame hub loads.
fn nbrev(r: &RevolutionResult, nb: usize) -> [[f64; 2]; 6] {
    std::array::from_fn(|i| {
        let s: Vec<f64> = r.hub.iter().map(|h| h[i]).collect();
        let (c, sn) = harmonics(&s, nb);
        [c[nb], sn[nb]]
    })
}

/// The time-domain and harmonic balance trims of one blade model agree within 0.1 deg
/// on every trim variable, and their 4/rev hub loads within 5% of the largest 4/rev
/// component; prints both and the differences.
fn compare(blade: BladeModel) {
    let (td, td_revs, td_s) = trimmed(config(blade, SolverMethod::TimeDomain));
    let (hb, hb_revs, hb_s) = trimmed(config(blade, SolverMethod::HarmonicBalance));
    println!(
        "{blade:?} blade, mu = 0.30, QS, uniform: time domain {td_revs} revolutions {td_s:.1} s, \
         harmonic balance (H = 12) {hb_revs} revolutions {hb_s:.1} s"
    );
    println!(
        "{:<10} {:>14} {:>14} {:>12}",
        "trim, deg", "time domain", "harm. balance", "difference"
    );
    for (i, name) in Rotor::trim_names().iter().enumerate() {
        let (a, b) = (td.trim[i].to_degrees(), hb.trim[i].to_degrees());
        println!("{name:<10} {a:>14.5} {b:>14.5} {:>12.2e}", b - a);
        assert!((a - b).abs() < 0.1, "{name}: {a} vs {b} deg");
    }
    let nb = 4;
    let (a, b) = (nbrev(&td, nb), nbrev(&hb, nb));
    let largest = a
        .iter()
        .flat_map(|x| x.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "{:<10} {:>14} {:>14} {:>12}  (nondimensional; % of the largest 4/rev component {largest:.4e})",
        "4/rev", "time domain", "harm. balance", "difference"
    );
    for i in 0..6 {
        for (j, part) in ["cos", "sin"].iter().enumerate() {
            let d = b[i][j] - a[i][j];
            println!(
                "{:<10} {:>14.6e} {:>14.6e} {:>12.2e}  {:>6.2}%",
                format!("{} {part}", LOADS[i]),
                a[i][j],
                b[i][j],
                d,
                100.0 * d.abs() / largest
            );
            assert!(
                d.abs() < 0.05 * largest,
                "{} {part}: {} vs {}",
                LOADS[i],
                a[i][j],
                b[i][j]
            );
        }
    }
}

#[test]
fn elastic_blade_trim_and_nbrev_loads_match_time_domain() {
    compare(BladeModel::Elastic);
}

#[test]
fn rigid_blade_trim_and_nbrev_loads_match_time_domain() {
    compare(BladeModel::Rigid);
}

/// The coupled Newton of section 3.3 (trim, collocation states and inflow at once)
/// lands on the trim of the partitioned solution (harmonic balance response inside,
/// trim autopilot outside) within 0.01 deg, and leaves the rotor trimmed: the next
/// revolution is converged as it stands.
#[test]
fn coupled_newton_matches_partitioned_trim() {
    for blade in [BladeModel::Elastic, BladeModel::Rigid] {
        let (part, _, _) = trimmed(config(blade, SolverMethod::HarmonicBalance));
        let t = Instant::now();
        let mut rotor = Rotor::new(config(blade, SolverMethod::HarmonicBalance)).unwrap();
        let out = rotor.trim_harmonic_balance(1e-9, 20).expect("coupled trim");
        println!(
            "{blade:?}: coupled Newton {} iterations, residual {:.2e} (HB {:.2e}, trim {:.2e}, inflow {:.2e}), {:.1} s",
            out.iterations,
            out.residual,
            out.hb_residual,
            out.trim_residual,
            out.inflow_residual,
            t.elapsed().as_secs_f64()
        );
        let q = rotor.trim();
        for (i, name) in Rotor::trim_names().iter().enumerate() {
            let (a, b) = (part.trim[i].to_degrees(), q[i].to_degrees());
            println!(
                "  {name:<10} partitioned {a:>10.5}  coupled {b:>10.5}  {:>9.2e}",
                b - a
            );
            assert!((a - b).abs() < 0.01, "{name}: {a} vs {b} deg");
        }
        let next = rotor.run_revolution().unwrap();
        assert!(next.trim_converged, "{:?}", next.trim_residuals);
        assert!(next.periodicity_residual < 1e-9);
    }
}

/// RFA aerodynamics carries states the harmonic balance does not solve for; the
/// rotor refuses it with harmonic balance, naming solver.method, at Rotor::new (the
/// params-file check is in the node crate's tests/params.rs).
#[test]
fn rfa_with_harmonic_balance_is_refused() {
    let mut cfg = config(BladeModel::Elastic, SolverMethod::HarmonicBalance);
    cfg.aero_model = AeroModel::Rfa;
    let e = Rotor::new(cfg).unwrap_err();
    assert!(e.contains("solver.method") && e.contains("rfa"), "{e}");
}

/// A flap command reaches the blades through harmonic balance too: with the controls
/// held, 2 deg of 3/rev flap gives the time domain's settled 4/rev hub loads within
/// 1% of the largest, and harmonic balance takes the new schedule whole at the
/// revolution boundary (no blend: the first sample is the new schedule's), where the
/// time domain blends it in over `flap.blend_steps`.
#[test]
fn flap_command_taken_at_the_boundary() {
    let flap = rotor_sim::flap::FlapHarmonics {
        harmonics: vec![3],
        cos: vec![2f64.to_radians()],
        sin: vec![0.0],
    };
    let run = |method| {
        let mut cfg = config(BladeModel::Rigid, method);
        cfg.trim.held = true;
        let mut rotor = Rotor::new(cfg).unwrap();
        rotor.settle(1e-9, 60).unwrap();
        rotor.set_flap(flap.clone());
        let first = rotor.run_revolution().unwrap();
        (first, rotor.settle(1e-9, 60).unwrap())
    };
    let (td_first, td) = run(SolverMethod::TimeDomain);
    let (hb_first, hb) = run(SolverMethod::HarmonicBalance);
    let new0 = flap.eval(0.0)[0];
    assert!((hb_first.flap_angle[0][0] - new0).abs() < 1e-15);
    assert!((td_first.flap_angle[0][0] - new0).abs() > 0.5 * new0.abs());
    // The same schedule (to the rounding of the revolutions' start times).
    let d = td
        .flap_angle
        .iter()
        .flatten()
        .zip(hb.flap_angle.iter().flatten());
    assert!(d.map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) < 1e-12);
    let (a, b) = (nbrev(&td, 4), nbrev(&hb, 4));
    let largest = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..6 {
        for j in 0..2 {
            assert!(
                (a[i][j] - b[i][j]).abs() < 0.01 * largest,
                "{} {j}: {} vs {}",
                LOADS[i],
                a[i][j],
                b[i][j]
            );
        }
    }
}

/// Harmonic balance with the free wake (paper Fig. 4: the circulation loop and the wake
/// geometry around the periodic response), mu = 0.15, QS, rigid blade: it trims, and
/// its trim is the time domain's within 0.1 deg. The two need not agree closer: the
/// forward-flight wake geometry is held after a fixed number of sweeps, so it depends
/// on the path each solver takes to the trim.
#[test]
fn free_wake_trim_matches_time_domain() {
    let cfg = |method| {
        let mut c = config(BladeModel::Rigid, method);
        c.flight.advance_ratio = 0.15;
        c.inflow_model = rotor_sim::config::InflowModel::FreeWake;
        c
    };
    let (td, td_revs, _) = trimmed_to(cfg(SolverMethod::TimeDomain), 1e-6);
    let (hb, hb_revs, _) = trimmed_to(cfg(SolverMethod::HarmonicBalance), 1e-6);
    for (i, name) in Rotor::trim_names().iter().enumerate() {
        let (a, b) = (td.trim[i].to_degrees(), hb.trim[i].to_degrees());
        println!("free wake {name:<9} time domain {a:>9.4} ({td_revs} revs) HB {b:>9.4} ({hb_revs} revs)");
        assert!((a - b).abs() < 0.1, "{name}: {a} vs {b} deg");
    }
}

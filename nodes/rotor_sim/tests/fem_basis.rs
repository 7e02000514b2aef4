//! The elastic blade flown on the finite-element modes (`blade.mode_basis: fem`, paper
//! sections 3.1 and 3.3: FE free vibration, modal reduction, then the nonlinear modal
//! equations) against the same blade on its Rayleigh-Ritz modes: at mu = 0.30, QS,
//! uniform inflow, the trims and the 4/rev hub loads agree (with harmonic balance; in
//! the time domain too: 8e-5 deg and 0.05%, measured once). The two bases span the same rotating modes (within 0.02% in
//! frequency, `fem_modes.rs`), so what differs is discretisation only.

use hub_analyzer::fourier::harmonics;
use rotor_sim::config::{BladeModel, ModeBasis, RotorConfig, SolverMethod};
use rotor_sim::rotor::{RevolutionResult, Rotor};
use rotor_sim::structure::sections::Family;

fn trimmed(basis: ModeBasis, method: SolverMethod) -> RevolutionResult {
    let mut cfg = RotorConfig {
        blade_model: BladeModel::Elastic,
        ..Default::default()
    };
    cfg.elastic.mode_basis = basis;
    cfg.solver.method = method;
    let mut rotor = Rotor::new(cfg).expect("Table 1 elastic rotor builds");
    let (r, ok) = rotor
        .run_to_convergence(1e-8, 400, &mut |_| {})
        .expect("no divergence");
    assert!(ok, "{basis:?} {method:?}: not trimmed");
    r
}

fn nbrev(r: &RevolutionResult) -> Vec<f64> {
    (0..6)
        .flat_map(|i| {
            let s: Vec<f64> = r.hub.iter().map(|h| h[i]).collect();
            let (c, sn) = harmonics(&s, 4);
            [c[4], sn[4]]
        })
        .collect()
}

/// FE basis against Galerkin basis, per solver: trim within 0.01 deg, 4/rev hub loads
/// within 1% of the largest 4/rev component.
#[test]
fn fem_basis_matches_galerkin_basis() {
    // Harmonic balance only: it is the time domain's equal (`harmonic_balance.rs`).
    for method in [SolverMethod::HarmonicBalance] {
        let g = trimmed(ModeBasis::Galerkin, method);
        let f = trimmed(ModeBasis::Fem, method);
        for (i, name) in Rotor::trim_names().iter().enumerate() {
            let (a, b) = (g.trim[i].to_degrees(), f.trim[i].to_degrees());
            println!("{method:?} {name:<9} Galerkin {a:>10.5} FE {b:>10.5} deg");
            assert!((a - b).abs() < 0.01, "{method:?} {name}: {a} vs {b}");
        }
        let (a, b) = (nbrev(&g), nbrev(&f));
        let largest = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        println!(
            "{method:?} 4/rev: worst difference {:.3}% of the largest",
            100.0 * worst / largest
        );
        assert!(worst < 0.01 * largest, "{method:?}: 4/rev {a:?} vs {b:?}");
    }
}

/// The FE basis modes have unit tip value, their family's frequencies, and shapes that
/// are the Galerkin ones along the span (flap 1 within 0.5% of the tip value).
#[test]
fn fem_basis_modes_are_the_rotating_modes() {
    let cfg = RotorConfig::default();
    let s = rotor_sim::structure::elastic::structure_of(&cfg, 0).unwrap();
    let fe = rotor_sim::structure::fem::basis_modes(
        &s,
        [3, 2, 2],
        rotor_sim::structure::fem::BASIS_ELEMENTS,
    )
    .unwrap();
    let gal = rotor_sim::structure::sections::basis(&s, [3, 2, 2]).unwrap();
    assert_eq!(fe.len(), 7);
    for (a, b) in fe.iter().zip(&gal) {
        assert_eq!(a.family, b.family);
        assert!(
            (a.frequency / b.frequency - 1.0).abs() < 1e-3,
            "{} vs {}",
            a.frequency,
            b.frequency
        );
        let l = s.length();
        assert!((a.eval(l).0 - 1.0).abs() < 1e-12);
        if a.family == Family::Flap && (a.frequency - b.frequency).abs() < 0.01 {
            for k in 1..10 {
                let x = l * k as f64 / 10.0;
                assert!((a.eval(x).0 - b.eval(x).0).abs() < 5e-3, "at {x}");
            }
        }
    }
    assert!(rotor_sim::structure::fem::basis_modes(&s, [3, 2, 2], 0).is_err());
}

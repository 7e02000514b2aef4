//! The beam finite-element blade (paper section 3.1) against the Galerkin/Rayleigh-Ritz
//! rotating modes the time-domain blade uses: two discretisations of one continuous
//! problem, so they must agree and the elements must converge toward it.

use rotor_sim::config::RotorConfig;
use rotor_sim::structure::elastic::structure_of;
use rotor_sim::structure::fem::{free_vibration, FemMode, FemSettings, Kind};
use rotor_sim::structure::sections::{
    family_modes, BladeStructure, Mode, SectionTable, RITZ_FUNCTIONS,
};

/// The modes compared: 3 flap, 2 lag, 2 torsion (the Galerkin basis of `elastic`).
const COMPARED: [(Kind, usize); 3] = [(Kind::Flap, 3), (Kind::Lag, 2), (Kind::Torsion, 2)];

fn table_1() -> BladeStructure {
    structure_of(&RotorConfig::default(), 0).unwrap()
}

fn galerkin(s: &BladeStructure, kind: Kind, speed: f64) -> Vec<Mode> {
    family_modes(s, kind.family().unwrap(), RITZ_FUNCTIONS, speed).unwrap()
}

fn fe(s: &BladeStructure, elements: usize, speed: f64) -> Vec<FemMode> {
    let settings = FemSettings {
        elements,
        speed,
        ..Default::default()
    };
    free_vibration(s, &settings).unwrap().1
}

fn of_kind(modes: &[FemMode], kind: Kind, index: usize) -> &FemMode {
    modes
        .iter()
        .find(|m| m.kind == kind && m.index == index)
        .unwrap_or_else(|| panic!("no {kind:?} mode {index}"))
}

/// (kind, index, FE, Galerkin, difference %) of the compared modes.
fn compare(s: &BladeStructure, elements: usize) -> Vec<(Kind, usize, f64, f64, f64)> {
    let modes = fe(s, elements, 1.0);
    let mut out = Vec::new();
    for (kind, n) in COMPARED {
        let g = galerkin(s, kind, 1.0);
        for (i, gm) in g.iter().enumerate().take(n) {
            let f = of_kind(&modes, kind, i).frequency;
            let r = gm.frequency;
            out.push((kind, i, f, r, 100.0 * (f - r) / r));
        }
    }
    out
}

fn print(title: &str, rows: &[(Kind, usize, f64, f64, f64)]) {
    println!("{title}");
    println!("  mode        FE /rev   Galerkin /rev   diff %");
    for (kind, i, f, r, d) in rows {
        println!(
            "  {:<10}{:>9.5}{:>16.5}{:>10.5}",
            format!("{kind:?} {}", i + 1),
            f,
            r,
            d
        );
    }
}

/// Table 1 blade at nominal speed, 10 elements: the first 3 flap, 2 lag and 2 torsion
/// frequencies are within 1% of `family_modes` (9 Ritz functions).
#[test]
fn table_1_frequencies_match_galerkin() {
    let s = table_1();
    let rows = compare(&s, 10);
    print("Table 1 blade, speed 1.0, 10 elements", &rows);
    let modes = fe(&s, 10, 1.0);
    let axial = of_kind(&modes, Kind::Axial, 0);
    println!(
        "  Axial 1   {:>9.5}  (no Galerkin counterpart)",
        axial.frequency
    );
    for (kind, i, f, r, d) in &rows {
        assert!(d.abs() < 1.0, "{kind:?} {}: FE {f} vs Galerkin {r}", i + 1);
    }
    // Paper section 5's values for this blade.
    assert!((of_kind(&modes, Kind::Flap, 0).frequency - 1.124).abs() < 0.005);
    assert!((of_kind(&modes, Kind::Lag, 0).frequency - 0.732).abs() < 0.005);
    assert!((of_kind(&modes, Kind::Torsion, 0).frequency - 3.18).abs() < 0.01);
}

/// FE convergence: for the highest compared mode, 20 elements are closer to the
/// Galerkin value than 4 elements, and the FE is above it (both are Ritz bounds, the
/// finer one on a richer space).
#[test]
fn fe_converges_with_elements() {
    let s = table_1();
    let coarse = compare(&s, 4);
    let fine = compare(&s, 20);
    print("Table 1 blade, speed 1.0, 4 elements", &coarse);
    print("Table 1 blade, speed 1.0, 20 elements", &fine);
    let top = (0..coarse.len())
        .max_by(|a, b| coarse[*a].3.total_cmp(&coarse[*b].3))
        .unwrap();
    let (kind, i, f4, r, d4) = coarse[top];
    let (_, _, f20, _, d20) = fine[top];
    println!("highest compared mode {kind:?} {}: Galerkin {r:.6}, 4 el {f4:.6} ({d4:+.2e} %), 20 el {f20:.6} ({d20:+.2e} %)", i + 1);
    assert!(d20.abs() < d4.abs(), "{d20} vs {d4}");
}

/// Non-rotating uniform cantilever (L = 1, m = 1): the first flap frequency is
/// beta_1^2 sqrt(EI / (m L^4)) with beta_1 L = 1.8751 (Blevins, "Formulas for Natural
/// Frequency and Mode Shape", 1979, Table 8-1), within 0.1%.
#[test]
fn non_rotating_cantilever_matches_blevins() {
    let s = table_1();
    let modes = fe(&s, 10, 0.0);
    let f = of_kind(&modes, Kind::Flap, 0).frequency;
    let want = 1.8751f64.powi(2) * s.uniform.ei_flap.sqrt();
    println!("non-rotating flap 1: FE {f:.6}, Blevins {want:.6}");
    assert!((f - want).abs() < 1e-3 * want, "{f} vs {want}");
}

/// Zero elements is refused with a message naming the setting.
#[test]
fn zero_elements_is_an_error() {
    let settings = FemSettings {
        elements: 0,
        ..Default::default()
    };
    let e = free_vibration(&table_1(), &settings).unwrap_err();
    assert!(e.contains("elements = 0"), "{e}");
}

/// The same physics with a hub offset (Table 2's e = 0.106) and spanwise-varying
/// properties: FE and Galerkin still agree within 1%, and the first flap shape agrees
/// along the span.
#[test]
fn hub_offset_and_tapered_blade_match_galerkin() {
    let mut s = table_1();
    s.e = 0.106;
    s.table = SectionTable {
        r: vec![0.106, 0.5, 1.0],
        mass: vec![1.4, 1.0, 0.8],
        ei_flap: vec![0.02, 0.0106, 0.006],
        ei_lag: vec![0.05, 0.0301, 0.02],
        gj: vec![0.002, 0.001473, 0.0012],
    };
    let rows = compare(&s, 20);
    print("e = 0.106, tapered blade, speed 1.0, 20 elements", &rows);
    for (kind, i, f, r, d) in &rows {
        assert!(d.abs() < 1.0, "{kind:?} {}: FE {f} vs Galerkin {r}", i + 1);
    }
    let (model, modes) = free_vibration(
        &s,
        &FemSettings {
            elements: 20,
            ..Default::default()
        },
    )
    .unwrap();
    let g = &galerkin(&s, Kind::Flap, 1.0)[0];
    let m = of_kind(&modes, Kind::Flap, 0);
    for k in 1..=10 {
        let x = model.length * k as f64 / 10.0;
        let (a, b) = (model.eval(&m.shape, Kind::Flap, x).0, g.eval(x).0);
        assert!((a - b).abs() < 1e-2, "x = {x}: FE {a} vs Galerkin {b}");
    }
}

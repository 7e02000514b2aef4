//! The elastic blade in the rotor: dissimilar blades and measurement noise.

use rotor_sim::config::{BladeModel, RotorConfig};
use rotor_sim::rotor::{RevolutionResult, Rotor};

fn elastic(stiffness: Vec<f64>, noise: f64) -> RotorConfig {
    let mut cfg = RotorConfig {
        blade_model: BladeModel::Elastic,
        ..Default::default()
    };
    cfg.trim.held = true;
    cfg.elastic.per_blade_stiffness = stiffness;
    cfg.sensors.hub_noise = noise;
    cfg
}

/// Amplitude of the n/rev harmonic of hub component i over one revolution.
fn harmonic(r: &RevolutionResult, i: usize, n: f64) -> f64 {
    let len = r.hub.len() as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for (k, h) in r.hub.iter().enumerate() {
        let psi = 2.0 * std::f64::consts::PI * k as f64 / len;
        c += h[i] * (n * psi).cos();
        s += h[i] * (n * psi).sin();
    }
    2.0 * (c * c + s * s).sqrt() / len
}

fn settled(cfg: RotorConfig) -> RevolutionResult {
    let mut r = Rotor::new(cfg).unwrap();
    r.settle(1e-8, 30).unwrap()
}

/// A rotor of identical blades passes only multiples of N_b/rev to the hub; one blade
/// 10% stiffer passes every harmonic, 1/rev included (Johnson, "Helicopter Theory",
/// 1980, section 12.1: the fixed-frame filtering holds only for identical blades).
#[test]
fn dissimilar_blade_makes_one_per_rev() {
    let same = settled(elastic(vec![], 0.0));
    let odd = settled(elastic(vec![1.1, 1.0, 1.0, 1.0], 0.0));
    for i in [2, 3, 4] {
        let (a, b) = (harmonic(&same, i, 1.0), harmonic(&odd, i, 1.0));
        assert!(a < 1e-9, "identical blades: 1/rev of hub load {i} = {a:e}");
        assert!(
            b > 1e-6 && b > 1e3 * a,
            "dissimilar: 1/rev of hub load {i} = {b:e}"
        );
    }
    // The 4/rev vertical force is there either way.
    assert!(harmonic(&same, 2, 4.0) > 1e-6);
}

/// Measurement noise: the hub samples differ from the exact ones by white noise of the
/// requested standard deviation (sigma W), the same for the same seed, while the mean
/// loads (and so the trim) are the exact ones.
#[test]
fn measurement_noise_on_the_hub_loads() {
    let sigma = 1e-3;
    let exact = settled(elastic(vec![], 0.0));
    let noisy = settled(elastic(vec![], sigma));
    let again = settled(elastic(vec![], sigma));
    let w = elastic(vec![], 0.0).weight();
    let d: Vec<f64> = exact
        .hub
        .iter()
        .zip(&noisy.hub)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x) / w))
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    // 2160 samples: the sample standard deviation is within 5% of sigma (3 sigma of
    // its sampling error, 1/sqrt(2 n) = 1.5%).
    assert!((sd / sigma - 1.0).abs() < 0.05, "sd {sd:e}");
    assert!(mean.abs() < 4.0 * sigma / n.sqrt(), "mean {mean:e}");
    assert_eq!(noisy.hub, again.hub, "same seed, same noise");
    assert_eq!(exact.mean_hub, noisy.mean_hub);
}

/// Hover is steady flow for every section (k = 0), where the RFA's C0 is the steady
/// doublet-lattice data: with the tip Mach number near zero it is thin-airfoil theory
/// (lift slope 2 pi), so the RFA and quasisteady rotors give the same thrust; at the
/// Bo105 tip Mach number (0.64) compressibility raises the lift (Prandtl-Glauert,
/// 1/sqrt(1 - (r M_tip)^2), about 10-15% at the outboard sections that carry the
/// thrust), so the RFA thrust is higher.
#[test]
fn rfa_hover_thrust() {
    let thrust = |aero: rotor_sim::config::AeroModel, tip_mach: f64| {
        let mut cfg = RotorConfig {
            aero_model: aero,
            ..Default::default()
        };
        cfg.flight.advance_ratio = 0.0;
        cfg.trim.held = true;
        cfg.trim.initial = Some([0.0, 0.14, 0.0, 0.0, 0.0, 0.0]);
        cfg.rfa.tip_mach = tip_mach;
        cfg.rfa.machs = vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7];
        let mut r = Rotor::new(cfg).unwrap();
        r.settle(1e-9, 60).unwrap().mean_hub[2]
    };
    use rotor_sim::config::AeroModel::{Quasisteady, Rfa};
    let qs = thrust(Quasisteady, 0.0);
    let low = thrust(Rfa, 0.01);
    let bo105 = thrust(Rfa, 0.64);
    assert!(
        (low - qs).abs() < 0.005 * qs,
        "QS {qs:e}, RFA at M_tip 0.01 {low:e}"
    );
    assert!(
        bo105 > 1.05 * qs && bo105 < 1.25 * qs,
        "QS {qs:e}, RFA at M_tip 0.64 {bo105:e}"
    );
}

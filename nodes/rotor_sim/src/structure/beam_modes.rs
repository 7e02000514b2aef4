//! Free vibration of a uniform rotating cantilever, by Rayleigh-Ritz on the exact
//! non-rotating cantilever modes (the paper's section 4.3 approach). Here it serves to
//! match the rigid blade to the elastic one; the elastic blade model builds on it.

use crate::quadrature::composite;
use nalgebra::{DMatrix, SymmetricEigen};

/// Root beta_j L of cos(bL) cosh(bL) = -1 of the j-th cantilever bending mode (j >= 1).
pub fn cantilever_root(j: usize) -> f64 {
    let mut b = (2.0 * j as f64 - 1.0) * std::f64::consts::FRAC_PI_2;
    if j == 1 {
        b = 1.875;
    }
    for _ in 0..60 {
        let f = b.cos() * b.cosh() + 1.0;
        let df = -b.sin() * b.cosh() + b.cos() * b.sinh();
        let d = f / df;
        b -= d;
        if d.abs() < 1e-15 * b {
            break;
        }
    }
    b
}

/// A non-rotating uniform cantilever bending mode on [0, 1], normalized so that
/// the integral of phi^2 is 1 (Bishop & Johnson, "The Mechanics of Vibration", 1960).
#[derive(Clone, Copy, Debug)]
pub struct CantileverMode {
    /// beta_j L.
    pub beta: f64,
    sigma: f64,
    one_minus_sigma: f64,
}

impl CantileverMode {
    /// The j-th mode (j >= 1).
    pub fn new(j: usize) -> Self {
        let b = cantilever_root(j);
        let den = b.cosh() + b.cos();
        let sigma = (b.sinh() - b.sin()) / den;
        // 1 - sigma written without the cancellation of cosh - sinh at large beta.
        let one_minus_sigma = ((-b).exp() + b.cos() + b.sin()) / den;
        CantileverMode {
            beta: b,
            sigma,
            one_minus_sigma,
        }
    }

    /// (phi, phi', phi'') at x in [0, 1].
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let (b, s) = (self.beta, self.sigma);
        let y = b * x;
        let ep = 0.5 * self.one_minus_sigma * y.exp();
        let em = 0.5 * (1.0 + s) * (-y).exp();
        let (sy, cy) = y.sin_cos();
        let phi = ep + em - cy + s * sy;
        let d1 = b * (ep - em + sy + s * cy);
        let d2 = b * b * (ep + em + cy - s * sy);
        (phi, d1, d2)
    }
}

/// One rotating mode from the Rayleigh-Ritz solution.
#[derive(Clone, Debug)]
pub struct RotatingMode {
    /// Natural frequency, in units of Omega (per rev) when `stiffness` is EI/(m Omega^2 R^4).
    pub frequency: f64,
    /// Ritz coefficients on the cantilever modes.
    pub coefficients: Vec<f64>,
}

/// Bending of a uniform rotating cantilever of unit length, unit mass per length and
/// rotor speed 1: `stiffness` = EI/(m Omega^2 L^4), hub offset `e` (in L), `lag` adds the
/// -m Omega^2 v term of in-plane bending. Returns the modes in ascending frequency.
/// Stiffness matrix: EI beta_i^4 delta_ij + integral T phi_i' phi_j', with the
/// centrifugal tension T(x) = e (1 - x) + (1 - x^2)/2.
pub fn rotating_bending_modes(
    stiffness: f64,
    e: f64,
    lag: bool,
    n_ritz: usize,
) -> Vec<RotatingMode> {
    let modes: Vec<CantileverMode> = (1..=n_ritz).map(CantileverMode::new).collect();
    let (xq, wq) = composite(0.0, 1.0, 24, 8);
    let mut k = DMatrix::<f64>::zeros(n_ritz, n_ritz);
    for (x, w) in xq.iter().zip(&wq) {
        let tension = e * (1.0 - x) + 0.5 * (1.0 - x * x);
        let d1: Vec<f64> = modes.iter().map(|m| m.eval(*x).1).collect();
        for i in 0..n_ritz {
            for j in 0..n_ritz {
                k[(i, j)] += w * tension * d1[i] * d1[j];
            }
        }
    }
    for (i, m) in modes.iter().enumerate() {
        k[(i, i)] += stiffness * m.beta.powi(4);
        if lag {
            k[(i, i)] -= 1.0;
        }
    }
    let eig = SymmetricEigen::new(k);
    let mut idx: Vec<usize> = (0..n_ritz).collect();
    idx.sort_by(|a, b| eig.eigenvalues[*a].total_cmp(&eig.eigenvalues[*b]));
    idx.iter()
        .map(|&i| {
            let mut c: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
            // Sign convention: positive tip deflection.
            let tip: f64 = c.iter().zip(&modes).map(|(c, m)| c * m.eval(1.0).0).sum();
            if tip < 0.0 {
                c.iter_mut().for_each(|v| *v = -*v);
            }
            RotatingMode {
                frequency: eig.eigenvalues[i].max(0.0).sqrt(),
                coefficients: c,
            }
        })
        .collect()
}

/// Mode shape (w, w', w'') of a Ritz mode at x.
pub fn mode_shape(mode: &RotatingMode, x: f64) -> (f64, f64, f64) {
    let mut out = (0.0, 0.0, 0.0);
    for (j, c) in mode.coefficients.iter().enumerate() {
        let (p, d1, d2) = CantileverMode::new(j + 1).eval(x);
        out.0 += c * p;
        out.1 += c * d1;
        out.2 += c * d2;
    }
    out
}

/// First moment of the mode about the root per unit tip deflection,
/// G = integral x w(x) dx / w(1): the root bending moment per unit tip deflection is
/// (nu^2 - 1) G for flap, by equilibrium of inertial and centrifugal loads.
pub fn first_moment_per_tip(mode: &RotatingMode) -> f64 {
    let (xq, wq) = composite(0.0, 1.0, 24, 8);
    let tip = mode_shape(mode, 1.0).0;
    xq.iter()
        .zip(&wq)
        .map(|(x, w)| w * x * mode_shape(mode, *x).0)
        .sum::<f64>()
        / tip
}

/// First torsion frequency of a uniform rotating clamped-free blade (per rev), with the
/// propeller moment: nu_T^2 = (pi/2)^2 GJ/(m k_m^2) + (k_m2^2 - k_m1^2)/k_m^2.
/// The shaft functions sin((2j-1) pi x/2) are exact for the uniform blade, so the
/// Ritz problem is diagonal and this closed form is its first eigenvalue. The tension
/// term T (k_A/k_m)^2 phi'' is left out: Table 1's 3.18/rev is reproduced without it.
pub fn torsion_frequency(gj: f64, km1: f64, km2: f64) -> f64 {
    let km_sq = km1 * km1 + km2 * km2;
    ((std::f64::consts::FRAC_PI_2).powi(2) * gj / km_sq + (km2 * km2 - km1 * km1) / km_sq).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-rotating cantilever: 3.5160, 22.0345, 61.6972 in units sqrt(EI/(m L^4))
    /// (Blevins, "Formulas for Natural Frequency and Mode Shape", 1979, Table 8-1).
    #[test]
    fn non_rotating_cantilever_frequencies() {
        let expected = [3.5160, 22.0345, 61.6972];
        for (j, f) in expected.iter().enumerate() {
            let b = cantilever_root(j + 1);
            assert!((b * b - f).abs() / f < 1e-4, "mode {}: {}", j + 1, b * b);
        }
    }

    /// The modes are orthonormal, so the Ritz mass matrix is the identity.
    #[test]
    fn cantilever_modes_orthonormal() {
        let (xq, wq) = composite(0.0, 1.0, 40, 8);
        let m: Vec<CantileverMode> = (1..=9).map(CantileverMode::new).collect();
        for i in 0..9 {
            for j in 0..9 {
                let s: f64 = xq
                    .iter()
                    .zip(&wq)
                    .map(|(x, w)| w * m[i].eval(*x).0 * m[j].eval(*x).0)
                    .sum();
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((s - e).abs() < 1e-9, "({i},{j}) = {s}");
            }
        }
    }

    /// Rotating uniform cantilever, lambda = Omega sqrt(m L^4/EI) = 10: first flap
    /// frequency 11.2023 sqrt(EI/(m L^4)) (Hamza Cherif & Houmat, ICAS 2004; also
    /// Wright et al., J. Appl. Mech. 1982), within 0.1%.
    #[test]
    fn rotating_cantilever_lambda_10() {
        // Scaled to Omega = 1: EI/(m Omega^2 L^4) = 1/lambda^2, frequencies in Omega.
        let lambda = 10.0;
        let modes = rotating_bending_modes(1.0 / (lambda * lambda), 0.0, false, 9);
        let f1 = modes[0].frequency * lambda;
        assert!((f1 - 11.2023).abs() / 11.2023 < 1e-3, "first flap {f1}");
    }

    /// Table 1 blade (EI_y = 0.0106, EI_z = 0.0301, GJ = 0.001473, k_m2 = 0.02): the
    /// paper's rotating frequencies 1.124 (flap), 0.732 (lag), 3.18 (torsion) per rev.
    #[test]
    fn table_1_blade_frequencies() {
        let f = rotating_bending_modes(0.0106, 0.0, false, 9)[0].frequency;
        let l = rotating_bending_modes(0.0301, 0.0, true, 9)[0].frequency;
        let t = torsion_frequency(0.001473, 0.0, 0.02);
        assert!((f - 1.124).abs() < 0.005, "flap {f}");
        assert!((l - 0.732).abs() < 0.005, "lag {l}");
        assert!((t - 3.18).abs() < 0.01, "torsion {t}");
    }

    /// Root moment by equilibrium equals EI w''(0): checks the Ritz mode shape. The
    /// Ritz curvature converges more slowly than the integral (every cantilever function
    /// has the same root curvature), hence 5%; the matching uses the integral.
    #[test]
    fn root_moment_equilibrium() {
        let ei = 0.0106;
        let m = &rotating_bending_modes(ei, 0.0, false, 9)[0];
        let g = first_moment_per_tip(m);
        let tip = mode_shape(m, 1.0).0;
        let ei_curv = ei * mode_shape(m, 0.0).2 / tip;
        let equil = (m.frequency.powi(2) - 1.0) * g;
        assert!(
            (ei_curv - equil).abs() / equil < 0.05,
            "{ei_curv} vs {equil}"
        );
    }
}

/// Kind of a blade mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// Flap (out of plane) bending.
    Flap,
    /// Lag (in plane) bending.
    Lag,
    /// Torsion.
    Torsion,
}

impl ModeKind {
    /// "flap", "lag" or "torsion".
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::Flap => "flap",
            ModeKind::Lag => "lag",
            ModeKind::Torsion => "torsion",
        }
    }
}

/// Rotating frequencies of the uniform blade at a fraction `speed` of the nominal rotor
/// speed, in units of the nominal Omega: `flap` and `lag` bending modes by Rayleigh-Ritz
/// on 9 cantilever modes (the stiffness EI/(m Omega^2 R^4) scales as 1/speed^2), and
/// `torsion` modes in closed form, nu_j^2 = ((2j-1) pi/2)^2 GJ/(m k_m^2) + speed^2
/// (k_m2^2 - k_m1^2)/k_m^2. Nondimensional stiffnesses are on the nominal Omega.
pub fn blade_modes(
    ei_flap: f64,
    ei_lag: f64,
    gj: f64,
    km1: f64,
    km2: f64,
    speed: f64,
    counts: (usize, usize, usize),
) -> Vec<(ModeKind, usize, f64)> {
    let mut out = Vec::new();
    let bend = |ei: f64, lag: bool, n: usize| -> Vec<f64> {
        if speed <= 1e-9 {
            // Non-rotating: omega = beta_j^2 sqrt(EI/(m R^4)), in nominal Omega.
            return (1..=n)
                .map(|j| cantilever_root(j).powi(2) * ei.sqrt())
                .collect();
        }
        rotating_bending_modes(ei / (speed * speed), 0.0, lag, 9)
            .iter()
            .take(n)
            .map(|m| m.frequency * speed)
            .collect()
    };
    for (j, f) in bend(ei_flap, false, counts.0).into_iter().enumerate() {
        out.push((ModeKind::Flap, j + 1, f));
    }
    for (j, f) in bend(ei_lag, true, counts.1).into_iter().enumerate() {
        out.push((ModeKind::Lag, j + 1, f));
    }
    let km_sq = km1 * km1 + km2 * km2;
    for j in 1..=counts.2 {
        let k = (2 * j - 1) as f64 * std::f64::consts::FRAC_PI_2;
        let nu2 = k * k * gj / km_sq + speed * speed * (km2 * km2 - km1 * km1) / km_sq;
        out.push((ModeKind::Torsion, j, nu2.max(0.0).sqrt()));
    }
    out
}

#[cfg(test)]
mod fan_tests {
    use super::*;

    /// At nominal speed the Table 1 blade has the paper's 1.124, 0.732 and 3.18 /rev;
    /// at rest the flap frequencies are the cantilever's beta_j^2 sqrt(EI) (Blevins);
    /// the fan is continuous towards rest.
    #[test]
    fn fan_of_the_table_1_blade() {
        let m = blade_modes(0.0106, 0.0301, 0.001473, 0.0, 0.02, 1.0, (3, 2, 2));
        assert_eq!(m.len(), 7);
        assert!(
            (m[0].2 - 1.124).abs() < 0.005
                && (m[3].2 - 0.732).abs() < 0.005
                && (m[5].2 - 3.18).abs() < 0.01
        );
        let rest = blade_modes(0.0106, 0.0301, 0.001473, 0.0, 0.02, 0.0, (3, 2, 2));
        assert!((rest[0].2 - 3.5160 * 0.0106f64.sqrt()).abs() < 1e-3);
        let slow = blade_modes(0.0106, 0.0301, 0.001473, 0.0, 0.02, 0.01, (3, 2, 2));
        for (a, b) in rest.iter().zip(&slow) {
            assert!((a.2 - b.2).abs() < 2e-3 * a.2.max(1.0), "{a:?} vs {b:?}");
        }
        // Centrifugal stiffening: flap frequencies rise with rotor speed.
        let half = blade_modes(0.0106, 0.0301, 0.001473, 0.0, 0.02, 0.5, (3, 2, 2));
        assert!(rest[0].2 < half[0].2 && half[0].2 < m[0].2);
    }
}

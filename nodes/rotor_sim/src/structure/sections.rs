//! Structural description of the elastic hingeless blade and its free vibration
//! (paper section 4.1 and 4.3): spanwise properties as parallel arrays, the rotating
//! flap, lag and torsion modes by Rayleigh-Ritz on the first exact non-rotating
//! uniform cantilever modes (bending) and clamped-free shaft modes (torsion), and a
//! blade built from target frequencies (Table 2).
//!
//! Nondimensional on Omega, the reference mass per length m and R. The blade runs from
//! the hub offset r = e to the tip r = 1; x = r - e is the distance from the root along
//! the undeformed elastic axis and L = 1 - e the blade length.
//!
//! What the free-vibration problem contains (linearized about the undeformed blade at
//! zero pitch, which is also the Galerkin basis of `elastic`):
//! - bending: EI w'''' - (T w')' + m w_tt = 0, with the centrifugal tension
//!   T(x) = integral from x to L of m (e + xi) d xi; lag adds the -m Omega^2 v term;
//! - torsion: -(GJ phi')' + m (k_m2^2 - k_m1^2) phi + m k_m^2 phi_tt = 0 (the propeller
//!   moment), and, only if `tension_torsion`, the term -(T k_A^2 phi')'. It is off by
//!   default: with it, Table 1's first torsion frequency is 3.50/rev instead of the
//!   3.18/rev the paper quotes, so the paper's model leaves it out.
//!
//! Collective pitch couples flap and lag through the section's principal axes; that
//! coupling acts in the time-domain equations (`elastic`), where the pitch is known,
//! and `coupled_frequencies` shows it on the free vibration at a given pitch.

use crate::quadrature::composite;
use crate::structure::beam_modes::CantileverMode;
use nalgebra::{DMatrix, SymmetricEigen};

/// Most Ritz functions per family (the paper's 9 exact cantilever modes).
pub const RITZ_FUNCTIONS: usize = 9;

/// Spanwise properties as parallel arrays over r / R (parameter
/// `blade.sections.*`, `acf params show`), interpolated linearly and held constant outside the table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SectionTable {
    /// Radial stations r / R, increasing.
    pub r: Vec<f64>,
    /// Mass per length / m.
    pub mass: Vec<f64>,
    /// Flap stiffness EI_y / (m Omega^2 R^4).
    pub ei_flap: Vec<f64>,
    /// Lag stiffness EI_z / (m Omega^2 R^4).
    pub ei_lag: Vec<f64>,
    /// Torsional stiffness GJ / (m Omega^2 R^4).
    pub gj: Vec<f64>,
}

/// Section properties at one radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Mass per length / m.
    pub mass: f64,
    /// EI_y / (m Omega^2 R^4).
    pub ei_flap: f64,
    /// EI_z / (m Omega^2 R^4).
    pub ei_lag: f64,
    /// GJ / (m Omega^2 R^4).
    pub gj: f64,
}

/// The elastic blade's structure.
#[derive(Clone, Debug, PartialEq)]
pub struct BladeStructure {
    /// Hub offset e / R (root of the clamped blade).
    pub e: f64,
    /// Uniform properties, used for every column the table does not give.
    pub uniform: Section,
    /// Spanwise table (empty: uniform blade).
    pub table: SectionTable,
    /// Principal mass radius of gyration k_m1 / R (thickness-wise).
    pub km1: f64,
    /// Principal mass radius of gyration k_m2 / R (chordwise).
    pub km2: f64,
    /// (k_A / k_m)^2.
    pub ka_over_km_sq: f64,
    /// Include the tension-torsion term T k_A^2 phi'.
    pub tension_torsion: bool,
    /// Factor on all three stiffnesses (per-blade differences).
    pub stiffness_scale: f64,
    /// Factor on the mass per length (per-blade differences).
    pub mass_scale: f64,
}

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if x <= xs[0] {
        return ys[0];
    }
    for i in 1..xs.len() {
        if x <= xs[i] {
            let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
            return ys[i - 1] + t * (ys[i] - ys[i - 1]);
        }
    }
    ys[ys.len() - 1]
}

impl BladeStructure {
    /// Check the data: positive mass and stiffness everywhere, a table with one value
    /// per station and increasing radii, a hub offset inside the blade. Errors name
    /// the parameter.
    pub fn validate(&self) -> Result<(), String> {
        if !(0.0..0.5).contains(&self.e) {
            return Err(format!("blade.hub_offset = {} must be in [0, 0.5)", self.e));
        }
        let t = &self.table;
        if !t.r.is_empty() {
            if t.r.len() < 2 {
                return Err("blade.sections.r needs at least 2 stations".into());
            }
            for (name, col) in [
                ("mass", &t.mass),
                ("ei_flap", &t.ei_flap),
                ("ei_lag", &t.ei_lag),
                ("gj", &t.gj),
            ] {
                if !col.is_empty() && col.len() != t.r.len() {
                    return Err(format!(
                        "blade.sections.{name} has {} values but blade.sections.r has {}",
                        col.len(),
                        t.r.len()
                    ));
                }
                if let Some((i, v)) = col
                    .iter()
                    .enumerate()
                    .find(|(_, v)| v.is_nan() || **v <= 0.0)
                {
                    return Err(format!(
                        "blade.sections.{name}[{i}] = {v} at r = {}: must be positive",
                        t.r[i]
                    ));
                }
            }
            if let Some(i) = (1..t.r.len()).find(|&i| t.r[i] <= t.r[i - 1]) {
                return Err(format!(
                    "blade.sections.r must increase: r[{}] = {} after r[{}] = {}",
                    i,
                    t.r[i],
                    i - 1,
                    t.r[i - 1]
                ));
            }
        } else if !(t.mass.is_empty()
            && t.ei_flap.is_empty()
            && t.ei_lag.is_empty()
            && t.gj.is_empty())
        {
            return Err("blade.sections.* columns given without blade.sections.r".into());
        }
        let u = &self.uniform;
        for (name, v) in [
            ("rotor.ei_flap", u.ei_flap),
            ("rotor.ei_lag", u.ei_lag),
            ("rotor.gj", u.gj),
            ("blade mass per length", u.mass),
            ("blade.per_blade.stiffness_scale", self.stiffness_scale),
            ("blade.per_blade.mass_scale", self.mass_scale),
        ] {
            if v.is_nan() || v <= 0.0 || !v.is_finite() {
                return Err(format!("{name} = {v}: must be positive"));
            }
        }
        if self.km1 * self.km1 + self.km2 * self.km2 <= 0.0 {
            return Err(
                "rotor.km1 and rotor.km2 are both zero: the blade needs a pitch inertia".into(),
            );
        }
        Ok(())
    }

    /// Blade length L = 1 - e.
    pub fn length(&self) -> f64 {
        1.0 - self.e
    }

    /// Properties at distance x from the root.
    pub fn at(&self, x: f64) -> Section {
        let r = self.e + x;
        let t = &self.table;
        let col = |c: &Vec<f64>, u: f64| {
            if t.r.is_empty() || c.is_empty() {
                u
            } else {
                interp(&t.r, c, r)
            }
        };
        let u = &self.uniform;
        Section {
            mass: self.mass_scale * col(&t.mass, u.mass),
            ei_flap: self.stiffness_scale * col(&t.ei_flap, u.ei_flap),
            ei_lag: self.stiffness_scale * col(&t.ei_lag, u.ei_lag),
            gj: self.stiffness_scale * col(&t.gj, u.gj),
        }
    }

    /// k_m^2 = k_m1^2 + k_m2^2.
    pub fn km_sq(&self) -> f64 {
        self.km1 * self.km1 + self.km2 * self.km2
    }

    /// k_A^2 = (k_A/k_m)^2 k_m^2.
    pub fn ka_sq(&self) -> f64 {
        self.ka_over_km_sq * self.km_sq()
    }

    /// Quadrature over the blade, x in [0, L], fine enough for 9 Ritz functions.
    pub fn quadrature(&self) -> (Vec<f64>, Vec<f64>) {
        composite(0.0, self.length(), 32, 6)
    }

    /// Centrifugal tension T(x) = integral from x to L of m (e + xi) d xi at each
    /// point of `xq` (increasing), by the same quadrature.
    pub fn tension(&self, xq: &[f64]) -> Vec<f64> {
        xq.iter()
            .map(|&x| {
                let (xs, ws) = composite(x, self.length(), 8, 6);
                xs.iter()
                    .zip(&ws)
                    .map(|(xi, w)| w * self.at(*xi).mass * (self.e + xi))
                    .sum()
            })
            .collect()
    }
}

/// Kind of a basis function family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Out-of-plane bending w.
    Flap,
    /// In-plane bending v.
    Lag,
    /// Torsion phi.
    Torsion,
}

/// One rotating mode: frequency and its Ritz coefficients on the family's functions,
/// normalized to unit tip value; or a finite-element mode's shape (`fem`).
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Family.
    pub family: Family,
    /// Frequency, per rev.
    pub frequency: f64,
    /// Coefficients on the Ritz functions (empty for a finite-element shape).
    pub coefficients: Vec<f64>,
    /// Blade length L (the functions live on [0, L]).
    length: f64,
    /// The shape on equal beam elements instead of the Ritz functions.
    nodal: Option<Nodal>,
}

/// A mode shape on equal beam elements (paper section 3.1): per element, the cubic
/// Hermite dofs (value, slope at both ends) of a bending mode, or the quadratic
/// Lagrange dofs (ends and midpoint) of a torsion mode.
#[derive(Clone, Debug, PartialEq)]
enum Nodal {
    Hermite(Vec<[f64; 4]>),
    Lagrange(Vec<[f64; 3]>),
}

/// Ritz function j (0-based) of a family on [0, L] and its first two derivatives in x.
fn ritz(family: Family, j: usize, length: f64, x: f64) -> (f64, f64, f64) {
    let s = x / length;
    match family {
        Family::Flap | Family::Lag => {
            let (p, d1, d2) = CantileverMode::new(j + 1).eval(s);
            (p, d1 / length, d2 / (length * length))
        }
        Family::Torsion => {
            let k = (2 * j + 1) as f64 * std::f64::consts::FRAC_PI_2;
            let (sn, cs) = (k * s).sin_cos();
            (sn, k * cs / length, -k * k * sn / (length * length))
        }
    }
}

impl Mode {
    /// A bending mode (flap or lag) given on equal elements by its Hermite dofs
    /// [value, slope, value, slope] per element, over a blade of length `length`.
    pub fn from_hermite(
        family: Family,
        frequency: f64,
        length: f64,
        elements: Vec<[f64; 4]>,
    ) -> Mode {
        Mode {
            family,
            frequency,
            coefficients: Vec::new(),
            length,
            nodal: Some(Nodal::Hermite(elements)),
        }
    }

    /// A torsion mode given on equal elements by its quadratic Lagrange dofs [root end,
    /// midpoint, tip end] per element.
    pub fn from_lagrange(frequency: f64, length: f64, elements: Vec<[f64; 3]>) -> Mode {
        Mode {
            family: Family::Torsion,
            frequency,
            coefficients: Vec::new(),
            length,
            nodal: Some(Nodal::Lagrange(elements)),
        }
    }

    /// (value, slope, curvature) at distance x from the root.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        if let Some(n) = &self.nodal {
            return self.eval_nodal(n, x);
        }
        let mut out = (0.0, 0.0, 0.0);
        for (j, c) in self.coefficients.iter().enumerate() {
            let (p, d1, d2) = ritz(self.family, j, self.length, x);
            out.0 += c * p;
            out.1 += c * d1;
            out.2 += c * d2;
        }
        out
    }
}

impl Mode {
    /// The element interpolation of `fem` at x: the curvature of a Hermite element is
    /// linear and that of a Lagrange element constant, so both kink at element ends.
    fn eval_nodal(&self, n: &Nodal, x: f64) -> (f64, f64, f64) {
        let ne = match n {
            Nodal::Hermite(e) => e.len(),
            Nodal::Lagrange(e) => e.len(),
        };
        let h = self.length / ne as f64;
        let k = ((x / h).floor().max(0.0) as usize).min(ne - 1);
        let xi = x / h - k as f64;
        match n {
            Nodal::Hermite(e) => {
                let (f, d, c) = crate::structure::shape::hermite(xi, h);
                (0..4).fold((0.0, 0.0, 0.0), |a, i| {
                    (
                        a.0 + f[i] * e[k][i],
                        a.1 + d[i] * e[k][i],
                        a.2 + c[i] * e[k][i],
                    )
                })
            }
            Nodal::Lagrange(e) => {
                let (f, d) = crate::structure::shape::lagrange(xi, h);
                let c = [4.0 / (h * h), -8.0 / (h * h), 4.0 / (h * h)];
                (0..3).fold((0.0, 0.0, 0.0), |a, i| {
                    (
                        a.0 + f[i] * e[k][i],
                        a.1 + d[i] * e[k][i],
                        a.2 + c[i] * e[k][i],
                    )
                })
            }
        }
    }
}

/// Rotating modes of one family at a fraction `speed` of the nominal rotor speed
/// (frequencies in nominal Omega), by Rayleigh-Ritz on `n_ritz` functions:
/// K c = omega^2 M c, solved through the Cholesky factor of M.
pub fn family_modes(
    s: &BladeStructure,
    family: Family,
    n_ritz: usize,
    speed: f64,
) -> Result<Vec<Mode>, String> {
    let n = n_ritz;
    let len = s.length();
    let (xq, wq) = s.quadrature();
    let tension = s.tension(&xq);
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut m = DMatrix::<f64>::zeros(n, n);
    let w2 = speed * speed;
    let (km_sq, ka_sq) = (s.km_sq(), s.ka_sq());
    let dkm = s.km2 * s.km2 - s.km1 * s.km1;
    for ((x, w), t) in xq.iter().zip(&wq).zip(&tension) {
        let sec = s.at(*x);
        let f: Vec<(f64, f64, f64)> = (0..n).map(|j| ritz(family, j, len, *x)).collect();
        for i in 0..n {
            for j in 0..n {
                let (pi, di, ci) = f[i];
                let (pj, dj, cj) = f[j];
                let (kij, mij) = match family {
                    Family::Flap => (sec.ei_flap * ci * cj + w2 * t * di * dj, sec.mass * pi * pj),
                    Family::Lag => (
                        sec.ei_lag * ci * cj + w2 * (t * di * dj - sec.mass * pi * pj),
                        sec.mass * pi * pj,
                    ),
                    Family::Torsion => {
                        let mut kt = sec.gj * di * dj + w2 * sec.mass * dkm * pi * pj;
                        if s.tension_torsion {
                            kt += w2 * t * ka_sq * di * dj;
                        }
                        (kt, sec.mass * km_sq * pi * pj)
                    }
                };
                k[(i, j)] += w * kij;
                m[(i, j)] += w * mij;
            }
        }
    }
    let chol = m
        .clone()
        .cholesky()
        .ok_or("the blade's Ritz mass matrix is not positive definite: check the mass data")?;
    let l_inv = chol
        .l()
        .try_inverse()
        .ok_or("the blade's Ritz mass matrix cannot be inverted")?;
    let a = &l_inv * &k * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|p, q| eig.eigenvalues[*p].total_cmp(&eig.eigenvalues[*q]));
    let mut out = Vec::with_capacity(n);
    for i in idx {
        let lam = eig.eigenvalues[i];
        if lam < 0.0 && family != Family::Lag {
            return Err(format!(
                "{family:?} Ritz problem has a negative eigenvalue {lam:e}: check the stiffness data"
            ));
        }
        let y = eig.eigenvectors.column(i).into_owned();
        let c = l_inv.transpose() * y;
        let mut mode = Mode {
            family,
            frequency: lam.max(0.0).sqrt(),
            coefficients: c.iter().copied().collect(),
            length: len,
            nodal: None,
        };
        let tip = mode.eval(len).0;
        if tip.abs() < 1e-12 {
            return Err(format!("{family:?} mode with zero tip value"));
        }
        mode.coefficients.iter_mut().for_each(|v| *v /= tip);
        out.push(mode);
    }
    Ok(out)
}

/// The Galerkin basis: the first `counts` = (flap, lag, torsion) rotating modes at
/// nominal speed, each at most `RITZ_FUNCTIONS`.
pub fn basis(s: &BladeStructure, counts: [usize; 3]) -> Result<Vec<Mode>, String> {
    s.validate()?;
    let mut out = Vec::new();
    for (fam, n, name) in [
        (Family::Flap, counts[0], "flap"),
        (Family::Lag, counts[1], "lag"),
        (Family::Torsion, counts[2], "torsion"),
    ] {
        if n > RITZ_FUNCTIONS {
            return Err(format!(
                "blade.modes.{name} = {n}: at most {RITZ_FUNCTIONS} modes per family (the Ritz basis has {RITZ_FUNCTIONS} functions)"
            ));
        }
        out.extend(
            family_modes(s, fam, RITZ_FUNCTIONS, 1.0)?
                .into_iter()
                .take(n),
        );
    }
    Ok(out)
}

/// Multiply the stiffness of one family (uniform value and table column) by `scale`.
fn scale_stiffness(s: &mut BladeStructure, fam: Family, scale: f64) {
    let (u, tab) = (&mut s.uniform, &mut s.table);
    let (value, column) = match fam {
        Family::Flap => (&mut u.ei_flap, &mut tab.ei_flap),
        Family::Lag => (&mut u.ei_lag, &mut tab.ei_lag),
        Family::Torsion => (&mut u.gj, &mut tab.gj),
    };
    *value *= scale;
    column.iter_mut().for_each(|v| *v *= scale);
}

/// Stiffnesses found from target first frequencies (flap, lag, torsion per rev): the
/// uniform EI_y, EI_z and GJ (or the factors on the table's columns) such that the
/// first rotating mode of each family has its target. Each frequency rises
/// monotonically with its stiffness, so bisection on log(stiffness) finds it.
pub fn stiffness_for_targets(
    s: &BladeStructure,
    targets: [f64; 3],
) -> Result<BladeStructure, String> {
    let mut out = s.clone();
    for (fam, target, name) in [
        (Family::Flap, targets[0], "flap"),
        (Family::Lag, targets[1], "lag"),
        (Family::Torsion, targets[2], "torsion"),
    ] {
        let freq = |scale: f64| -> Result<f64, String> {
            let mut t = out.clone();
            scale_stiffness(&mut t, fam, scale);
            Ok(family_modes(&t, fam, RITZ_FUNCTIONS, 1.0)?[0].frequency)
        };
        let (mut lo, mut hi) = (1e-4f64, 1e4f64);
        let (f_lo, f_hi) = (freq(lo)?, freq(hi)?);
        if !(f_lo < target && target < f_hi) {
            return Err(format!(
                "blade.target_frequencies: first {name} frequency {target}/rev is outside what \
                 the blade can reach ({f_lo:.3} to {f_hi:.3}/rev)"
            ));
        }
        for _ in 0..80 {
            let mid = (lo * hi).sqrt();
            if freq(mid)? < target {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi / lo - 1.0 < 1e-12 {
                break;
            }
        }
        scale_stiffness(&mut out, fam, (lo * hi).sqrt());
    }
    Ok(out)
}

/// The uniform Table 1 blade (unit mass per length), for the unit tests here and in
/// `fem`.
#[cfg(test)]
pub(crate) fn table_1_blade() -> BladeStructure {
    BladeStructure {
        e: 0.0,
        uniform: Section {
            mass: 1.0,
            ei_flap: 0.0106,
            ei_lag: 0.0301,
            gj: 0.001473,
        },
        table: SectionTable::default(),
        km1: 0.0,
        km2: 0.02,
        ka_over_km_sq: 2.0415,
        tension_torsion: false,
        stiffness_scale: 1.0,
        mass_scale: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::beam_modes::rotating_bending_modes;

    use super::table_1_blade as table_1;

    /// Rotating uniform cantilever, lambda = Omega sqrt(m L^4/EI) = 10: first flap
    /// frequency 11.2023 sqrt(EI/(m L^4)) (Hamza Cherif & Houmat, ICAS 2004), within
    /// 0.1%, through the general (distributed-property) Ritz solver.
    #[test]
    fn general_ritz_lambda_10() {
        let mut s = table_1();
        s.uniform.ei_flap = 0.01;
        let f = family_modes(&s, Family::Flap, 9, 1.0).unwrap()[0].frequency * 10.0;
        assert!((f - 11.2023).abs() / 11.2023 < 1e-3, "{f}");
    }

    /// Hub offset: the general solver in R units (blade of length L = 1/1.1 from
    /// e = 0.1 L) equals the uniform solver in L units with hub offset 0.1 (tension
    /// e (1 - x) + (1 - x^2)/2), an independent scaling of the same problem; and the
    /// offset stiffens the mode above the lambda = 10 value 11.2023 (Hamza Cherif &
    /// Houmat, ICAS 2004, which is for zero offset).
    #[test]
    fn hub_offset_consistent_with_the_uniform_solver() {
        let len = 1.0 / 1.1;
        let mut s = table_1();
        s.e = 1.0 - len;
        s.uniform.ei_flap = 0.01 * len.powi(4);
        let f = family_modes(&s, Family::Flap, 9, 1.0).unwrap()[0].frequency;
        let g = rotating_bending_modes(0.01, 0.1, false, 9)[0].frequency;
        assert!((f - g).abs() < 1e-6 * g, "{f} vs {g}");
        assert!(f * 10.0 > 11.2023 + 0.1, "{f}");
    }

    /// The general solver and the uniform one agree on the Table 1 blade (1.124 flap,
    /// 0.732 lag, 3.18 torsion per rev, paper section 5).
    #[test]
    fn table_1_through_the_general_solver() {
        let s = table_1();
        let b = basis(&s, [3, 2, 2]).unwrap();
        let old_f = rotating_bending_modes(0.0106, 0.0, false, 9);
        let old_l = rotating_bending_modes(0.0301, 0.0, true, 9);
        for i in 0..3 {
            assert!((b[i].frequency - old_f[i].frequency).abs() < 1e-6 * old_f[i].frequency);
        }
        for i in 0..2 {
            assert!((b[3 + i].frequency - old_l[i].frequency).abs() < 1e-6 * old_l[i].frequency);
        }
        assert!((b[0].frequency - 1.124).abs() < 0.005);
        assert!((b[3].frequency - 0.732).abs() < 0.005);
        assert!((b[5].frequency - 3.18).abs() < 0.01, "{}", b[5].frequency);
        // Unit tip value.
        for m in &b {
            assert!((m.eval(1.0).0 - 1.0).abs() < 1e-12);
        }
    }

    /// The tension-torsion term raises Table 1's torsion frequency to about 3.50/rev
    /// (closed form with T = (1 - x^2)/2 on the first shaft function: nu^2 = 10.086 +
    /// (k_A/k_m)^2 (pi^2/8) 0.4347 / 0.5 = 12.28).
    #[test]
    fn tension_torsion_term() {
        let mut s = table_1();
        s.tension_torsion = true;
        let t = family_modes(&s, Family::Torsion, 9, 1.0).unwrap()[0].frequency;
        assert!(t > 3.40 && t < 3.51, "{t}");
    }

    /// Table 2 rotor (omega_F1 = 1.11, omega_L1 = 1.08, omega_T1 = 4.6 /rev, e = 0.106):
    /// the stiffnesses found give back the targets.
    #[test]
    fn table_2_from_target_frequencies() {
        let mut s = table_1();
        s.e = 0.106;
        let t = stiffness_for_targets(&s, [1.11, 1.08, 4.6]).unwrap();
        let b = basis(&t, [1, 1, 1]).unwrap();
        for (m, want) in b.iter().zip([1.11, 1.08, 4.6]) {
            assert!(
                (m.frequency - want).abs() < 1e-6,
                "{} vs {want}",
                m.frequency
            );
        }
        assert!(t.uniform.ei_flap > 0.0 && t.uniform.ei_lag > t.uniform.ei_flap);
        // A stiff lag (1.08/rev, stiff in plane) needs EI_z well above Table 1's.
        assert!(t.uniform.ei_lag > 0.0301);
    }

    /// Bad data is refused with the parameter's name.
    #[test]
    fn bad_data_refused() {
        let mut s = table_1();
        s.uniform.ei_flap = -0.01;
        assert!(basis(&s, [3, 2, 2]).unwrap_err().contains("rotor.ei_flap"));
        let mut s = table_1();
        s.uniform.mass = 0.0;
        assert!(basis(&s, [3, 2, 2]).unwrap_err().contains("mass"));
        let s = table_1();
        assert!(basis(&s, [10, 2, 2])
            .unwrap_err()
            .contains("blade.modes.flap"));
        let mut s = table_1();
        s.table = SectionTable {
            r: vec![0.0, 0.5, 1.0],
            mass: vec![1.0, 0.0, 1.0],
            ..Default::default()
        };
        let e = basis(&s, [3, 2, 2]).unwrap_err();
        assert!(e.contains("blade.sections.mass[1]"), "{e}");
    }

    /// A table with the uniform values gives the uniform blade's frequencies.
    #[test]
    fn uniform_table_equals_uniform_blade() {
        let u = table_1();
        let mut t = table_1();
        t.table = SectionTable {
            r: vec![0.0, 1.0],
            mass: vec![1.0, 1.0],
            ei_flap: vec![0.0106, 0.0106],
            ei_lag: vec![0.0301, 0.0301],
            gj: vec![0.001473, 0.001473],
        };
        let a = basis(&u, [3, 2, 2]).unwrap();
        let b = basis(&t, [3, 2, 2]).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!((x.frequency - y.frequency).abs() < 1e-12);
        }
    }
}

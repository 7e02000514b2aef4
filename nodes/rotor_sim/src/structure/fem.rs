//! Beam finite-element model of the straight elastic blade for free vibration (paper
//! section 3.1 and the modal transformation of section 3.3): three-node elements,
//! cubic Hermite in the bending deflections v (lag) and w (flap), quadratic Lagrange in
//! the axial displacement u and the elastic twist phi, assembled into the M, K of the
//! linear part of eq. 2 and solved as K q = omega^2 M q.
//!
//! The physics is that of `structure::family_modes`, so the two discretisations of the
//! same continuous problem can be compared: Hamilton's principle linearised about the
//! undeformed, unpitched blade, with the kinetic energy
//! 1/2 integral m (u_t^2 + v_t^2 + w_t^2) + m k_m^2 phi_t^2 (no bending rotary inertia),
//! the strain energy 1/2 integral EI_y w''^2 + EI_z v''^2 + GJ phi'^2 + EA u'^2, and the
//! centrifugal potential (times speed^2) 1/2 integral T (v'^2 + w'^2) - m v^2 - m u^2 +
//! m (k_m2^2 - k_m1^2) phi^2, plus T k_A^2 phi'^2 only if `tension_torsion`. T is
//! `BladeStructure::tension`. Nondimensional on m, Omega, R; x = r - e from the root.
//!
//! Transverse shear, warping and the swept tip of the paper's 23-dof element are left
//! out: the blade here is the straight Bernoulli-Euler beam the Galerkin model uses.
//! With no chordwise offsets (Table 1) the families decouple, but the model still
//! assembles one matrix pair and classifies each eigenvector by its kinetic energy, so
//! coupling terms can be added to the element later without changing the solver.
//!
//! EA is not in `BladeStructure`. By default it follows from the paper's own
//! definition k_A^2 = (EI_y + EI_z) / EA (list of symbols) with Table 1's
//! (k_A/k_m)^2 = 2.0415 and k_m2 = 0.02: EA / (m Omega^2 R^2) = 49.8, first axial
//! mode about 11/rev. That value is an assumption about what the paper's k_A means for
//! this blade; `FemSettings::axial_stiffness` overrides it.

use crate::quadrature::gauss_legendre;
use crate::structure::sections::{BladeStructure, Family};
use crate::structure::shape::{hermite, lagrange};
use nalgebra::{DMatrix, DVector, SMatrix};

/// Default number of equal beam elements along the blade.
pub const DEFAULT_ELEMENTS: usize = 10;

/// Most elements accepted: the eigen solver is dense, its cost grows as (8 N)^3.
pub const MAX_ELEMENTS: usize = 200;

/// Gauss points per element: the highest integrand (linear mass times two cubic
/// Hermite functions, or the cubic tension times two quadratic slopes) is of degree 7,
/// which 4 points integrate exactly.
pub const GAUSS_POINTS: usize = 4;

/// Modes kept in the modal transformation, (flap, lag, torsion, axial): paper section
/// 3.3.
pub const PAPER_MODAL_SET: [usize; 4] = [3, 2, 2, 1];

/// Degrees of freedom of one element: 6 at each end node, 2 at the mid node.
const ELEMENT_DOFS: usize = 14;

type ElementMatrix = SMatrix<f64, ELEMENT_DOFS, ELEMENT_DOFS>;

// Element-local indices (end node A: 0..6, mid node: 6..8, end node B: 8..14). End
// node order u, v, v', w, w', phi; mid node order u, phi. This makes element i occupy
// the contiguous global range 8 i .. 8 i + 14.
const IU: [usize; 3] = [0, 6, 8];
const IV: [usize; 4] = [1, 2, 9, 10];
const IW: [usize; 4] = [3, 4, 11, 12];
const IP: [usize; 3] = [5, 7, 13];

/// Kind of motion of a degree of freedom or of a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Out-of-plane bending w (per R).
    Flap,
    /// In-plane bending v (per R).
    Lag,
    /// Elastic twist phi (rad).
    Torsion,
    /// Axial displacement u (per R).
    Axial,
}

impl Kind {
    /// All kinds, in the order of `PAPER_MODAL_SET` and of `FemMode::energy_share`.
    pub const ALL: [Kind; 4] = [Kind::Flap, Kind::Lag, Kind::Torsion, Kind::Axial];

    /// Position in `Kind::ALL`.
    pub fn index(self) -> usize {
        match self {
            Kind::Flap => 0,
            Kind::Lag => 1,
            Kind::Torsion => 2,
            Kind::Axial => 3,
        }
    }

    /// The matching Galerkin family of `structure` (none for axial).
    pub fn family(self) -> Option<Family> {
        match self {
            Kind::Flap => Some(Family::Flap),
            Kind::Lag => Some(Family::Lag),
            Kind::Torsion => Some(Family::Torsion),
            Kind::Axial => None,
        }
    }
}

/// Settings of the finite-element model.
#[derive(Clone, Debug, PartialEq)]
pub struct FemSettings {
    /// Number of equal elements from root to tip (default `DEFAULT_ELEMENTS`).
    pub elements: usize,
    /// Rotor speed as a fraction of the nominal Omega (frequencies stay per nominal
    /// rev, as in `family_modes`); 0 gives the non-rotating blade.
    pub speed: f64,
    /// EA / (m Omega^2 R^2), uniform; None (default) takes EA(x) = (EI_y + EI_z) / k_A^2
    /// from the paper's definition of k_A (an assumption, see the module notes).
    pub axial_stiffness: Option<f64>,
}

impl Default for FemSettings {
    fn default() -> Self {
        FemSettings {
            elements: DEFAULT_ELEMENTS,
            speed: 1.0,
            axial_stiffness: None,
        }
    }
}

/// One free degree of freedom of the assembled model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dof {
    /// Displacement it belongs to.
    pub kind: Kind,
    /// True for a bending slope (v' or w', rad), false for a value.
    pub slope: bool,
    /// Node position x / R from the root.
    pub x: f64,
}

/// Spanwise coefficients at one quadrature point, all per m, Omega, R.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coefficients {
    /// Mass per length.
    mass: f64,
    /// EI_y.
    ei_flap: f64,
    /// EI_z.
    ei_lag: f64,
    /// GJ.
    gj: f64,
    /// EA.
    ea: f64,
    /// Centrifugal tension T at unit speed.
    tension: f64,
    /// Pitch inertia m k_m^2.
    pitch_inertia: f64,
    /// Propeller-moment stiffness m (k_m2^2 - k_m1^2) at unit speed.
    propeller: f64,
    /// Tension-torsion stiffness T k_A^2 at unit speed (0 when the term is off).
    tension_torsion: f64,
}

/// Add c a_i a_j into the block `idx` of `m`.
fn add_outer<const N: usize>(m: &mut ElementMatrix, idx: &[usize; N], a: &[f64; N], c: f64) {
    for i in 0..N {
        for j in 0..N {
            m[(idx[i], idx[j])] += c * a[i] * a[j];
        }
    }
}

/// Stiffness and mass of one element of length `l` by Gauss quadrature: `gauss` holds
/// the rule on [0, 1] and `coef` the spanwise coefficients at its points.
fn element_matrices(
    l: f64,
    gauss: &(Vec<f64>, Vec<f64>),
    coef: &[Coefficients],
    speed_sq: f64,
) -> (ElementMatrix, ElementMatrix) {
    let mut k = ElementMatrix::zeros();
    let mut m = ElementMatrix::zeros();
    for ((xi, wg), c) in gauss.0.iter().zip(&gauss.1).zip(coef) {
        let w = wg * l;
        let (h, hd, hc) = hermite(*xi, l);
        let (p, pd) = lagrange(*xi, l);
        let t = speed_sq * c.tension;
        // Flap.
        add_outer(&mut k, &IW, &hc, w * c.ei_flap);
        add_outer(&mut k, &IW, &hd, w * t);
        add_outer(&mut m, &IW, &h, w * c.mass);
        // Lag: the -m Omega^2 v term is the in-plane centrifugal softening.
        add_outer(&mut k, &IV, &hc, w * c.ei_lag);
        add_outer(&mut k, &IV, &hd, w * t);
        add_outer(&mut k, &IV, &h, -w * speed_sq * c.mass);
        add_outer(&mut m, &IV, &h, w * c.mass);
        // Torsion: GJ, the propeller moment and the optional tension-torsion term.
        add_outer(&mut k, &IP, &pd, w * (c.gj + speed_sq * c.tension_torsion));
        add_outer(&mut k, &IP, &p, w * speed_sq * c.propeller);
        add_outer(&mut m, &IP, &p, w * c.pitch_inertia);
        // Axial: the centrifugal force grows with u, hence the -m Omega^2 u softening.
        add_outer(&mut k, &IU, &pd, w * c.ea);
        add_outer(&mut k, &IU, &p, -w * speed_sq * c.mass);
        add_outer(&mut m, &IU, &p, w * c.mass);
    }
    (k, m)
}

/// Assembled finite-element model of one blade (paper section 3.1, linear part of
/// eq. 2), root dofs removed.
#[derive(Clone, Debug)]
pub struct FemModel {
    /// Settings it was built with.
    pub settings: FemSettings,
    /// Blade length L / R.
    pub length: f64,
    /// Free degrees of freedom, in the order of the matrices (8 per element).
    pub dofs: Vec<Dof>,
    /// Global stiffness matrix K of eq. 2's linear part, nondimensional on m, Omega, R.
    pub stiffness: DMatrix<f64>,
    /// Global mass matrix M of eq. 2's linear part, nondimensional on m, R.
    pub mass: DMatrix<f64>,
}

/// One free-vibration mode of the finite-element model.
#[derive(Clone, Debug, PartialEq)]
pub struct FemMode {
    /// Dominant kind of motion (largest kinetic energy share).
    pub kind: Kind,
    /// 0-based index among the modes of its kind, by frequency.
    pub index: usize,
    /// Frequency omega / Omega (per nominal rev); 0 if the eigenvalue is negative.
    pub frequency: f64,
    /// Eigenvalue omega^2 / Omega^2 (negative: centrifugal divergence of lag or axial).
    pub eigenvalue: f64,
    /// Kinetic energy share of each kind, in `Kind::ALL` order, summing to 1.
    pub energy_share: [f64; 4],
    /// Nodal vector over `FemModel::dofs`, unit tip value of its dominant kind.
    pub shape: DVector<f64>,
}

/// Modal transformation of the paper's section 3.3: the kept modes, the basis and the
/// reduced matrices.
#[derive(Clone, Debug)]
pub struct ModalReduction {
    /// Kept modes: all flap, then lag, torsion and axial, each by frequency.
    pub modes: Vec<FemMode>,
    /// Basis Phi (dofs x kept modes), q = Phi eta; columns are the mode shapes.
    pub basis: DMatrix<f64>,
    /// Reduced mass Phi^T M Phi (diagonal to round-off).
    pub mass: DMatrix<f64>,
    /// Reduced stiffness Phi^T K Phi (diagonal to round-off, omega^2 times the mass).
    pub stiffness: DMatrix<f64>,
}

impl FemModel {
    /// Build and assemble the model of `s` with `settings`; errors name the setting.
    pub fn new(s: &BladeStructure, settings: &FemSettings) -> Result<Self, String> {
        let n = settings.elements;
        if n == 0 {
            return Err("fem: elements = 0: the blade needs at least one beam element".into());
        }
        if n > MAX_ELEMENTS {
            return Err(format!(
                "fem: elements = {n}: at most {MAX_ELEMENTS} (the eigen solver is dense)"
            ));
        }
        if !settings.speed.is_finite() || settings.speed < 0.0 {
            return Err(format!(
                "fem: speed = {}: must be a finite fraction of Omega, 0 or more",
                settings.speed
            ));
        }
        if let Some(ea) = settings.axial_stiffness {
            if !(ea.is_finite() && ea > 0.0) {
                return Err(format!("fem: axial_stiffness = {ea}: must be positive"));
            }
        }
        s.validate()?;

        let length = s.length();
        let h = length / n as f64;
        let (zg, wg) = gauss_legendre(GAUSS_POINTS);
        let gauss = (
            zg.iter().map(|z| 0.5 * (z + 1.0)).collect::<Vec<_>>(),
            wg.iter().map(|w| 0.5 * w).collect::<Vec<_>>(),
        );
        // All quadrature points at once, so the tension is the same function of x
        // that `family_modes` uses.
        let xq: Vec<f64> = (0..n)
            .flat_map(|e| gauss.0.iter().map(move |xi| (e as f64 + xi) * h))
            .collect();
        let tension = s.tension(&xq);
        let (km_sq, ka_sq) = (s.km_sq(), s.ka_sq());
        let dkm = s.km2 * s.km2 - s.km1 * s.km1;
        let coef: Vec<Coefficients> = xq
            .iter()
            .zip(&tension)
            .map(|(x, t)| {
                let sec = s.at(*x);
                Coefficients {
                    mass: sec.mass,
                    ei_flap: sec.ei_flap,
                    ei_lag: sec.ei_lag,
                    gj: sec.gj,
                    ea: settings
                        .axial_stiffness
                        .unwrap_or((sec.ei_flap + sec.ei_lag) / ka_sq),
                    tension: *t,
                    pitch_inertia: sec.mass * km_sq,
                    propeller: sec.mass * dkm,
                    tension_torsion: if s.tension_torsion { t * ka_sq } else { 0.0 },
                }
            })
            .collect();

        let full = 8 * n + 6;
        let mut k = DMatrix::<f64>::zeros(full, full);
        let mut m = DMatrix::<f64>::zeros(full, full);
        let speed_sq = settings.speed * settings.speed;
        for e in 0..n {
            let c = &coef[e * GAUSS_POINTS..(e + 1) * GAUSS_POINTS];
            let (ke, me) = element_matrices(h, &gauss, c, speed_sq);
            let o = 8 * e;
            for i in 0..ELEMENT_DOFS {
                for j in 0..ELEMENT_DOFS {
                    k[(o + i, o + j)] += ke[(i, j)];
                    m[(o + i, o + j)] += me[(i, j)];
                }
            }
        }
        // Cantilever root: the six dofs of node 0 are the first six; drop them.
        let free = full - 6;
        let stiffness = k.view((6, 6), (free, free)).into_owned();
        let mass = m.view((6, 6), (free, free)).into_owned();
        let dofs = (6..full)
            .map(|g| {
                let (node, local) = (g / 8, g % 8);
                let x = if local < 6 {
                    node as f64 * h
                } else {
                    (node as f64 + 0.5) * h
                };
                let (kind, slope) = match local {
                    0 | 6 => (Kind::Axial, false),
                    1 => (Kind::Lag, false),
                    2 => (Kind::Lag, true),
                    3 => (Kind::Flap, false),
                    4 => (Kind::Flap, true),
                    _ => (Kind::Torsion, false),
                };
                Dof { kind, slope, x }
            })
            .collect();
        Ok(FemModel {
            settings: settings.clone(),
            length,
            dofs,
            stiffness,
            mass,
        })
    }

    /// Free vibration K q = omega^2 M q (Cholesky of M, symmetric eigen of
    /// L^-1 K L^-T): all modes by frequency, classified by kind.
    pub fn modes(&self) -> Result<Vec<FemMode>, String> {
        let chol = self.mass.clone().cholesky().ok_or(
            "fem: the assembled mass matrix is not positive definite: check the mass data",
        )?;
        let l = chol.l();
        let singular = "fem: the mass matrix's Cholesky factor is singular";
        let x = l.solve_lower_triangular(&self.stiffness).ok_or(singular)?;
        let a = l.solve_lower_triangular(&x.transpose()).ok_or(singular)?;
        let a = (&a + a.transpose()) * 0.5;
        let eig = a.symmetric_eigen();
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|p, q| eig.eigenvalues[*p].total_cmp(&eig.eigenvalues[*q]));

        let tip = |kind: Kind| {
            self.dofs
                .iter()
                .rposition(|d| d.kind == kind && !d.slope)
                .expect("every kind has a tip value dof")
        };
        let tips = Kind::ALL.map(tip);
        let mut counts = [0usize; 4];
        let mut out = Vec::with_capacity(order.len());
        for i in order {
            let lam = eig.eigenvalues[i];
            let y = eig.eigenvectors.column(i).into_owned();
            let mut q = l.tr_solve_lower_triangular(&y).ok_or(singular)?;
            let share = self.energy_share(&q);
            let kind = Kind::ALL[(0..4)
                .max_by(|a, b| share[*a].total_cmp(&share[*b]))
                .unwrap_or(0)];
            if lam < 0.0 && matches!(kind, Kind::Flap | Kind::Torsion) {
                return Err(format!(
                    "fem: {kind:?} mode with negative eigenvalue {lam:e}: check the stiffness data"
                ));
            }
            // Unit tip value like the Galerkin modes; a node of the tip falls back to
            // the largest value of the kind so the scale stays defined.
            let mut scale = q[tips[kind.index()]];
            let biggest = self
                .dofs
                .iter()
                .zip(q.iter())
                .filter(|(d, _)| d.kind == kind && !d.slope)
                .map(|(_, v)| *v)
                .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
            if scale.abs() < 1e-9 * biggest.abs() {
                scale = biggest;
            }
            if scale == 0.0 {
                return Err(format!("fem: {kind:?} mode with no motion of its kind"));
            }
            q /= scale;
            out.push(FemMode {
                kind,
                index: counts[kind.index()],
                frequency: lam.max(0.0).sqrt(),
                eigenvalue: lam,
                energy_share: share,
                shape: q,
            });
            counts[kind.index()] += 1;
        }
        Ok(out)
    }

    /// Kinetic energy share q_k^T M_kk q_k / sum over kinds, per kind in `Kind::ALL`
    /// order; the diagonal blocks keep every share non-negative when M couples kinds.
    pub fn energy_share(&self, q: &DVector<f64>) -> [f64; 4] {
        let mut e = [0.0; 4];
        for (i, di) in self.dofs.iter().enumerate() {
            for (j, dj) in self.dofs.iter().enumerate() {
                if di.kind == dj.kind {
                    e[di.kind.index()] += q[i] * self.mass[(i, j)] * q[j];
                }
            }
        }
        let total: f64 = e.iter().sum();
        if total > 0.0 {
            e.iter_mut().for_each(|v| *v /= total);
        }
        e
    }

    /// Value and x-slope of displacement `kind` of the nodal vector `q` at x / R in
    /// [0, L] from the root, by the element interpolation (root dofs are zero).
    pub fn eval(&self, q: &DVector<f64>, kind: Kind, x: f64) -> (f64, f64) {
        let n = self.settings.elements;
        let h = self.length / n as f64;
        let e = ((x / h).floor().max(0.0) as usize).min(n - 1);
        let xi = x / h - e as f64;
        let at = |local: usize| {
            let g = 8 * e + local;
            if g < 6 {
                0.0
            } else {
                q[g - 6]
            }
        };
        match kind {
            Kind::Flap | Kind::Lag => {
                let idx = if kind == Kind::Flap { IW } else { IV };
                let (hn, hd, _) = hermite(xi, h);
                (0..4).fold((0.0, 0.0), |(v, d), i| {
                    (v + hn[i] * at(idx[i]), d + hd[i] * at(idx[i]))
                })
            }
            Kind::Torsion | Kind::Axial => {
                let idx = if kind == Kind::Torsion { IP } else { IU };
                let (ln, ld) = lagrange(xi, h);
                (0..3).fold((0.0, 0.0), |(v, d), i| {
                    (v + ln[i] * at(idx[i]), d + ld[i] * at(idx[i]))
                })
            }
        }
    }
}

/// Frequencies and modes of blade `s` (paper section 3.1): `FemModel::new` then
/// `FemModel::modes`.
pub fn free_vibration(
    s: &BladeStructure,
    settings: &FemSettings,
) -> Result<(FemModel, Vec<FemMode>), String> {
    let model = FemModel::new(s, settings)?;
    let modes = model.modes()?;
    Ok((model, modes))
}

/// Modal transformation (paper section 3.3): the first `set` = (flap, lag, torsion,
/// axial) modes of `modes`, the basis Phi and Phi^T M Phi, Phi^T K Phi of `model`.
pub fn modal_reduction(
    model: &FemModel,
    modes: &[FemMode],
    set: [usize; 4],
) -> Result<ModalReduction, String> {
    let mut kept = Vec::new();
    for kind in Kind::ALL {
        let want = set[kind.index()];
        let of_kind: Vec<&FemMode> = modes.iter().filter(|m| m.kind == kind).collect();
        if of_kind.len() < want {
            return Err(format!(
                "fem: {want} {kind:?} modes asked for, the model has {} (use more elements)",
                of_kind.len()
            ));
        }
        kept.extend(of_kind.into_iter().take(want).cloned());
    }
    let ndof = model.dofs.len();
    let basis = DMatrix::from_fn(ndof, kept.len(), |i, j| kept[j].shape[i]);
    let mass = basis.transpose() * &model.mass * &basis;
    let stiffness = basis.transpose() * &model.stiffness * &basis;
    Ok(ModalReduction {
        modes: kept,
        basis,
        mass,
        stiffness,
    })
}

/// Elements of the FE basis the elastic blade flies (`blade.mode_basis: fem`): the
/// strain-energy quadrature's 32 panels (`BladeStructure::quadrature`) then meet every
/// element end, where the FE curvature kinks.
pub const BASIS_ELEMENTS: usize = 16;

/// The finite-element modes as the elastic blade's modal basis (the modal
/// transformation of paper section 3.3 feeding the nonlinear modal equations): the
/// first `counts` = (flap, lag, torsion) modes of blade `s`, each its dominant family's
/// shape element by element, unit tip value. The paper's axial mode is not among them:
/// the elastic blade takes u from the axial substitution (foreshortening).
pub fn basis_modes(
    s: &BladeStructure,
    counts: [usize; 3],
    elements: usize,
) -> Result<Vec<crate::structure::sections::Mode>, String> {
    use crate::structure::sections::Mode;
    let settings = FemSettings {
        elements,
        ..FemSettings::default()
    };
    let (model, modes) = free_vibration(s, &settings)?;
    let mut out = Vec::new();
    for (kind, want) in [
        (Kind::Flap, counts[0]),
        (Kind::Lag, counts[1]),
        (Kind::Torsion, counts[2]),
    ] {
        let of: Vec<&FemMode> = modes.iter().filter(|m| m.kind == kind).take(want).collect();
        if of.len() < want {
            return Err(format!(
                "fem basis: {want} {kind:?} modes asked for, {elements} elements give {}",
                of.len()
            ));
        }
        for m in of {
            let at = |g: usize| if g < 6 { 0.0 } else { m.shape[g - 6] };
            let fam = kind
                .family()
                .ok_or("fem basis: no family for an axial mode")?;
            out.push(match kind {
                Kind::Flap | Kind::Lag => {
                    let idx = if kind == Kind::Flap { IW } else { IV };
                    let e = (0..elements).map(|k| idx.map(|i| at(8 * k + i))).collect();
                    Mode::from_hermite(fam, m.frequency, model.length, e)
                }
                _ => {
                    let e = (0..elements).map(|k| IP.map(|i| at(8 * k + i))).collect();
                    Mode::from_lagrange(m.frequency, model.length, e)
                }
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(mass: f64, tension: f64) -> Coefficients {
        Coefficients {
            mass,
            ei_flap: 0.0106,
            ei_lag: 0.0301,
            gj: 0.001473,
            ea: 50.0,
            tension,
            pitch_inertia: 4e-4 * mass,
            propeller: 4e-4 * mass,
            tension_torsion: 0.0,
        }
    }

    fn rule(n: usize) -> (Vec<f64>, Vec<f64>) {
        let (z, w) = gauss_legendre(n);
        (
            z.iter().map(|z| 0.5 * (z + 1.0)).collect(),
            w.iter().map(|w| 0.5 * w).collect(),
        )
    }

    fn vector(entries: &[(usize, f64)]) -> SMatrix<f64, ELEMENT_DOFS, 1> {
        let mut v = SMatrix::<f64, ELEMENT_DOFS, 1>::zeros();
        for (i, x) in entries {
            v[*i] = *x;
        }
        v
    }

    fn quad(a: &ElementMatrix, v: &SMatrix<f64, ELEMENT_DOFS, 1>) -> f64 {
        (v.transpose() * a * v)[(0, 0)]
    }

    use crate::structure::sections::table_1_blade as table_1;

    /// Both element matrices are symmetric (they come from quadratic forms).
    #[test]
    fn element_matrices_symmetric() {
        let g = rule(GAUSS_POINTS);
        let c: Vec<_> = (0..GAUSS_POINTS)
            .map(|i| uniform(1.0 + 0.3 * i as f64, 0.5 - 0.1 * i as f64))
            .collect();
        let (k, m) = element_matrices(0.13, &g, &c, 1.0);
        assert!((k - k.transpose()).amax() < 1e-14 * k.amax());
        assert!((m - m.transpose()).amax() < 1e-14 * m.amax());
    }

    /// Non-rotating: rigid translations (u, v, w, phi constant) and rigid rotations
    /// (v, w = x) store no strain energy, and the mass of a translation is m l.
    #[test]
    fn rigid_body_modes_have_no_strain_energy() {
        let l = 0.2;
        let g = rule(GAUSS_POINTS);
        let c = vec![uniform(1.3, 0.0); GAUSS_POINTS];
        let (k, m) = element_matrices(l, &g, &c, 0.0);
        let rigid = [
            vector(&[(0, 1.0), (6, 1.0), (8, 1.0)]),
            vector(&[(1, 1.0), (9, 1.0)]),
            vector(&[(3, 1.0), (11, 1.0)]),
            vector(&[(5, 1.0), (7, 1.0), (13, 1.0)]),
            vector(&[(2, 1.0), (9, l), (10, 1.0)]),
            vector(&[(4, 1.0), (11, l), (12, 1.0)]),
        ];
        for r in &rigid {
            assert!((k * r).amax() < 1e-12 * k.amax(), "{r}");
        }
        for r in &rigid[0..3] {
            assert!((quad(&m, r) - 1.3 * l).abs() < 1e-14);
        }
        assert!((quad(&m, &rigid[3]) - 1.3 * 4e-4 * l).abs() < 1e-16);
    }

    /// Constant strain: u = x, phi = x store EA l / 2, GJ l / 2; constant curvature
    /// v, w = x^2 / 2 stores EI l / 2 (energy 1/2 q^T K q).
    #[test]
    fn constant_strain_energy() {
        let l = 0.3;
        let g = rule(GAUSS_POINTS);
        let c0 = uniform(1.0, 0.0);
        let (k, _) = element_matrices(l, &g, &vec![c0; GAUSS_POINTS], 0.0);
        let u = vector(&[(6, l / 2.0), (8, l)]);
        assert!((quad(&k, &u) - c0.ea * l).abs() < 1e-12 * c0.ea);
        let p = vector(&[(7, l / 2.0), (13, l)]);
        assert!((quad(&k, &p) - c0.gj * l).abs() < 1e-15);
        let w = vector(&[(11, l * l / 2.0), (12, l)]);
        assert!((quad(&k, &w) - c0.ei_flap * l).abs() < 1e-15);
        let v = vector(&[(9, l * l / 2.0), (10, l)]);
        assert!((quad(&k, &v) - c0.ei_lag * l).abs() < 1e-15);
    }

    /// Rotating terms: a rigid rotation v, w = x has centrifugal energy integral T, the
    /// lag one less integral m x^2 (softening); a rigid u and phi give -m l and
    /// m (k_m2^2 - k_m1^2) l.
    #[test]
    fn centrifugal_terms() {
        let l = 0.25;
        let g = rule(GAUSS_POINTS);
        let c = vec![uniform(1.0, 0.4); GAUSS_POINTS];
        let (k0, _) = element_matrices(l, &g, &c, 0.0);
        let (k1, _) = element_matrices(l, &g, &c, 1.0);
        let d = k1 - k0;
        let w = vector(&[(4, 1.0), (11, l), (12, 1.0)]);
        assert!((quad(&d, &w) - 0.4 * l).abs() < 1e-15);
        let v = vector(&[(2, 1.0), (9, l), (10, 1.0)]);
        assert!((quad(&d, &v) - (0.4 * l - l * l * l / 3.0)).abs() < 1e-15);
        let u = vector(&[(0, 1.0), (6, 1.0), (8, 1.0)]);
        assert!((quad(&d, &u) + l).abs() < 1e-15);
        let p = vector(&[(5, 1.0), (7, 1.0), (13, 1.0)]);
        assert!((quad(&d, &p) - 4e-4 * l).abs() < 1e-17);
    }

    /// Linear properties and cubic tension are integrated exactly by GAUSS_POINTS:
    /// the matrices equal those of a 10-point rule.
    #[test]
    fn gauss_rule_exact_for_linear_properties() {
        let l = 0.4;
        let coef = |xs: &[f64]| -> Vec<Coefficients> {
            xs.iter()
                .map(|xi| {
                    let mut c = uniform(1.0 + 0.8 * xi, 0.0);
                    c.ei_flap *= 1.0 - 0.5 * xi;
                    c.ei_lag *= 1.0 + 0.2 * xi;
                    c.gj *= 1.0 - 0.3 * xi;
                    c.ea *= 1.0 + xi;
                    c.tension = 0.5 - 0.3 * xi + 0.1 * xi * xi - 0.05 * xi * xi * xi;
                    c.tension_torsion = 1e-3 * c.tension;
                    c
                })
                .collect()
        };
        let (g4, g10) = (rule(GAUSS_POINTS), rule(10));
        let (k4, m4) = element_matrices(l, &g4, &coef(&g4.0), 1.0);
        let (k10, m10) = element_matrices(l, &g10, &coef(&g10.0), 1.0);
        assert!((k4 - k10).amax() < 1e-13 * k10.amax());
        assert!((m4 - m10).amax() < 1e-13 * m10.amax());
    }

    /// The assembled model has 8 dofs per element, symmetric matrices, and its modes
    /// reduce to a diagonal modal mass and stiffness with K_ii = omega_i^2 M_ii.
    #[test]
    fn assembly_and_reduction() {
        let s = table_1();
        let (model, modes) = free_vibration(&s, &FemSettings::default()).unwrap();
        assert_eq!(model.dofs.len(), 8 * DEFAULT_ELEMENTS);
        let k = &model.stiffness;
        assert!((k - k.transpose()).amax() < 1e-12 * k.amax());
        let red = modal_reduction(&model, &modes, PAPER_MODAL_SET).unwrap();
        assert_eq!(red.basis.shape(), (8 * DEFAULT_ELEMENTS, 8));
        let kinds: Vec<Kind> = red.modes.iter().map(|m| m.kind).collect();
        use Kind::*;
        assert_eq!(kinds, [Flap, Flap, Flap, Lag, Lag, Torsion, Torsion, Axial]);
        for i in 0..8 {
            for j in 0..8 {
                if i != j {
                    let scale = (red.mass[(i, i)] * red.mass[(j, j)]).sqrt();
                    assert!(red.mass[(i, j)].abs() < 1e-10 * scale);
                    let scale = (red.stiffness[(i, i)] * red.stiffness[(j, j)]).sqrt();
                    assert!(red.stiffness[(i, j)].abs() < 1e-10 * scale);
                }
            }
            let w2 = red.stiffness[(i, i)] / red.mass[(i, i)];
            let f = red.modes[i].frequency;
            assert!((w2 - f * f).abs() < 1e-9 * f * f, "{w2} vs {}", f * f);
            // Decoupled families: each mode is purely one kind.
            assert!(red.modes[i].energy_share[red.modes[i].kind.index()] > 1.0 - 1e-12);
            let m = &red.modes[i];
            assert!((model.eval(&m.shape, m.kind, model.length).0 - 1.0).abs() < 1e-12);
        }
    }

    /// Too few elements for the paper's modal set is an error, not a panic.
    #[test]
    fn reduction_needs_enough_modes() {
        let s = table_1();
        let settings = FemSettings {
            elements: 1,
            ..Default::default()
        };
        let (model, modes) = free_vibration(&s, &settings).unwrap();
        let e = modal_reduction(&model, &modes, PAPER_MODAL_SET).unwrap_err();
        assert!(e.contains("Flap"), "{e}");
    }
}

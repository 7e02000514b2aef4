//! Harmonic balance of a periodic response (paper section 3.3): the periodic solution
//! of x' = f(psi, x), x(psi + 2 pi) = x(psi), found directly instead of by integrating
//! until the transient has died out.
//!
//! Fourier collocation (the time-domain form of harmonic balance; Hall, Thomas and
//! Clark, AIAA J. 40(5), 2002): the unknowns are the states x_j at N = 2H + 1 equally
//! spaced azimuths psi_j = 2 pi j / N, which fix a trigonometric polynomial of degree
//! H. Its derivative at the points is D x with the spectral differentiation matrix D
//! (Trefethen, "Spectral Methods in MATLAB", 2000, ch. 3), and the harmonic balance
//! equations are the collocation residual R = (D kron I) X - F(X) = 0. Working on
//! point values rather than on Fourier coefficients keeps f a black box evaluated at
//! N instants, and makes the Jacobian (D kron I) - blockdiag(df/dx (psi_j)) sparse in
//! a known way: each point's f sees only its own state. N odd keeps the Nyquist
//! harmonic, which D cannot differentiate, out of the basis.

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Collocation points per period N = 2H + 1 for H harmonics (section 3.3's HB).
pub fn points(harmonics: usize) -> usize {
    2 * harmonics + 1
}

/// Collocation azimuths psi_j = 2 pi j / N, rad (section 3.3's HB).
pub fn azimuths(harmonics: usize) -> Vec<f64> {
    let n = points(harmonics);
    (0..n).map(|j| 2.0 * PI * j as f64 / n as f64).collect()
}

/// Spectral differentiation matrix D (N x N, per rad) on the collocation azimuths:
/// exact for trigonometric polynomials of degree H (section 3.3's HB).
pub fn differentiation_matrix(harmonics: usize) -> DMatrix<f64> {
    let n = points(harmonics);
    // Odd N: D_jk = (1/2) (-1)^(j-k) / sin((j - k) pi / N) (Trefethen 2000, ch. 3; the
    // cot form is the even-N one, whose basis carries the undifferentiable Nyquist mode).
    DMatrix::from_fn(n, n, |j, k| {
        if j == k {
            0.0
        } else {
            let d = j as f64 - k as f64;
            let sign = if (j + k) % 2 == 0 { 1.0 } else { -1.0 };
            0.5 * sign / (d * PI / n as f64).sin()
        }
    })
}

/// Weights L_j(psi) of trigonometric interpolation at azimuth psi, rad, from the
/// collocation points: x(psi) = sum_j L_j(psi) x_j (section 3.3's HB).
pub fn interpolation_weights(harmonics: usize, psi: f64) -> Vec<f64> {
    let n = points(harmonics);
    // The cosine sum (1/N)(1 + 2 sum_m cos m(psi - psi_j)) is the Dirichlet kernel
    // without its 0/0 at the points.
    azimuths(harmonics)
        .iter()
        .map(|pj| {
            let d = psi - pj;
            let s: f64 = (1..=harmonics).map(|m| (m as f64 * d).cos()).sum();
            (1.0 + 2.0 * s) / n as f64
        })
        .collect()
}

/// The state at an azimuth from the collocation states and that azimuth's
/// `interpolation_weights` (section 3.3's HB).
pub fn interpolate(states: &[Vec<f64>], weights: &[f64]) -> Vec<f64> {
    let n = states.first().map_or(0, Vec::len);
    let mut x = vec![0.0; n];
    for (xj, w) in states.iter().zip(weights) {
        for (a, b) in x.iter_mut().zip(xj) {
            *a += w * b;
        }
    }
    x
}

/// Why a harmonic balance solution (section 3.3) failed.
#[derive(Clone, Debug, PartialEq)]
pub enum HbError {
    /// The Newton Jacobian is singular (to working precision).
    Singular {
        /// Newton iteration (1-based) whose Jacobian it was.
        iteration: usize,
        /// Largest collocation residual at that iterate.
        residual: f64,
    },
    /// The iteration limit was reached above the tolerance.
    NotConverged {
        /// Iterations taken.
        iteration: usize,
        /// Largest collocation residual at the last iterate.
        residual: f64,
    },
    /// No step along the Newton direction lowered the residual.
    Stalled {
        /// Newton iteration (1-based).
        iteration: usize,
        /// Largest collocation residual at the iterate that could not be improved.
        residual: f64,
    },
    /// f returned a non-finite value.
    NonFinite {
        /// Newton iteration (0: the initial guess).
        iteration: usize,
        /// Collocation point.
        point: usize,
    },
    /// The initial guess does not have N points of the problem's state length.
    BadGuess(String),
}

impl std::fmt::Display for HbError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HbError::Singular {
                iteration,
                residual,
            } => write!(
                f,
                "harmonic balance: singular Jacobian at Newton iteration {iteration} (residual {residual:.3e})"
            ),
            HbError::NotConverged {
                iteration,
                residual,
            } => write!(
                f,
                "harmonic balance: not converged after {iteration} Newton iterations (residual {residual:.3e})"
            ),
            HbError::Stalled {
                iteration,
                residual,
            } => write!(
                f,
                "harmonic balance: no decrease along the Newton step at iteration {iteration} (residual {residual:.3e})"
            ),
            HbError::NonFinite { iteration, point } => write!(
                f,
                "harmonic balance: non-finite state rate at collocation point {point}, Newton iteration {iteration}"
            ),
            HbError::BadGuess(m) => write!(f, "harmonic balance: bad initial guess: {m}"),
        }
    }
}

impl std::error::Error for HbError {}

/// A converged periodic solution (section 3.3's HB).
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// States at the collocation azimuths, [point][state].
    pub states: Vec<Vec<f64>>,
    /// Newton iterations taken (0: the guess already met the tolerance).
    pub iterations: usize,
    /// Largest |R| of the collocation residual, state units per rad.
    pub residual: f64,
}

/// Forward-difference Jacobian df/dx (n x n) of one collocation point's rate
/// function at x, given fx = f(x) (section 3.3's HB Newton).
pub fn point_jacobian<F: FnMut(&[f64], &mut [f64])>(
    mut f: F,
    x: &[f64],
    fx: &[f64],
) -> DMatrix<f64> {
    let n = x.len();
    let mut a = DMatrix::zeros(n, n);
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; n];
    for c in 0..n {
        // Near sqrt(machine epsilon) relative: the forward difference's truncation and
        // rounding errors balance there.
        let h = 1e-7 * (1.0 + x[c].abs());
        xp[c] = x[c] + h;
        f(&xp, &mut fp);
        xp[c] = x[c];
        for r in 0..n {
            a[(r, c)] = (fp[r] - fx[r]) / h;
        }
    }
    a
}

/// A factored Newton matrix (section 3.3's HB Jacobian, or the coupled system's).
pub type Lu = nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>;

/// LU of a Newton matrix (section 3.3's HB), or None if singular to working precision:
/// nalgebra's LU only reports exactly zero pivots, which a rank-deficient matrix rarely has.
pub fn factor(j: DMatrix<f64>) -> Option<Lu> {
    if j.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let lu = j.lu();
    let u = lu.u();
    let d = u.diagonal();
    let big = d.amax();
    let small = d.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if big == 0.0 || small <= 1e-13 * big {
        return None;
    }
    Some(lu)
}

/// The collocation system of one periodic problem with `n_states` states and H
/// harmonics: D built once (section 3.3's HB).
#[derive(Clone, Debug)]
pub struct Collocation {
    harmonics: usize,
    n_states: usize,
    d: DMatrix<f64>,
    psi: Vec<f64>,
}

impl Collocation {
    /// The section 3.3 HB system for H = `harmonics` and state length `n_states`.
    pub fn new(harmonics: usize, n_states: usize) -> Self {
        Collocation {
            harmonics,
            n_states,
            d: differentiation_matrix(harmonics),
            psi: azimuths(harmonics),
        }
    }

    /// Harmonics H of the section 3.3 HB.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    /// Collocation points N = 2H + 1 (section 3.3's HB).
    pub fn points(&self) -> usize {
        self.psi.len()
    }

    /// Collocation azimuths psi_j, rad (section 3.3's HB).
    pub fn azimuths(&self) -> &[f64] {
        &self.psi
    }

    /// The differentiation matrix D, per rad (section 3.3's HB).
    pub fn differentiation(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// f at every collocation point, [point][state], state units per rad (section
    /// 3.3's HB); Err(point) at the first non-finite value.
    pub fn rates<F: FnMut(f64, &[f64], &mut [f64])>(
        &self,
        f: &mut F,
        states: &[Vec<f64>],
    ) -> Result<Vec<Vec<f64>>, usize> {
        let mut out = Vec::with_capacity(states.len());
        for (j, x) in states.iter().enumerate() {
            let mut dx = vec![0.0; self.n_states];
            f(self.psi[j], x, &mut dx);
            if dx.iter().any(|v| !v.is_finite()) {
                return Err(j);
            }
            out.push(dx);
        }
        Ok(out)
    }

    /// Collocation residual R = (D kron I) X - F(X) of section 3.3's HB, flattened
    /// point-major (index j n + i), state units per rad, from the states and rates.
    pub fn residual(&self, states: &[Vec<f64>], rates: &[Vec<f64>]) -> DVector<f64> {
        let (np, n) = (self.points(), self.n_states);
        let mut r = DVector::zeros(np * n);
        for (j, fj) in rates.iter().enumerate() {
            for (k, xk) in states.iter().enumerate() {
                let djk = self.d[(j, k)];
                if djk != 0.0 {
                    for (i, x) in xk.iter().enumerate() {
                        r[j * n + i] += djk * x;
                    }
                }
            }
            for (i, f) in fj.iter().enumerate() {
                r[j * n + i] -= f;
            }
        }
        r
    }

    /// Newton matrix (D kron I) - blockdiag(A_j) of section 3.3's HB from each point's
    /// df/dx A_j, per rad.
    pub fn jacobian(&self, blocks: &[DMatrix<f64>]) -> DMatrix<f64> {
        let (np, n) = (self.points(), self.n_states);
        let mut j = DMatrix::zeros(np * n, np * n);
        for p in 0..np {
            for k in 0..np {
                let d = self.d[(p, k)];
                if d != 0.0 {
                    for i in 0..n {
                        j[(p * n + i, k * n + i)] = d;
                    }
                }
            }
            let mut diag = j.view_mut((p * n, p * n), (n, n));
            diag -= &blocks[p];
        }
        j
    }

    /// The periodic solution by Newton from `guess` ([point][state]): stops when the
    /// largest |R| is at most `tol` (state units per rad), after at most `max_iter`
    /// steps, halving a step that does not lower |R|_2 (section 3.3's HB).
    pub fn solve<F: FnMut(f64, &[f64], &mut [f64])>(
        &self,
        f: F,
        guess: Vec<Vec<f64>>,
        tol: f64,
        max_iter: usize,
    ) -> Result<Solution, HbError> {
        self.solve_reusing(f, guess, tol, max_iter, &mut None)
    }

    /// As `solve`, first stepping with the factored Jacobian in `jacobian` (from an
    /// earlier solve of a nearby problem) while each step cuts |R|_2 at least fourfold,
    /// then with fresh Jacobians; leaves the last fresh one in `jacobian` (section 3.3).
    pub fn solve_reusing<F: FnMut(f64, &[f64], &mut [f64])>(
        &self,
        mut f: F,
        guess: Vec<Vec<f64>>,
        tol: f64,
        max_iter: usize,
        jacobian: &mut Option<Lu>,
    ) -> Result<Solution, HbError> {
        let (np, n) = (self.points(), self.n_states);
        if guess.len() != np || guess.iter().any(|x| x.len() != n) {
            *jacobian = None;
            return Err(HbError::BadGuess(format!(
                "{} points of lengths {:?}, need {np} of {n}",
                guess.len(),
                guess.iter().map(Vec::len).collect::<Vec<_>>()
            )));
        }
        if jacobian.as_ref().is_some_and(|lu| lu.l().nrows() != np * n) {
            *jacobian = None;
        }
        let mut x = guess;
        let mut fx = self.rates(&mut f, &x).map_err(|point| HbError::NonFinite {
            iteration: 0,
            point,
        })?;
        let mut r = self.residual(&x, &fx);
        let step = |x: &[Vec<f64>], dx: &DVector<f64>, alpha: f64| -> Vec<Vec<f64>> {
            (0..np)
                .map(|p| (0..n).map(|i| x[p][i] + alpha * dx[p * n + i]).collect())
                .collect()
        };
        for it in 1..=max_iter + 1 {
            let rmax = r.amax();
            if rmax <= tol {
                return Ok(Solution {
                    states: x,
                    iterations: it - 1,
                    residual: rmax,
                });
            }
            if it > max_iter {
                return Err(HbError::NotConverged {
                    iteration: max_iter,
                    residual: rmax,
                });
            }
            let norm = r.norm();
            // A chord step costs one residual (N rates) against a fresh Jacobian's
            // N (n + 1) rates and an LU, so it is worth trying while it contracts well;
            // the revolution-to-revolution changes of trim and inflow are small.
            if let Some(lu) = jacobian.as_ref() {
                if let Some(dx) = lu.solve(&(-&r)) {
                    let trial = step(&x, &dx, 1.0);
                    if let Ok(ft) = self.rates(&mut f, &trial) {
                        let rt = self.residual(&trial, &ft);
                        if rt.norm() <= 0.25 * norm {
                            x = trial;
                            fx = ft;
                            r = rt;
                            continue;
                        }
                    }
                }
                *jacobian = None;
            }
            let blocks: Vec<DMatrix<f64>> = (0..np)
                .map(|p| {
                    let psi = self.psi[p];
                    point_jacobian(|xs, out| f(psi, xs, out), &x[p], &fx[p])
                })
                .collect();
            let lu = factor(self.jacobian(&blocks)).ok_or(HbError::Singular {
                iteration: it,
                residual: rmax,
            })?;
            let dx = lu.solve(&(-&r)).ok_or(HbError::Singular {
                iteration: it,
                residual: rmax,
            })?;
            *jacobian = Some(lu);
            let mut alpha = 1.0;
            let accepted = loop {
                let trial = step(&x, &dx, alpha);
                if let Ok(ft) = self.rates(&mut f, &trial) {
                    let rt = self.residual(&trial, &ft);
                    // Sufficient decrease (Armijo on |R|_2): a full step on a mildly
                    // nonlinear blade is almost always taken; halving guards the first
                    // steps from a cold start.
                    if rt.norm() <= (1.0 - 1e-4 * alpha) * norm {
                        break Some((trial, ft, rt));
                    }
                }
                alpha *= 0.5;
                if alpha < 1.0 / 1024.0 {
                    break None;
                }
            };
            match accepted {
                Some((xt, ft, rt)) => {
                    x = xt;
                    fx = ft;
                    r = rt;
                }
                None => {
                    return Err(HbError::Stalled {
                        iteration: it,
                        residual: rmax,
                    })
                }
            }
        }
        unreachable!("the loop returns at it = max_iter + 1")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Periodic response of x' = f(psi, x) by RK4 over one period in `steps` steps and
    /// Newton shooting on x(0) with the monodromy matrix by forward differences.
    type Rate<'a> = &'a dyn Fn(f64, &[f64], &mut [f64]);

    fn rk4_shooting(f: Rate, x0: Vec<f64>, steps: usize) -> Vec<f64> {
        let n = x0.len();
        let h = 2.0 * PI / steps as f64;
        let flow = |x0: &[f64]| -> Vec<f64> {
            let mut x = x0.to_vec();
            let (mut k1, mut k2, mut k3, mut k4) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for s in 0..steps {
                let t = s as f64 * h;
                let add = |k: &[f64], c: f64| -> Vec<f64> {
                    x.iter().zip(k).map(|(a, b)| a + c * b).collect()
                };
                f(t, &x, &mut k1);
                f(t + 0.5 * h, &add(&k1, 0.5 * h), &mut k2);
                f(t + 0.5 * h, &add(&k2, 0.5 * h), &mut k3);
                f(t + h, &add(&k3, h), &mut k4);
                for i in 0..n {
                    x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            x
        };
        let mut x = x0;
        for _ in 0..20 {
            let xe = flow(&x);
            let g = DVector::from_iterator(n, (0..n).map(|i| xe[i] - x[i]));
            if g.amax() < 1e-14 {
                break;
            }
            let mut m = DMatrix::zeros(n, n);
            for c in 0..n {
                let mut xp = x.clone();
                xp[c] += 1e-7;
                let xpe = flow(&xp);
                for r in 0..n {
                    m[(r, c)] = (xpe[r] - xe[r]) / 1e-7;
                }
            }
            let dx = (DMatrix::identity(n, n) - m).lu().solve(&g).unwrap();
            for i in 0..n {
                x[i] += dx[i];
            }
        }
        x
    }

    /// D differentiates every trigonometric polynomial of degree H exactly (to
    /// rounding), and not degree H + 1, which aliases onto degree H on N = 2H + 1 points.
    #[test]
    fn differentiation_matrix_is_exact_to_degree_h() {
        for h in [1usize, 4, 12] {
            let d = differentiation_matrix(h);
            let psi = azimuths(h);
            let err = |k: f64| {
                let s = DVector::from_iterator(psi.len(), psi.iter().map(|p| (k * p).sin()));
                let c = DVector::from_iterator(psi.len(), psi.iter().map(|p| (k * p).cos()));
                let ds = &d * s;
                let dc = &d * c;
                psi.iter()
                    .enumerate()
                    .map(|(j, p)| {
                        (ds[j] - k * (k * p).cos())
                            .abs()
                            .max((dc[j] + k * (k * p).sin()).abs())
                    })
                    .fold(0.0, f64::max)
            };
            for k in 0..=h {
                let e = err(k as f64);
                assert!(e < 1e-12 * (1.0 + h as f64), "H {h}, k {k}: error {e:e}");
            }
            assert!(
                err(h as f64 + 1.0) > 0.1,
                "H {h}: degree H + 1 should alias"
            );
        }
    }

    /// Trigonometric interpolation reproduces a degree-H polynomial between the points.
    #[test]
    fn interpolation_is_exact_to_degree_h() {
        let h = 5;
        let g = |p: f64| 0.3 + (2.0 * p).cos() - 0.7 * (5.0 * p).sin();
        let states: Vec<Vec<f64>> = azimuths(h).iter().map(|p| vec![g(*p)]).collect();
        for p in [0.0, 0.123, 1.0, 3.3, 6.2] {
            let x = interpolate(&states, &interpolation_weights(h, p));
            assert!((x[0] - g(p)).abs() < 1e-13, "psi {p}: {} vs {}", x[0], g(p));
        }
    }

    /// A damped oscillator x'' + 2 zeta w x' + w^2 x = F1 cos psi + F3 sin 3 psi: its
    /// periodic response is a trigonometric polynomial of degree 3, so harmonic balance
    /// with H >= 3 reproduces the closed form x = sum Re(F e^{i k psi} / (w^2 - k^2 +
    /// 2 i zeta w k)) to rounding, at and between the points.
    #[test]
    fn damped_oscillator_matches_closed_form() {
        let (w, zeta, f1, f3) = (2.3, 0.05, 0.7, -0.4);
        let f = |p: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = f1 * p.cos() + f3 * (3.0 * p).sin() - 2.0 * zeta * w * x[1] - w * w * x[0];
        };
        // Response to a cos(k psi) + b sin(k psi): amplitude (a - i b) / (w^2 - k^2 + 2 i zeta w k)
        // on e^{i k psi}.
        let exact = |p: f64| -> [f64; 2] {
            let mut x = [0.0; 2];
            for (k, a, b) in [(1.0, f1, 0.0), (3.0, 0.0, f3)] {
                let (dr, di) = (w * w - k * k, 2.0 * zeta * w * k);
                let den = dr * dr + di * di;
                // c = (a - i b) / (dr + i di)
                let cr = (a * dr - b * di) / den;
                let ci = (-b * dr - a * di) / den;
                let (s, c) = (k * p).sin_cos();
                x[0] += cr * c - ci * s;
                x[1] += k * (-cr * s - ci * c);
            }
            x
        };
        for h in [3usize, 12] {
            let col = Collocation::new(h, 2);
            let sol = col
                .solve(f, vec![vec![0.0; 2]; points(h)], 1e-13, 5)
                .unwrap();
            assert!(sol.iterations <= 2, "linear: {} iterations", sol.iterations);
            for p in [0.0, 0.4, 1.7, 2.9, 5.5] {
                let x = interpolate(&sol.states, &interpolation_weights(h, p));
                let e = exact(p);
                for i in 0..2 {
                    assert!(
                        (x[i] - e[i]).abs() < 1e-10,
                        "H {h}, psi {p}, state {i}: {} vs {}",
                        x[i],
                        e[i]
                    );
                }
            }
        }
    }

    /// A Mathieu-type periodic-coefficient system, x'' + c x' + (delta + eps cos psi) x
    /// = cos psi + 0.5 sin 2 psi: the response has every harmonic, decaying
    /// geometrically, so H = 20 is converged far below RK4's error at 2000 steps.
    #[test]
    fn mathieu_system_matches_rk4_shooting() {
        let (c, delta, eps) = (0.1, 1.6, 0.4);
        let f = move |p: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = p.cos() + 0.5 * (2.0 * p).sin() - c * x[1] - (delta + eps * p.cos()) * x[0];
        };
        let h = 20;
        let sol = Collocation::new(h, 2)
            .solve(f, vec![vec![0.0; 2]; points(h)], 1e-13, 5)
            .unwrap();
        let x0 = rk4_shooting(&f, vec![0.0, 0.0], 2000);
        for (i, (a, b)) in sol.states[0].iter().zip(&x0).enumerate() {
            assert!((a - b).abs() < 1e-8, "state {i}: HB {a} RK4 {b}");
        }
    }

    /// A hardening Duffing oscillator: Newton converges from rest in a few damped
    /// steps to the RK4 + shooting periodic response; one iteration is not enough and
    /// says so.
    #[test]
    fn duffing_newton_matches_rk4_shooting() {
        let f = |p: f64, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = 0.8 * p.cos() - 0.2 * x[1] - x[0] - 0.5 * x[0].powi(3);
        };
        let h = 16;
        let col = Collocation::new(h, 2);
        let sol = col
            .solve(f, vec![vec![0.0; 2]; points(h)], 1e-11, 20)
            .unwrap();
        assert!(sol.iterations > 1 && sol.residual <= 1e-11);
        let x0 = rk4_shooting(&f, vec![0.0, 0.0], 2000);
        for (i, (a, b)) in sol.states[0].iter().zip(&x0).enumerate() {
            assert!((a - b).abs() < 1e-7, "state {i}: HB {a} RK4 {b}");
        }
        match col.solve(f, vec![vec![0.0; 2]; points(h)], 1e-11, 1) {
            Err(e @ HbError::NotConverged { iteration: 1, .. }) => {
                assert!(e.to_string().contains("1 Newton iterations"), "{e}")
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
    }

    /// A Jacobian kept from one solve serves a nearby problem (the Duffing oscillator
    /// with 2% more forcing): the same solution as a fresh solve, in chord steps.
    #[test]
    fn reused_jacobian_reaches_the_same_solution() {
        let duffing = |a: f64| {
            move |p: f64, x: &[f64], dx: &mut [f64]| {
                dx[0] = x[1];
                dx[1] = a * p.cos() - 0.2 * x[1] - x[0] - 0.5 * x[0].powi(3);
            }
        };
        let h = 16;
        let col = Collocation::new(h, 2);
        let mut jac = None;
        let first = col
            .solve_reusing(
                duffing(0.8),
                vec![vec![0.0; 2]; points(h)],
                1e-11,
                20,
                &mut jac,
            )
            .unwrap();
        assert!(jac.is_some());
        let fresh = col
            .solve(duffing(0.816), first.states.clone(), 1e-11, 20)
            .unwrap();
        let reused = col
            .solve_reusing(duffing(0.816), first.states, 1e-11, 20, &mut jac)
            .unwrap();
        for (a, b) in fresh.states.iter().zip(&reused.states) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-10, "{x} vs {y}");
            }
        }
    }

    /// x' = 1 has no periodic solution: D has the constants in its null space, so the
    /// Jacobian is singular and the solver says so instead of returning garbage.
    #[test]
    fn singular_jacobian_is_an_error() {
        let col = Collocation::new(4, 1);
        let e = col
            .solve(|_, _, dx| dx[0] = 1.0, vec![vec![0.0]; 9], 1e-12, 10)
            .unwrap_err();
        assert!(matches!(e, HbError::Singular { iteration: 1, .. }), "{e:?}");
        assert!(e.to_string().contains("iteration 1"), "{e}");
        let bad = col.solve(|_, _, dx| dx[0] = 0.0, vec![vec![0.0]; 3], 1e-12, 10);
        assert!(matches!(bad, Err(HbError::BadGuess(_))));
    }
}

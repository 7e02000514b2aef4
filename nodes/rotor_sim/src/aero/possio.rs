//! Oscillatory airloads of a thin airfoil with a trailing-edge flap in subsonic
//! compressible flow: Possio's integral equation, solved by a two-dimensional doublet
//! lattice. These are the oscillatory data the RFA of the paper's section 4.2 (eqs. 7-8)
//! is fitted to.
//!
//! Units: semichord b = 1, free stream U = 1, density rho = 1, time b/U; harmonic motion
//! e^{ikt} at reduced frequency k = omega b / U and Mach number M < 1. x runs from the
//! leading edge -1 to the trailing edge 1. The lifting pressure Delta p (lower minus
//! upper, on rho U^2) of a point load L at xi induces the upward velocity
//! w(x) = K(x - xi) L, and Possio's equation asks integral K(x - xi) Delta p(xi) dxi =
//! -DW(x) for a prescribed downwash DW (the relative air velocity through the chord,
//! down positive; a plate at angle alpha has DW = alpha).
//!
//! The kernel from the linearized acceleration potential. The pressure satisfies
//! beta^2 p_xx + p_zz - 2ikM^2 p_x + k^2 M^2 p = 0 (beta^2 = 1 - M^2); for a point load
//! its normal gradient on the plate is, with lambda = k M^2/beta^2, kappa = k M/beta^2,
//!   f(s) = dp/dz(s, 0+) = (beta/2) e^{i lambda s} (i kappa / (2|s|)) H1^(2)(kappa |s|)
//! (the inverse Fourier transform of gamma(alpha)/2, gamma^2 = alpha^2 - M^2 (alpha+k)^2,
//! radiating branch), and the vertical momentum equation (ik + d/dx) w = -dp/dz gives
//!   K(x) = -e^{-ikx} FP integral_{-inf}^{x} e^{iks} f(s) ds.
//! The hypersingular part of f, -(beta/(2 pi s^2)) e^{i lambda s}, is integrated in
//! closed form (exponential integrals: Ci, Si); the rest has a logarithmic singularity
//! and is integrated numerically, its tail beyond s = -L by the Hankel asymptotics on a
//! rotated path. Limits: K -> -beta/(2 pi x) as k -> 0 (Prandtl-Glauert) and the
//! incompressible kernel as M -> 0, where f is exactly -1/(2 pi s^2).

use crate::quadrature::gauss_legendre;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// Complex number.
pub type C64 = Complex<f64>;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}

/// Cosine and sine integrals Ci(x), Si(x) for x > 0 (power series below 4, the
/// continued fraction of E1(ix) = -Ci(x) - i (pi/2 - Si(x)) above; Abramowitz & Stegun
/// 5.2.14, 5.2.16 and 5.1.22).
pub fn ci_si(x: f64) -> (f64, f64) {
    if x <= 0.0 {
        return (f64::NEG_INFINITY, 0.0);
    }
    if x < 4.0 {
        let (mut si, mut ci) = (0.0, 0.0);
        let x2 = x * x;
        // term_n = (-1)^n x^(2n+1)/(2n+1)! and (-1)^n x^(2n)/(2n)!.
        let mut odd = x;
        let mut even = 1.0;
        for n in 0..60 {
            let m = n as f64;
            si += odd / (2.0 * m + 1.0);
            if n > 0 {
                ci += even / (2.0 * m);
            }
            odd *= -x2 / ((2.0 * m + 2.0) * (2.0 * m + 3.0));
            even *= -x2 / ((2.0 * m + 1.0) * (2.0 * m + 2.0));
            if odd.abs() < 1e-18 && even.abs() < 1e-18 {
                break;
            }
        }
        return (EULER_GAMMA + x.ln() + ci, si);
    }
    // Modified Lentz on E1(z) = e^{-z} / (z + 1 - 1/(z + 3 - 4/(z + 5 - ...))).
    let z = c(0.0, x);
    let tiny = c(1e-30, 0.0);
    let mut b = z + 1.0;
    let mut cc = C64::new(1.0, 0.0) / tiny;
    let mut d = C64::new(1.0, 0.0) / b;
    let mut h = d;
    for i in 1..1000 {
        let a = -((i * i) as f64);
        b += 2.0;
        d = C64::new(1.0, 0.0) / (d * a + b);
        cc = b + C64::new(a, 0.0) / cc;
        let del = cc * d;
        h *= del;
        if (del - 1.0).norm() < 1e-16 {
            break;
        }
    }
    let e1 = h * (-z).exp();
    (-e1.re, PI / 2.0 + e1.im)
}

/// H1^(2)(z) - 2i/(pi z) for z > 0: the Hankel function less its pole, by the
/// ascending series below 6 (A&S 9.1.11) so that nothing cancels near 0.
fn hankel1_less_pole(z: f64) -> C64 {
    if z >= 6.0 {
        let j1 = puruspe::Jn(1, z);
        let y1 = puruspe::Yn(1, z);
        return c(j1, -y1 - 2.0 / (PI * z));
    }
    let h = z / 2.0;
    let h2 = h * h;
    let mut j1 = 0.0;
    let mut s = 0.0;
    // t_m = (-1)^m h^(2m+1) / (m! (m+1)!), psi(m+1) + psi(m+2) = -2 gamma + H_m + H_{m+1}.
    let mut t = h;
    let mut harm = 0.0;
    for m in 0..80 {
        let mf = m as f64;
        let harm_next = harm + 1.0 / (mf + 1.0);
        j1 += t;
        s += (-2.0 * EULER_GAMMA + harm + harm_next) * t;
        harm = harm_next;
        t *= -h2 / ((mf + 1.0) * (mf + 2.0));
        if t.abs() < 1e-18 {
            break;
        }
    }
    // Y1 = -2/(pi z) + (2/pi) ln(z/2) J1 - (1/pi) s.
    let y1_less_pole = (2.0 / PI) * h.ln() * j1 - s / PI;
    c(j1, -y1_less_pole)
}

/// The Possio kernel at one reduced frequency and Mach number.
#[derive(Clone, Debug)]
pub struct Kernel {
    /// Reduced frequency k.
    pub k: f64,
    /// Mach number M.
    pub mach: f64,
    beta: f64,
    lambda: f64,
    kappa: f64,
    mu: f64,
}

impl Kernel {
    /// The kernel for k >= 0, 0 <= M < 1.
    pub fn new(k: f64, mach: f64) -> Self {
        let beta2 = 1.0 - mach * mach;
        Kernel {
            k,
            mach,
            beta: beta2.sqrt(),
            lambda: k * mach * mach / beta2,
            kappa: k * mach / beta2,
            mu: k / beta2,
        }
    }

    /// The regular part is kept unless M < 1e-4: it is of order k M^2 (the e^{iks}
    /// oscillation cancels its O(kappa) integral), below 1e-8 there.
    fn has_regular(&self) -> bool {
        self.kappa > 0.0 && self.mach >= 1e-4
    }

    /// Regular part of e^{iks} f(s): f less its hypersingular part, times e^{iks}.
    fn regular(&self, s: f64) -> C64 {
        if !self.has_regular() {
            return c(0.0, 0.0);
        }
        let a = s.abs();
        let z = self.kappa * a;
        let amp = c(0.0, 0.5 * self.beta * self.kappa / (2.0 * a));
        amp * hankel1_less_pole(z) * c(0.0, (self.k + self.lambda) * s).exp()
    }

    /// FP integral_{-inf}^{x} e^{i mu s} / s^2 ds = -e^{i mu x}/x + i mu E(x) with
    /// E(x) = Ci(mu |x|) + i (pi/2 + sgn(x) Si(mu |x|)).
    fn hypersingular(&self, x: f64) -> C64 {
        let mu = self.mu;
        let lead = -c(0.0, mu * x).exp() / x;
        if mu == 0.0 {
            return lead;
        }
        let (ci, si) = ci_si(mu * x.abs());
        let e = c(ci, PI / 2.0 + x.signum() * si);
        lead + c(0.0, mu) * e
    }

    /// Tail integral_{-inf}^{-l} e^{iks} f_regular(s) ds, by the large-argument Hankel
    /// expansion on the path t = l - i tau (s = -t), where it decays as e^{-nu tau}.
    fn tail(&self, l: f64) -> C64 {
        // e^{iks} f(s) for s = -t: (beta/2)(i kappa/(2t)) H1^(2)(kappa t) e^{-i(k+lambda)t};
        // H1^(2)(z) ~ sqrt(2/(pi z)) e^{-i(z - 3pi/4)} (P - iQ), P = 1 + 15/(128 z^2),
        // Q = 3/(8z) (A&S 9.2.8). The hypersingular part's tail is integrated exactly.
        let (b, kp) = (self.beta, self.kappa);
        let full = |t: C64| -> C64 {
            let z = t * kp;
            let p = C64::new(1.0, 0.0) + C64::new(15.0 / 128.0, 0.0) / (z * z);
            let q = C64::new(3.0 / 8.0, 0.0) / z;
            let h1 = (C64::new(2.0 / PI, 0.0) / z).sqrt()
                * (c(0.0, -1.0) * (z - 0.75 * PI)).exp()
                * (p - c(0.0, 1.0) * q);
            c(0.0, 0.5 * b * kp) / (t * 2.0) * h1 * (c(0.0, -(self.k + self.lambda)) * t).exp()
        };
        let nu = self.k + self.lambda + kp;
        let (xg, wg) = gauss_legendre(24);
        // integral_{s=-inf}^{-l} g(s) ds = integral_{t=l}^{inf} g(-t) dt, on the path
        // t = l - i tau (dt = -i dtau), tau = (1 + u)/(1 - u)/nu for u in (-1, 1).
        let mut sum = c(0.0, 0.0);
        for (u, w) in xg.iter().zip(&wg) {
            let tau = (1.0 + u) / (1.0 - u) / nu;
            let dtau = 2.0 / ((1.0 - u) * (1.0 - u)) / nu;
            sum += full(c(l, -tau)) * (w * dtau);
        }
        let full_tail = sum * c(0.0, -1.0);
        // Less the hypersingular part's tail: f_reg = f + (beta/(2 pi)) e^{i lambda s}/s^2.
        full_tail + self.hypersingular(-l) * (b / (2.0 * PI))
    }

    /// K(x) at every x of `xs` (any order, none zero): one sweep of the regular integral
    /// from far upstream, through a grid graded towards s = 0.
    pub fn eval_many(&self, xs: &[f64]) -> Vec<C64> {
        let mut order: Vec<usize> = (0..xs.len()).collect();
        order.sort_by(|a, b| xs[*a].total_cmp(&xs[*b]));
        let mut out = vec![c(0.0, 0.0); xs.len()];
        let x_max = xs.iter().copied().fold(0.0, f64::max);
        let x_min = xs.iter().copied().fold(0.0, f64::min);
        let regular = self.has_regular();
        let mut breaks: Vec<f64> = Vec::new();
        let mut acc = c(0.0, 0.0);
        if regular {
            let nu = self.k + self.lambda + self.kappa;
            // The tail's Hankel expansion is good to about 1e-7 beyond kappa |s| = 20.
            let l = (20.0 / self.kappa).max(4.0 - x_min);
            acc = self.tail(l);
            // Far field: panels growing geometrically (the amplitude varies on the
            // scale |s|), each at most a quarter of the wavelength 2 pi / nu.
            let mut far = vec![l];
            let mut t = 1.0f64;
            while t < l {
                far.push(t);
                t = (1.5 * t).min(t + 0.5 * PI / nu);
            }
            far.sort_by(|a, b| b.total_cmp(a));
            far.dedup();
            breaks.extend(far.iter().map(|t| -t));
            // Graded towards 0 from both sides (the logarithmic singularity).
            let mut g = -1.0;
            while g < -1e-14 {
                breaks.push(g);
                g *= 0.5;
            }
            breaks.push(0.0);
            let mut g = 1e-14;
            while g < x_max.max(1.0) {
                breaks.push(g);
                g *= 2.0;
            }
            breaks.push(x_max.max(1.0) + 1.0);
        }
        let (xg, wg) = gauss_legendre(8);
        let integrate = |a: f64, b: f64| -> C64 {
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            let mut s = c(0.0, 0.0);
            for (u, w) in xg.iter().zip(&wg) {
                s += self.regular(mid + half * u) * (w * half);
            }
            s
        };
        let mut pos = if regular {
            breaks[0]
        } else {
            f64::NEG_INFINITY
        };
        let mut bi = 0;
        for &i in &order {
            let x = xs[i];
            if regular {
                // Advance through the breakpoints below x, then to x.
                while bi < breaks.len() && breaks[bi] <= x {
                    if breaks[bi] > pos {
                        acc += integrate(pos, breaks[bi]);
                        pos = breaks[bi];
                    }
                    bi += 1;
                }
                if x > pos {
                    acc += integrate(pos, x);
                    pos = x;
                }
            }
            let j = acc;
            let hs = self.hypersingular(x) * (-self.beta / (2.0 * PI));
            out[i] = -c(0.0, -self.k * x).exp() * (hs + j);
        }
        out
    }

    /// K(x) at one point.
    pub fn eval(&self, x: f64) -> C64 {
        self.eval_many(&[x])[0]
    }
}

/// The generalized motions of the paper's Fig. 5, as downwash distributions DW(x):
/// uniform (W0) and linear (W1 = x) over the chord, uniform (D0) and linear from the
/// hinge (D1 = x - c) over the flap.
pub const MOTIONS: [&str; 4] = ["W0", "W1", "D0", "D1"];

/// The loads of eq. 9: lift Cl, pitching moment Cm about the elastic axis (nose up),
/// hinge moment Ch about the flap hinge (trailing edge down), on 1/2 rho U^2 c and
/// 1/2 rho U^2 c^2.
pub const LOADS: [&str; 3] = ["Cl", "Cm", "Ch"];

/// A doublet lattice on the chord with a panel edge at the flap hinge.
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Flap hinge c, semichords aft of mid-chord.
    pub hinge: f64,
    /// Elastic axis a, semichords aft of mid-chord (the moment reference).
    pub axis: f64,
    /// Load points (panel quarter points).
    pub load: Vec<f64>,
    /// Collocation points (panel three-quarter points).
    pub colloc: Vec<f64>,
}

impl Lattice {
    /// About `panels` panels of equal width, split at the hinge.
    pub fn new(panels: usize, hinge: f64, axis: f64) -> Result<Self, String> {
        if !(-1.0 < hinge && hinge < 1.0) {
            return Err(format!(
                "flap hinge {hinge} must lie inside the chord (-1, 1)"
            ));
        }
        let n_flap = ((panels as f64) * (1.0 - hinge) / 2.0).round().max(2.0) as usize;
        let n_main = panels.saturating_sub(n_flap).max(2);
        let mut load = Vec::new();
        let mut colloc = Vec::new();
        for (a, b, n) in [(-1.0, hinge, n_main), (hinge, 1.0, n_flap)] {
            let h = (b - a) / n as f64;
            for j in 0..n {
                let x0 = a + j as f64 * h;
                load.push(x0 + 0.25 * h);
                colloc.push(x0 + 0.75 * h);
            }
        }
        Ok(Lattice {
            hinge,
            axis,
            load,
            colloc,
        })
    }

    /// Downwash of generalized motion `m` (index into MOTIONS) at x.
    fn downwash(&self, m: usize, x: f64) -> f64 {
        let on_flap = x > self.hinge;
        match m {
            0 => 1.0,
            1 => x,
            2 => f64::from(u8::from(on_flap)),
            _ => {
                if on_flap {
                    x - self.hinge
                } else {
                    0.0
                }
            }
        }
    }

    /// The 3 x 4 matrix Q(ik) of eq. 7: loads (Cl, Cm, Ch) per unit generalized motion
    /// (W0, W1, D0, D1), at reduced frequency k and Mach number M.
    // m indexes both the motion (its downwash) and the column of Q.
    #[allow(clippy::needless_range_loop)]
    pub fn oscillatory(&self, k: f64, mach: f64) -> Result<[[C64; 4]; 3], String> {
        let n = self.load.len();
        let kernel = Kernel::new(k, mach);
        let mut xs = Vec::with_capacity(n * n);
        for xi in &self.colloc {
            for xj in &self.load {
                xs.push(xi - xj);
            }
        }
        let kv = kernel.eval_many(&xs);
        let a = DMatrix::from_fn(n, n, |i, j| kv[i * n + j]);
        let lu = a.lu();
        let mut q = [[c(0.0, 0.0); 4]; 3];
        for m in 0..4 {
            let rhs = DVector::from_fn(n, |i, _| c(-self.downwash(m, self.colloc[i]), 0.0));
            let l = lu
                .solve(&rhs)
                .ok_or_else(|| format!("doublet lattice singular at k = {k}, M = {mach}"))?;
            let (mut cl, mut cm, mut ch) = (c(0.0, 0.0), c(0.0, 0.0), c(0.0, 0.0));
            for (j, xj) in self.load.iter().enumerate() {
                cl += l[j];
                cm -= l[j] * (0.5 * (xj - self.axis));
                if *xj > self.hinge {
                    ch -= l[j] * (0.5 * (xj - self.hinge));
                }
            }
            q[0][m] = cl;
            q[1][m] = cm;
            q[2][m] = ch;
        }
        Ok(q)
    }
}

/// Q(ik) of eq. 7 by Richardson extrapolation of two lattices, `panels` and twice as
/// many: the 1/4-3/4 doublet lattice converges at first order in the panel width
/// (the phase of e^{-ikx} across a panel), so 2 Q(2N) - Q(N) cancels the leading error
/// (at k = 2, M = 0: 1.3% with 120 panels, 0.01% extrapolated from 120 and 240).
pub fn airloads(
    panels: usize,
    hinge: f64,
    axis: f64,
    k: f64,
    mach: f64,
) -> Result<[[C64; 4]; 3], String> {
    let coarse = Lattice::new(panels, hinge, axis)?.oscillatory(k, mach)?;
    let fine = Lattice::new(2 * panels, hinge, axis)?.oscillatory(k, mach)?;
    let mut q = [[c(0.0, 0.0); 4]; 3];
    for i in 0..3 {
        for j in 0..4 {
            q[i][j] = fine[i][j] * 2.0 - coarse[i][j];
        }
    }
    Ok(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Theodorsen's function C(k) = H1(k)/(H1(k) + i H0(k)) (Hankel functions of the
    /// second kind; Theodorsen, NACA Report 496, 1935), from puruspe's J and Y.
    fn theodorsen(k: f64) -> C64 {
        let h0 = c(puruspe::Jn(0, k), -puruspe::Yn(0, k));
        let h1 = c(puruspe::Jn(1, k), -puruspe::Yn(1, k));
        h1 / (h1 + c(0.0, 1.0) * h0)
    }

    /// Ci and Si against tabulated values (Abramowitz & Stegun Table 5.1):
    /// Si(1) = 0.946083070, Ci(1) = 0.337403923, Si(5) = 1.549931245,
    /// Ci(5) = -0.190029750, Si(10) = 1.658347594, Ci(10) = -0.045456433.
    #[test]
    fn cosine_and_sine_integrals() {
        for (x, ci, si) in [
            (1.0, 0.337403923, 0.946083070),
            (5.0, -0.190029750, 1.549931245),
            (10.0, -0.045456433, 1.658347594),
        ] {
            let (c_, s_) = ci_si(x);
            let tol = 1e-8;
            assert!(
                (c_ - ci).abs() < tol && (s_ - si).abs() < tol,
                "x {x}: {c_} {s_}"
            );
        }
        // Continuity across the switch at 4.
        let (a, b) = (ci_si(4.0 - 1e-9), ci_si(4.0 + 1e-9));
        assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9);
    }

    /// Kernel limits: k -> 0 gives Prandtl-Glauert's steady kernel -beta/(2 pi x);
    /// M -> 0 gives the incompressible kernel, where the regular part vanishes.
    #[test]
    fn kernel_limits() {
        for m in [0.0, 0.3, 0.7] {
            let beta = (1.0f64 - m * m).sqrt();
            let kern = Kernel::new(1e-7, m);
            for x in [-1.9, -0.4, -0.01, 0.01, 0.4, 1.9] {
                let want = -beta / (2.0 * PI * x);
                let got = kern.eval(x);
                assert!(
                    (got - want).norm() < 1e-5 * want.abs(),
                    "M {m} x {x}: {got} vs {want}"
                );
            }
        }
        for k in [0.1, 1.0, 2.0] {
            let inc = Kernel::new(k, 0.0);
            let small = Kernel::new(k, 1e-4);
            for x in [-1.5, -0.2, 0.05, 0.7, 1.5] {
                let (a, b) = (inc.eval(x), small.eval(x));
                assert!((a - b).norm() < 1e-4 * a.norm(), "k {k} x {x}: {a} vs {b}");
            }
        }
    }

    /// The downwash the kernel gives for a smooth load, Delta p = (1 - xi^2)^2, equals a
    /// direct numerical Fourier inversion of the linearized acceleration potential,
    /// w_hat(alpha) = i gamma(alpha) Delta p_hat(alpha) / (2 (alpha + k - i0)),
    /// gamma^2 = alpha^2 - M^2 (alpha + k)^2 on the radiating branch. Checked at points
    /// up to 0.9 semichords from the load's centre, so a kernel that drifts with k x
    /// away from x = 0 would show.
    #[test]
    fn kernel_matches_fourier_inversion() {
        for (k, m) in [(0.5, 0.5), (1.5, 0.7), (0.1, 0.3), (2.0, 0.0)] {
            for x in [-0.9, -0.3, 0.4, 0.9] {
                let a = kernel_downwash(k, m, x);
                let b = fourier_downwash(k, m, x);
                assert!(
                    (a - b).norm() < 2e-4 * b.norm().max(0.1),
                    "k {k} M {m} x {x}: kernel {a} Fourier {b}"
                );
            }
        }
    }

    fn load(xi: f64) -> f64 {
        (1.0 - xi * xi).powi(2)
    }

    /// Fourier transform of (1 - xi^2)^2 on [-1, 1] (integration by parts; Gauss
    /// quadrature near alpha = 0 where the closed form cancels).
    fn load_hat(alpha: f64) -> f64 {
        if alpha.abs() < 8.0 {
            let (xg, wg) = gauss_legendre(40);
            return xg
                .iter()
                .zip(&wg)
                .map(|(x, w)| w * load(*x) * (alpha * x).cos())
                .sum();
        }
        let (s, co) = alpha.sin_cos();
        -(16.0 * s / alpha + 48.0 * co / (alpha * alpha) - 48.0 * s / alpha.powi(3))
            / (alpha * alpha)
    }

    fn gamma_of(alpha: f64, k: f64, m: f64) -> C64 {
        let g2 = alpha * alpha - m * m * (alpha + k).powi(2);
        if g2 >= 0.0 {
            c(g2.sqrt(), 0.0)
        } else {
            c(0.0, (alpha + k).signum() * (-g2).sqrt())
        }
    }

    fn fourier_downwash(k: f64, m: f64, x: f64) -> C64 {
        // The pole at alpha = -k: subtract (ik/2) Delta p_hat(-k) e^{-(alpha+k)^2}, whose
        // transform with the pole is (ik/2) Delta p_hat(-k) e^{-ikx} (i/2)(1 + erf(x/2)).
        let p0 = load_hat(-k);
        let smooth = |a: f64| -> C64 {
            let num = c(0.0, 0.5) * gamma_of(a, k, m) * load_hat(a)
                - c(0.0, 0.5 * k * p0) * (-(a + k).powi(2)).exp();
            num / (a + k) * c(0.0, a * x).exp()
        };
        let mut brk = vec![-400.0, -k, 0.0, 400.0];
        if m > 0.0 {
            brk.push(-k * m / (1.0 + m));
            brk.push(k * m / (1.0 - m));
        }
        for i in -40..=40 {
            brk.push(i as f64 * 10.0);
        }
        brk.sort_by(f64::total_cmp);
        brk.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let (xg, wg) = gauss_legendre(16);
        let mut sum = c(0.0, 0.0);
        for win in brk.windows(2) {
            let (lo, hi) = (win[0], win[1]);
            // Graded towards every breakpoint (branch points have sqrt behaviour).
            let n = 24;
            for j in 0..n {
                let t0 = (j as f64 / n as f64).powi(3);
                let t1 = ((j + 1) as f64 / n as f64).powi(3);
                for side in [0, 1] {
                    let (a0, a1) = if side == 0 {
                        (lo + 0.5 * (hi - lo) * t0, lo + 0.5 * (hi - lo) * t1)
                    } else {
                        (hi - 0.5 * (hi - lo) * t1, hi - 0.5 * (hi - lo) * t0)
                    };
                    let (mid, half) = (0.5 * (a0 + a1), 0.5 * (a1 - a0));
                    for (u, w) in xg.iter().zip(&wg) {
                        sum += smooth(mid + half * u) * (w * half);
                    }
                }
            }
        }
        let pole = c(0.0, 0.5 * k * p0)
            * c(0.0, -k * x).exp()
            * c(0.0, 0.5)
            * (1.0 + puruspe::erf(x / 2.0));
        sum / (2.0 * PI) + pole
    }

    fn kernel_downwash(k: f64, m: f64, x: f64) -> C64 {
        // integral K(x - xi) Delta p(xi) dxi with K = -beta/(2 pi (x - xi)) + K_rest:
        // the Cauchy part in closed form (principal value), the rest (logarithmic at
        // xi = x) by Gauss quadrature graded towards xi = x.
        let beta = (1.0f64 - m * m).sqrt();
        let kern = Kernel::new(k, m);
        let (xg, wg) = gauss_legendre(16);
        let mut xs = Vec::new();
        let mut ws = Vec::new();
        for (lo, hi) in [(-1.0, x), (x, 1.0)] {
            let n = 30;
            for j in 0..n {
                // Geometric grading towards xi = x.
                let g = |t: f64| 0.5f64.powf(40.0 * (1.0 - t));
                let (t0, t1) = (j as f64 / n as f64, (j + 1) as f64 / n as f64);
                let (d0, d1) = if j == 0 { (0.0, g(t1)) } else { (g(t0), g(t1)) };
                let (a0, a1) = if lo == -1.0 {
                    (x - (x - lo) * d1, x - (x - lo) * d0)
                } else {
                    (x + (hi - x) * d0, x + (hi - x) * d1)
                };
                let (mid, half) = (0.5 * (a0 + a1), 0.5 * (a1 - a0));
                for (u, w) in xg.iter().zip(&wg) {
                    xs.push(mid + half * u);
                    ws.push(w * half);
                }
            }
        }
        let diffs: Vec<f64> = xs.iter().map(|xi| x - xi).collect();
        let kv = kern.eval_many(&diffs);
        let mut rest = c(0.0, 0.0);
        for ((xi, w), kk) in xs.iter().zip(&ws).zip(&kv) {
            let cauchy = -beta / (2.0 * PI * (x - xi));
            rest += (kk - cauchy) * (w * load(*xi));
        }
        // PV integral f(xi)/(x - xi) = f(x) ln((1 + x)/(1 - x)) + integral (f(xi) - f(x))/(x - xi).
        let (xg, wg) = gauss_legendre(40);
        let reg: f64 = xg
            .iter()
            .zip(&wg)
            .map(|(xi, w)| w * (load(*xi) - load(x)) / (x - xi))
            .sum();
        let pv = load(x) * ((1.0 + x) / (1.0 - x)).ln() + reg;
        rest + c(-beta / (2.0 * PI) * pv, 0.0)
    }

    /// Doublet lattice at M = 0 against Theodorsen's exact theory (NACA Report 496,
    /// 1935) within 1%: uniform downwash W0 (plunge velocity) gives Cl = 2 pi C(k) +
    /// i pi k and, about mid-chord, Cm = pi C(k) / 2; linear downwash W1 (pitch rate
    /// about mid-chord) gives Cl = pi C(k); the flap (D0 = delta, D1 = i k delta) gives
    /// Cl = C(k) (2 T10 + i k T11) - i k T4 + k^2 T1; C(0.1) and C(0.5) are recovered.
    #[test]
    fn incompressible_limit_is_theodorsen() {
        let hinge = 0.5;
        let t = crate::aero::theodorsen::TFunctions::new(hinge, 0.0).t;
        let (t1, t4, t10, t11) = (t[0], t[3], t[9], t[10]);
        let q_of = |k: f64| airloads(60, hinge, 0.0, k, 0.0).unwrap();
        for k in [0.1, 0.5, 1.0, 2.0] {
            let q = q_of(k);
            let ck = theodorsen(k);
            let ik = c(0.0, k);
            let close = |got: C64, want: C64, what: &str| {
                assert!(
                    (got - want).norm() < 0.01 * want.norm(),
                    "k {k} {what}: DLM {got} Theodorsen {want}"
                );
            };
            close(q[0][0], ck * (2.0 * PI) + c(0.0, PI * k), "Cl(W0)");
            close(q[1][0], ck * (PI / 2.0), "Cm(W0)");
            close(q[0][1], ck * PI, "Cl(W1)");
            let flap = q[0][2] + ik * q[0][3];
            close(
                flap,
                ck * (c(2.0 * t10, 0.0) + ik * t11) - ik * t4 + c(k * k * t1, 0.0),
                "Cl(flap)",
            );
            // C(k) itself from the plunge lift.
            let c_dlm = (q[0][0] - c(0.0, PI * k)) / (2.0 * PI);
            close(c_dlm, ck, "C(k)");
        }
        let c01 = (q_of(0.1)[0][0] - c(0.0, PI * 0.1)) / (2.0 * PI);
        assert!(
            (c01 - c(0.83192, -0.17230)).norm() < 0.01 * 0.85,
            "C(0.1) = {c01}"
        );
        let c05 = (q_of(0.5)[0][0] - c(0.0, PI * 0.5)) / (2.0 * PI);
        assert!(
            (c05 - c(0.59794, -0.15071)).norm() < 0.01 * 0.62,
            "C(0.5) = {c05}"
        );
    }

    /// Steady limit: lift slope 2 pi / sqrt(1 - M^2) (Prandtl-Glauert; Glauert, Proc.
    /// R. Soc. A 118, 1928) within 2% up to M = 0.7, and the steady flap lift 2 T10 /
    /// beta (thin-airfoil flap effectiveness, NACA Report 496's T10).
    #[test]
    fn steady_limit_is_prandtl_glauert() {
        let lat = Lattice::new(80, 0.5, -0.5).unwrap();
        let t10 = crate::aero::theodorsen::TFunctions::new(0.5, -0.5).t[9];
        for m in [0.0, 0.3, 0.5, 0.7] {
            let beta = (1.0f64 - m * m).sqrt();
            let q = lat.oscillatory(1e-6, m).unwrap();
            let slope = q[0][0].re;
            assert!(
                (slope - 2.0 * PI / beta).abs() < 0.02 * 2.0 * PI / beta,
                "M {m}: {slope}"
            );
            assert!(
                (q[0][2].re - 2.0 * t10 / beta).abs() < 0.02 * 2.0 * t10 / beta,
                "M {m}: flap {}",
                q[0][2]
            );
            // Quarter-chord moment of a flat plate at angle: zero.
            assert!(q[1][0].norm() < 0.02, "M {m}: Cm_c/4 {}", q[1][0]);
        }
        // Incompressible steady flap moment and hinge moment (thin-airfoil theory in
        // NACA Report 496's T-functions, C(k) = 1, k = 0): about the quarter chord
        // Cm = -(T4 + T10)/2 per unit delta; about the hinge
        // Ch = -(T5 - T4 T10 + T12 T10)/(2 pi).
        let t = crate::aero::theodorsen::TFunctions::new(0.5, -0.5).t;
        let q = lat.oscillatory(1e-6, 0.0).unwrap();
        let cm = -(t[3] + t[9]) / 2.0;
        let ch = -(t[4] - t[3] * t[9] + t[11] * t[9]) / (2.0 * PI);
        assert!(
            (q[1][2].re - cm).abs() < 0.02 * cm.abs(),
            "Cm(D0) {} vs {cm}",
            q[1][2]
        );
        assert!(
            (q[2][2].re - ch).abs() < 0.03 * ch.abs(),
            "Ch(D0) {} vs {ch}",
            q[2][2]
        );
    }

    /// Panel convergence: Cl(W0) and Cl(D0) at k = 1, M = 0.5 settle as the lattice is
    /// refined (changes shrink at least twofold per doubling).
    #[test]
    fn panel_convergence() {
        let vals: Vec<(C64, C64)> = [20, 40, 80, 160]
            .iter()
            .map(|n| {
                let q = Lattice::new(*n, 0.5, 0.0)
                    .unwrap()
                    .oscillatory(1.0, 0.5)
                    .unwrap();
                (q[0][0], q[0][2])
            })
            .collect();
        for i in 1..3 {
            let d_prev = (vals[i].0 - vals[i - 1].0).norm() + (vals[i].1 - vals[i - 1].1).norm();
            let d_next = (vals[i + 1].0 - vals[i].0).norm() + (vals[i + 1].1 - vals[i].1).norm();
            assert!(d_next < 0.6 * d_prev, "{vals:?}");
        }
        let last = (vals[3].0 - vals[2].0).norm() / vals[3].0.norm();
        assert!(last < 5e-3, "{vals:?}");
    }

    /// The Theodorsen check of the test itself: C(0.1) = 0.83192 - 0.17230i and
    /// C(0.5) = 0.59794 - 0.15071i (Bisplinghoff, Ashley & Halfman, "Aeroelasticity",
    /// 1955, Table 5-1).
    #[test]
    fn theodorsen_function_reference() {
        let a = theodorsen(0.1);
        assert!(
            (a.re - 0.83192).abs() < 2e-5 && (a.im + 0.17230).abs() < 2e-5,
            "{a}"
        );
        let b = theodorsen(0.5);
        assert!(
            (b.re - 0.59794).abs() < 2e-5 && (b.im + 0.15071).abs() < 2e-5,
            "{b}"
        );
    }
}

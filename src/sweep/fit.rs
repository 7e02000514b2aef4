//! The superposition model the experiment (the paper's Ref. 18) relied on,
//! M_i = z0 + T_i delta_f e^{j phi}, fitted to one sweep by linear least squares.

use nalgebra::{DMatrix, DVector};

/// The superposition model fitted to one sweep: M(phi) = z0 + T delta_f e^{j phi},
/// complex z0 (N m) and T (N m per rad), by linear least squares on the complex
/// harmonics (the experiment had only amplitudes; the simulation has both).
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    /// Uncontrolled term z0, N m (re, im).
    pub z0: (f64, f64),
    /// Flap transfer T_i, N m per rad (re, im).
    pub t: (f64, f64),
    /// RMS of |M - M_fit| over the phases, relative to the mean amplitude.
    pub residual_complex: f64,
    /// RMS of |M| - |M_fit| over the phases, relative to the mean amplitude.
    pub residual_amplitude: f64,
}

impl Fit {
    /// |T| delta_f / |z0|: above 1 the flap's own response dominates the curve (its
    /// mean is about |T| delta_f, so a larger T lifts the whole curve); below 1 the
    /// uncontrolled load does (the mean stays about |z0| while the peak-to-valley,
    /// 2 |T| delta_f, grows with T).
    pub fn ratio(&self, amp: f64) -> f64 {
        let z = (self.z0.0.powi(2) + self.z0.1.powi(2)).sqrt();
        let t = (self.t.0.powi(2) + self.t.1.powi(2)).sqrt() * amp;
        t / z.max(f64::MIN_POSITIVE)
    }
}

/// Fit z0 and T to measured complex harmonics `m` at phases `phi_deg`, amplitude `amp`.
pub fn fit(phi_deg: &[f64], m: &[(f64, f64)], amp: f64) -> Option<Fit> {
    let n = m.len();
    if n < 3 || phi_deg.len() != n {
        return None;
    }
    // Unknowns [z0r, z0i, tr, ti]; rows: real and imaginary parts.
    let mut a = DMatrix::zeros(2 * n, 4);
    let mut b = DVector::zeros(2 * n);
    for (k, (&p, &(mr, mi))) in phi_deg.iter().zip(m).enumerate() {
        let (s, c) = p.to_radians().sin_cos();
        let (er, ei) = (amp * c, amp * s);
        // (tr + j ti)(er + j ei) = (tr er - ti ei) + j (tr ei + ti er)
        a[(2 * k, 0)] = 1.0;
        a[(2 * k, 2)] = er;
        a[(2 * k, 3)] = -ei;
        a[(2 * k + 1, 1)] = 1.0;
        a[(2 * k + 1, 2)] = ei;
        a[(2 * k + 1, 3)] = er;
        b[2 * k] = mr;
        b[2 * k + 1] = mi;
    }
    let x = a.clone().svd(true, true).solve(&b, 1e-12).ok()?;
    let r = &a * &x - &b;
    let mean_amp = m.iter().map(|(r, i)| r.hypot(*i)).sum::<f64>() / n as f64;
    let scale = mean_amp.max(f64::MIN_POSITIVE);
    let res_c = ((0..n)
        .map(|k| r[2 * k].powi(2) + r[2 * k + 1].powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / scale;
    let fitted = &a * &x;
    let res_a = ((0..n)
        .map(|k| {
            let f = fitted[2 * k].hypot(fitted[2 * k + 1]);
            (f - m[k].0.hypot(m[k].1)).powi(2)
        })
        .sum::<f64>()
        / n as f64)
        .sqrt()
        / scale;
    Some(Fit {
        z0: (x[0], x[1]),
        t: (x[2], x[3]),
        residual_complex: res_c,
        residual_amplitude: res_a,
    })
}

/// Amplitude |M| of a complex harmonic.
pub(super) fn amp((r, i): (f64, f64)) -> f64 {
    r.hypot(i)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::spec::SweepSpec;

    /// The superposition fit recovers z0 and T from exact data, and its residual sees
    /// a departure from superposition.
    #[test]
    fn fit_recovers_superposition() {
        let (z0, t, amp) = ((0.3, -0.2), (1.5, 0.7), 5f64.to_radians());
        let phis = SweepSpec::phases(30.0).unwrap();
        let m: Vec<(f64, f64)> = phis
            .iter()
            .map(|p| {
                let (s, c) = p.to_radians().sin_cos();
                let (er, ei) = (amp * c, amp * s);
                (z0.0 + t.0 * er - t.1 * ei, z0.1 + t.0 * ei + t.1 * er)
            })
            .collect();
        let f = fit(&phis, &m, amp).unwrap();
        assert!((f.z0.0 - z0.0).abs() < 1e-12 && (f.z0.1 - z0.1).abs() < 1e-12);
        assert!((f.t.0 - t.0).abs() < 1e-10 && (f.t.1 - t.1).abs() < 1e-10);
        assert!(f.residual_complex < 1e-12 && f.residual_amplitude < 1e-12);
        // A 2 phi term is not superposition: the residual says so.
        let bent: Vec<(f64, f64)> = phis
            .iter()
            .zip(&m)
            .map(|(p, z)| (z.0 + 0.05 * (2.0 * p.to_radians()).cos(), z.1))
            .collect();
        assert!(fit(&phis, &bent, amp).unwrap().residual_complex > 0.05);
    }
}

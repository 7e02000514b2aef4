//! Inflow models: uniform momentum inflow (Glauert) and Drees' linear inflow.
//!
//! Inflow ratios are positive down through the disk, in units of Omega R. The free
//! stream enters through `lambda_free`, the free-stream velocity component down
//! through the disk (mu tan alpha_R for a forward-tilted rotor).

/// Inflow state at a revolution (OpenFAST's "z" constraint state of the inflow).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InflowState {
    /// Mean induced inflow lambda_i.
    pub lambda_i: f64,
    /// Longitudinal gradient k_x of lambda_i (r cos psi, psi = 0 aft).
    pub kx: f64,
    /// Lateral gradient k_y of lambda_i (r sin psi, psi = 90 deg advancing side).
    pub ky: f64,
}

impl InflowState {
    /// lambda_i(r, psi) = lambda_i (1 + kx r cos psi + ky r sin psi).
    pub fn at(&self, r: f64, psi: f64) -> f64 {
        self.lambda_i * (1.0 + self.kx * r * psi.cos() + self.ky * r * psi.sin())
    }
}

/// Glauert's forward-flight momentum equation,
/// lambda_i = C_T / (2 sqrt(mu^2 + (lambda_i + lambda_free)^2)),
/// solved by Newton iteration (Glauert, ARC R&M 1111, 1926; Johnson, "Helicopter
/// Theory", 1980, eq. 4.1.x). Returns lambda_i; `mu` is the in-plane free stream.
pub fn glauert(ct: f64, mu: f64, lambda_free: f64) -> f64 {
    if ct == 0.0 {
        return 0.0;
    }
    // Start from the hover value or the high-speed value, whichever is smaller.
    let mut l = (ct.abs() / 2.0).sqrt().min(ct.abs() / (2.0 * mu.max(1e-9))) * ct.signum();
    for _ in 0..100 {
        let lt = l + lambda_free;
        let s = (mu * mu + lt * lt).sqrt();
        let f = l - ct / (2.0 * s);
        let df = 1.0 + ct * lt / (2.0 * s * s * s);
        let dl = f / df;
        l -= dl;
        if dl.abs() < 1e-15 {
            break;
        }
    }
    l
}

/// Drees' linear inflow gradients (Drees, "A theory of airflow through rotors and
/// its application to some helicopter problems", J. Helicopter Assoc. GB 3(2), 1949;
/// as quoted in Johnson 1980 and Chen, NASA TM 102219, 1989):
/// k_x = (4/3)(1 - cos chi - 1.8 mu^2)/sin chi, k_y = -2 mu, with the wake skew
/// angle chi = atan(mu / lambda), lambda the total inflow.
pub fn drees(mu: f64, lambda: f64) -> (f64, f64) {
    let chi = mu.atan2(lambda);
    let s = chi.sin();
    let kx = if s.abs() < 1e-9 {
        0.0
    } else {
        4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * mu * mu) / s
    };
    (kx, -2.0 * mu)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hover: momentum theory lambda = sqrt(C_T / 2).
    #[test]
    fn glauert_hover_is_momentum_theory() {
        let ct = 0.00515;
        assert!((glauert(ct, 0.0, 0.0) - (ct / 2.0).sqrt()).abs() < 1e-14);
    }

    /// High speed: lambda_i -> C_T / (2 mu) (Glauert's wing-like limit); and the
    /// residual of the full equation vanishes at the solution for a tilted disk.
    #[test]
    fn glauert_forward_flight() {
        let ct = 0.00515;
        let l = glauert(ct, 0.6, 0.0);
        assert!((l - ct / (2.0 * 0.6)).abs() / l < 1e-4);
        let (mu, lf) = (0.3, 0.3 * 0.05f64.tan());
        let l = glauert(ct, mu, lf);
        let res = l - ct / (2.0 * (mu * mu + (l + lf).powi(2)).sqrt());
        assert!(res.abs() < 1e-15, "{res}");
    }

    /// Drees: k_x from the skew angle; at mu = 0.3, lambda = 0.02 (chi = 86.2 deg),
    /// k_x = (4/3)(1 - 0.0665 - 0.162)/0.99779 = 1.031; k_y = -0.6.
    #[test]
    fn drees_gradients() {
        let (kx, ky) = drees(0.3, 0.02);
        let chi = 0.3f64.atan2(0.02);
        let expect = 4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * 0.09) / chi.sin();
        assert!(
            (kx - expect).abs() < 1e-12 && (kx - 1.031).abs() < 2e-3,
            "{kx}"
        );
        assert_eq!(ky, -0.6);
        assert_eq!(drees(0.0, 0.05).0, 0.0);
    }
}

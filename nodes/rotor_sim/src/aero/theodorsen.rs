//! Theodorsen's T-functions for an airfoil with a trailing-edge flap.
//!
//! Theodorsen, T., "General Theory of Aerodynamic Instability and the Mechanism of
//! Flutter", NACA Report 496, 1935. Positions are in semichords aft of mid-chord:
//! `c` the flap hinge, `a` the elastic axis (the pitch axis of the section).

/// The T-functions T1..T14 of NACA Report 496 for hinge `c` and axis `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TFunctions {
    /// Flap hinge position c, semichords aft of mid-chord (0.5 for a 0.25c flap).
    pub c: f64,
    /// Elastic-axis position a, semichords aft of mid-chord (-0.5 at quarter chord).
    pub a: f64,
    /// T1..T14, `t[0]` is T1.
    pub t: [f64; 14],
}

impl TFunctions {
    /// Evaluate the T-functions (NACA Report 496, p. 7 and p. 16) for hinge `c`, axis `a`.
    pub fn new(c: f64, a: f64) -> Self {
        let s = (1.0 - c * c).sqrt();
        let ac = c.acos();
        let t1 = -(2.0 + c * c) * s / 3.0 + c * ac;
        let t2 = c * (1.0 - c * c) - (1.0 + c * c) * s * ac + c * ac * ac;
        let t3 = -(0.125 + c * c) * ac * ac + 0.25 * c * s * ac * (7.0 + 2.0 * c * c)
            - 0.125 * (1.0 - c * c) * (5.0 * c * c + 4.0);
        let t4 = -ac + c * s;
        let t5 = -(1.0 - c * c) - ac * ac + 2.0 * c * s * ac;
        let t6 = t2;
        let t7 = -(0.125 + c * c) * ac + 0.125 * c * s * (7.0 + 2.0 * c * c);
        let t8 = -(2.0 * c * c + 1.0) * s / 3.0 + c * ac;
        let t9 = 0.5 * ((1.0 - c * c).powf(1.5) / 3.0 + a * t4);
        let t10 = s + ac;
        let t11 = ac * (1.0 - 2.0 * c) + s * (2.0 - c);
        let t12 = s * (2.0 + c) - ac * (2.0 * c + 1.0);
        let t13 = 0.5 * (-t7 - (c - a) * t1);
        let t14 = 1.0 / 16.0 + 0.5 * a * c;
        TFunctions {
            c,
            a,
            t: [t1, t2, t3, t4, t5, t6, t7, t8, t9, t10, t11, t12, t13, t14],
        }
    }

    /// T_n for n in 1..=14.
    pub fn get(&self, n: usize) -> f64 {
        self.t[n - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values quoted for a 0.25c flap (hinge c = 0.5), evaluated from the formulas of
    /// NACA Report 496 (Theodorsen 1935): T4 = -0.6142, T10 = 1.9132, T11 = 1.2990,
    /// T12 = 0.0707 (four decimals).
    #[test]
    fn t_functions_quarter_chord_flap_naca_496() {
        let t = TFunctions::new(0.5, -0.5);
        assert!((t.get(4) - (-0.6142)).abs() < 5e-5, "T4 = {}", t.get(4));
        assert!((t.get(10) - 1.9132).abs() < 5e-5, "T10 = {}", t.get(10));
        assert!((t.get(11) - 1.2990).abs() < 5e-5, "T11 = {}", t.get(11));
        assert!((t.get(12) - 0.0707).abs() < 5e-5, "T12 = {}", t.get(12));
    }

    /// A hinge at the trailing edge (c = 1) is no flap: every flap function vanishes.
    #[test]
    fn hinge_at_trailing_edge_gives_no_flap() {
        let t = TFunctions::new(1.0, -0.5);
        for n in [1, 3, 4, 5, 7, 8, 10, 11, 12] {
            assert!(t.get(n).abs() < 1e-12, "T{n} = {}", t.get(n));
        }
    }

    /// A hinge at the leading edge (c = -1) makes the whole chord a flap: the flap
    /// circulation term U T10/pi delta must equal the pitch term U alpha (T10 = pi).
    #[test]
    fn hinge_at_leading_edge_is_whole_airfoil() {
        let t = TFunctions::new(-1.0, -0.5);
        assert!((t.get(10) - std::f64::consts::PI).abs() < 1e-12);
        assert!((t.get(4) + std::f64::consts::PI).abs() < 1e-12);
    }
}

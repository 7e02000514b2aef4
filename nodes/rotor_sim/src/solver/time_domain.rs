//! The time-domain solution of a blade's response (paper section 4.3): fourth-order
//! Runge-Kutta at a fixed azimuth step, and the chord-Newton (shooting) correction
//! that makes "until periodic" quick.
//!
//! Shooting: at the revolution boundary each blade's state is corrected towards the
//! periodic response, x <- x0 + (I - M)^-1 (x(2 pi) - x0), with the monodromy matrix M
//! of one revolution by finite differences, computed once and renewed only when the
//! correction stops contracting. Without it the lag mode, damped only by profile drag,
//! takes hundreds of revolutions to settle.

use nalgebra::{DMatrix, DVector};

/// One classical RK4 step of length `h` from `x`: `f(stage, x, dx)` writes the rate
/// at stage 0 (the start), 1 and 2 (the midpoint) and 3 (the end).
pub fn rk4_step(h: f64, x: &[f64], mut f: impl FnMut(usize, &[f64], &mut [f64])) -> Vec<f64> {
    let n = x.len();
    let add = |x: &[f64], k: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + s * b).collect()
    };
    let (mut k1, mut k2, mut k3, mut k4) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    f(0, x, &mut k1);
    f(1, &add(x, &k1, 0.5 * h), &mut k2);
    f(2, &add(x, &k2, 0.5 * h), &mut k3);
    f(3, &add(x, &k3, h), &mut k4);
    (0..n)
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

/// Monodromy matrix dx(2 pi)/dx(0) of one revolution by forward differences:
/// `revolution` integrates a revolution from a start state; `x_end` is its value at x0.
pub fn monodromy(
    x0: &[f64],
    x_end: &[f64],
    revolution: impl Fn(&[f64]) -> Vec<f64>,
) -> DMatrix<f64> {
    let n = x0.len();
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        let h = 1e-6 * (1.0 + x0[i].abs());
        let mut xp = x0.to_vec();
        xp[i] += h;
        let xe = revolution(&xp);
        for r in 0..n {
            m[(r, i)] = (xe[r] - x_end[r]) / h;
        }
    }
    m
}

/// Largest |a_i - b_i|.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The shooting correction's memory per blade: its monodromy matrix and the residual
/// it last corrected.
#[derive(Clone, Debug, Default)]
pub struct Shooting {
    monodromy: Vec<Option<DMatrix<f64>>>,
    last_corrected_residual: Vec<f64>,
}

impl Shooting {
    /// For `blades` blades, no matrix yet.
    pub fn new(blades: usize) -> Self {
        Shooting {
            monodromy: vec![None; blades],
            last_corrected_residual: vec![f64::INFINITY; blades],
        }
    }

    /// Blade b's start state for the next revolution, from its start `x0` and end
    /// `x_end` of this one. `moved`: the trim moved at the last boundary; `inflow_step`:
    /// how far the inflow moved; `revolution` integrates this revolution from a start
    /// state (for a new monodromy matrix).
    pub fn correct(
        &mut self,
        b: usize,
        x0: &[f64],
        x_end: &[f64],
        moved: bool,
        inflow_step: f64,
        revolution: impl Fn(&[f64]) -> Vec<f64>,
    ) -> Vec<f64> {
        let mut next = x_end.to_vec();
        let r = max_abs_diff(x_end, x0);
        if r < 1e-13 {
            return next;
        }
        // The chord method's contraction test means something only for an unchanged
        // problem: while the autopilot moves the controls, or the inflow relaxes by
        // more than a tenth of the residual, the residual mostly measures that move,
        // and renewing the matrix (2 n extra revolutions) buys nothing.
        let problem_moved = moved || inflow_step > 0.1 * r;
        if r > 0.2 * self.last_corrected_residual[b] && !problem_moved {
            self.monodromy[b] = None;
        }
        if self.monodromy[b].is_none() {
            self.monodromy[b] = Some(monodromy(x0, x_end, revolution));
        }
        let ns = x_end.len();
        let m = self.monodromy[b]
            .clone()
            .unwrap_or_else(|| DMatrix::zeros(ns, ns));
        let d = DVector::from_iterator(ns, (0..ns).map(|i| x_end[i] - x0[i]));
        if let Some(dx) = (DMatrix::identity(ns, ns) - m).lu().solve(&d) {
            for i in 0..ns {
                next[i] = x0[i] + dx[i];
            }
        }
        self.last_corrected_residual[b] = r;
        next
    }
}

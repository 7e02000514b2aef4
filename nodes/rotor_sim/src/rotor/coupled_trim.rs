//! The coupled trim of the frequency-domain model (paper section 3.3): trim, every
//! blade's periodic response and the mean inflow solved at once by Newton's method on
//! the harmonic balance equations, the six trim equations and the inflow equation.

use super::result::{add_hub, HbTrim, SimError};
use super::Rotor;
use crate::config::SolverMethod;
use crate::solver::collocation::{self as hb, HbError, Lu};
use crate::structure::io::BladeOutput;
use crate::trim::propulsive::TrimVars;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

impl Rotor {
    /// Fly trim q with mean induced inflow lambda_i.
    pub(super) fn hb_apply(&mut self, q: &TrimVars, lambda_i: f64) {
        self.autopilot.q = *q;
        self.inflow.state = self.inflow.with_mean(self.heli.free_stream(q), lambda_i);
    }

    /// The trim and inflow equations of the coupled system for the mean hub loads:
    /// the six of `trim_residuals`, then lambda_i - glauert(C_T).
    pub(super) fn hb_equations(
        &self,
        q: &TrimVars,
        lambda_i: f64,
        mean_hub: &[f64; 6],
    ) -> [f64; 7] {
        let t = self.trim_residuals(q, mean_hub);
        let ct = mean_hub[2] / (self.cfg.air_density() * PI);
        [
            t[0],
            t[1],
            t[2],
            t[3],
            t[4],
            t[5],
            lambda_i - self.inflow.momentum(ct, self.heli.free_stream(q)).lambda_i,
        ]
    }

    /// The coupled residual of section 3.3 at the rotor's trim and inflow and the
    /// collocation states xs: each blade's harmonic balance residual, and the trim and
    /// inflow equations on the mean hub loads of every azimuth step (those the
    /// revolution-by-revolution trim sees).
    pub(super) fn hb_coupled_residual(
        &self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
    ) -> Result<(Vec<DVector<f64>>, [f64; 7]), SimError> {
        let v = self.heli.free_stream(&self.autopilot.q);
        let t0 = self.time(k, 0);
        let mut r = Vec::with_capacity(xs.len());
        for (b, x) in xs.iter().enumerate() {
            let rates = self.hb.systems[b]
                .rates(&mut self.hb_rates(b, t0, v), x)
                .map_err(|point| SimError::HarmonicBalance {
                    revolution: k,
                    blade: Some(b),
                    error: HbError::NonFinite {
                        iteration: 0,
                        point,
                    },
                })?;
            r.push(self.hb.systems[b].residual(x, &rates));
        }
        let mean = self.hb_outputs(k, v, xs, None)?;
        let eq = self.hb_equations(&self.autopilot.q, self.inflow.state.lambda_i, &mean);
        Ok((r, eq))
    }

    /// Rates at every collocation point of every blade, and the mean hub loads over the
    /// collocation points, for the rotor's trim and inflow.
    pub(super) fn hb_collocation_loads(
        &self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
    ) -> (Vec<Vec<Vec<f64>>>, [f64; 6]) {
        let v = self.heli.free_stream(&self.autopilot.q);
        let t0 = self.time(k, 0);
        let mut mean = [0.0; 6];
        let mut rates = Vec::with_capacity(xs.len());
        for (b, x) in xs.iter().enumerate() {
            let np = x.len();
            let mut rb = Vec::with_capacity(np);
            for (j, xj) in x.iter().enumerate() {
                let input = self.blade_input(t0 + self.hb.systems[b].azimuths()[j], b, v);
                let mut o = BladeOutput::default();
                let mut dx = vec![0.0; xj.len()];
                self.blades[b].derivatives(xj, &input, None, Some(&mut o), &mut dx);
                let mut hub = [0.0; 6];
                add_hub(&mut hub, input.psi, &o);
                for i in 0..6 {
                    mean[i] += hub[i] / np as f64;
                }
                rb.push(dx);
            }
            rates.push(rb);
        }
        (rates, mean)
    }

    /// The state blocks of the coupled Newton's Jacobian by point-by-point finite
    /// differences: each blade's factored harmonic balance Jacobian, and the
    /// derivative of the mean hub loads over the collocation points with respect to its
    /// states (6 x N n).
    fn hb_state_blocks(
        &self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
        singular: &dyn Fn() -> SimError,
    ) -> Result<(Vec<Lu>, Vec<DMatrix<f64>>), SimError> {
        let v = self.heli.free_stream(&self.autopilot.q);
        let t0 = self.time(k, 0);
        let nb = xs.len();
        let mut lus = Vec::with_capacity(nb);
        // d(mean hub)/dX_b: 6 x (N n) per blade.
        let mut dmean = Vec::with_capacity(nb);
        for (b, x) in xs.iter().enumerate() {
            let ns = self.blades[b].states();
            let np = x.len();
            let mut blocks = Vec::with_capacity(np);
            let mut dm = DMatrix::zeros(6, np * ns);
            for (j, xj) in x.iter().enumerate() {
                let input = self.blade_input(t0 + self.hb.systems[b].azimuths()[j], b, v);
                let eval = |xx: &[f64]| {
                    let mut o = BladeOutput::default();
                    let mut dx = vec![0.0; ns];
                    self.blades[b].derivatives(xx, &input, None, Some(&mut o), &mut dx);
                    let mut hub = [0.0; 6];
                    add_hub(&mut hub, input.psi, &o);
                    (dx, hub)
                };
                let (f0, h0) = eval(xj);
                let mut a = DMatrix::zeros(ns, ns);
                let mut xp = xj.clone();
                for c in 0..ns {
                    let h = 1e-7 * (1.0 + xj[c].abs());
                    xp[c] = xj[c] + h;
                    let (fp, hp) = eval(&xp);
                    xp[c] = xj[c];
                    for r in 0..ns {
                        a[(r, c)] = (fp[r] - f0[r]) / h;
                    }
                    for i in 0..6 {
                        dm[(i, j * ns + c)] = (hp[i] - h0[i]) / (h * np as f64);
                    }
                }
                blocks.push(a);
            }
            lus.push(hb::factor(self.hb.systems[b].jacobian(&blocks)).ok_or_else(singular)?);
            dmean.push(dm);
        }
        Ok((lus, dmean))
    }

    /// One Newton step of the coupled system (dX per blade, then d[q, lambda_i]) by
    /// block elimination. The Jacobian is by finite differences: the harmonic balance
    /// blocks point by point (each point's rate sees only its own state); the trim and
    /// inflow columns by full evaluations of the system; the dependence of the mean
    /// hub loads on the states from the same point-by-point differences, i.e. through
    /// the collocation-point mean rather than the mean over every azimuth step the
    /// residual uses, which costs one evaluation per point instead of one per step and
    /// differs from it by aliasing alone (a slightly slower, still fast, contraction).
    pub(super) fn hb_coupled_step(
        &mut self,
        k: u64,
        xs: &[Vec<Vec<f64>>],
        r_hb: &[DVector<f64>],
        r_eq: &[f64; 7],
        iteration: usize,
    ) -> Result<(Vec<DVector<f64>>, [f64; 7]), SimError> {
        let q0 = self.autopilot.q;
        let lam0 = self.inflow.state.lambda_i;
        let nb = xs.len();
        let singular = |residual: f64| SimError::HarmonicBalance {
            revolution: k,
            blade: None,
            error: HbError::Singular {
                iteration,
                residual,
            },
        };
        let residual = r_hb
            .iter()
            .map(|r| r.amax())
            .fold(r_eq.iter().fold(0.0f64, |m, x| m.max(x.abs())), f64::max);
        let (lus, dmean) = self.hb_state_blocks(k, xs, &|| singular(residual))?;
        // d(equations)/d(mean hub), 7 x 6: cheap, the equations are explicit in the loads.
        let (rates0, mean0) = self.hb_collocation_loads(k, xs);
        let eq0 = self.hb_equations(&q0, lam0, &mean0);
        let mut de_dm = DMatrix::zeros(7, 6);
        for c in 0..6 {
            let h = 1e-7 * (1.0 + mean0[c].abs());
            let mut m = mean0;
            m[c] += h;
            let e = self.hb_equations(&q0, lam0, &m);
            for r in 0..7 {
                de_dm[(r, c)] = (e[r] - eq0[r]) / h;
            }
        }
        // Trim and inflow columns: 6 + 1 full evaluations at the states held.
        let mut bcols: Vec<DMatrix<f64>> = xs
            .iter()
            .enumerate()
            .map(|(b, x)| DMatrix::zeros(x.len() * self.blades[b].states(), 7))
            .collect();
        let mut e = DMatrix::zeros(7, 7);
        for c in 0..7 {
            let (mut q, mut lam) = (q0, lam0);
            // Small steps: nothing has to settle, so the rounding error of the rates,
            // not a transient, bounds the step from below.
            let h = if c < 6 {
                1e-6
            } else {
                1e-7 * (1.0 + lam0.abs())
            };
            if c < 6 {
                q[c] += h;
            } else {
                lam += h;
            }
            self.hb_apply(&q, lam);
            let (rates, mean) = self.hb_collocation_loads(k, xs);
            let eq = self.hb_equations(&q, lam, &mean);
            for b in 0..nb {
                let ns = self.blades[b].states();
                for (j, (rj, r0)) in rates[b].iter().zip(&rates0[b]).enumerate() {
                    for i in 0..ns {
                        // R = D X - F: the rates enter with a minus sign.
                        bcols[b][(j * ns + i, c)] = -(rj[i] - r0[i]) / h;
                    }
                }
            }
            for r in 0..7 {
                e[(r, c)] = (eq[r] - eq0[r]) / h;
            }
        }
        self.hb_apply(&q0, lam0);
        // Block elimination: the blades couple only through [q, lambda_i].
        let mut schur = e;
        let mut rhs = DVector::from_iterator(7, r_eq.iter().map(|x| -x));
        let mut w = Vec::with_capacity(nb);
        let mut wr = Vec::with_capacity(nb);
        for b in 0..nb {
            let ab = lus[b].solve(&bcols[b]).ok_or_else(|| singular(residual))?;
            let ar = lus[b].solve(&r_hb[b]).ok_or_else(|| singular(residual))?;
            let cb = &de_dm * &dmean[b];
            schur -= &cb * &ab;
            rhs += &cb * &ar;
            w.push(ab);
            wr.push(ar);
        }
        let dy = hb::factor(schur)
            .and_then(|lu| lu.solve(&rhs))
            .ok_or_else(|| singular(residual))?;
        let dx = (0..nb).map(|b| -&wr[b] - &w[b] * &dy).collect();
        Ok((dx, [dy[0], dy[1], dy[2], dy[3], dy[4], dy[5], dy[6]]))
    }

    /// Trim by the coupled Newton of paper section 3.3: unknowns the trim vector of
    /// eq. 4, every blade's collocation states and lambda_i; residuals the harmonic
    /// balance equations, the six trim equations (propulsive or wind tunnel, as
    /// configured) and lambda_i - glauert(C_T); until the largest residual is at most
    /// `tol` (state units per rad, W and W R, Omega R), in at most `max_iter` Newton
    /// steps. Leaves the rotor on the trimmed periodic response; prints nothing.
    pub fn trim_harmonic_balance(&mut self, tol: f64, max_iter: usize) -> Result<HbTrim, SimError> {
        let mut hb_cfg = self.cfg.clone();
        hb_cfg.solver.method = SolverMethod::HarmonicBalance;
        hb_cfg
            .check_solver()
            .map_err(|m| SimError::Unsupported(format!("trim_harmonic_balance: {m}")))?;
        let k = self.revolution;
        self.flap.start_revolution(self.time(k, 0), 0.0);
        let nb = self.blades.len();
        let mut q = self.autopilot.q;
        let mut lam = self.inflow.state.lambda_i;
        self.hb_apply(&q, lam);
        // Start on each blade's periodic response at the initial trim: the Newton steps
        // then mostly move the trim and inflow, and the line search's merit is not
        // dominated by a cold start's harmonic balance residual.
        let v = self.heli.free_stream(&q);
        let mut xs = (0..nb)
            .map(|b| {
                self.hb_blade(k, b, v, self.hb.guess(b, &self.states[b]), &mut None)
                    .map(|s| s.states)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (mut r_hb, mut r_eq) = self.hb_coupled_residual(k, &xs)?;
        let summary = |r_hb: &[DVector<f64>], r_eq: &[f64; 7], iterations: usize| {
            let hb_residual = r_hb.iter().map(|r| r.amax()).fold(0.0, f64::max);
            let trim_residual = r_eq[..6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let inflow_residual = r_eq[6].abs();
            HbTrim {
                iterations,
                residual: hb_residual.max(trim_residual).max(inflow_residual),
                hb_residual,
                trim_residual,
                inflow_residual,
            }
        };
        let merit = |r_hb: &[DVector<f64>], r_eq: &[f64; 7]| {
            (r_hb.iter().map(|r| r.norm_squared()).sum::<f64>()
                + r_eq.iter().map(|x| x * x).sum::<f64>())
            .sqrt()
        };
        for it in 1..=max_iter + 1 {
            let now = summary(&r_hb, &r_eq, it - 1);
            if now.residual <= tol {
                self.states = xs.iter().map(|x| x[0].clone()).collect();
                self.hb.warm = xs.into_iter().map(Some).collect();
                self.autopilot.moved = false;
                self.inflow.step = 0.0;
                return Ok(now);
            }
            let fail = |error| SimError::HarmonicBalance {
                revolution: k,
                blade: None,
                error,
            };
            if it > max_iter {
                return Err(fail(HbError::NotConverged {
                    iteration: max_iter,
                    residual: now.residual,
                }));
            }
            let (dx, dy) = self.hb_coupled_step(k, &xs, &r_hb, &r_eq, it)?;
            // A step limit on the trim keeps a first step from a rough momentum-theory
            // guess inside the region where the blade equations stay mildly nonlinear.
            let largest = dy[..6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mut alpha: f64 = if largest > 0.1 { 0.1 / largest } else { 1.0 };
            let m0 = merit(&r_hb, &r_eq);
            loop {
                let qt: TrimVars = std::array::from_fn(|i| q[i] + alpha * dy[i]);
                let lt = lam + alpha * dy[6];
                let xt: Vec<Vec<Vec<f64>>> = xs
                    .iter()
                    .zip(&dx)
                    .map(|(x, d)| {
                        let ns = x[0].len();
                        x.iter()
                            .enumerate()
                            .map(|(j, xj)| {
                                xj.iter()
                                    .enumerate()
                                    .map(|(i, v)| v + alpha * d[j * ns + i])
                                    .collect()
                            })
                            .collect()
                    })
                    .collect();
                self.hb_apply(&qt, lt);
                if let Ok((rh, re)) = self.hb_coupled_residual(k, &xt) {
                    if merit(&rh, &re) <= (1.0 - 1e-4 * alpha) * m0 {
                        q = qt;
                        lam = lt;
                        xs = xt;
                        r_hb = rh;
                        r_eq = re;
                        break;
                    }
                }
                alpha *= 0.5;
                if alpha < 1.0 / 64.0 {
                    self.hb_apply(&q, lam);
                    return Err(fail(HbError::Stalled {
                        iteration: it,
                        residual: now.residual,
                    }));
                }
            }
        }
        unreachable!("the loop returns at it = max_iter + 1")
    }
}

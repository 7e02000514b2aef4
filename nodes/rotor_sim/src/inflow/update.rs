//! The inflow the blades fly in a revolution and its update at each revolution
//! boundary: momentum inflow relaxed towards Glauert's (and Drees' gradients for
//! `linear`), or the free wake's induced field (paper section 2), blended in over the
//! first `inflow.wake.blend_deg` of the next revolution.

use crate::config::InflowModel;
use crate::inflow::free_wake::{BladeSample, FreeWake};
use crate::inflow::momentum::{drees, glauert, InflowState};
use crate::structure::io::Induced;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The rotor's inflow.
#[derive(Clone, Debug)]
pub struct Inflow {
    model: InflowModel,
    /// The inflow flown in this revolution (with a free wake: the linear fit of its
    /// field).
    pub state: InflowState,
    /// Largest change of the inflow at the last boundary.
    pub step: f64,
    /// The free wake (inflow model `free_wake`).
    pub wake: Option<FreeWake>,
    /// The wake's induced inflow before its last update (`FreeWake::inflow_field`
    /// layout), blended out over the revolution's first `inflow.wake.blend_deg`.
    before: Vec<f64>,
}

impl Inflow {
    /// Inflow of `model`, zero until set; `wake` with the free wake.
    pub fn new(model: InflowModel, wake: Option<FreeWake>) -> Self {
        Inflow {
            model,
            state: InflowState {
                lambda_i: 0.0,
                kx: 0.0,
                ky: 0.0,
            },
            step: 0.0,
            wake,
            before: Vec::new(),
        }
    }

    /// Uniform (and, for `linear`, Drees') momentum inflow for thrust coefficient `ct`
    /// in the free stream `v` (hub frame, Omega R).
    pub fn momentum(&self, ct: f64, v: Vector3<f64>) -> InflowState {
        let mu = (v.x * v.x + v.y * v.y).sqrt();
        let lam_free = -v.z;
        let li = glauert(ct, mu, lam_free);
        let (kx, ky) = match self.model {
            InflowModel::Uniform | InflowModel::FreeWake => (0.0, 0.0),
            InflowModel::Linear => drees(mu, li + lam_free),
        };
        InflowState {
            lambda_i: li,
            kx,
            ky,
        }
    }

    /// The inflow for mean induced inflow `lambda_i` in the free stream `v`: Drees'
    /// gradients on it for `linear`, none otherwise (the fixed point of the update).
    pub fn with_mean(&self, v: Vector3<f64>, lambda_i: f64) -> InflowState {
        let mu = (v.x * v.x + v.y * v.y).sqrt();
        let (kx, ky) = match self.model {
            InflowModel::Linear => drees(mu, lambda_i - v.z),
            InflowModel::Uniform | InflowModel::FreeWake => (0.0, 0.0),
        };
        InflowState { lambda_i, kx, ky }
    }

    /// The free wake's induced inflow along `blade` at time t, once the wake has a
    /// field; `blend` lets the field before the last update fade out over the
    /// revolution's first `inflow.wake.blend_deg`.
    pub fn induced(&self, t: f64, blade: usize, blend: bool) -> Option<Induced<'_>> {
        self.wake.as_ref().filter(|w| w.started()).map(|w| {
            let n = w.steps();
            let t_rev = t.rem_euclid(2.0 * PI);
            let x = t_rev / (2.0 * PI) * n as f64;
            let i0 = (x.floor() as usize).min(n - 1);
            let i1 = (i0 + 1) % n;
            // A wake update replaces the inflow field at the revolution boundary; the
            // blade would meet that as a jump of the downwash, which the RFA's
            // apparent mass and lag states take as an impulse (and feed back into the
            // wake through the circulation). The old field is blended out instead,
            // smoothly, over the revolution's first `blend` radians. Harmonic balance
            // needs a periodic revolution and takes the new field whole.
            let span = w.settings().blend;
            let old = (!self.before.is_empty() && t_rev < span && blend).then(|| {
                let nr = w.radii().len();
                let row = |i: usize| {
                    let k = (blade * n + i) * nr;
                    &self.before[k..k + nr]
                };
                let u = t_rev / span;
                (row(i0), row(i1), u * u * (3.0 - 2.0 * u))
            });
            Induced {
                r: w.radii(),
                a: w.inflow_row(blade, i0),
                b: w.inflow_row(blade, i1),
                w: (x - i0 as f64).clamp(0.0, 1.0),
                old,
            }
        })
    }

    /// The boundary update towards `target` (the momentum inflow of the revolution's
    /// thrust) with relaxation `w`: the free wake takes the revolution's circulation
    /// `samples` in the free stream `v` (eq. 1 geometry, eq. 6 circulation) and returns
    /// its update; momentum inflow relaxes and returns None.
    pub fn update(
        &mut self,
        target: InflowState,
        w: f64,
        v: Vector3<f64>,
        samples: &[Vec<BladeSample>],
    ) -> Result<Option<crate::inflow::free_wake::WakeUpdate>, String> {
        if let Some(wake) = self.wake.as_mut() {
            self.before = if wake.started() {
                wake.inflow_field().to_vec()
            } else {
                // Before the wake's first field the blades flew in uniform inflow.
                vec![self.state.lambda_i; wake.inflow_field().len()]
            };
            let upd = wake.update(samples, v, target.lambda_i, w)?;
            self.step = upd.inflow_change;
            let (lambda_i, kx, ky) = wake.linear_fit();
            self.state = InflowState { lambda_i, kx, ky };
            return Ok(Some(upd));
        }
        self.step = (w * (target.lambda_i - self.state.lambda_i)).abs();
        self.state = InflowState {
            lambda_i: self.state.lambda_i + w * (target.lambda_i - self.state.lambda_i),
            kx: target.kx,
            ky: target.ky,
        };
        Ok(None)
    }
}

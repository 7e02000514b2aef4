//! The frequency-domain solution (paper section 3.3) as the rotor flies it,
//! revolution by revolution: each blade's collocation system, its last collocation
//! states (the warm start of the next revolution), its last factored Jacobian (reused
//! while it contracts), and the Fourier interpolation from the collocation points to
//! every azimuth step, where the outputs are sampled as in the time domain.

use crate::solver::collocation::{interpolation_weights, Collocation, Lu};
use std::f64::consts::PI;

/// Every blade's states at the collocation azimuths, [blade][point][state].
pub type Collocated = Vec<Vec<Vec<f64>>>;

/// The harmonic balance memory of a rotor.
#[derive(Clone, Debug)]
pub struct HarmonicBalance {
    /// Each blade's collocation system.
    pub systems: Vec<Collocation>,
    /// Each blade's collocation states of the last revolution.
    pub warm: Vec<Option<Vec<Vec<f64>>>>,
    /// Interpolation weights from the collocation points to each azimuth step,
    /// [step][point].
    pub weights: Vec<Vec<f64>>,
    /// Each blade's last factored Jacobian.
    pub jacobians: Vec<Option<Lu>>,
}

impl HarmonicBalance {
    /// `harmonics` per rev for blades of `states` states each, sampled at `steps`
    /// azimuth steps per revolution.
    pub fn new(harmonics: usize, states: &[usize], steps: usize) -> Self {
        let nb = states.len();
        HarmonicBalance {
            systems: states
                .iter()
                .map(|&n| Collocation::new(harmonics, n))
                .collect(),
            warm: vec![None; nb],
            weights: (0..steps)
                .map(|j| interpolation_weights(harmonics, 2.0 * PI * j as f64 / steps as f64))
                .collect(),
            jacobians: vec![None; nb],
        }
    }

    /// Blade b's starting point: its last collocation states, else `state` at every
    /// point.
    pub fn guess(&self, b: usize, state: &[f64]) -> Vec<Vec<f64>> {
        self.warm[b]
            .clone()
            .unwrap_or_else(|| vec![state.to_vec(); self.systems[b].points()])
    }
}

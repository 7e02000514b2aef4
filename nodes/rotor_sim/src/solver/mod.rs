//! Solutions of a blade's periodic response, as numerics on rate functions (the rotor
//! supplies the blades' equations).
//!
//! - [`time_domain`]: RK4 at a fixed azimuth step and the periodic shooting
//!   correction (paper section 4.3), the time-domain model's solver;
//! - [`collocation`]: harmonic balance by Fourier collocation (section 3.3), the
//!   frequency-domain model's solver;
//! - [`harmonic_balance`]: the collocation systems, warm starts and interpolation a
//!   rotor keeps from revolution to revolution.

pub mod collocation;
pub mod harmonic_balance;
pub mod time_domain;

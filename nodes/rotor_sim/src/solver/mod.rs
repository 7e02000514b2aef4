//! Solutions of a blade's periodic response.
//!
//! - [`collocation`]: harmonic balance by Fourier collocation (paper section 3.3), the
//!   frequency-domain model's solver. The time-domain solver (RK4 with periodic
//!   shooting, section 4.3) is the rotor's revolution (`rotor`).

pub mod collocation;

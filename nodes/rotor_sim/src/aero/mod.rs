//! Sectional aerodynamics of the blade with its trailing-edge flap.
//!
//! - [`quasisteady`]: Theodorsen's theory with C(k) = 1, noncirculatory terms kept
//!   (paper section 3.2);
//! - [`theodorsen`]: Theodorsen's T-functions of the flap geometry;
//! - [`possio`]: oscillatory airloads in subsonic compressible flow, by a 2-D doublet
//!   lattice (the data of section 4.2);
//! - [`rfa`]: their rational function approximation (eqs. 7-8) and the state-space
//!   airloads of eq. 10 at run time.

pub mod possio;
pub mod quasisteady;
pub mod rfa;
pub mod theodorsen;

//! Induced inflow at the rotor disk.
//!
//! - [`momentum`]: uniform momentum inflow (Glauert) and Drees' linear inflow;
//! - [`free_wake`]: the free wake of paper section 2 (tip vortices, near wake, far wake,
//!   eq. 1 geometry, eq. 6 circulation loop);
//! - [`vortex`]: the Biot-Savart kernel of a straight vortex segment with a viscous core;
//! - [`update`]: the inflow the blades fly in a revolution and its update at the
//!   revolution boundary, by momentum or by the free wake.

pub mod free_wake;
pub mod momentum;
pub mod update;
pub mod vortex;

//! Trim of the rotor.
//!
//! - [`propulsive`]: the helicopter around the rotor: the six trim unknowns of eq. 4,
//!   the force and moment equations with the fuselage offsets of Table 1, and the
//!   wind-tunnel trim's equations and first guesses;
//! - [`autopilot`]: the time-domain model's trim (section 4.3), one Newton step per
//!   revolution. The frequency-domain model's coupled trim (section 3.3) is the
//!   rotor's (`rotor::coupled_trim`), since it solves trim, response and inflow at once.

pub mod autopilot;
pub mod propulsive;

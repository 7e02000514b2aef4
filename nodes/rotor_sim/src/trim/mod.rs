//! Trim of the rotor.
//!
//! - [`propulsive`]: the helicopter around the rotor: the six trim unknowns of eq. 4,
//!   the force and moment equations with the fuselage offsets of Table 1, the
//!   wind-tunnel trim's settings and first guesses.

pub mod propulsive;

//! Aeroelastic model of a hingeless rotor with an actively controlled trailing-edge
//! flap, after the paper "active-flap BVI" (its section numbers are quoted throughout).
//! Pure Rust, no ROS, deterministic. Nondimensional throughout (Omega, blade mass per
//! length m, R), as the paper; `scaling` turns results into SI.
//!
//! One folder per part of the model, each in OpenFAST's shape (parameters built once,
//! inputs, states, outputs):
//!
//! - [`aero`]: sectional airloads: quasisteady Theodorsen (section 3.2), Possio's
//!   compressible oscillatory loads and their rational function approximation (4.2);
//! - [`structure`]: the blade: the interface the rotor integrates, the rigid blade, the
//!   elastic hingeless blade (4.1, 4.3) and its sections, rotating modes and finite
//!   elements (3.1);
//! - [`inflow`]: momentum (uniform, linear) inflow and the free wake (section 2);
//! - [`solver`]: the periodic response of a blade: the harmonic balance collocation
//!   (3.3);
//! - [`trim`]: the helicopter's propulsive and wind-tunnel trim equations (3.3, 4.3);
//! - [`rotor`]: the glue: Nb blades over a revolution, the trim autopilot and the
//!   inflow update at its boundary.

pub mod aero;
pub mod config;
pub mod flap;
pub mod inflow;
pub mod quadrature;
pub mod rotor;
pub mod scaling;
pub mod solver;
pub mod structure;
pub mod trim;

//! The blade structure.
//!
//! - [`io`]: what a blade takes and gives at an instant (inputs u, outputs y);
//! - [`blade`]: the blade model behind one interface, the `Blade` enum;
//! - [`rigid`]: the rigid blade on spring-restrained hinges, matched to the elastic one;
//! - [`elastic`]: the elastic hingeless blade in moderate deflections on rotating modes
//!   (paper sections 4.1 and 4.3);
//! - [`sections`]: its spanwise properties and the rotating modes of each family;
//! - [`beam_modes`]: the exact non-rotating cantilever functions and the uniform
//!   rotating beam by Rayleigh-Ritz;
//! - [`fem`]: beam finite elements of the blade (section 3.1);
//! - [`shape`]: the element shape functions both discretisations share;
//! - `stations`: the spanwise stations and flap geometry both blade models build.

pub mod beam_modes;
pub mod blade;
pub mod elastic;
pub mod fem;
pub mod io;
pub mod rigid;
pub mod sections;
pub mod shape;
mod stations;

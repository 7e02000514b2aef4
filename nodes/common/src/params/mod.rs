//! ROS 2 parameters: params files, declarations and their resolution.
//!
//! The usual flow in a node:
//!
//! ```
//! use acf_common::params::*;
//! use std::path::Path;
//!
//! let file = ParamsFile::parse_str(
//!     "rotor_sim:\n  ros__parameters:\n    rotor: { blades: 4 }\n",
//!     Path::new("case.yaml"),
//! ).unwrap();
//! let decls = [
//!     ParamDecl::integer("rotor.blades", 4, "Number of blades N_b").int_range(2, 8),
//!     ParamDecl::double("rotor.lock_number", 5.5, "Lock number gamma").range(0.0, 50.0),
//! ];
//! let overrides = [parse_override("rotor.lock_number:=6").unwrap()];
//! let entries = collect_entries(&[file], &overrides, "/rotor_sim");
//! let p = resolve(&decls, &entries, "rotor_sim").unwrap();
//! assert_eq!(p.i64("rotor.blades").unwrap(), 4);
//! assert_eq!(p.f64("rotor.lock_number").unwrap(), 6.0);
//! ```

mod decl;
mod error;
mod file;
mod origin;
mod resolve;
mod scalar;
mod table;
mod value;
mod yaml;

pub use decl::{each_once, Constraint, ParamDecl};
pub use error::{ParamError, ParamErrors};
pub use file::{collect_entries, node_key_matches, ParamsFile};
pub use origin::{Origin, ParamEntry, Position};
pub use resolve::{resolve, suggest, Resolved, ResolvedParam};
pub use scalar::parse_override;
pub use table::{Field, FieldValue, Table};
pub use value::{ParamType, ParamValue};

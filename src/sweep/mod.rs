//! `acf sweep PARAMS`: the correlation study's phase sweeps (paper section 6.2, eq. 21).
//!
//! Open loop, delta(psi) = delta_f cos(i psi + phi) for each flap harmonic i and phase
//! phi, on a wind-tunnel-trimmed rotor whose controls are then held; for every point the
//! blade root flap bending moment at i/rev, and the uncontrolled baseline per harmonic.
//! One *unit* is one (aero model, C_f, harmonic): a rotor trimmed, its baseline, then
//! its phases in order. Units run on a [`Rig`]: in this process, or as rotor_sim and
//! hub_analyzer nodes in the unit's own namespace over DDS ([`dds`]).
//!
//! The superposition model the experiment (the paper's Ref. 18) relied on,
//! M_i = z0 + T_i delta_f e^{j phi}, is fitted to each sweep: [`fit`].
//!
//! The modules in the order they build on each other (none uses one listed after it):
//! [`spec`] (what to sweep), [`rig`] (where a unit flies), [`unit`] (one unit flown),
//! [`fit`], [`bag`], the rigs [`in_process`] and [`dds`], [`pool`] (every unit on
//! workers), the outputs [`json`], [`plots`] and [`table`], [`part`] (a shard's
//! part.json and `acf sweep merge`), and [`cli`] (the `acf sweep` command).

pub mod bag;
pub mod cli;
pub mod dds;
pub mod fit;
pub mod in_process;
pub mod json;
pub mod part;
pub mod plots;
pub mod pool;
pub mod rig;
pub mod spec;
pub mod table;
pub mod unit;

pub use bag::{unit_topic, SweepBag, UNIT_TOPICS};
pub use cli::{families, numbers, run, SweepArgs};
pub use dds::{write_namespaced_params, DdsRig};
pub use fit::{fit, Fit};
pub use in_process::InProcessRig;
pub use json::{families_json, sweep_head, sweep_json};
pub use part::{merge, PART_FILE};
pub use plots::write_sweep_plots;
pub use pool::{run_sweep, Pool, Transport};
pub use rig::{Observation, Rig};
pub use spec::{family_case, Family, SweepSpec, Unit};
pub use table::table;
pub use unit::{run_unit, trim_deg, UnitResult};

//! The hub_analyzer node's parameters, declared once: one table gives every key with
//! its type, default, range and description, and where its value goes in
//! [`AnalyzerParams`].

use crate::params::AnalyzerParams;
use acf_common::{ParamDecl, ParamError, Resolved, Table};

/// 0 in the parameter file means "the default range" (`None`).
fn zero_is_none(v: &Option<u32>) -> i64 {
    v.map_or(0, i64::from)
}

/// The table: every parameter hub_analyzer reads.
#[rustfmt::skip]
fn table() -> Table<AnalyzerParams> {
    let mut t = Table::new(AnalyzerParams::default());
    t.map("hub_max_harmonic", |c| zero_is_none(&c.hub_max_harmonic), |c, v: i64| c.hub_max_harmonic = (v != 0).then_some(v as u32), "highest hub-load harmonic analysed (0: 2 Nb)").int_range(0, 200);
    t.map("root_harmonic_min", |c| c.root_harmonic_min as i64, |c, v: i64| c.root_harmonic_min = v as u32, "lowest root-load harmonic analysed").int_range(0, 200);
    t.map("root_harmonic_max", |c| zero_is_none(&c.root_harmonic_max), |c, v: i64| c.root_harmonic_max = (v != 0).then_some(v as u32), "highest root-load harmonic analysed (0: Nb + 1)").int_range(0, 200);
    t
}

/// Every parameter hub_analyzer reads.
pub fn declarations() -> Vec<ParamDecl> {
    table().declarations()
}

/// AnalyzerParams from resolved parameters.
pub fn from_resolved(p: &Resolved) -> Result<AnalyzerParams, ParamError> {
    table().apply(p)
}

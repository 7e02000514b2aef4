//! A flight case: one params file with a section per node, resolved against every
//! node's declarations, with errors that name the file, line and key.

use acf_common::{
    collect_entries, resolve, Origin, ParamDecl, ParamError, ParamErrors, ParamValue, ParamsFile,
    Resolved,
};
use acf_controller::ControllerParams;
use hub_analyzer::params::AnalyzerParams;
use rotor_sim::config::RotorConfig;
use rotor_sim::scaling::Scaling;
use rotor_sim_node::params::RunSettings;
use std::path::{Path, PathBuf};

/// The nodes of the loop, by their default names.
pub const NODES: [&str; 3] = ["rotor_sim", "hub_analyzer", "acf_controller"];

/// A loaded, validated flight case.
#[derive(Clone, Debug)]
pub struct Case {
    /// Case name: the params file's stem.
    pub name: String,
    /// The params file.
    pub params_file: PathBuf,
    /// Rotor model configuration.
    pub rotor: RotorConfig,
    /// SI scaling.
    pub scaling: Scaling,
    /// Simulator run settings.
    pub run: RunSettings,
    /// Analyser settings.
    pub analyzer: AnalyzerParams,
    /// Controller settings.
    pub controller: ControllerParams,
    /// Resolved parameters per node, in NODES order.
    pub resolved: Vec<Resolved>,
    /// What the run's bag keeps (`acf run --record-every`, `--record-live-view-every`).
    pub recording: crate::recording::RecordingSettings,
}

/// Declarations of a node by name.
pub fn declarations(node: &str) -> Vec<ParamDecl> {
    match node {
        "rotor_sim" => rotor_sim_node::params::declarations(),
        "hub_analyzer" => hub_analyzer::node_params::declarations(),
        _ => acf_controller::node_params::declarations(),
    }
}

/// Give a conversion error the file and line of the key it names.
fn locate(e: ParamError, r: &Resolved, node: &str) -> ParamError {
    let mut e = e.with_node(node);
    if let Some(Origin::File { path, line, column }) = e.key.as_deref().and_then(|k| r.origin(k)) {
        e = e.with_file(path.clone()).at(*line, *column);
    }
    e
}

/// Load and validate a case. `overrides` are `(node, name, value)` from the command
/// line (`-p`), applied after the file. Every problem in the file is reported.
pub fn load_case(
    path: &Path,
    overrides: &[(String, String, ParamValue)],
) -> Result<Case, ParamErrors> {
    let file = ParamsFile::load(path)?;
    let mut errors = Vec::new();
    let fqns: Vec<String> = NODES.iter().map(|n| format!("/{n}")).collect();
    let fqn_refs: Vec<&str> = fqns.iter().map(|s| s.as_str()).collect();
    for key in file.unmatched_node_keys(&fqn_refs) {
        let mut e = ParamError::new(format!(
            "node key '{key}' matches none of the nodes {}",
            NODES.join(", ")
        ))
        .with_file(path);
        if let Some(p) = file.node_key_position(&key) {
            e = e.at(p.line, p.column);
        }
        errors.push(e);
    }
    let mut resolved = Vec::new();
    for (node, fqn) in NODES.iter().zip(&fqns) {
        let ov: Vec<(String, ParamValue)> = overrides
            .iter()
            .filter(|(n, _, _)| n == node)
            .map(|(_, k, v)| (k.clone(), v.clone()))
            .collect();
        let entries = collect_entries(std::slice::from_ref(&file), &ov, fqn);
        match resolve(&declarations(node), &entries, node) {
            Ok(r) => resolved.push(r),
            Err(ParamErrors(es)) => errors.extend(es),
        }
    }
    if !errors.is_empty() {
        return Err(ParamErrors(errors));
    }
    let (rotor, scaling, mut run) = rotor_sim_node::params::from_resolved(&resolved[0])
        .map_err(|e| ParamErrors(vec![locate(e, &resolved[0], NODES[0])]))?;
    let analyzer = hub_analyzer::node_params::from_resolved(&resolved[1])
        .map_err(|e| ParamErrors(vec![locate(e, &resolved[1], NODES[1])]))?;
    let controller = acf_controller::node_params::from_resolved(&resolved[2])
        .map_err(|e| ParamErrors(vec![locate(e, &resolved[2], NODES[2])]))?;
    // rotor_sim enforces what the controller was set to fly, unless its own
    // lockstep.harmonics / delta_max_deg / delta_rate_max / limit_points say otherwise.
    if run.declared_limits == rotor_sim_node::lockstep::DeclaredLimits::default() {
        run.declared_limits = declared_limits(&controller);
    }
    // Checks that need the whole model (the blade must build) belong to validation too.
    // `from_resolved` has built every elastic blade already (naming the key), so only
    // the rigid blade is left to build here.
    let built = match rotor.blade_model {
        rotor_sim::config::BladeModel::Elastic => Ok(()),
        rotor_sim::config::BladeModel::Rigid => (0..rotor.rotor.blades)
            .try_for_each(|b| rotor_sim::structure::blade::Blade::new(&rotor, b).map(|_| ())),
    };
    if let Err(m) = built {
        return Err(ParamErrors(vec![ParamError::new(m)
            .with_file(path)
            .with_node("rotor_sim")]));
    }
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "case".into());
    Ok(Case {
        name,
        params_file: path.to_path_buf(),
        rotor,
        scaling,
        run,
        analyzer,
        controller,
        resolved,
        recording: Default::default(),
    })
}

/// The flap limits a controller declares, for rotor_sim to enforce.
pub fn declared_limits(c: &ControllerParams) -> rotor_sim_node::lockstep::DeclaredLimits {
    rotor_sim_node::lockstep::DeclaredLimits {
        harmonics: c.harmonics.clone(),
        delta_max: c.delta_max,
        delta_rate_max: c.delta_rate_max,
        points: c.constraint_points as usize,
    }
}

/// rotor_sim's `-p` arguments that set its declared limits to `case`'s (the launcher
/// passes them so that rotor_sim over DDS enforces exactly what the in-process loop
/// does). The angle goes as the controller's own `limits.delta_max_deg` text, so that
/// both convert the same degrees to the same radians.
pub fn declared_limit_args(case: &Case) -> Vec<(String, String)> {
    let l = &case.run.declared_limits;
    let deg = ["lockstep.delta_max_deg", "limits.delta_max_deg"]
        .iter()
        .flat_map(|name| {
            case.resolved
                .iter()
                .flat_map(|r| r.iter())
                .filter(move |p| p.decl.name == *name)
        })
        .find(|p| matches!(p.value, ParamValue::Double(d) if d.to_radians() == l.delta_max))
        .map(|p| p.value.to_string())
        .unwrap_or_else(|| l.delta_max.to_degrees().to_string());
    let h: Vec<String> = l.harmonics.iter().map(|h| h.to_string()).collect();
    vec![
        ("lockstep.harmonics".into(), format!("[{}]", h.join(", "))),
        ("lockstep.delta_max_deg".into(), deg),
        (
            "lockstep.delta_rate_max".into(),
            l.delta_rate_max.to_string(),
        ),
        ("lockstep.limit_points".into(), l.points.to_string()),
    ]
}

/// JSON of a parameter value.
pub fn value_json(v: &ParamValue) -> serde_json::Value {
    use serde_json::json;
    match v {
        ParamValue::Bool(b) => json!(b),
        ParamValue::Integer(i) => json!(i),
        ParamValue::Double(d) => json!(d),
        ParamValue::String(s) => json!(s),
        ParamValue::BoolArray(a) => json!(a),
        ParamValue::IntegerArray(a) => json!(a),
        ParamValue::DoubleArray(a) => json!(a),
        ParamValue::StringArray(a) => json!(a),
    }
}

/// All resolved parameters as {node: {name: value}}.
pub fn resolved_json(case: &Case) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for (node, r) in NODES.iter().zip(&case.resolved) {
        let mut p = serde_json::Map::new();
        for rp in r.iter() {
            p.insert(rp.decl.name.clone(), value_json(&rp.value));
        }
        m.insert(node.to_string(), serde_json::Value::Object(p));
    }
    serde_json::Value::Object(m)
}

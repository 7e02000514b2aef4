//! rclcpp-style command-line arguments (`--ros-args ... --`) and ROS 2 name resolution.
//!
//! Grammar (as rcl parses it):
//!
//! ```text
//! [app args...] --ros-args --params-file FILE -p name:=value -r from:=to
//!               -r __ns:=/x -r __node:=name [--log-level L] [--] [more app args]
//! ```
//!
//! `--param`/`--remap` are the long forms; there may be several `--ros-args` blocks; each
//! ends at `--` or at the end of the arguments. Remap rules may carry a node prefix
//! (`rotor_sim:from:=to`), which limits them to that node. Options we accept but do not act
//! on (logging configuration) produce a warning rather than an error, so
//! launch files written for rclcpp still work.

use std::fmt;
use std::path::PathBuf;

use crate::params::{parse_override, ParamValue};

/// A problem with the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosArgsError {
    /// What is wrong, in words.
    pub message: String,
}

impl RosArgsError {
    fn new(message: impl Into<String>) -> Self {
        RosArgsError {
            message: message.into(),
        }
    }
}

impl fmt::Display for RosArgsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for RosArgsError {}

/// One `-r [node:]from:=to` rule, including the special `__ns` and `__node` rules.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// The node the rule is limited to (`rotor_sim:` prefix), if any.
    pub node: Option<String>,
    /// The name to match (or `__ns` / `__node`).
    pub from: String,
    /// The replacement.
    pub to: String,
}

impl Remap {
    fn applies_to(&self, node_name: &str) -> bool {
        // Written out rather than `is_none_or`, which is newer than the workspace's MSRV.
        match &self.node {
            None => true,
            Some(n) => n == node_name,
        }
    }

    fn is_special(&self) -> bool {
        matches!(self.from.as_str(), "__ns" | "__node" | "__name")
    }
}

/// Parsed command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `--params-file` arguments, in order (later files override earlier ones).
    pub params_files: Vec<PathBuf>,
    /// `-p name:=value` overrides, in order.
    pub overrides: Vec<(String, ParamValue)>,
    /// All `-r` rules in order, including `__ns`/`__node` ones; rcl uses the first rule that
    /// matches.
    pub remaps: Vec<Remap>,
    /// The first un-prefixed `-r __ns:=` rule.
    pub namespace: Option<String>,
    /// The first un-prefixed `-r __node:=` (or `__name:=`) rule.
    pub node_name: Option<String>,
    /// `--log-level` (`debug`, or `logger:=debug`); the last one given.
    pub log_level: Option<String>,
    /// `-e` / `--enclave`: the SROS2 enclave (a path such as `/acf/rotor_sim`) whose
    /// keys and permissions the node uses when ROS_SECURITY_ENABLE is true; the last one
    /// given.
    pub enclave: Option<String>,
    /// Arguments outside the `--ros-args` blocks, in order.
    pub app_args: Vec<String>,
    /// Options accepted but ignored, for the node to log.
    pub warnings: Vec<String>,
}

const LOG_LEVELS: [&str; 6] = ["debug", "info", "warn", "error", "fatal", "unset"];

impl RosArgs {
    /// Parses `std::env::args()` minus the program name.
    pub fn from_env() -> Result<RosArgs, RosArgsError> {
        Self::parse(std::env::args().skip(1))
    }

    /// Parses the arguments after the program name.
    pub fn parse<I, S>(args: I) -> Result<RosArgs, RosArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut out = RosArgs::default();
        let mut it = args.into_iter().map(Into::into);
        let mut in_ros = false;
        while let Some(arg) = it.next() {
            if !in_ros {
                if arg == "--ros-args" {
                    in_ros = true;
                } else {
                    out.app_args.push(arg);
                }
                continue;
            }
            // Flags that take a value read it here; a missing value is an error naming
            // the flag, because "--params-file" at the end of a launch line is a common slip.
            let mut value = |what: &str| -> Result<String, RosArgsError> {
                match it.next() {
                    Some(v) if v != "--" && v != "--ros-args" => Ok(v),
                    _ => Err(RosArgsError::new(format!("{arg} needs {what}"))),
                }
            };
            match arg.as_str() {
                "--ros-args" => {}
                "--" => in_ros = false,
                "--params-file" => out.params_files.push(PathBuf::from(value("a file name")?)),
                "-p" | "--param" => {
                    let v = value("name:=value")?;
                    if !v.contains(":=") {
                        return Err(RosArgsError::new(format!(
                            "{arg} needs name:=value, got '{v}'"
                        )));
                    }
                    let (name, val) = parse_override(&v)
                        .map_err(|e| RosArgsError::new(format!("{arg} {v}: {e}")))?;
                    out.overrides.push((name, val));
                }
                "-r" | "--remap" => {
                    let v = value("from:=to")?;
                    let rule = parse_remap(&v)
                        .map_err(|m| RosArgsError::new(format!("{arg} {v}: {m}")))?;
                    if rule.node.is_none() {
                        match rule.from.as_str() {
                            "__ns" if out.namespace.is_none() => {
                                out.namespace = Some(rule.to.clone())
                            }
                            "__node" | "__name" if out.node_name.is_none() => {
                                out.node_name = Some(rule.to.clone())
                            }
                            _ => {}
                        }
                    }
                    out.remaps.push(rule);
                }
                "--log-level" => {
                    let v = value("a level (debug, info, warn, error, fatal)")?;
                    let level = v.rsplit(":=").next().unwrap_or(&v);
                    if !LOG_LEVELS.contains(&level.to_ascii_lowercase().as_str()) {
                        return Err(RosArgsError::new(format!(
                            "--log-level: unknown level '{level}' (use one of {})",
                            LOG_LEVELS.join(", ")
                        )));
                    }
                    out.log_level = Some(v);
                }
                "-e" | "--enclave" => {
                    let v = value("an enclave path (for example /acf/rotor_sim)")?;
                    if !v.starts_with('/') {
                        return Err(RosArgsError::new(format!(
                            "{arg} {v}: an enclave is an absolute path such as /acf/rotor_sim"
                        )));
                    }
                    out.enclave = Some(v);
                }
                "--log-config-file" | "--log-file-name" => {
                    let v = value("a value")?;
                    out.warnings
                        .push(format!("ignoring {arg} {v} (not supported)"));
                }
                "--enable-rosout-logs"
                | "--disable-rosout-logs"
                | "--enable-stdout-logs"
                | "--disable-stdout-logs"
                | "--enable-external-lib-logs"
                | "--disable-external-lib-logs" => {
                    out.warnings.push(format!("ignoring {arg} (not supported)"));
                }
                other => {
                    return Err(RosArgsError::new(format!(
                        "unknown ROS argument '{other}' (end the --ros-args block with -- to pass \
                         arguments to the program)"
                    )))
                }
            }
        }
        Ok(out)
    }

    /// The node name after `__node` rules (prefixed rules match `default`).
    pub fn effective_node_name(&self, default: &str) -> String {
        self.remaps
            .iter()
            .find(|r| matches!(r.from.as_str(), "__node" | "__name") && r.applies_to(default))
            .map_or_else(|| default.to_string(), |r| r.to.clone())
    }

    /// The namespace after `__ns` rules (prefixed rules match the node's default name).
    pub fn effective_namespace(&self, default_name: &str, default_ns: &str) -> String {
        self.remaps
            .iter()
            .find(|r| r.from == "__ns" && r.applies_to(default_name))
            .map_or_else(|| default_ns.to_string(), |r| r.to.clone())
    }

    /// The node's fully-qualified name after `__ns` and `__node` rules.
    pub fn fqn(&self, default_name: &str, default_ns: &str) -> String {
        fully_qualified_name(
            &self.effective_namespace(default_name, default_ns),
            &self.effective_node_name(default_name),
        )
    }
}

/// Splits `[node:]from:=to` and checks both names.
fn parse_remap(s: &str) -> Result<Remap, String> {
    let (lhs, to) = s
        .split_once(":=")
        .ok_or_else(|| format!("a remap needs from:=to, got '{s}'"))?;
    // A node prefix is `name:` before the match; `~` and `/` cannot start one.
    let (node, from) = match lhs.split_once(':') {
        Some((n, f)) => (Some(n.to_string()), f),
        None => (None, lhs),
    };
    if let Some(n) = &node {
        check_base_name(n).map_err(|m| format!("node prefix '{n}': {m}"))?;
    }
    if from.is_empty() || to.is_empty() {
        return Err(format!("a remap needs from:=to, got '{s}'"));
    }
    match from {
        "__ns" => {
            if !to.starts_with('/') {
                return Err(format!(
                    "__ns must be an absolute namespace (start with '/'), got '{to}'"
                ));
            }
            if to != "/" {
                for seg in to[1..].split('/') {
                    check_base_name(seg).map_err(|m| format!("namespace '{to}': {m}"))?;
                }
            }
        }
        "__node" | "__name" => check_base_name(to).map_err(|m| format!("node name '{to}': {m}"))?,
        _ => {
            check_topic(from)?;
            check_topic(to)?;
        }
    }
    Ok(Remap {
        node,
        from: from.to_string(),
        to: to.to_string(),
    })
}

/// A node name or namespace segment: letters, digits, `_`, not starting with a digit.
fn check_base_name(s: &str) -> Result<(), String> {
    match s.chars().next() {
        None => Err("empty name".into()),
        Some(c) if c.is_ascii_digit() => Err("must not start with a digit".into()),
        _ => match s
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
        {
            Some(c) => Err(format!(
                "'{c}' is not allowed (letters, digits and '_' only)"
            )),
            None => Ok(()),
        },
    }
}

/// A topic name as written on a command line: relative, absolute or `~`-private.
fn check_topic(s: &str) -> Result<(), String> {
    let body = s.strip_prefix('~').unwrap_or(s);
    let body = body.strip_prefix('/').unwrap_or(body);
    if body.is_empty() {
        // "~" and "/" alone are names of their own.
        return Ok(());
    }
    for seg in body.split('/') {
        if seg.is_empty() {
            return Err(format!("topic name '{s}' has an empty segment"));
        }
        if let Some(c) = seg
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '{' | '}')))
        {
            return Err(format!("topic name '{s}': '{c}' is not allowed"));
        }
    }
    Ok(())
}

/// `/ns/name` from a namespace (`""`, `/`, `/rig2`, `rig2`, `/rig2/`) and a node name.
pub fn fully_qualified_name(ns: &str, name: &str) -> String {
    let ns = ns.trim_end_matches('/');
    if ns.is_empty() {
        format!("/{name}")
    } else if ns.starts_with('/') {
        format!("{ns}/{name}")
    } else {
        format!("/{ns}/{name}")
    }
}

/// Expands a name as rcl does: `{node}`/`{ns}` substitutions, `~` to the node's FQN,
/// relative names into the namespace; absolute names are kept.
fn expand(name: &str, ns: &str, node: &str) -> String {
    let ns_abs = fully_qualified_name(ns, "");
    let ns_abs = ns_abs.trim_end_matches('/');
    let name = name
        .replace("{node}", node)
        .replace("{namespace}", ns_abs)
        .replace("{ns}", ns_abs);
    let fqn = fully_qualified_name(ns, node);
    if name == "~" {
        fqn
    } else if let Some(rest) = name.strip_prefix("~/") {
        format!("{fqn}/{rest}")
    } else if name.starts_with('/') {
        name
    } else {
        format!("{ns_abs}/{name}")
    }
}

/// Resolves a topic (or service) name for a node in namespace `ns` named `node`: relative
/// names go into the namespace, `~/x` under the node, absolute names stay; then the first
/// remap rule (for this node or for all) whose `from`, expanded the same way, equals the
/// expanded name replaces it with its expanded `to`. So `-r state:=/rig2/state` and
/// `-r /ns/state:=...` both match a node publishing `state` in `/ns`, as with rclcpp.
pub fn resolve_topic(name: &str, ns: &str, node: &str, remaps: &[Remap]) -> String {
    let expanded = expand(name, ns, node);
    remaps
        .iter()
        .filter(|r| !r.is_special() && r.applies_to(node))
        .find(|r| expand(&r.from, ns, node) == expanded)
        .map_or(expanded, |r| expand(&r.to, ns, node))
}

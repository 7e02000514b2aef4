//! `--ros-args` parsing and name resolution.

use acf_common::*;
use std::path::PathBuf;

fn args(s: &str) -> Result<RosArgs, RosArgsError> {
    RosArgs::parse(s.split_whitespace())
}

#[test]
fn full_command_line() {
    let a = args(
        "case1 --verbose --ros-args --params-file params/mu030.yaml -p rotor.blades:=4 \
         --param aero.model:=rfa -r state:=/rig2/state --remap __ns:=/rig2 -r __node:=sim2 \
         --log-level debug -- --out run1 --ros-args --params-file extra.yaml",
    )
    .unwrap();
    assert_eq!(a.app_args, ["case1", "--verbose", "--out", "run1"]);
    assert_eq!(
        a.params_files,
        [
            PathBuf::from("params/mu030.yaml"),
            PathBuf::from("extra.yaml")
        ]
    );
    assert_eq!(
        a.overrides,
        [
            ("rotor.blades".to_string(), ParamValue::Integer(4)),
            ("aero.model".to_string(), ParamValue::String("rfa".into())),
        ]
    );
    assert_eq!(a.namespace.as_deref(), Some("/rig2"));
    assert_eq!(a.node_name.as_deref(), Some("sim2"));
    assert_eq!(a.log_level.as_deref(), Some("debug"));
    assert_eq!(a.remaps.len(), 3);
    assert_eq!(a.fqn("rotor_sim", "/"), "/rig2/sim2");
    assert!(a.warnings.is_empty());
}

#[test]
fn no_ros_args_is_all_app_args() {
    let a = args("a -p b").unwrap();
    assert_eq!(a.app_args, ["a", "-p", "b"]);
    assert_eq!(a.fqn("rotor_sim", ""), "/rotor_sim");
}

#[test]
fn ignored_options_warn() {
    let a = args("--ros-args -e /enc --enable-rosout-logs --log-config-file x.conf").unwrap();
    assert_eq!(a.warnings.len(), 2);
    assert!(a.warnings[0].contains("--enable-rosout-logs"));
}

#[test]
fn the_enclave_is_taken_and_must_be_absolute() {
    let a = args("--ros-args -e /acf/a --enclave /acf/rotor_sim").unwrap();
    assert_eq!(a.enclave.as_deref(), Some("/acf/rotor_sim"));
    let e = args("--ros-args --enclave acf/rotor_sim").unwrap_err();
    assert!(e.to_string().contains("absolute path"), "{e}");
}

#[test]
fn errors_are_clear() {
    let cases = [
        ("--ros-args -p foo", "-p needs name:=value, got 'foo'"),
        ("--ros-args -p", "-p needs name:=value"),
        (
            "--ros-args --params-file",
            "--params-file needs a file name",
        ),
        (
            "--ros-args --params-file --",
            "--params-file needs a file name",
        ),
        ("--ros-args -r foo", "a remap needs from:=to, got 'foo'"),
        (
            "--ros-args -r __ns:=rig2",
            "__ns must be an absolute namespace",
        ),
        ("--ros-args -r __node:=2sim", "must not start with a digit"),
        ("--ros-args -r a:=b//c", "empty segment"),
        ("--ros-args --log-level loud", "unknown level 'loud'"),
        (
            "--ros-args --frobnicate",
            "unknown ROS argument '--frobnicate'",
        ),
        ("--ros-args -p x:=[1,", "invalid YAML value"),
    ];
    for (line, want) in cases {
        let e = args(line).unwrap_err();
        assert!(e.to_string().contains(want), "{line}: got {e}");
    }
}

#[test]
fn first_matching_special_rule_wins_and_prefixes_filter() {
    let a = args("--ros-args -r other:__node:=x -r rotor_sim:__ns:=/r1 -r __ns:=/r2").unwrap();
    assert_eq!(a.effective_node_name("rotor_sim"), "rotor_sim");
    assert_eq!(a.effective_node_name("other"), "x");
    assert_eq!(a.effective_namespace("rotor_sim", "/"), "/r1");
    assert_eq!(a.effective_namespace("hub", "/"), "/r2");
    assert_eq!(a.namespace.as_deref(), Some("/r2"));
    let a = args("--ros-args --log-level rotor_sim:=WARN").unwrap();
    assert_eq!(a.log_level.as_deref(), Some("rotor_sim:=WARN"));
}

#[test]
fn fully_qualified_names() {
    assert_eq!(fully_qualified_name("", "n"), "/n");
    assert_eq!(fully_qualified_name("/", "n"), "/n");
    assert_eq!(fully_qualified_name("/rig2", "n"), "/rig2/n");
    assert_eq!(fully_qualified_name("/rig2/", "n"), "/rig2/n");
    assert_eq!(fully_qualified_name("rig2", "n"), "/rig2/n");
}

#[test]
fn topic_resolution() {
    let none: &[Remap] = &[];
    assert_eq!(
        resolve_topic("hub/loads", "/rig2", "sim", none),
        "/rig2/hub/loads"
    );
    assert_eq!(resolve_topic("hub/loads", "/", "sim", none), "/hub/loads");
    assert_eq!(resolve_topic("/clock", "/rig2", "sim", none), "/clock");
    assert_eq!(
        resolve_topic("~/status", "/rig2", "sim", none),
        "/rig2/sim/status"
    );
    assert_eq!(resolve_topic("~", "/", "sim", none), "/sim");
    assert_eq!(
        resolve_topic("{node}/x", "/rig2", "sim", none),
        "/rig2/sim/x"
    );

    // A rule matches whether written relative or absolute, since both sides are expanded.
    let a = args("--ros-args -r hub/loads:=loads_raw -r /rig2/cmd:=/ctl/cmd -r ~/status:=/status -r hub_analyzer:x:=y").unwrap();
    assert_eq!(
        resolve_topic("hub/loads", "/rig2", "sim", &a.remaps),
        "/rig2/loads_raw"
    );
    assert_eq!(
        resolve_topic("/rig2/hub/loads", "/rig2", "sim", &a.remaps),
        "/rig2/loads_raw"
    );
    assert_eq!(resolve_topic("cmd", "/rig2", "sim", &a.remaps), "/ctl/cmd");
    assert_eq!(
        resolve_topic("cmd", "/other", "sim", &a.remaps),
        "/other/cmd"
    );
    assert_eq!(
        resolve_topic("~/status", "/rig2", "sim", &a.remaps),
        "/status"
    );
    // Node-prefixed rules only apply to that node.
    assert_eq!(resolve_topic("x", "/", "sim", &a.remaps), "/x");
    assert_eq!(resolve_topic("x", "/", "hub_analyzer", &a.remaps), "/y");
    // __ns / __node rules are not topic rules.
    let a = args("--ros-args -r __ns:=/q").unwrap();
    assert_eq!(resolve_topic("__ns", "/", "sim", &a.remaps), "/__ns");
}

//! The acf_controller binary refuses a malformed params file at start-up, before any DDS
//! socket opens: exit 2 and a message naming the file, line and key.

use std::process::Command;

#[test]
fn a_malformed_params_file_is_refused_naming_file_line_and_key() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../tests/malformed/controller_weight_string.yaml"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_acf_controller"))
        .args(["--ros-args", "--params-file", file])
        .output()
        .expect("the node binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("controller_weight_string.yaml:64"), "{err}");
    assert!(err.contains("weights.z"), "{err}");
}

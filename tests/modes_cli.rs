//! `acf modes --json` gives the paper's rotating frequencies of the Table 1 blade
//! (1.124 flap, 0.732 lag, 3.18 torsion per rev, paper section 6 / Table 1 studies) and
//! writes the fan plot.

use std::process::Command;

#[test]
fn modes_json_and_fan_plot() {
    let out = std::env::temp_dir().join(format!("acf-modes-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_acf"))
        .args([
            "modes",
            concat!(env!("CARGO_MANIFEST_DIR"), "/params/mu030_qs_uniform.yaml"),
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 7);
    let f = |kind: &str, i: u64| {
        modes
            .iter()
            .find(|m| m["kind"] == kind && m["index"] == i)
            .and_then(|m| m["frequency_per_rev"].as_f64())
            .unwrap_or_else(|| panic!("no {kind} {i}"))
    };
    assert!((f("flap", 1) - 1.124).abs() < 0.005);
    assert!((f("lag", 1) - 0.732).abs() < 0.005);
    assert!((f("torsion", 1) - 3.18).abs() < 0.01);
    assert!(f("flap", 2) > f("flap", 1) && f("flap", 3) > f("flap", 2));
    for ext in ["svg", "png"] {
        assert!(out.join(format!("fan.{ext}")).exists(), "fan.{ext}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The Table 2 rotor is given by its first frequencies (omega_F1 = 1.11, omega_L1 =
/// 1.08, omega_T1 = 4.6 /rev, e = 0.106 R; paper Table 2): `acf modes` reports the
/// stiffnesses found and the frequencies they give back.
#[test]
fn table_2_blade_from_target_frequencies() {
    let out = std::env::temp_dir().join(format!("acf-modes-t2-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_acf"))
        .args([
            "modes",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/params/table2_correlation_rotor.yaml"
            ),
            "--json",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let first = |kind: &str| {
        v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["kind"] == kind && m["index"] == 1)
            .and_then(|m| m["frequency_per_rev"].as_f64())
            .unwrap()
    };
    assert!((first("flap") - 1.11).abs() < 1e-4, "{}", first("flap"));
    assert!((first("lag") - 1.08).abs() < 1e-4, "{}", first("lag"));
    assert!(
        (first("torsion") - 4.6).abs() < 1e-4,
        "{}",
        first("torsion")
    );
    let s = &v["structure"];
    assert_eq!(s["hub_offset"].as_f64(), Some(0.106));
    for k in ["ei_flap", "ei_lag", "gj"] {
        assert!(s[k].as_f64().unwrap() > 0.0, "{k}");
    }
    // The table's starting values are replaced.
    assert!((s["ei_lag"].as_f64().unwrap() - 0.0301).abs() > 1e-3);
    // Without --json the stiffnesses are printed.
    let o = Command::new(env!("CARGO_BIN_EXE_acf"))
        .args([
            "modes",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/params/table2_correlation_rotor.yaml"
            ),
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("stiffnesses found from the target frequencies"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

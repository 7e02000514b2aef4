//! `acf aero`: the RFA of the Table 1 servo flap (paper section 4.2, eq. 8) fits the
//! doublet-lattice data within 2% at every Mach number (issue 6's bound), and the
//! frequency-response plots are written.

use std::process::Command;

fn aero(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_acf"))
        .arg("aero")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/mu030_qs_uniform.yaml"
        ))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn aero_fit_and_plots() {
    let out = std::env::temp_dir().join(format!("acf-aero-{}", std::process::id()));
    let o = aero(&[
        "--json",
        "--mach",
        "0.55",
        "--motion",
        "D0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let poles: Vec<f64> = v["poles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_f64().unwrap())
        .collect();
    assert_eq!(poles.len(), 4);
    assert!(poles.iter().all(|p| *p > 0.0));
    let machs = v["machs"].as_array().unwrap();
    let errs = v["max_error_pct"].as_array().unwrap();
    assert_eq!(machs.len(), errs.len());
    for (m, e) in machs.iter().zip(errs) {
        assert!(e.as_f64().unwrap() < 2.0, "M {m}: {e}%");
    }
    // The fitted range narrows with Mach number (k <= n (b/R) M_tip / M).
    let range: Vec<f64> = v["fitted_range_k"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k.as_f64().unwrap())
        .collect();
    assert!(range.windows(2).all(|w| w[1] <= w[0]));
    // Between fitted Mach numbers (0.55) the interpolated fit still holds the response.
    assert!(v["response"]["max_error_pct"].as_f64().unwrap() < 2.0);
    for l in ["cl", "cm", "ch"] {
        for ext in ["svg", "png"] {
            assert!(
                out.join(format!("rfa_{l}_d0.{ext}")).exists(),
                "rfa_{l}_d0.{ext}"
            );
        }
    }
    let bad = aero(&["--motion", "W7", "--out", out.to_str().unwrap()]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("W0, W1, D0, D1"));
    let _ = std::fs::remove_dir_all(&out);
}

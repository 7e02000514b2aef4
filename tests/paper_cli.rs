//! `acf paper --only mu030_qs_uniform_elastic` (one of the uniform-inflow cases of the
//! paper's Fig. 14, about 25 s): the case runs as an `acf run` child, paper.md,
//! paper.json and the plots are written, and every claim that needs another case is
//! "not run". Unknown case names are refused.

use serde_json::Value;
use std::process::Command;

const ACF: &str = env!("CARGO_BIN_EXE_acf");
const CASE: &str = "mu030_qs_uniform_elastic";

#[test]
fn one_case_gives_the_report_with_the_other_claims_not_run() {
    let out = std::env::temp_dir().join(format!("acf-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(ACF)
        .args(["paper", "--only", CASE, "--params-dir"])
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/params"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // Progress: the start and end of the case, and the child's lines prefixed.
    assert!(
        stderr.contains(&format!("[{CASE}] start: acf run ")),
        "{stderr}"
    );
    assert!(stderr.contains(&format!("[{CASE}] rev ")), "{stderr}");
    assert!(
        stderr.contains(&format!("[{CASE}] end: ok, status ok, ")),
        "{stderr}"
    );
    let md = std::fs::read_to_string(out.join("paper.md")).expect("paper.md");
    assert!(md.contains("## Claims") && md.contains(&format!("### {CASE}")));
    let v: Value =
        serde_json::from_slice(&std::fs::read(out.join("paper.json")).expect("paper.json"))
            .unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 6);
    let case = cases.iter().find(|c| c["name"] == CASE).unwrap();
    assert_eq!(case["state"], "ok");
    assert_eq!(case["exit_code"], 0);
    assert_eq!(case["summary"]["status"], "ok");
    assert_eq!(case["summary"]["models"]["inflow"], "uniform");
    let run_dir = case["run_dir"].as_str().unwrap();
    assert!(
        std::path::Path::new(run_dir).join("summary.json").exists(),
        "{run_dir}"
    );
    for c in cases.iter().filter(|c| c["name"] != CASE) {
        assert_eq!(c["state"], "not run", "{}", c["name"]);
    }
    for c in v["claims"].as_array().unwrap() {
        let needs: Vec<&str> = c["cases"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Value::as_str)
            .collect();
        if needs.iter().any(|n| *n != CASE) {
            assert_eq!(c["verdict"], "not run", "{}", c["id"]);
        } else {
            // Its own acceptance check is judged, whatever the verdict.
            assert_ne!(c["verdict"], "not run", "{}", c["id"]);
            assert!(c["ours"].is_number(), "{}", c["id"]);
        }
    }
    for stem in ["reduction", "power", &format!("components_{CASE}")] {
        let svg = out.join(format!("{stem}.svg"));
        let len = std::fs::metadata(&svg).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{} missing or empty", svg.display());
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn unknown_case_and_no_workers_are_refused() {
    for args in [
        vec!["paper", "--only", "no_such_case"],
        vec!["paper", "--workers", "0"],
    ] {
        let o = Command::new(ACF).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(stderr.starts_with("acf paper: "), "{stderr}");
    }
}

/// A case that fails does not stop the report: exit 1, the case reported failed with
/// its exit code. A run stopped early (here by `-p rotor_sim:run.max_revolutions:=5`,
/// passed through to the child) keeps its summary; a missing params file leaves none.
#[test]
fn failed_cases_are_reported_with_their_exit_code() {
    let out = std::env::temp_dir().join(format!("acf-paper-fail-{}", std::process::id()));
    for (params_dir, exit, has_summary) in [
        (concat!(env!("CARGO_MANIFEST_DIR"), "/params"), 1, true),
        ("/nonexistent-params-dir", 2, false),
    ] {
        let _ = std::fs::remove_dir_all(&out);
        let o = Command::new(ACF)
            .args([
                "paper",
                "--only",
                CASE,
                "-p",
                "rotor_sim:run.max_revolutions:=5",
            ])
            .args(["--params-dir", params_dir, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains(&format!("acf paper: failed: {CASE}")),
            "{stderr}"
        );
        let md = std::fs::read_to_string(out.join("paper.md")).expect("paper.md");
        assert!(md.contains(&format!("**failed (exit {exit})**")), "{md}");
        let v: Value =
            serde_json::from_slice(&std::fs::read(out.join("paper.json")).unwrap()).unwrap();
        let case = v["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == CASE)
            .unwrap();
        assert_eq!(case["failed"], true);
        assert_eq!(case["exit_code"], exit);
        assert_eq!(case["summary"].is_object(), has_summary, "{case}");
        if has_summary {
            assert_eq!(case["summary"]["revolutions"], 5);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `--weights-u` flies the case once per W_u and writes the trade-off: a heavier
/// weight on the flap input (eq. 17) buys a smaller flap angle with more vibration
/// left (measured on this case: W_u 1e-9 leaves 1.9% at 8.5 deg, 1e-4 leaves 18.8% at
/// 0.8 deg). A negative weight is refused.
#[test]
fn weights_u_series_gives_the_tradeoff() {
    let out = std::env::temp_dir().join(format!("acf-paper-wu-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(ACF)
        .args([
            "paper",
            "--only",
            CASE,
            "--weights-u",
            "1e-9,1e-4",
            "--params-dir",
        ])
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/params"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("-p acf_controller:weights.u:=1e-4"),
        "{stderr}"
    );
    let v: Value =
        serde_json::from_slice(&std::fs::read(out.join("tradeoff.json")).expect("tradeoff.json"))
            .unwrap();
    let p = v["points"].as_array().unwrap();
    assert_eq!(p.len(), 2);
    let (light, heavy) = (&p[0], &p[1]);
    assert_eq!(light["w_u"], 1e-9);
    assert_eq!(heavy["w_u"], 1e-4);
    let f = |p: &Value, k: &str| p[k].as_f64().unwrap();
    assert!(
        f(heavy, "peak_deg") < 0.5 * f(light, "peak_deg"),
        "peak flap angle {} deg at W_u 1e-4 against {} deg at 1e-9",
        f(heavy, "peak_deg"),
        f(light, "peak_deg")
    );
    assert!(
        f(heavy, "jz_left_pct") > f(light, "jz_left_pct"),
        "sqrt(J_z) left {}% at W_u 1e-4 against {}% at 1e-9",
        f(heavy, "jz_left_pct"),
        f(light, "jz_left_pct")
    );
    assert!(out.join("tradeoff/wu_1e-4").is_dir());
    for f in ["tradeoff.md", "tradeoff.svg"] {
        let len = std::fs::metadata(out.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 200, "{f} missing or empty");
    }
    let bad = Command::new(ACF)
        .args(["paper", "--weights-u", "-1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--weights-u -1"));
    let _ = std::fs::remove_dir_all(&out);
}

/// The section of paper.md from `## Claims` to `## Cases`: the claims table.
fn claims_md(dir: &std::path::Path) -> String {
    let md = std::fs::read_to_string(dir.join("paper.md")).expect("paper.md");
    let a = md.find("## Claims").expect("## Claims");
    let b = md.find("## Cases").expect("## Cases");
    md[a..b].to_string()
}

/// paper.json's cases without what changes from run to run (wall times, run
/// directories).
fn cases_json(dir: &std::path::Path) -> Vec<Value> {
    let v: Value = serde_json::from_slice(&std::fs::read(dir.join("paper.json")).unwrap()).unwrap();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let mut c = c.clone();
            let o = c.as_object_mut().unwrap();
            o.remove("run_dir");
            o.remove("child_wall_time_s");
            if let Some(s) = o.get_mut("summary").and_then(Value::as_object_mut) {
                s.remove("wall_time_s");
            }
            c
        })
        .collect()
}

/// Both uniform-inflow cases, stopped after 5 revolutions (a failed case is an outcome
/// the report shows too), flown once as one `acf paper` and once as two `--shard`
/// processes sharing one OUT, then `acf paper merge`d into another directory: the
/// claims table and the cases are the same, the run directories are gathered under
/// the merge's runs/, and paper.md says it was merged from 2 shards. A missing shard
/// and bad --shard values are refused.
#[test]
fn shards_merge_into_one_report() {
    let base = std::env::temp_dir().join(format!("acf-paper-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let paper = |out: &std::path::Path, extra: &[&str]| {
        Command::new(ACF)
            .args([
                "paper",
                "--only",
                CASE,
                "--only",
                "mu030_rfa_uniform_elastic",
            ])
            .args(["-p", "rotor_sim:run.max_revolutions:=5", "--params-dir"])
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/params"))
            .arg("--out")
            .arg(out)
            .args(extra)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (full, shared, merged) = (base.join("full"), base.join("shards"), base.join("merged"));
    let children = [
        paper(&full, &[]),
        paper(&shared, &["--shard", "1/2"]),
        paper(&shared, &["--shard", "2/2"]),
    ];
    for c in children {
        let o = c.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "the cases stop early: {err}");
    }
    assert!(
        !shared.join("paper.md").exists(),
        "a shard writes its part only"
    );
    let part: Value =
        serde_json::from_slice(&std::fs::read(shared.join("part-2-of-2.json")).unwrap()).unwrap();
    assert_eq!(part["cases"][0]["name"], "mu030_rfa_uniform_elastic");
    assert_eq!(part["cases"].as_array().unwrap().len(), 1);

    let parts = [
        shared.join("part-2-of-2.json"),
        shared.join("part-1-of-2.json"),
    ];
    let o = Command::new(ACF)
        .args(["paper", "merge"])
        .args(&parts)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "a failed case: exit 1 as one run: {err}"
    );
    assert!(err.contains(&format!("acf paper: failed: {CASE}")), "{err}");
    assert_eq!(claims_md(&merged), claims_md(&full), "claims tables differ");
    assert_eq!(cases_json(&merged), cases_json(&full));
    let md = std::fs::read_to_string(merged.join("paper.md")).unwrap();
    assert!(
        md.contains("- merged from 2 shards:\n  - `acf paper --only"),
        "{md}"
    );
    let v: Value =
        serde_json::from_slice(&std::fs::read(merged.join("paper.json")).unwrap()).unwrap();
    assert_eq!(v["merged_from"].as_array().unwrap().len(), 2);
    let full_v: Value =
        serde_json::from_slice(&std::fs::read(full.join("paper.json")).unwrap()).unwrap();
    assert_eq!(v["claims"], full_v["claims"]);
    assert!(full_v.get("merged_from").is_none());
    for c in v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["selected"] == true)
    {
        let d = std::path::Path::new(c["run_dir"].as_str().unwrap());
        assert!(d.starts_with(merged.join("runs")), "{}", d.display());
        assert!(d.join("summary.json").is_file(), "{}", d.display());
    }

    let o = Command::new(ACF)
        .args(["paper", "merge"])
        .arg(&parts[0])
        .arg("--out")
        .arg(base.join("m1"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("shard 1/2 missing"), "{err}");
    for (args, want) in [
        (
            vec!["--shard", "0/2"],
            "--shard \"0/2\": K must be in 1..=2",
        ),
        (
            vec!["--shard", "2/1"],
            "--shard \"2/1\": K must be in 1..=1",
        ),
        (vec!["--shard", "x"], "--shard \"x\": give K/N"),
        (
            vec!["--shard", "1/2", "--weights-u", "1e-5"],
            "--shard does not go with --weights-u",
        ),
    ] {
        let o = Command::new(ACF).arg("paper").args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&base);
}

//! `acf sweep` on the correlation rotor (paper section 6.2, eq. 21, Table 2): sweep.json
//! and the plots for both aero models, the superposition fit, the same numbers over
//! DDS (two workers, each unit's nodes in its own namespace) as in one process, the
//! sweep flown in shards (separate processes) and merged into the same sweep.json, and
//! bad sweep options and parts refused.

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

const ACF: &str = env!("CARGO_BIN_EXE_acf");

fn params() -> String {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/params/table2_correlation_rotor.yaml"
    )
    .into()
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("acf-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(extra: &[&str], dir: &Path) -> Value {
    let o = Command::new(ACF)
        .args(["sweep", &params(), "--quiet", "--json", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "acf sweep {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let file: Value =
        serde_json::from_slice(&std::fs::read(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(v, file, "--json prints sweep.json");
    v
}

/// The in-process sweep of both aero models at 3/rev, 90 deg steps (three units),
/// flown once for the two tests that read it.
const REFERENCE: [&str; 9] = [
    "--in-process",
    "--step",
    "90",
    "--harmonics",
    "3",
    "--cf-quasisteady",
    "0.2,0.6",
    "--cf-rfa",
    "0.6",
];

struct Reference {
    dir: PathBuf,
    json: Value,
}

static REF: OnceLock<Reference> = OnceLock::new();
/// The tests that read the reference; the last one done removes it.
static REF_USERS: AtomicUsize = AtomicUsize::new(2);

fn reference() -> &'static Reference {
    REF.get_or_init(|| {
        let dir = out("inprocess");
        let json = sweep(&REFERENCE, &dir);
        Reference { dir, json }
    })
}

fn done_with_reference() {
    if REF_USERS.fetch_sub(1, Ordering::SeqCst) == 1 {
        if let Some(r) = REF.get() {
            let _ = std::fs::remove_dir_all(&r.dir);
        }
    }
}

fn blade0(h: &Value) -> &Value {
    &h["blades"][0]
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Both aero models at 3/rev, 90 deg phase steps: per model the phases, the per-blade
/// amplitudes and baseline, and the superposition fit, whose residual is small (the
/// response to a 5 deg flap is linear to a fraction of a percent) and whose z0 is the
/// measured uncontrolled harmonic, as superposition says it must be. The QS C_f study
/// (paper Fig. 20): raising C_f from 0.2 to 0.6 lifts the whole 3/rev curve, as the
/// paper found, because the flap term |T| delta dominates the baseline.
#[test]
fn sweep_json_plots_and_superposition() {
    let Reference { dir, json: v } = reference();
    assert_eq!(v["amplitude_deg"], 5.0);
    let fams = v["families"].as_array().unwrap();
    assert_eq!(fams.len(), 3);
    assert_eq!(fams[0]["aero_model"], "quasisteady");
    assert_eq!(fams[2]["aero_model"], "rfa");
    for fam in fams {
        let h = &fam["harmonics"][0];
        assert_eq!(h["harmonic"], 3);
        assert_eq!(h["phases_deg"].as_array().unwrap().len(), 4);
        assert_eq!(
            h["blades"].as_array().unwrap().len(),
            2,
            "Table 2: two blades"
        );
        let b = blade0(h);
        assert_eq!(b["amplitude_nm"].as_array().unwrap().len(), 4);
        let fit = &b["fit"];
        assert!(
            f(&fit["residual_amplitude"]) < 0.02,
            "{}: {fit}",
            fam["label"]
        );
        let scale = f(&fit["z0_amplitude_nm"]).max(f(&fit["t_delta_nm"]));
        assert!(
            f(&fit["z0_minus_baseline_nm"]) < 0.02 * scale,
            "{}: z0 is not the baseline: {fit}",
            fam["label"]
        );
        assert!(f(&b["baseline_nm"]) > 0.0);
        let unit = h["unit"].as_str().unwrap();
        assert!(dir.join(format!("sweep_{unit}.svg")).exists());
    }
    let (lo, hi) = (
        blade0(&fams[0]["harmonics"][0]),
        blade0(&fams[1]["harmonics"][0]),
    );
    assert!(
        f(&lo["mean_nm"]) < f(&hi["mean_nm"]),
        "C_f 0.2 {lo} vs 0.6 {hi}"
    );
    assert_eq!(lo["fit"]["regime"], "flap_dominated");
    assert!(dir.join("cf_study_qs.svg").exists());
    assert!(
        dir.join("metadata.yaml").exists(),
        "the sweep is recorded to a bag"
    );
    done_with_reference();
}

/// Over DDS with two workers (every unit's rotor_sim and hub_analyzer in
/// /sweep/<unit>, this process answering with open-loop FlapCommands) the sweep gives
/// the same bits as in one process, and the bag holds each unit's topics and opens in
/// the Python readers.
#[test]
fn sweep_over_dds_matches_in_process() {
    for n in ["rotor_sim", "hub_analyzer"] {
        assert!(
            Path::new(ACF).with_file_name(n).exists(),
            "{n} not built beside acf: run `cargo build --release --workspace`"
        );
    }
    let args = [
        "--step",
        "120",
        "--harmonics",
        "3,4",
        "--models",
        "quasisteady",
        "--cf-quasisteady",
        "0.2",
    ];
    let d_dds = out("dds");
    let mut a = args.to_vec();
    a.extend(["--workers", "2"]);
    let dds = sweep(&a, &d_dds);
    let d_in = out("dds-ref");
    let mut b = args.to_vec();
    b.push("--in-process");
    let inp = sweep(&b, &d_in);
    assert_eq!(dds["transport"], "dds");
    assert_eq!(
        dds["families"], inp["families"],
        "DDS and in-process sweeps differ"
    );
    let info = Command::new(ACF)
        .args(["bag", "info"])
        .arg(&d_dds)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&info.stdout);
    for t in [
        "/sweep/qs_cf020_n3/rotor/revolution",
        "/sweep/qs_cf020_n4/acf/flap_command",
        "/sweep/qs_cf020_n4/rotor/hub_harmonics",
    ] {
        assert!(text.contains(t), "bag lacks {t}:\n{text}");
    }
    // The bag opens in rosbags and mcap-ros2-support (tests/interop/bag_check.py), with
    // one RevolutionSamples per revolution each unit flew.
    let h = &dds["families"][0]["harmonics"][0];
    let revs = h["trim_revolutions"].as_u64().unwrap()
        + h["point_revolutions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_u64().unwrap())
            .sum::<u64>();
    let unit = h["unit"].as_str().unwrap();
    common::python_bag_check(&d_dds, &format!("/sweep/{unit}/rotor/revolution"), revs);
    let _ = std::fs::remove_dir_all(&d_dds);
    let _ = std::fs::remove_dir_all(&d_in);
}

/// Bad sweep options are refused with the option named, before anything runs.
#[test]
fn bad_sweep_options_are_refused() {
    for (args, want) in [
        (vec!["--step", "7"], "divide 360"),
        (vec!["--models", "potential"], "--models"),
        (vec!["--harmonics", "0"], "--harmonics"),
        (vec!["--cf-rfa", "1.5"], "C_f 1.5"),
        (vec!["--workers", "0"], "--workers"),
        (
            vec!["--shard", "0/2"],
            "--shard \"0/2\": K must be in 1..=2",
        ),
        (
            vec!["--shard", "3/2"],
            "--shard \"3/2\": K must be in 1..=2",
        ),
        (
            vec!["--shard", "1/0"],
            "--shard \"1/0\": N must be at least 1",
        ),
        (vec!["--shard", "2"], "--shard \"2\": give K/N"),
        (vec!["--shard", "a/b"], "--shard \"a/b\""),
    ] {
        let o = Command::new(ACF)
            .args(["sweep", &params(), "--in-process", "--quiet"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// sweep.json with the two fields about the run itself normalized: its wall time and
/// its directory (`bag`). Everything else is compared as the bytes written.
fn normalized(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("sweep.json")).unwrap();
    text.lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with("\"wall_time_s\": ") || t.starts_with("\"bag\": ") {
                format!("{}<run>", &l[..l.find(':').unwrap() + 1])
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn merge(parts: &[&Path], out_dir: &Path) -> std::process::Output {
    Command::new(ACF)
        .args(["sweep", "merge"])
        .args(parts)
        .arg("--out")
        .arg(out_dir)
        .output()
        .unwrap()
}

fn refused(o: &std::process::Output, want: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.starts_with("acf sweep merge: "), "{err}");
    for w in want {
        assert!(err.contains(w), "wanted {w:?} in: {err}");
    }
}

/// The reference sweep (3 units) flown as shards 1/2 (units 0 and 2) and 2/2 (unit 1),
/// two `acf sweep --shard` processes at once, and `acf sweep merge`d: the merged
/// sweep.json is the unsharded one byte for byte (but its wall time and directory),
/// and the merged bag holds every message of the unsharded bag, topic by topic. Parts
/// that do not make one sweep are refused, naming the part file.
#[test]
fn shards_merge_into_the_unsharded_sweep() {
    let (d1, d2) = (out("shard1"), out("shard2"));
    let shard = |k: &str, d: &Path, extra: &[&str]| {
        Command::new(ACF)
            .args(["sweep", &params(), "--quiet", "--out"])
            .arg(d)
            .args(REFERENCE)
            .args(extra)
            .args(["--shard", k])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let c1 = shard("1/2", &d1, &[]);
    let c2 = shard("2/2", &d2, &[]);
    let r = reference();
    for (k, c) in [("1/2", c1), ("2/2", c2)] {
        let o = c.wait_with_output().unwrap();
        assert!(
            o.status.success(),
            "shard {k}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let part = |d: &Path| -> Value {
        serde_json::from_slice(&std::fs::read(d.join("part.json")).unwrap()).unwrap()
    };
    let (p1, p2) = (part(&d1), part(&d2));
    let names = |p: &Value| -> Vec<String> {
        p["units"]
            .as_array()
            .unwrap()
            .iter()
            .map(|u| u["name"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names(&p1), ["qs_cf020_n3", "rfa_cf060_n3"]);
    assert_eq!(names(&p2), ["qs_cf060_n3"]);
    assert_eq!(p1["shard"], serde_json::json!({"index": 1, "count": 2}));
    assert_eq!(p1["fingerprint"], p2["fingerprint"]);
    assert!(!d1.join("sweep.json").exists(), "a shard writes part.json");

    let dm = out("merged");
    let o = merge(&[&d1.join("part.json"), &d2], &dm);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        normalized(&dm),
        normalized(&r.dir),
        "merged vs unsharded sweep.json"
    );
    let merged: Value =
        serde_json::from_slice(&std::fs::read(dm.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(merged["families"], r.json["families"]);
    let wall = p1["wall_time_s"].as_f64().unwrap() + p2["wall_time_s"].as_f64().unwrap();
    assert_eq!(merged["wall_time_s"].as_f64(), Some(wall));
    for f in ["sweep_qs_cf060_n3.svg", "cf_study_qs.svg"] {
        assert!(dm.join(f).exists(), "{f}");
    }
    let by_topic = |d: &Path| {
        let mut m: std::collections::BTreeMap<String, Vec<(u64, Vec<u8>)>> = Default::default();
        for (t, ns, cdr) in acf_bag::read_messages(d).unwrap() {
            m.entry(t).or_default().push((ns, cdr));
        }
        m
    };
    let (bm, br) = (by_topic(&dm), by_topic(&r.dir));
    assert_eq!(bm.len(), 12, "3 units x 4 topics");
    assert!(bm == br, "the merged bag differs from the unsharded one");

    // Refused, naming the part file: a shard missing, a shard twice, another N, a
    // part of another sweep (other parameters; another amplitude), a part edited.
    refused(&merge(&[&d1], &out("m1")), &["shard 2/2 missing"]);
    refused(
        &merge(&[&d1, &d1.join("part.json")], &out("m2")),
        &["shard 1/2 given twice", &d1.display().to_string()],
    );
    // Shards whose share is empty fly nothing: cheap parts of other shardings.
    let empty = |name: &str, k: &str, extra: &[&str]| {
        let d = out(name);
        let o = shard(k, &d, extra).wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(part(&d)["units"], serde_json::json!([]));
        d
    };
    let d4 = empty("n4", "4/4", &[]);
    refused(
        &merge(&[&d1, &d4], &out("m3")),
        &["is shard 4/4 but", "wrong N"],
    );
    let dp = empty("other-p", "4/4", &["-p", "rotor_sim:trim.tolerance:=1e-3"]);
    let dp_part = dp.join("part.json").display().to_string();
    refused(
        &merge(&[&d1, &dp], &out("m4")),
        &[
            &format!("{dp_part} is from a different sweep"),
            "family_cases_sha256",
        ],
    );
    let df = empty("other-a", "4/4", &["--amplitude", "4"]);
    refused(
        &merge(&[&d1, &df], &out("m5")),
        &["is from a different sweep", "amplitude_rad"],
    );
    let de = out("edited");
    std::fs::create_dir_all(&de).unwrap();
    let mut edited = p2.clone();
    edited["units"] = serde_json::json!([]);
    std::fs::write(de.join("part.json"), edited.to_string()).unwrap();
    refused(
        &merge(&[&d1, &de], &out("m6")),
        &[
            "(shard 2/2) lacks unit(s) qs_cf060_n3",
            "run that shard again",
        ],
    );
    edited = p2.clone();
    edited["sweep"]["settle_tol"] = serde_json::json!(1e-3);
    std::fs::write(de.join("part.json"), edited.to_string()).unwrap();
    refused(
        &merge(&[&d1, &de], &out("m7")),
        &["fingerprint does not match"],
    );
    refused(
        &merge(&[&d1, &r.dir.join("sweep.json")], &out("m8")),
        &["not a part file"],
    );
    done_with_reference();
    for d in [d1, d2, dm, d4, dp, df, de] {
        let _ = std::fs::remove_dir_all(d);
    }
    for m in ["m1", "m2", "m3", "m4", "m5", "m6", "m7", "m8"] {
        let _ = std::fs::remove_dir_all(out(m));
    }
}

//! Shared by the integration tests: the Python bag readers' check.

use std::path::Path;
use std::process::Command;

/// Open the bag in rosbags and mcap-ros2-support (`tests/interop/bag_check.py`, in the
/// venv of `tests/interop/venv.sh`), expecting `count` messages on `topic`.
#[allow(dead_code)]
pub fn python_bag_check(bag: &Path, topic: &str, count: u64) {
    let root = env!("CARGO_MANIFEST_DIR");
    let venv = Command::new("bash")
        .arg(format!("{root}/tests/interop/venv.sh"))
        .output()
        .expect("venv.sh runs");
    assert!(
        venv.status.success(),
        "venv.sh: {}",
        String::from_utf8_lossy(&venv.stderr)
    );
    let py = String::from_utf8_lossy(&venv.stdout)
        .lines()
        .last()
        .unwrap_or("")
        .trim()
        .to_string();
    let out = Command::new(py)
        .arg(format!("{root}/tests/interop/bag_check.py"))
        .arg(bag)
        .arg("--expect-topic")
        .arg(format!("{topic}:{count}"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "bag_check.py on {}:\n{}\n{}",
        bag.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Record one case of the fault suite once its checks have passed: a line of JSON in
/// `target/fault-suite/records.jsonl` that `tests/fault_suite.py` tallies (a case whose
/// checks failed writes nothing and counts as failed there). `figures` are what the
/// case tried and handled, e.g. `("rogue_tried", 420)`, `("data_lost", 0)`.
#[allow(dead_code)]
pub fn fault_case(group: &str, case: &str, figures: &[(&str, u64)]) {
    use std::io::Write;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("fault-suite");
    std::fs::create_dir_all(&dir).expect("target/fault-suite");
    let figures: serde_json::Map<String, serde_json::Value> = figures
        .iter()
        .map(|(k, v)| (k.to_string(), serde_json::Value::from(*v)))
        .collect();
    let line = serde_json::json!({"group": group, "case": case, "figures": figures});
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("records.jsonl"))
        .expect("records.jsonl");
    // One write(2) per line: tests run in parallel, and an O_APPEND write of a whole
    // line is not interleaved with another's (writeln! may write in pieces).
    f.write_all(format!("{line}\n").as_bytes())
        .expect("records.jsonl");
}

/// What a flight case's bag holds of its revolutions: (HubHarmonics, one per
/// revolution analysed; RevolutionSamples, the share `acf run --record-every` keeps).
/// Panics unless the RevolutionSamples are exactly as many as summary.json says the
/// recorder kept (`recording.revolution_samples_in_bag`): none kept was lost.
#[allow(dead_code)]
pub fn bag_revolutions(run: &Path) -> (u64, u64) {
    let msgs = acf_bag::read_messages(run).expect("bag readable");
    let count = |topic: &str| msgs.iter().filter(|(t, _, _)| t == topic).count() as u64;
    let (harmonics, samples) = (count("/rotor/hub_harmonics"), count("/rotor/revolution"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        Some(samples),
        s["recording"]["revolution_samples_in_bag"].as_u64(),
        "{}: RevolutionSamples in the bag against summary.json's recording",
        run.display()
    );
    (harmonics, samples)
}

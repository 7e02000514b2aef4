//! The bag tools on damaged bags (issue "what survives a fault"): `acf bag info` and
//! `acf report` name the file and the byte offset of the damage and exit 1, never
//! panic or abort; a bag whose writer died is read up to where it was cut, and
//! `bag info` says so; a file that is not MCAP is called that. No DDS socket opens.

mod common;

use acf_bag::{BagOptions, BagWriter, Qos, TopicInfo};
use acf_msgs::TrimState;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ACF: &str = env!("CARGO_BIN_EXE_acf");

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("bag_faults")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A finished bag of 200 TrimState messages in small chunks; its .mcap bytes.
fn bag(name: &str) -> Vec<u8> {
    let d = dir(name);
    let mut w = BagWriter::create_with_options(
        &d,
        BagOptions {
            chunk_size: 4096,
            compression_level: 0,
        },
    )
    .unwrap();
    w.add_topic(&TopicInfo::new(
        "/rotor/trim",
        "acf_msgs/msg/TrimState",
        Qos::default(),
    ))
    .unwrap();
    for k in 0..200u64 {
        let t = TrimState {
            revolution: k,
            theta_0: 0.1 + 1e-3 * k as f64,
            ..Default::default()
        };
        w.write("/rotor/trim", k * 1_000_000, &t).unwrap();
    }
    w.finish().unwrap();
    std::fs::read(d.join(format!("{name}_0.mcap"))).unwrap()
}

/// `args` on a bag directory holding `bytes` as its one .mcap file.
fn on(name: &str, bytes: &[u8], args: &[&str]) -> (Output, String) {
    let d = dir(name);
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("x_0.mcap");
    std::fs::write(&file, bytes).unwrap();
    let o = Command::new(ACF).args(args).arg(&d).output().unwrap();
    (o, file.display().to_string())
}

#[test]
fn damaged_bags_are_named_errors() {
    let good = bag("source_damaged");
    // A flipped bit in the middle of the file, inside a compressed chunk: caught by
    // the chunk's CRC, exit 1 with file and offset (acf_bag's fuzz tests cover the
    // other damage, such as the chunk size that asked for 4.8e18 bytes).
    let mut flipped = good.clone();
    let mid = good.len() / 2;
    flipped[mid] ^= 0x04;
    for args in [&["bag", "info"][..], &["report"][..]] {
        let (o, file) = on("flipped", &flipped, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&file) && err.contains("at byte"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // Not MCAP at all.
    let (o, _) = on("not_mcap", b"not a bag at all", &["bag", "info"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("not an MCAP file"), "{err}");
    common::fault_case(
        "bags corrupted",
        "a flipped bit (bag info, report) and a file that is not MCAP: exit 1 naming file and byte",
        &[("bags_tried", 3), ("bags_handled", 3)],
    );
}

#[test]
fn a_cut_bag_is_read_to_the_cut_and_says_so() {
    let good = bag("source_cut");
    let (o, file) = on("cut", &good[..good.len() * 2 / 3], &["bag", "info"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains(&format!("Truncated:        {file} at byte")),
        "{out}"
    );
    let count: u64 = out
        .lines()
        .find_map(|l| l.strip_prefix("Messages:"))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!(
        count > 50 && count < 200,
        "{count} messages of 200 before the cut"
    );
    common::fault_case(
        "bags corrupted",
        "a bag cut at two thirds: bag info reads it to the cut and says \"Truncated\"",
        &[("bags_tried", 1), ("bags_handled", 1)],
    );
}

/// `acf bag repair` makes a cut bag whole: a complete MCAP and metadata.yaml holding
/// every message before the cut, with each topic's type and QoS, which rosbags and
/// mcap's own reader open (the cut one they refuse).
#[test]
fn a_cut_bag_is_repaired_into_one_every_reader_opens() {
    let good = bag("source_repair");
    let d = dir("repair_cut");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("x_0.mcap"), &good[..good.len() * 2 / 3]).unwrap();
    let before = acf_bag::read_messages(&d).unwrap();
    assert!(!before.is_empty() && before.len() < 200);
    let out = d.with_file_name("repair_cut-repaired");
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(ACF)
        .args(["bag", "repair"])
        .arg(&d)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("cut:") && text.contains(&format!("copied:   {} messages", before.len())),
        "{text}"
    );
    assert!(out.join("metadata.yaml").exists());
    let info = acf_bag::info(&out).unwrap();
    assert!(info.truncated.is_empty(), "{:?}", info.truncated);
    assert_eq!(acf_bag::read_messages(&out).unwrap(), before);
    let meta = std::fs::read_to_string(out.join("metadata.yaml")).unwrap();
    assert!(
        meta.contains("acf_msgs/msg/TrimState") && meta.contains("reliability: reliable"),
        "{meta}"
    );
    common::python_bag_check(&out, "/rotor/trim", before.len() as u64);
    common::fault_case(
        "bags corrupted",
        "a bag cut by kill -9: acf bag repair keeps every message before the cut; rosbags and mcap open it",
        &[("bags_tried", 1), ("bags_handled", 1), ("data_lost", 0)],
    );
}

/// A full disk (a 3 MB tmpfs in a private mount namespace, `unshare -rm`): the run
/// still prints its result table, names the first error (the disk full, not the
/// "write after a failed write" of the messages after it), leaves no empty
/// summary.json, and the bag keeps, readable, the revolutions written before.
#[test]
fn a_full_disk_keeps_the_table_and_names_the_first_error() {
    let d = dir("disk_full");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("mnt")).unwrap();
    std::fs::create_dir_all(d.join("kept")).unwrap();
    let params = format!(
        "{}/params/mu030_qs_uniform.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let script = format!(
        "mount -t tmpfs -o size=3m tmpfs '{m}' || exit 99; \
         '{ACF}' run '{params}' --in-process --quiet --record-every 1 --out-dir '{m}'; rc=$?; \
         cp -r '{m}'/* '{k}/'; exit $rc",
        m = d.join("mnt").display(),
        k = d.join("kept").display(),
    );
    let o = Command::new("unshare")
        .args(["-rm", "sh", "-c", &script])
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_ne!(o.status.code(), Some(99), "cannot mount a tmpfs: {err}");
    assert_eq!(o.status.code(), Some(1), "{out}\n{err}");
    assert!(out.contains("sqrt(J_z)"), "no result table:\n{out}");
    let status = out.lines().next().unwrap_or("");
    assert!(
        status.contains("No space left on device")
            && !status.contains("after a write method failed"),
        "the status does not name the first error: {status}"
    );
    let run = std::fs::read_dir(d.join("kept"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_dir())
        .expect("no run directory");
    let summary = run.join("summary.json");
    if summary.exists() {
        let text = std::fs::read_to_string(&summary).unwrap();
        assert!(
            serde_json::from_str::<serde_json::Value>(&text).is_ok(),
            "a partial summary.json was left: {} bytes",
            text.len()
        );
    }
    let kept = acf_bag::read_messages(&run).expect("the bag before the disk filled is readable");
    let revs = kept
        .iter()
        .filter(|(t, _, _)| t == "/rotor/revolution")
        .count() as u64;
    assert!(revs > 0, "no revolution kept");
    common::fault_case(
        "faults survived",
        "disk full: the table printed, the first error named, no partial summary.json, the bag readable to the full disk",
        &[("revolutions_kept_before_full", revs)],
    );
}

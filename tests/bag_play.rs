//! `acf bag play` replays every topic of a bag under its own name, type and QoS (/tf,
//! a sweep bag's namespaced topics), and its reliable topics whole at any rate;
//! `acf bag record` takes the loop's topics, a list, or `-a`. Each DDS process runs in a
//! private network namespace (`acf netns`).

use acf_bag::{read_bag, BagWriter, Reliability, TopicInfo};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const ACF: &str = env!("CARGO_BIN_EXE_acf");

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bag_play-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The main job in one process (158 revolutions, about 4 s); its bag directory.
fn main_job_bag(d: &Path) -> PathBuf {
    let st = Command::new(ACF)
        .args([
            "run",
            "params/mu030_qs_uniform.yaml",
            "--in-process",
            "--quiet",
            "--out-dir",
        ])
        .arg(d)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.join("metadata.yaml").exists())
        .expect("a run directory")
}

/// A shell line in a fresh private namespace; its output.
fn in_netns(line: &str) -> std::process::Output {
    Command::new(ACF)
        .args(["netns", "--", "sh", "-c", line])
        .output()
        .unwrap()
}

/// `in_netns`, which must succeed; its stdout and stderr.
fn in_netns_ok(line: &str) -> String {
    let o = in_netns(line);
    let out = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{out}");
    out
}

/// Topic -> its messages' CDR, in order.
fn by_topic(bag: &Path) -> (Vec<TopicInfo>, BTreeMap<String, Vec<Vec<u8>>>) {
    let (topics, msgs) = read_bag(bag).unwrap();
    let mut m: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for (t, _, c) in msgs {
        m.entry(t).or_default().push(c);
    }
    (topics, m)
}

/// Every reliable topic of `src` is in `rec` with the same messages, byte for byte and
/// in order; every best-effort one is there with some.
fn same_reliable(src: &Path, rec: &Path, out: &str) {
    let (topics, a) = by_topic(src);
    let (_, b) = by_topic(rec);
    for t in &topics {
        let got = b.get(&t.name).map(|v| v.len()).unwrap_or(0);
        if t.qos.reliability == Reliability::Reliable {
            assert_eq!(
                got,
                a[&t.name].len(),
                "{}: {got} of {} recorded\n{out}",
                t.name,
                a[&t.name].len()
            );
            assert!(
                b[&t.name] == a[&t.name],
                "{}: the recorded bytes differ from the bag's",
                t.name
            );
        } else {
            assert!(
                got > 0,
                "{}: none of {} recorded\n{out}",
                t.name,
                a[&t.name].len()
            );
        }
    }
}

/// The main job's bag played as fast as possible (`--rate 0`) into `acf bag record -a`:
/// all nine topics go out, /tf among them (which play used to skip), and the recorder
/// gets every message of every reliable topic, byte for byte (158 HubHarmonics of 158;
/// issue 21 saw 60 lost at f28088c, with the recorder of `acf run` and typed play).
/// Measured on this commit with and without play's acknowledgment waits, and with the
/// recorder's readers at depth 32 or 1000: nothing lost in any, so this guards the
/// result rather than one mechanism. Best effort at --rate 0 loses samples by design.
#[test]
fn play_replays_every_topic_and_reliable_ones_whole_at_rate_0() {
    let d = out_dir("rate0");
    let bag = main_job_bag(&d.join("run"));
    let rec = d.join("rec");
    let out = in_netns_ok(&format!(
        "'{ACF}' bag record '{}' -a --idle 3 --max 120 & R=$!; '{ACF}' bag play '{}' --rate 0; P=$?; wait $R; exit $((P + $?))",
        rec.display(),
        bag.display()
    ));
    assert!(out.contains("on 9 topics") && out.contains("/tf"), "{out}");
    same_reliable(&bag, &rec, &out);
}

/// A bag laid out as a merged sweep bag (each unit's topics under `/sweep/<unit>/`)
/// plays on those names, and `acf bag record -a` finds them on the graph, while a
/// recorder given one topic records that topic only.
#[test]
fn a_sweep_bag_plays_on_its_namespaced_topics() {
    let d = out_dir("sweep");
    let bag = main_job_bag(&d.join("run"));
    let (topics, msgs) = read_bag(&bag).unwrap();
    let sweep = d.join("sweep");
    let mut w = BagWriter::create(&sweep).unwrap();
    let reliable: Vec<&TopicInfo> = topics
        .iter()
        .filter(|t| t.qos.reliability == Reliability::Reliable)
        .collect();
    for unit in ["u0", "u1"] {
        for t in &reliable {
            w.add_topic(&TopicInfo::new(
                &format!("/sweep/{unit}{}", t.name),
                &t.type_name,
                t.qos,
            ))
            .unwrap();
        }
        for (name, t, c) in &msgs {
            if reliable.iter().any(|r| &r.name == name) {
                w.write_cdr(&format!("/sweep/{unit}{name}"), *t, c).unwrap();
            }
        }
    }
    w.finish().unwrap();
    let (all, one) = (d.join("rec_all"), d.join("rec_one"));
    let out = in_netns_ok(&format!(
        "'{ACF}' bag record '{}' -a --idle 3 --max 120 & A=$!; \
         '{ACF}' bag record '{}' /sweep/u1/rotor/trim --idle 3 --max 120 & B=$!; \
         '{ACF}' bag play '{}' --rate 0 --wait-subscribers 2; P=$?; wait $A; a=$?; wait $B; exit $((P + a + $?))",
        all.display(),
        one.display(),
        sweep.display()
    ));
    same_reliable(&sweep, &all, &out);
    let (_, b) = by_topic(&one);
    assert_eq!(
        b.keys().collect::<Vec<_>>(),
        ["/sweep/u1/rotor/trim"],
        "{out}"
    );
    assert_eq!(b["/sweep/u1/rotor/trim"].len(), 158, "{out}");
}

/// Play names what is wrong: a --topics name not in the bag (with the bag's topics),
/// and, when no one subscribes, the reliable topics nobody had matched.
#[test]
fn play_names_a_missing_topic_and_topics_without_subscribers() {
    let d = out_dir("names");
    let bag = main_job_bag(&d.join("run"));
    let o = in_netns(&format!(
        "'{ACF}' bag play '{}' --topics /rotor/nothing",
        bag.display()
    ));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("/rotor/nothing") && err.contains("/rotor/hub_harmonics"),
        "{err}"
    );
    let o = in_netns(&format!(
        "'{ACF}' bag play '{}' --rate 0 --topics /rotor/trim /tf",
        bag.display()
    ));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let line = err
        .lines()
        .find(|l| l.contains("no subscriber on"))
        .unwrap_or_default();
    assert!(
        line.contains("/rotor/trim") && line.contains("/tf"),
        "{err}"
    );
}

//! SIGINT and SIGTERM during `acf run` (acf::interrupt): the run stops, the bag is
//! finished (metadata.yaml, a complete MCAP), summary.json says `interrupted`, and the
//! exit code is 130; over DDS the signal to the launcher we started is forwarded to
//! the one inside the namespace, and no node is left running. Signals go to the PID
//! this test started, never by name.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

const ACF: &str = env!("CARGO_BIN_EXE_acf");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(ROOT).join("target").join("test-bags").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `acf run` of the mu 0.30 case paced at real time (about 22 s), sent `sig` after
/// `after`; returns the exit code and the run directory.
fn interrupted_run(
    name: &str,
    extra: &[&str],
    sig: i32,
    after: Duration,
) -> (Option<i32>, PathBuf) {
    signalled_run(name, extra, sig, after, false)
}

/// [`interrupted_run`], the signal sent to the run's whole process group when `group`
/// (the run leads a group of its own, as a shell's foreground job does: Ctrl-C).
fn signalled_run(
    name: &str,
    extra: &[&str],
    sig: i32,
    after: Duration,
    group: bool,
) -> (Option<i32>, PathBuf) {
    use std::os::unix::process::CommandExt;
    let out = out_dir(name);
    let mut cmd = Command::new(ACF);
    cmd.args([
        "run",
        &format!("{ROOT}/params/mu030_qs_uniform.yaml"),
        "--quiet",
    ])
    .args(["-p", "rotor_sim:run.realtime:=true", "--out-dir"])
    .arg(&out)
    .args(extra)
    .stdout(Stdio::null());
    if group {
        cmd.process_group(0);
    }
    let mut child = cmd.spawn().unwrap();
    std::thread::sleep(after);
    let pid = child.id() as i32;
    // SAFETY: kill(2) on the child this test spawned and has not reaped, or on the
    // process group it leads (its own processes only).
    assert_eq!(
        unsafe { libc::kill(if group { -pid } else { pid }, sig) },
        0
    );
    let code = child.wait().unwrap().code();
    let run = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_dir())
        .expect("no run directory");
    (code, run)
}

/// The checks of an interrupted run; the revolutions flown and in the bag.
fn check_outputs(run: &Path) -> (u64, u64) {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted", "{}", run.display());
    let revs = s["revolutions"].as_u64().unwrap();
    assert!(
        (1..150).contains(&revs),
        "{revs} revolutions: not interrupted mid-run"
    );
    assert!(run.join("metadata.yaml").exists(), "bag not finished");
    let info = acf_bag::info(run).unwrap();
    assert!(
        info.truncated.is_empty(),
        "MCAP without footer: {:?}",
        info.truncated
    );
    // Every revolution flown has its HubHarmonics in the bag (the last may be cut
    // short), and the RevolutionSamples the recorder kept are all there.
    let (per_rev, samples) = common::bag_revolutions(run);
    assert!(
        per_rev >= revs.saturating_sub(1) && samples > 0,
        "{per_rev} HubHarmonics and {samples} RevolutionSamples of {revs} revolutions"
    );
    (revs, per_rev)
}

fn record(case: &str, (revs, in_bag): (u64, u64)) {
    common::fault_case(
        "faults survived",
        case,
        &[
            ("revolutions_flown", revs),
            ("revolutions_in_bag", in_bag),
            ("data_lost", revs.saturating_sub(in_bag)),
        ],
    );
}

#[test]
fn sigint_in_one_process_finishes_the_outputs() {
    let (code, run) = interrupted_run(
        "interrupt_inprocess",
        &["--in-process"],
        libc::SIGINT,
        Duration::from_secs(3),
    );
    assert_eq!(code, Some(130));
    record(
        "SIGINT in one process: status interrupted, exit 130, bag finished",
        check_outputs(&run),
    );
}

#[test]
fn sigterm_to_the_dds_launcher_is_forwarded() {
    let (code, run) = interrupted_run("interrupt_dds", &[], libc::SIGTERM, Duration::from_secs(6));
    assert_eq!(code, Some(130));
    let figures = check_outputs(&run);
    // The nodes ran, and are gone: no process still has one of the run's node logs
    // open as its output (each node's stdout is its log in the run directory).
    let logs: Vec<PathBuf> = ["rotor_sim", "hub_analyzer", "acf_controller"]
        .iter()
        .map(|n| run.join(format!("{n}.log")).canonicalize().unwrap())
        .collect();
    for l in &logs {
        let text = std::fs::read_to_string(l).unwrap();
        assert!(
            text.contains("acf: DDS participant"),
            "{} never started",
            l.display()
        );
    }
    std::thread::sleep(Duration::from_millis(500));
    for p in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(fds) = std::fs::read_dir(p.path().join("fd")) else {
            continue;
        };
        for fd in fds.flatten() {
            if let Ok(target) = std::fs::read_link(fd.path()) {
                assert!(
                    !logs.contains(&target),
                    "process {} still writes {}",
                    p.file_name().to_string_lossy(),
                    target.display()
                );
            }
        }
    }
    record(
        "SIGTERM to the DDS launcher: forwarded, nodes stopped, status interrupted, bag finished",
        figures,
    );
}

/// Ctrl-C at a terminal: SIGINT to the run's whole process group, the launchers and the
/// nodes at once (it used to leave no summary and no metadata.yaml). The run still ends
/// `interrupted`, exit 130, with its bag finished.
#[test]
fn ctrl_c_to_the_process_group_of_a_dds_run() {
    let (code, run) = signalled_run(
        "interrupt_dds_group",
        &[],
        libc::SIGINT,
        Duration::from_secs(6),
        true,
    );
    assert_eq!(code, Some(130));
    record(
        "Ctrl-C to the process group of a DDS run (launchers and nodes): status interrupted, bag finished",
        check_outputs(&run),
    );
}

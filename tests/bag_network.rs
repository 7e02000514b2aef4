//! `acf bag play` and `acf bag record` open DDS sockets only where no packet can leave
//! the machine unless told otherwise; `acf bag record` says what it waits for and
//! finishes its bag on Ctrl-C; `acf netns` runs a command in a private namespace.
//!
//! A network that "reaches other machines" is made here without reaching any: a veth
//! pair inside a private namespace (both ends in it), an interface beyond loopback
//! that carries nothing out.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

const ACF: &str = env!("CARGO_BIN_EXE_acf");

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bag_network-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `acf ARGS` in a private namespace that has a veth pair besides loopback.
fn with_veth(args: &[&str]) -> std::process::Output {
    let mut script = String::from("ip link add v0 type veth peer name v1 && exec \"$0\"");
    for i in 1..=args.len() {
        script.push_str(&format!(" \"${i}\""));
    }
    Command::new("unshare")
        .args(["-rn", "sh", "-c", &script, ACF])
        .args(args)
        .output()
        .unwrap()
}

/// Beside an interface other than loopback, play and record refuse with exit 2, name
/// the interfaces and the way out, and create nothing; `--host-network` lets them on
/// (play then fails on the missing bag, before any socket).
#[test]
fn play_and_record_refuse_a_network_beyond_loopback() {
    let d = out_dir("refuse");
    let missing = d.join("no-such-bag");
    let o = with_veth(&["bag", "play", missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("v0") && err.contains("v1") && err.contains("--host-network"),
        "{err}"
    );
    let rec = d.join("rec");
    let o = with_veth(&["bag", "record", rec.to_str().unwrap(), "--max", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("acf bag record") && err.contains("--host-network"),
        "{err}"
    );
    assert!(!rec.exists(), "a refused record created {}", rec.display());
    let o = with_veth(&["bag", "play", missing.to_str().unwrap(), "--host-network"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no-such-bag") && !err.contains("--host-network"),
        "{err}"
    );
}

/// `acf netns -- acf bag record DIR` with nothing publishing: it names the topics it
/// records, says after 5 s that nothing has come, and on SIGINT (passed on by `acf
/// netns`) finishes a bag every reader opens, exit 130.
#[test]
fn record_says_what_it_waits_for_and_finishes_on_sigint() {
    let d = out_dir("sigint");
    let rec = d.join("rec");
    let mut child = Command::new(ACF)
        .args(["netns", "--", ACF, "bag", "record"])
        .arg(&rec)
        .args(["--idle", "3", "--max", "120"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(6500));
    // SAFETY: kill(2) on the child this test spawned and has not reaped.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    let t0 = std::time::Instant::now();
    let o = loop {
        if child.try_wait().unwrap().is_some() {
            break child.wait_with_output().unwrap();
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("acf bag record did not stop within 20 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(130), "{err}{out}");
    assert!(
        err.contains("recording 10 (")
            && err.contains("/rotor/revolution")
            && err.contains("/rosout"),
        "{err}"
    );
    assert!(err.contains("nothing yet after 5 s"), "{err}");
    assert!(out.contains("interrupted; 0 messages"), "{out}");
    assert!(
        rec.join("metadata.yaml").exists(),
        "no metadata.yaml in {}",
        rec.display()
    );
    let info = Command::new(ACF)
        .args(["bag", "info"])
        .arg(&rec)
        .output()
        .unwrap();
    assert!(
        info.status.success(),
        "acf bag info of the interrupted recording: {}",
        String::from_utf8_lossy(&info.stderr)
    );
}

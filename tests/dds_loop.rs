//! The loop over real DDS (child processes in a private network namespace, README
//! "Network namespace"): the same result as in one process, bit for bit; a bag the ordinary
//! readers open; a missing controller stops the run and keeps the bag; commands and
//! harmonics from a foreign node are ignored without changing the result; bad
//! parameters stop a node with key and line.
//!
//! The scenarios share one test so they never run at the same time (one kills
//! acf_controller by name).

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const ACF: &str = env!("CARGO_BIN_EXE_acf");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn params() -> String {
    format!("{ROOT}/params/mu030_qs_uniform.yaml")
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(ROOT).join("target").join("test-bags").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn only_run_dir(out: &Path) -> PathBuf {
    let dirs: Vec<PathBuf> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    assert_eq!(
        dirs.len(),
        1,
        "one run directory expected in {}",
        out.display()
    );
    dirs[0].clone()
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn without_wall_time(mut v: Value) -> Value {
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

fn python_check(bag: &Path, revolutions: u64) {
    common::python_bag_check(bag, "/rotor/revolution", revolutions);
}

#[test]
fn dds_loop_scenarios() {
    for n in ["rotor_sim", "hub_analyzer", "acf_controller"] {
        assert!(
            Path::new(ACF).with_file_name(n).exists(),
            "{n} not built beside acf: run `cargo build --release --workspace` (cargo test --workspace builds it)"
        );
    }

    // 1. Over DDS and in one process: identical summaries; the bag opens in rosbags'
    //    AnyReader and mcap-ros2-support, every topic decodes, one RevolutionSamples
    //    per revolution.
    let d_dds = out_dir("dds");
    let st = Command::new(ACF)
        .args(["run", &params(), "--quiet", "--out-dir"])
        .arg(&d_dds)
        .status()
        .unwrap();
    assert!(st.success(), "acf run over DDS failed");
    let d_in = out_dir("inprocess");
    let st = Command::new(ACF)
        .args(["run", &params(), "--in-process", "--quiet", "--out-dir"])
        .arg(&d_in)
        .status()
        .unwrap();
    assert!(st.success(), "acf run --in-process failed");
    let (run_dds, run_in) = (only_run_dir(&d_dds), only_run_dir(&d_in));
    let (s_dds, s_in) = (
        without_wall_time(summary(&run_dds)),
        without_wall_time(summary(&run_in)),
    );
    assert_eq!(s_dds, s_in, "DDS and in-process summaries differ");
    let revs = s_dds["revolutions"].as_u64().unwrap();
    assert!(revs > 20);
    // Every revolution's HubHarmonics, and the RevolutionSamples the recorder kept
    // (acf::recording): every 10th, the controller's phase changes and the last.
    let (harmonics, samples) = common::bag_revolutions(&run_dds);
    assert_eq!(harmonics, revs, "a HubHarmonics per revolution");
    assert!(
        (revs / 10..revs / 2).contains(&samples),
        "{samples} RevolutionSamples of {revs} revolutions"
    );
    python_check(&run_dds, samples);

    // 1b. Stopped by run.max_revolutions before the controller finished: exit 1 and the
    //     same status over DDS as in one process (over DDS rotor_sim ends cleanly at the
    //     cap, and the run used to say "ok" with exit 0).
    //     And a controller that held because convergence.max_steps ran out (1 step
    //     here) is not "ok" either: exit 1, the same status both ways.
    //     And rotor_sim refuses a command beyond the limits the loop declared to it (here
    //     5 deg, while the controller flies up to 20): the run stops at the first control
    //     step, naming the refused command, the same way both ways.
    for (flags, expect) in [
        (
            &["rotor_sim:run.max_revolutions:=12"][..],
            "stopped after run.max_revolutions = 12",
        ),
        (
            &["acf_controller:convergence.max_steps:=1"][..],
            "the controller held after convergence.max_steps = 1 steps without converging",
        ),
        (
            // Hub loads buried in noise (1.0 W): the controller runs out of steps.
            &["rotor_sim:measurement.hub_noise:=1.0"][..],
            "the controller held after convergence.max_steps = 10 steps without converging",
        ),
        (
            &[
                "rotor_sim:lockstep.delta_max_deg:=5",
                "rotor_sim:lockstep.timeout_s:=3",
            ][..],
            "no acceptable FlapCommand for revolution 120 on /acf/flap_command within 3 s \
             (the last one was refused: peak flap angle 15.551 deg exceeds the controller's \
             declared limit 5.000 deg)",
        ),
    ] {
        let flag = flags.join(" ");
        let mut stopped = Vec::new();
        for (name, in_process) in [("cap-dds", false), ("cap-inprocess", true)] {
            let d = out_dir(name);
            let mut cmd = Command::new(ACF);
            cmd.args(["run", &params(), "--quiet"]);
            for f in flags {
                cmd.args(["-p", f]);
            }
            if in_process {
                cmd.arg("--in-process");
            }
            let st = cmd.arg("--out-dir").arg(&d).status().unwrap();
            assert_eq!(st.code(), Some(1), "{name} {flag}: exit {st}");
            let s = summary(&only_run_dir(&d));
            let status = s["status"].as_str().unwrap().to_string();
            assert!(status.starts_with(expect), "{name}: {status}");
            let beyond = s["refused"]["commands_beyond_declared_limits"].as_u64();
            let want = u64::from(flag.contains("delta_max_deg"));
            assert_eq!(
                beyond,
                Some(want),
                "{name}: commands beyond the declared limits"
            );
            stopped.push(status);
        }
        assert_eq!(
            stopped[0], stopped[1],
            "DDS and in-process stop differently"
        );
        common::fault_case(
            "honest exit status",
            &format!("-p {flag}: exit 1, the same status over DDS and in one process"),
            &[("runs", 2)],
        );
    }

    // 2. A foreign node answers every revolution before the controller can: malformed
    //    commands, a valid 0.9 rad command, a `hold`, and forged HubHarmonics
    //    (revolution 1e12, loads x3). None is taken (acf_ros::trust: each node takes
    //    its input from the participant acf run started for it), each is counted in
    //    the summary, and the loop ends at the in-process result.
    let d_fault = out_dir("fault");
    let script = format!(
        "{} && export ACF_PRIVATE_NETNS=1 && ( '{ACF}' fault --seconds 60 >/dev/null 2>&1 & ) && exec '{ACF}' run '{}' --quiet --out-dir '{}'",
        acf_ros::netns::SETUP,
        params(),
        d_fault.display()
    );
    let st = Command::new("unshare")
        .args(["-rn", "sh", "-c", &script])
        .status()
        .unwrap();
    assert!(st.success(), "run with the fault injector failed");
    let run_fault = only_run_dir(&d_fault);
    let mut s_fault = without_wall_time(summary(&run_fault));
    let refused = s_fault.as_object_mut().unwrap().remove("refused").unwrap();
    let mut s_ref = s_in.clone();
    s_ref.as_object_mut().unwrap().remove("refused");
    assert_eq!(s_fault, s_ref, "the foreign messages changed the result");
    for topic in ["/acf/flap_command", "/rotor/hub_harmonics"] {
        let n = refused["foreign_messages"][topic].as_u64().unwrap_or(0);
        assert!(n > 0, "no foreign {topic} counted: {refused}");
    }
    for (node, topic) in [
        ("rotor_sim", "/acf/flap_command"),
        ("acf_controller", "/rotor/hub_harmonics"),
    ] {
        let log = std::fs::read_to_string(run_fault.join(format!("{node}.log"))).unwrap();
        assert!(
            log.contains(&format!(
                "ignoring messages on {topic} from DDS participant"
            )),
            "{node} did not log the foreign participant:\n{log}"
        );
    }
    let n = refused["foreign_total"].as_u64().unwrap_or(0);
    common::fault_case(
        "rogue inputs",
        "unsecured loop: a foreign node's 0.9 rad command, hold, malformed commands and forged HubHarmonics",
        &[("rogue_tried", n), ("rogue_refused", n), ("result_changed", 0)],
    );

    // 2b. Two runs on one DDS domain at once (one namespace): each loop takes only its
    //     own nodes' messages, so both end at the in-process result; each counts the
    //     other's messages as foreign.
    let d_two = [out_dir("two_a"), out_dir("two_b")];
    let script = format!(
        "{} && export ACF_PRIVATE_NETNS=1 && ( '{ACF}' run '{p}' --quiet --out-dir '{}' & a=$!; '{ACF}' run '{p}' --quiet --out-dir '{}'; b=$?; wait $a; a=$?; [ $a -eq 0 ] && [ $b -eq 0 ] )",
        acf_ros::netns::SETUP,
        d_two[0].display(),
        d_two[1].display(),
        p = params(),
    );
    let st = Command::new("unshare")
        .args(["-rn", "sh", "-c", &script])
        .status()
        .unwrap();
    assert!(st.success(), "two runs on one domain: a run failed");
    let mut foreign_seen = 0;
    for d in &d_two {
        let mut s = without_wall_time(summary(&only_run_dir(d)));
        let refused = s.as_object_mut().unwrap().remove("refused").unwrap();
        foreign_seen += refused["foreign_total"].as_u64().unwrap();
        assert_eq!(
            s, s_ref,
            "a run beside another on its domain changed its result"
        );
    }
    assert!(foreign_seen > 0, "the two runs never heard each other");
    common::fault_case(
        "rogue inputs",
        "two runs on one DDS domain: each takes only its own nodes' messages",
        &[
            ("rogue_tried", foreign_seen),
            ("rogue_refused", foreign_seen),
            ("result_changed", 0),
        ],
    );

    // 2c. The secure loop (acf run --secure, DDS Security with the keystore's enclaves)
    //     beside three rogue peers: one without certificates, one with a controller's
    //     certificate of another keystore (another CA), and one with a valid /acf/observer certificate
    //     of the loop's own keystore. The first two cannot join: they hear no
    //     revolution and what they send blind (for each revolution number in turn the
    //     six commands of acf fault and two HubHarmonics) reaches nobody, not even the
    //     recorder. The observer
    //     hears the loop but DDS Security refuses it the writers of acf/flap_command and
    //     rotor/hub_harmonics. The loop ends at the in-process result.
    let d_sec = out_dir("secure");
    let (ks, ks_other) = (d_sec.join("keystore"), d_sec.join("keystore_other"));
    for k in [&ks, &ks_other] {
        let st = Command::new(ACF)
            .args(["keystore", "create"])
            .arg(k)
            .stdout(Stdio::null())
            .status()
            .unwrap();
        assert!(st.success(), "acf keystore create {}", k.display());
    }
    let runs = d_sec.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    let secured = |ks: &Path| {
        format!(
            "ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE='{}'",
            ks.display()
        )
    };
    let script = format!(
        "{} && export ACF_PRIVATE_NETNS=1 || exit 1; \
         '{ACF}' fault --seconds 14 > '{d}/unauthenticated.txt' 2>&1 & p1=$!; \
         {other} '{ACF}' fault --enclave /acf/acf_controller --seconds 14 > '{d}/other_ca.txt' 2>&1 & p2=$!; \
         {own} '{ACF}' fault --enclave /acf/observer --seconds 14 > '{d}/observer.txt' 2>&1 & p3=$!; \
         '{ACF}' run '{p}' --secure --keystore '{k}' --quiet --out-dir '{r}'; rc=$?; \
         wait $p1 $p2 $p3; exit $rc",
        acf_ros::netns::SETUP,
        d = d_sec.display(),
        other = secured(&ks_other),
        own = secured(&ks),
        p = params(),
        k = ks.display(),
        r = runs.display(),
    );
    let st = Command::new("unshare")
        .args(["-rn", "sh", "-c", &script])
        .status()
        .unwrap();
    assert!(st.success(), "the secure run beside the rogue peers failed");
    let mut s_sec = without_wall_time(summary(&only_run_dir(&runs)));
    let obj = s_sec.as_object_mut().unwrap();
    let refused = obj.remove("refused").unwrap();
    assert_eq!(obj.remove("dds_security").unwrap()["enabled"], true);
    let mut s_ref_sec = s_ref.clone();
    s_ref_sec.as_object_mut().unwrap().remove("dds_security");
    assert_eq!(s_sec, s_ref_sec, "the secure loop's result differs");
    assert_eq!(
        refused["foreign_total"], 0,
        "a rogue peer's message reached the secure loop's recorder: {refused}"
    );
    let report = |name: &str| std::fs::read_to_string(d_sec.join(name)).unwrap();
    let heard_sent = |text: &str| -> (u64, u64) {
        let line = text
            .lines()
            .find(|l| l.starts_with("acf fault: heard"))
            .unwrap_or_else(|| panic!("no report from acf fault:\n{text}"));
        let nums: Vec<u64> = line
            .split_whitespace()
            .filter_map(|w| w.trim_start_matches('(').parse().ok())
            .collect();
        (nums[0], nums[1])
    };
    let mut blind = Vec::new();
    for name in ["unauthenticated.txt", "other_ca.txt"] {
        let (heard, sent) = heard_sent(&report(name));
        blind.push(sent);
        assert_eq!(
            heard, 0,
            "{name}: a peer outside the keystore heard the loop"
        );
        assert!(
            sent > 1000,
            "{name}: too few blind commands ({sent}) to test anything"
        );
    }
    // The observer hearing the loop also shows that all four share one namespace.
    let obs = report("observer.txt");
    let (heard, sent) = heard_sent(&obs);
    assert!(heard > 20, "the observer heard {heard} revolutions:\n{obs}");
    assert_eq!(sent, 0, "the observer could publish:\n{obs}");
    for t in ["/acf/flap_command", "/rotor/hub_harmonics"] {
        assert!(
            obs.contains(&format!("writer refused: {t}"))
                && obs.contains("not allowed by security"),
            "the observer was not refused {t}:\n{obs}"
        );
    }
    for (case, n) in [
        (
            "secured loop: a peer without certificates, blind rogue commands, holds and HubHarmonics",
            blind[0],
        ),
        (
            "secured loop: a controller certificate of another CA, blind commands and HubHarmonics",
            blind[1],
        ),
        (
            "secured loop: the keystore's observer asks for the command and harmonics writers",
            2,
        ),
    ] {
        common::fault_case(
            "rogue inputs",
            case,
            &[
                ("rogue_tried", n),
                ("rogue_refused", n),
                ("result_changed", 0),
            ],
        );
    }

    // 3. Killing acf_controller mid-run stops the run at once with a message naming the
    //    node and the signal (it used to wait for rotor_sim's lockstep timeout, which
    //    blamed a missing command), and the bag up to that point is readable.
    let d_kill = out_dir("kill");
    let child = Command::new(ACF)
        .args([
            "run",
            &params(),
            "--quiet",
            "-p",
            "rotor_sim:lockstep.timeout_s:=3.0",
            // Paced at real time (about 22 s for the case), so the kill lands mid-run
            // however fast the machine integrates.
            "-p",
            "rotor_sim:run.realtime:=true",
            "--out-dir",
        ])
        .arg(&d_kill)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let exe = Path::new(ACF).with_file_name("acf_controller");
    // This run's own acf_controller: a descendant of the child we started (through the
    // namespace re-execution), found by PID, so no other run's node is touched.
    let ours = || descendant_running(child.id(), &exe);
    while ours().is_none() && t0.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    // A few revolutions into the loop, so that the bag has some before the kill.
    std::thread::sleep(Duration::from_secs(2));
    let pid = ours().expect("acf_controller was not running to be killed");
    let k = Command::new("kill").arg(pid.to_string()).status().unwrap();
    assert!(k.success(), "kill {pid} failed");
    let out = child.wait_with_output().unwrap();
    assert!(t0.elapsed() < Duration::from_secs(60));
    assert!(
        !out.status.success(),
        "the run should fail without its controller"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("acf_controller was killed by signal 15 during the run"),
        "stderr does not name the killed node:\n{err}"
    );
    let run_kill = only_run_dir(&d_kill);
    assert_eq!(
        summary(&run_kill)["status"]
            .as_str()
            .map(|s| s.starts_with("acf_controller was killed")),
        Some(true),
        "summary status does not name the killed node"
    );
    let (n, samples) = common::bag_revolutions(&run_kill);
    assert!(n > 0 && samples > 0, "no revolutions in the bag");
    python_check(&run_kill, samples);
    let flown = summary(&run_kill)["revolutions"].as_u64().unwrap();
    common::fault_case(
        "faults survived",
        "acf_controller killed mid-run: the run stops at once naming it, bag and summary kept",
        &[
            ("revolutions_flown", flown),
            ("revolutions_in_bag", n),
            ("data_lost", flown.saturating_sub(n)),
        ],
    );

    // 3b. kill -9 of the launcher that started the nodes (the one inside the namespace)
    //     takes its nodes with it (parent-death signal): none is left running.
    let d_orphan = out_dir("orphan");
    let mut child = Command::new(ACF)
        .args([
            "run",
            &params(),
            "--quiet",
            "-p",
            "rotor_sim:run.realtime:=true",
        ])
        .arg("--out-dir")
        .arg(&d_orphan)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let node_pids = || {
        ["hub_analyzer", "acf_controller", "rotor_sim"]
            .map(|n| descendant_running(child.id(), &Path::new(ACF).with_file_name(n)))
    };
    while node_pids().iter().any(Option::is_none) && t0.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let nodes: Vec<u32> = node_pids()
        .iter()
        .map(|p| p.expect("node not started"))
        .collect();
    let inner = descendant_running(child.id(), Path::new(ACF)).expect("inner acf run");
    let k = Command::new("kill")
        .args(["-9", &inner.to_string()])
        .status()
        .unwrap();
    assert!(k.success(), "kill -9 {inner} failed");
    let alive = |pid: u32| {
        std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .map(|s| {
                !s.rsplit(')')
                    .next()
                    .unwrap_or("")
                    .trim_start()
                    .starts_with('Z')
            })
            .unwrap_or(false)
    };
    let t1 = Instant::now();
    while nodes.iter().any(|&p| alive(p)) && t1.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let left: Vec<u32> = nodes.iter().copied().filter(|&p| alive(p)).collect();
    for &p in &left {
        let _ = Command::new("kill").args(["-9", &p.to_string()]).status();
    }
    let _ = child.wait();
    assert!(left.is_empty(), "nodes {left:?} outlived their launcher");
    common::fault_case(
        "faults survived",
        "kill -9 of the launcher: its three nodes die with it (parent-death signal)",
        &[("nodes_left", 0)],
    );

    // 5. Playing the DDS bag's RevolutionSamples while the analyser runs, and recording:
    //    the new recording's harmonics equal the original bag's of the same
    //    revolutions, bit for bit.
    let d_play = out_dir("replay");
    let replay = d_play.join("bag");
    // The recorder runs in the foreground and stops 3 s after the last message; the
    // player waits for both the analyser and the recorder to subscribe.
    let script = format!(
        "{} && export ACF_PRIVATE_NETNS=1 && {{ '{}' --ros-args --params-file '{}' >/dev/null 2>&1 & A=$!; }} && \
         {{ '{ACF}' bag play '{}' --rate 20 --topics /rotor/revolution --wait-subscribers 2 > '{}/play.log' 2>&1 & P=$!; }} && \
         '{ACF}' bag record '{}' --idle 3 --max 120; rc=$?; wait $P; kill $A; exit $rc",
        acf_ros::netns::SETUP,
        Path::new(ACF).with_file_name("hub_analyzer").display(),
        params(),
        run_dds.display(),
        d_play.display(),
        replay.display()
    );
    let st = Command::new("unshare")
        .args(["-rn", "sh", "-c", &script])
        .status()
        .unwrap();
    assert!(st.success(), "replay failed");
    let orig = acf::report::read_bag(&run_dds).unwrap();
    let again = acf::report::read_bag(&replay).unwrap();
    // The bag keeps the RevolutionSamples of some revolutions (acf::recording): each
    // one replayed gives that revolution's recorded harmonics again.
    assert_eq!(
        again.harmonics.len(),
        orig.samples.len(),
        "replayed harmonics count"
    );
    assert!(
        again
            .harmonics
            .iter()
            .all(|(k, h)| orig.harmonics.get(k) == Some(h)),
        "replayed harmonics differ from the original bag"
    );
    let o = Command::new(ACF)
        .args(["report"])
        .arg(&run_dds)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "acf report: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in [
        "hub_loads",
        "flap_deflection",
        "root_vertical_shear",
        "flap_power",
        "vibration_index",
        "trim_history",
    ] {
        for ext in ["svg", "png"] {
            assert!(
                run_dds.join("report").join(format!("{f}.{ext}")).exists(),
                "{f}.{ext} missing"
            );
        }
    }

    // 4. A node given a bad params file or an unknown -p key exits non-zero naming the
    //    key and the line.
    let rs = Path::new(ACF).with_file_name("rotor_sim");
    let bad = format!("{ROOT}/tests/malformed/unknown_parameter.yaml");
    let o = Command::new(&rs)
        .args(["--ros-args", "--params-file", &bad])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("rotor.lock_numbr") && e.contains("unknown_parameter.yaml:7:"),
        "{e}"
    );
    let o = Command::new(&rs)
        .args(["--ros-args", "-p", "rotor.bladez:=3"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("rotor.bladez") && e.contains("rotor.blades"),
        "{e}"
    );
}

/// The PID of a running descendant of process `root` whose executable is `exe`, from
/// /proc (parent links in `stat`, the command in `cmdline`).
fn descendant_running(root: u32, exe: &Path) -> Option<u32> {
    let mut parent = std::collections::HashMap::new();
    for e in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        // pid (comm) state ppid ...: comm may hold spaces, so split after its ')'.
        let ppid = stat
            .rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().nth(1))
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(ppid) = ppid {
            parent.insert(pid, ppid);
        }
    }
    let descends = |mut p: u32| {
        while let Some(&q) = parent.get(&p) {
            if q == root {
                return true;
            }
            if q <= 1 {
                return false;
            }
            p = q;
        }
        false
    };
    parent.keys().copied().find(|&pid| {
        let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
        let first = cmd.split(|b| *b == 0).next().unwrap_or_default();
        Path::new(std::str::from_utf8(first).unwrap_or("")) == exe && descends(pid)
    })
}

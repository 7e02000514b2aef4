//! `acf bag play` and `acf bag record`: a bag republished onto the same topics with its
//! recorded timing (or faster), so the analyser, a controller or any ROS 2 tool sees
//! it as live; and a standalone recorder for what is on the topics.

use crate::bag::{absolute, add_topics, ROSOUT};
use crate::dds::{Accept, Recorder};
use acf_bag::{from_cdr, read_messages, BagWriter};
use acf_msgs::std_types::{Clock, WrenchStamped};
use acf_msgs::{
    ControllerStatus, FlapCommand, HubHarmonics, RevolutionSamples, RotorState, TrimState,
};
use acf_ros::ros2_client::{Node, NodeName, NodeOptions, Publisher};
use acf_ros::topics::{TopicSpec, ALL};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

fn publisher<T: Serialize>(node: &mut Node, s: &TopicSpec) -> Result<Publisher<T>, String> {
    acf_ros::node::publisher(node, &absolute(s), s)
}

fn send<T: Serialize + DeserializeOwned + std::fmt::Debug>(
    p: &Publisher<T>,
    cdr: &[u8],
    topic: &str,
) -> Result<(), String> {
    let m: T = from_cdr(cdr).map_err(|e| format!("undecodable message on {topic}: {e}"))?;
    p.publish(m)
        .map_err(|e| format!("cannot publish on {topic}: {e:?}"))
}

/// Play `bag`: `rate` times real (sim) time, 0 for as fast as possible; `topics` empty
/// for all; first wait (up to 10 s) for `subscribers` subscribers on every played
/// reliable topic. Returns the messages sent.
pub fn play(bag: &Path, rate: f64, topics: &[String], subscribers: usize) -> Result<u64, String> {
    let msgs = read_messages(bag).map_err(|e| format!("{}: {e}", bag.display()))?;
    let ctx = acf_ros::node::context()?;
    let mut node = ctx
        .new_node(
            NodeName::new("/", "acf_player").map_err(|e| format!("{e:?}"))?,
            NodeOptions::new(),
        )
        .map_err(|e| format!("cannot create the player node: {e:?}"))?;
    let wanted = |s: &TopicSpec| topics.is_empty() || topics.iter().any(|t| *t == absolute(s));
    let find = |n: &str| {
        ALL.iter()
            .find(|s| s.name == n)
            .copied()
            .ok_or(format!("no topic {n}"))
    };
    let p_rev = publisher::<RevolutionSamples>(&mut node, &find("rotor/revolution")?)?;
    let p_hh = publisher::<HubHarmonics>(&mut node, &find("rotor/hub_harmonics")?)?;
    let p_trim = publisher::<TrimState>(&mut node, &find("rotor/trim")?)?;
    let p_cmd = publisher::<FlapCommand>(&mut node, &find("acf/flap_command")?)?;
    let p_st = publisher::<ControllerStatus>(&mut node, &find("acf/status")?)?;
    let p_state = publisher::<RotorState>(&mut node, &find("rotor/state")?)?;
    let p_wr = publisher::<WrenchStamped>(&mut node, &find("rotor/hub_wrench")?)?;
    let p_clock = publisher::<Clock>(&mut node, &find("/clock")?)?;
    let spinner = node.spinner().map_err(|e| format!("{e:?}"))?;
    std::thread::spawn(move || {
        let _ = futures::executor::block_on(spinner.spin());
    });
    // Give subscribers of the played reliable topics a moment to match, so that the
    // first messages are not published into the void.
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(10) {
        let ready = ALL
            .iter()
            .filter(|s| s.reliable && wanted(s))
            .all(|s| match s.name {
                "rotor/revolution" => p_rev.get_subscription_count(&node) >= subscribers,
                "rotor/hub_harmonics" => p_hh.get_subscription_count(&node) >= subscribers,
                "rotor/trim" => p_trim.get_subscription_count(&node) >= subscribers,
                "acf/flap_command" => p_cmd.get_subscription_count(&node) >= subscribers,
                "acf/status" => p_st.get_subscription_count(&node) >= subscribers,
                _ => true,
            });
        if ready {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let start = Instant::now();
    let t_first = msgs.iter().map(|m| m.1).min().unwrap_or(0);
    let mut sent = 0;
    for (topic, t, cdr) in &msgs {
        if topic == ROSOUT {
            continue;
        }
        let Some(spec) = ALL.iter().find(|s| absolute(s) == *topic) else {
            continue;
        };
        if !wanted(spec) {
            continue;
        }
        if rate > 0.0 {
            let due = start + Duration::from_secs_f64((t - t_first) as f64 * 1e-9 / rate);
            if let Some(d) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(d);
            }
        }
        match spec.name {
            "rotor/revolution" => send(&p_rev, cdr, topic)?,
            "rotor/hub_harmonics" => send(&p_hh, cdr, topic)?,
            "rotor/trim" => send(&p_trim, cdr, topic)?,
            "acf/flap_command" => send(&p_cmd, cdr, topic)?,
            "acf/status" => send(&p_st, cdr, topic)?,
            "rotor/state" => send(&p_state, cdr, topic)?,
            "rotor/hub_wrench" => send(&p_wr, cdr, topic)?,
            "/clock" => send(&p_clock, cdr, topic)?,
            _ => continue,
        }
        sent += 1;
    }
    // Reliable delivery of the tail before the participant goes away.
    std::thread::sleep(Duration::from_millis(500));
    Ok(sent)
}

/// How long `record` waits silently before it says nothing has come.
const NOTHING_YET: Duration = Duration::from_secs(5);

/// Record every topic of the contract (and /rosout) into a new bag in `dir` until
/// `idle_s` seconds pass without a message (after the first), `max_s` in all, or
/// SIGINT/SIGTERM (when caught); the messages recorded.
pub fn record(dir: &Path, idle_s: f64, max_s: f64) -> Result<u64, String> {
    let mut w = BagWriter::create(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    add_topics(&mut w).map_err(|e| format!("{e}"))?;
    let rec = Recorder::start(w, 1.0, Accept::Everyone)?;
    let names: Vec<String> = ALL
        .iter()
        .map(absolute)
        .chain(std::iter::once(ROSOUT.to_string()))
        .collect();
    eprintln!(
        "acf bag record: recording {} ({}) into {}: until {idle_s} s after the last message, \
         {max_s} s at most, or Ctrl-C",
        names.len(),
        names.join(" "),
        dir.display()
    );
    let start = Instant::now();
    let mut last_count = 0;
    let mut last_change = Instant::now();
    let mut said_nothing = false;
    loop {
        std::thread::sleep(Duration::from_millis(50));
        let n = rec.shared.lock().map(|s| s.written).unwrap_or(0);
        if n != last_count {
            last_count = n;
            last_change = Instant::now();
        }
        if n == 0 && !said_nothing && start.elapsed() > NOTHING_YET {
            said_nothing = true;
            eprintln!(
                "acf bag record: nothing yet after {} s: is the loop running in this network \
                 namespace, on this ROS_DOMAIN_ID? Still waiting",
                NOTHING_YET.as_secs()
            );
        }
        if (n > 0 && last_change.elapsed().as_secs_f64() > idle_s)
            || start.elapsed().as_secs_f64() > max_s
            || crate::interrupt::received().is_some()
        {
            break;
        }
    }
    let shared = rec.shared.clone();
    if let Some(w) = rec.stop() {
        w.finish().map_err(|e| format!("bag not finished: {e}"))?;
    }
    let n = shared.lock().map(|s| s.written).unwrap_or(0);
    Ok(n)
}

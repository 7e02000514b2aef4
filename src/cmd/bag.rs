//! `acf bag info|play|record|repair`: bags inspected, replayed onto their topics,
//! recorded, and cut bags made whole.

use clap::Subcommand;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The `acf bag` subcommands.
#[derive(Subcommand)]
pub enum BagCmd {
    /// Topics, types, counts and duration, like `ros2 bag info`.
    Info { bag: PathBuf },
    /// Republish a bag onto its topics with the recorded (sim) timing.
    Play {
        bag: PathBuf,
        /// Times real time, from 0.001 to 1000; 0 for as fast as possible.
        #[arg(long, default_value_t = 1.0, value_parser = parse_rate, allow_negative_numbers = true)]
        rate: f64,
        /// Only these topics (absolute names, e.g. /rotor/revolution).
        #[arg(long, num_args = 1..)]
        topics: Vec<String>,
        /// Wait for this many subscribers on each played reliable topic first.
        #[arg(long, default_value_t = 1)]
        wait_subscribers: usize,
        /// Publish on a network that reaches other machines (refused by default: run
        /// where the loop runs, inside its private namespace, e.g. `acf netns -- ...`).
        #[arg(long)]
        host_network: bool,
    },
    /// Copy a bag whose writer died (no footer, no metadata.yaml) into a complete one
    /// that every reader opens: every message up to where it was cut.
    Repair {
        bag: PathBuf,
        /// The new bag's directory (default: BAG-repaired).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Record topics into a new bag until they go quiet: the loop's topics and /rosout,
    /// the TOPICs named, or with -a every topic of a type acf reads.
    Record {
        dir: PathBuf,
        /// Only these topics (absolute names, in any namespace: /rig2/rotor/revolution).
        #[arg(conflicts_with = "all")]
        topics: Vec<String>,
        /// Every topic on the graph of a type acf reads, as it appears.
        #[arg(short = 'a', long)]
        all: bool,
        /// Stop this many seconds after the last message.
        #[arg(long, default_value_t = 3.0)]
        idle: f64,
        /// Stop after this many seconds in all.
        #[arg(long, default_value_t = 3600.0)]
        max: f64,
        /// Listen on a network that reaches other machines (refused by default, as for
        /// `acf bag play`).
        #[arg(long)]
        host_network: bool,
    },
}

/// `--rate`: 0 (as fast as possible) or 0.001 to 1000 times real time. Outside that the
/// waits between messages overflow (1e-30) or mean nothing (NaN, negative).
fn parse_rate(s: &str) -> Result<f64, String> {
    let r: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if r == 0.0 || (1e-3..=1e3).contains(&r) {
        Ok(r)
    } else {
        Err(format!(
            "{s} is outside 0.001 to 1000 (or 0 for as fast as possible)"
        ))
    }
}

/// Run one `acf bag` subcommand.
pub fn run(cmd: BagCmd) -> ExitCode {
    match cmd {
        BagCmd::Info { bag } => info(&bag),
        BagCmd::Play {
            bag,
            rate,
            topics,
            wait_subscribers,
            host_network,
        } => match private_network("acf bag play", host_network) {
            Ok(()) => play(&bag, rate, &topics, wait_subscribers),
            Err(code) => code,
        },
        BagCmd::Record {
            dir,
            topics,
            all,
            idle,
            max,
            host_network,
        } => match private_network("acf bag record", host_network) {
            Ok(()) => {
                let sel = if all {
                    acf::bag_record::Selection::All
                } else if topics.is_empty() {
                    acf::bag_record::Selection::Loop
                } else {
                    acf::bag_record::Selection::Named(topics)
                };
                record(&dir, &sel, idle, max)
            }
            Err(code) => code,
        },
        BagCmd::Repair { bag, out } => repair(&bag, out),
    }
}

/// `acf bag repair`: the cut bag copied whole into OUT (default BAG-repaired).
fn repair(bag: &Path, out: Option<PathBuf>) -> ExitCode {
    let out = out.unwrap_or_else(|| {
        let mut name = bag
            .file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_else(|| "bag".into());
        name.push("-repaired");
        bag.with_file_name(name)
    });
    match acf_bag::repair(bag, &out) {
        Ok(r) => {
            for (f, fault) in &r.cut {
                println!("cut:      {} {fault}", f.display());
            }
            if r.cut.is_empty() {
                println!("complete: every file had its footer; copied as it was");
            }
            println!("copied:   {} messages", r.messages);
            println!("bag:      {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf bag repair: {}: {e}", bag.display());
            ExitCode::from(1)
        }
    }
}

/// The bag's files, size, sim-time span and topics, in `ros2 bag info`'s layout.
fn info(bag: &Path) -> ExitCode {
    match acf_bag::info(bag) {
        Ok(i) => {
            println!(
                "Files:            {}",
                i.files
                    .iter()
                    .map(|(p, _)| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            println!(
                "Bag size:         {:.1} MiB",
                i.files.iter().map(|f| f.1).sum::<u64>() as f64 / 1048576.0
            );
            println!("Storage id:       mcap");
            println!(
                "Duration:         {:.6} s (sim time)",
                (i.end_ns.saturating_sub(i.start_ns)) as f64 * 1e-9
            );
            println!("Start:            {:.6} s", i.start_ns as f64 * 1e-9);
            println!("End:              {:.6} s", i.end_ns as f64 * 1e-9);
            println!("Messages:         {}", i.messages);
            for (f, fault) in &i.truncated {
                println!(
                    "Truncated:        {} {fault}; read up to there",
                    f.display()
                );
            }
            println!("Topic information:");
            for (t, ty, n, _, _) in &i.topics {
                // rosbag2's columns, then the topic's serialized size (before zstd).
                let mib = i.topic_bytes.get(t).copied().unwrap_or(0) as f64 / 1048576.0;
                println!(
                    "  Topic: {t:<22} | Type: {ty:<32} | Count: {n:<6} | Serialization Format: cdr | Size: {mib:.2} MiB"
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf bag info: {e}");
            ExitCode::from(1)
        }
    }
}

/// Republish the bag; the count of messages played.
fn play(bag: &Path, rate: f64, topics: &[String], wait_subscribers: usize) -> ExitCode {
    match acf::play::play(bag, rate, topics, wait_subscribers) {
        Ok(r) => {
            let n: u64 = r.topics.iter().map(|t| t.1).sum();
            println!(
                "acf bag play: {n} messages on {} topics from {}",
                r.topics.len(),
                bag.display()
            );
            for (t, k) in &r.topics {
                println!("  {t:<28} {k}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf bag play: {e}");
            ExitCode::from(1)
        }
    }
}

/// Ok when DDS may open sockets here: a namespace with loopback only, or the host
/// network when asked for. Checked before any socket exists, so a refusal sends
/// nothing.
fn private_network(cmd: &str, host_network: bool) -> Result<(), ExitCode> {
    let beyond = acf_ros::netns::interfaces_beyond_loopback();
    if host_network || beyond.is_empty() {
        return Ok(());
    }
    eprintln!(
        "{cmd}: this network reaches other machines (interfaces {}), where DDS discovery \
         would multicast. Run it where the loop runs, inside its private namespace \
         (`acf netns -- sh -c '...'` runs a shell line in a fresh one; README, \"Network \
         namespace\"), or pass --host-network to use this network",
        beyond.join(", ")
    );
    Err(ExitCode::from(2))
}

/// Record until the topics go quiet (or SIGINT/SIGTERM); the count of messages
/// recorded. The bag is finished (footer, metadata.yaml) either way.
fn record(dir: &Path, sel: &acf::bag_record::Selection, idle: f64, max: f64) -> ExitCode {
    if let acf::bag_record::Selection::Named(v) = sel {
        if let Some(bad) = v.iter().find(|t| !t.starts_with('/')) {
            eprintln!("acf bag record: topic {bad:?} is not an absolute name (/rotor/revolution)");
            return ExitCode::from(2);
        }
    }
    acf::interrupt::catch();
    match acf::bag_record::record(dir, sel, idle, max) {
        Ok(n) if acf::interrupt::received().is_some() => {
            println!(
                "acf bag record: interrupted; {n} messages into {}, finished",
                dir.display()
            );
            ExitCode::from(acf::interrupt::EXIT_CODE)
        }
        Ok(n) => {
            println!("acf bag record: {n} messages into {}", dir.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("acf bag record: {e}");
            ExitCode::from(1)
        }
    }
}

//! `acf run PARAMS`: fly a flight case in this process or over DDS into a new run
//! directory, then write summary.json, print the table and draw the summary plots.

use super::{parse_overrides, reexec_in_netns};
use acf::case::{load_case, Case};
use acf::record::{MessageRecord, RevolutionRecord};
use acf::summary::{git_commit, summary_json, table, write_summary};
use acf_common::ParamValue;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Flags of `acf run`.
#[derive(Args)]
pub struct Flags {
    /// Params file (ROS 2 params-file YAML, one section per node).
    params: PathBuf,
    /// Close the loop with the three libraries in this process.
    #[arg(long)]
    in_process: bool,
    /// Directory under which the run directory is written.
    #[arg(long, default_value = "bags")]
    out_dir: PathBuf,
    /// Override a parameter: NODE:NAME:=VALUE (e.g. rotor_sim:flight.advance_ratio:=0.15).
    #[arg(short = 'p', long = "param")]
    params_override: Vec<String>,
    /// No progress display.
    #[arg(long)]
    quiet: bool,
    /// Over DDS, use the host network instead of a private network namespace
    /// (for a real ROS 2 network; tests and demos always use the namespace).
    #[arg(long)]
    no_netns: bool,
    /// Over DDS, secure the loop with DDS Security (SROS2-style): every participant
    /// authenticated by the keystore's CA, discovery and data encrypted, and each loop
    /// topic writable only by its own node's enclave. Peers without the keystore's
    /// certificates cannot join. Off by default, so that plain ROS 2 tools still see the
    /// loop.
    #[arg(long)]
    secure: bool,
    /// The keystore for --secure (`acf keystore create DIR`); without it, the run makes
    /// a new one of its own in a temporary directory and removes it at the end.
    #[arg(long, requires = "secure")]
    keystore: Option<PathBuf>,
    /// Keep in the bag the RevolutionSamples (every azimuth step) of every N-th
    /// revolution, besides those of the controller's baseline, of each revolution after
    /// which its phase or step changed, and of the last; 1 keeps every revolution. Every
    /// HubHarmonics, trim state, command and status is always kept.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    record_every: u64,
    /// Keep in the bag the per-step live view (/rotor/state, /rotor/hub_wrench, /clock)
    /// of every N-th azimuth step; 0 keeps none, 1 every step published.
    #[arg(long, default_value_t = 10)]
    record_live_view_every: u32,
}

/// Load the case, fly it, write the outputs; exit 2 on bad parameters, 1 if the run
/// or its outputs failed.
pub fn run(a: Flags) -> ExitCode {
    if !a.in_process {
        if let Err(e) = acf_ros::node::domain_id() {
            eprintln!("acf run: {e}");
            return ExitCode::from(2);
        }
    }
    if a.secure && a.in_process {
        eprintln!("acf run: --secure secures the DDS loop; it does not go with --in-process");
        return ExitCode::from(2);
    }
    if let Some(ks) = &a.keystore {
        if let Err(e) = acf::keystore::check(ks) {
            eprintln!("acf run: --keystore {}: {e}", ks.display());
            return ExitCode::from(2);
        }
    }
    if !a.in_process && !a.no_netns {
        if let Some(code) = reexec_in_netns("acf run") {
            return code;
        }
    }
    let overrides = match parse_overrides(&a.params_override) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("acf run: {e}");
            return ExitCode::from(2);
        }
    };
    let mut case = match load_case(&a.params, &overrides) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("acf run: invalid parameters:\n{e}");
            return ExitCode::from(2);
        }
    };
    case.recording = acf::recording::RecordingSettings {
        every: a.record_every,
        live_every: a.record_live_view_every,
    };
    let dir = a
        .out_dir
        .join(format!("{}-{}", case.name, acf::time::utc_stamp()));
    // Before any thread starts: the nodes and the recorder read these (acf_ros::security).
    let own_keystore = match a.secure.then(|| secure_env(a.keystore.as_deref())) {
        Some(Ok(own)) => own,
        Some(Err(e)) => {
            eprintln!("acf run: --secure: {e}");
            return ExitCode::from(1);
        }
        None => None,
    };
    // From here a SIGINT or SIGTERM ends the run with its outputs (acf::interrupt).
    acf::interrupt::catch();
    let mut progress = Progress::new(a.quiet);
    let start = Instant::now();
    let flown = if a.in_process {
        fly_in_process(&case, &dir, &mut |r| progress.show(r))
    } else {
        fly_over_dds(&case, &dir, &overrides, &mut progress)
    };
    if let Some(ks) = &own_keystore {
        let _ = std::fs::remove_dir_all(ks);
    }
    let mut rec = match flown {
        Ok(r) => r,
        Err(code) => return code,
    };
    rec.dds_security = a.secure;
    progress.bar.finish_and_clear();
    write_outputs(&case, &dir, &rec, start.elapsed().as_secs_f64())
}

/// Enable DDS Security for this process and the nodes it starts, with `keystore` or a
/// new keystore of this run's own (returned, to be removed at the end).
fn secure_env(keystore: Option<&Path>) -> Result<Option<PathBuf>, String> {
    let (ks, own) = match keystore {
        Some(k) => (k.to_path_buf(), None),
        None => {
            let k = std::env::temp_dir().join(format!("acf-keystore-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&k);
            acf::keystore::create(&k)?;
            (k.clone(), Some(k))
        }
    };
    let ks = ks.canonicalize().unwrap_or(ks);
    eprintln!("acf run: DDS Security on, keystore {}", ks.display());
    acf_ros::security::enable(&ks);
    Ok(own)
}

/// The run's progress: a spinner on a terminal, else a log line per phase change and
/// every 20 revolutions (none with --quiet).
struct Progress {
    bar: ProgressBar,
    tty: bool,
    quiet: bool,
    last_phase: String,
}

impl Progress {
    /// The display for this stderr.
    fn new(quiet: bool) -> Self {
        let tty = std::io::stderr().is_terminal() && !quiet;
        let bar = if tty {
            ProgressBar::new_spinner()
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("{spinner} rev {pos} {wide_msg} [{elapsed}]")
                .unwrap_or(ProgressStyle::default_spinner()),
        );
        Progress {
            bar,
            tty,
            quiet,
            last_phase: String::new(),
        }
    }

    /// Show one revolution the loop completed.
    fn show(&mut self, r: &RevolutionRecord) {
        // The free wake's residuals: eq. 6 and the geometry's (first turn, R).
        let wake = if r.wake_residual >= 0.0 {
            format!(
                "  wake eq.6 {:.1e} geometry {}",
                r.wake_residual,
                if r.wake_geometry_residual > 0.0 {
                    format!("{:.1e}", r.wake_geometry_residual)
                } else {
                    "held".into()
                }
            )
        } else {
            String::new()
        };
        let msg = format!(
            "{:<10} step {:>2}  sqrt(Jz) {:.3e}  trim res {:.1e}{}  periodicity {:.1e}{wake}",
            r.phase,
            r.step,
            r.sqrt_jz,
            r.trim_residual,
            if r.trim_converged { " ok" } else { "" },
            r.periodicity
        );
        self.bar.set_position(r.revolution + 1);
        self.bar.set_message(msg.clone());
        if !self.tty && !self.quiet && (r.phase != self.last_phase || r.revolution % 20 == 0) {
            eprintln!("rev {:>4}  {msg}", r.revolution);
        }
        self.last_phase = r.phase.clone();
    }
}

/// Close the loop in this process, every message into the bag in `dir`; Err(exit 1)
/// once the reason is on stderr. A bag that failed midway is the record's error, not Err.
fn fly_in_process(
    case: &Case,
    dir: &Path,
    progress: &mut dyn FnMut(&RevolutionRecord),
) -> Result<MessageRecord, ExitCode> {
    let mut writer = match acf_bag::BagWriter::create(dir) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("acf run: cannot create the bag in {}: {e}", dir.display());
            return Err(ExitCode::from(1));
        }
    };
    if let Err(e) = acf::bag::add_topics(&mut writer) {
        eprintln!("acf run: bag topics: {e}");
        return Err(ExitCode::from(1));
    }
    let decimation = case.run.publish_state.then_some(case.run.state_decimation);
    let thinning = acf::recording::Thinning::new(
        case.recording,
        &case.scaling,
        case.rotor.solver.steps_per_rev,
    );
    let mut sink = acf::bag::BagSink::new(writer, case.scaling, decimation, thinning);
    let mut rec = acf::inprocess::run_closed_loop_into(case, progress, &mut sink);
    sink.finish();
    rec.samples_in_bag = sink.thinning.kept;
    rec.samples_left_out = sink.thinning.dropped;
    if let Some(e) = sink.error.take() {
        rec.error.get_or_insert(e);
    }
    if let Some(w) = sink.writer.take() {
        if let Err(e) = w.finish() {
            rec.error.get_or_insert(format!("bag not finished: {e}"));
        }
    }
    Ok(rec)
}

/// Fly the three nodes over DDS with the overrides as their -p arguments; Err(exit
/// 1) once the reason is on stderr (the progress display cleared first).
fn fly_over_dds(
    case: &Case,
    dir: &Path,
    overrides: &[(String, String, ParamValue)],
    progress: &mut Progress,
) -> Result<MessageRecord, ExitCode> {
    let ov_text: Vec<(String, String, String)> = overrides
        .iter()
        .map(|(n, k, v)| (n.clone(), k.clone(), v.to_string()))
        .collect();
    match acf::dds::run_dds(case, dir, &ov_text, &mut |r| progress.show(r)) {
        Ok(r) => Ok(r.record),
        Err(e) => {
            progress.bar.finish_and_clear();
            eprintln!("acf run: {e}");
            Err(ExitCode::from(1))
        }
    }
}

/// summary.json, the table and the plots of a flown run; exit 1 if the run stopped
/// with an error or summary.json could not be written.
fn write_outputs(case: &Case, dir: &Path, rec: &MessageRecord, wall_time_s: f64) -> ExitCode {
    let s = summary_json(case, rec, wall_time_s, &git_commit());
    let path = dir.join("summary.json");
    // The table first: on a full disk it is all the run can still show.
    print!("{}", table(&s));
    if let Err(e) = write_summary(&path, &s) {
        eprintln!("acf run: {e}");
        return ExitCode::from(1);
    }
    let (plots, plot_errors) = acf::plots::write_plots(dir, &case.name, rec);
    for e in plot_errors {
        eprintln!("acf run: plot not written: {e}");
    }
    println!("bag:     {}", dir.display());
    println!("summary: {}", path.display());
    for p in plots {
        println!("plot:    {}", p.display());
    }
    match &rec.error {
        Some(e) if e == acf::interrupt::STATUS => {
            eprintln!("acf run: {e}");
            ExitCode::from(acf::interrupt::EXIT_CODE)
        }
        Some(e) => {
            eprintln!("acf run: {e}");
            ExitCode::from(1)
        }
        None => ExitCode::SUCCESS,
    }
}

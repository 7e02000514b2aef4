//! RustDDS's own log lines on stderr, for diagnosing discovery and DDS Security:
//! `ACF_DDS_LOG=warn` (or error, info, debug, trace; optionally `LEVEL,TARGET` to keep
//! only targets starting with TARGET, e.g. `debug,rustdds::security`). Off when unset.

use log::{Level, LevelFilter, Log, Metadata, Record};

struct StderrLog {
    level: LevelFilter,
    target: Option<String>,
}

impl Log for StderrLog {
    fn enabled(&self, m: &Metadata) -> bool {
        m.level() <= self.level
            && self
                .target
                .as_deref()
                .is_none_or(|t| m.target().starts_with(t))
    }

    fn log(&self, r: &Record) {
        if self.enabled(r.metadata()) {
            let tag = match r.level() {
                Level::Error => "ERROR",
                Level::Warn => "WARN",
                Level::Info => "INFO",
                Level::Debug => "DEBUG",
                Level::Trace => "TRACE",
            };
            eprintln!("[dds {tag}] {}: {}", r.target(), r.args());
        }
    }

    fn flush(&self) {}
}

/// Install the stderr logger once if ACF_DDS_LOG asks for it.
pub fn init() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let Ok(spec) = std::env::var("ACF_DDS_LOG") else {
            return;
        };
        let (lvl, target) = match spec.split_once(',') {
            Some((l, t)) => (l, Some(t.to_string())),
            None => (spec.as_str(), None),
        };
        let Ok(level) = lvl.parse::<LevelFilter>() else {
            eprintln!("acf: ACF_DDS_LOG={spec:?}: unknown level {lvl:?} (error, warn, info, debug, trace)");
            return;
        };
        if log::set_boxed_logger(Box::new(StderrLog { level, target })).is_ok() {
            log::set_max_level(level);
        }
    });
}

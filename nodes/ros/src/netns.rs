//! The private network namespace of README "Network namespace": only loopback, with the
//! multicast route DDS discovery needs, so that no packet leaves the machine.
//! `unshare -rn` makes a user and network namespace (root on these machines; also
//! unprivileged where user namespaces are enabled).

use std::ffi::OsString;
use std::process::Command;

/// Environment marker set inside the namespace, so a process re-executes only once.
pub const MARKER: &str = "ACF_PRIVATE_NETNS";

/// True when this process already runs inside the project's private namespace.
pub fn inside() -> bool {
    std::env::var_os(MARKER).is_some()
}

/// The network interfaces of this process's namespace other than loopback (from
/// /proc/net/dev, which, unlike /sys/class/net, follows the namespace): empty inside
/// a private namespace, where no packet can leave the machine.
pub fn interfaces_beyond_loopback() -> Vec<String> {
    std::fs::read_to_string("/proc/net/dev")
        .map(|t| {
            t.lines()
                .skip(2)
                .filter_map(|l| l.split(':').next())
                .map(|n| n.trim().to_string())
                .filter(|n| !n.is_empty() && n != "lo")
                .collect()
        })
        // Unreadable: assume the worst, a network that reaches other machines.
        .unwrap_or_else(|_| vec!["(unknown: /proc/net/dev unreadable)".into()])
}

/// The shell set-up run inside the namespace before the command.
pub const SETUP: &str =
    "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo";

/// A command that runs `program args` inside a fresh private namespace.
pub fn command(program: impl Into<OsString>, args: &[OsString]) -> Command {
    let mut c = Command::new("unshare");
    c.arg("-rn")
        .arg("sh")
        .arg("-c")
        .arg(format!("{SETUP} && exec \"$0\" \"$@\""));
    c.arg(program.into());
    c.args(args);
    c.env(MARKER, "1");
    c
}

/// Re-execute the current process inside a private namespace and return its exit
/// code, or None when already inside (then the caller just goes on).
pub fn reexec_current() -> Result<Option<i32>, String> {
    reexec_current_with(|_| {})
}

/// As [`reexec_current`], handing the re-executed process's pid to `started` (to
/// forward signals to it) before waiting for it.
pub fn reexec_current_with(started: impl FnOnce(u32)) -> Result<Option<i32>, String> {
    if inside() {
        return Ok(None);
    }
    let exe =
        std::env::current_exe().map_err(|e| format!("cannot find the current executable: {e}"))?;
    let args: Vec<OsString> = std::env::args_os().skip(1).collect();
    let mut child = command(exe, &args).spawn().map_err(|e| {
        format!("cannot start `unshare -rn` for the private network namespace (util-linux and iproute2 needed): {e}")
    })?;
    started(child.id());
    let status = child
        .wait()
        .map_err(|e| format!("waiting for the namespaced process: {e}"))?;
    Ok(Some(status.code().unwrap_or(1)))
}

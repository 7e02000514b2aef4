//! A sweep unit over ROS 2: rotor_sim and hub_analyzer as child processes in the
//! unit's namespace /sweep/<unit>, and this process in place of the controller,
//! answering every HubHarmonics(k) with the open-loop FlapCommand of revolution k + 1
//! (docs/architecture.md, "The lockstep, per revolution k"). Everything received and sent goes to the bag.

use super::bag::{unit_topic, SweepBag};
use super::rig::{Observation, Rig};
use crate::case::Case;
use acf_msgs::{FlapCommand, HubHarmonics, RevolutionSamples, TrimState};
use acf_ros::ros2_client::{Context, Node, NodeName, NodeOptions, Publisher, Subscription};
use acf_ros::topics::{FLAP_COMMAND, HUB_HARMONICS, REVOLUTION, TRIM};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Seconds to wait for a revolution's messages before the unit fails.
const REVOLUTION_TIMEOUT_S: f64 = 120.0;

/// One unit's nodes and this process's end of their lockstep.
pub struct DdsRig<'a> {
    unit: String,
    bag: &'a SweepBag,
    logs: PathBuf,
    children: Vec<(String, Child)>,
    _ctx: Context,
    _node: Node,
    pub_cmd: Publisher<FlapCommand>,
    sub_rev: Subscription<RevolutionSamples>,
    sub_hh: Subscription<HubHarmonics>,
    sub_trim: Subscription<TrimState>,
    revs: BTreeMap<u64, RevolutionSamples>,
    hhs: BTreeMap<u64, HubHarmonics>,
    trims: BTreeMap<u64, TrimState>,
}

fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

impl<'a> DdsRig<'a> {
    /// Subscribe, then start hub_analyzer and rotor_sim for `unit` with the case's
    /// params file and `overrides` (node, name, value), logs beside the bag.
    pub fn start(
        case: &Case,
        unit: &str,
        overrides: &[(String, String, String)],
        bag: &'a SweepBag,
        run_dir: &Path,
    ) -> Result<Self, String> {
        let ns = format!("/sweep/{unit}");
        let ctx = acf_ros::node::context()?;
        let mut node = ctx
            .new_node(
                NodeName::new(&ns, "acf_sweep").map_err(|e| format!("{e:?}"))?,
                NodeOptions::new(),
            )
            .map_err(|e| format!("cannot create the sweep node in {ns}: {e:?}"))?;
        let pub_cmd =
            acf_ros::node::publisher(&mut node, &unit_topic(unit, &FLAP_COMMAND), &FLAP_COMMAND)?;
        let sub_rev =
            acf_ros::node::subscription(&mut node, &unit_topic(unit, &REVOLUTION), &REVOLUTION)?;
        let sub_hh = acf_ros::node::subscription(
            &mut node,
            &unit_topic(unit, &HUB_HARMONICS),
            &HUB_HARMONICS,
        )?;
        let sub_trim = acf_ros::node::subscription(&mut node, &unit_topic(unit, &TRIM), &TRIM)?;
        let spinner = node.spinner().map_err(|e| format!("{e:?}"))?;
        std::thread::spawn(move || {
            let _ = futures::executor::block_on(spinner.spin());
        });
        bag.add_unit(unit);
        let _ = case;
        // The run directory's copy with namespace-wide node keys (`run_sweep` writes it
        // with `write_namespaced_params`).
        let params = run_dir.join("params.yaml");
        let params = params.canonicalize().unwrap_or(params);
        let mut rig = DdsRig {
            unit: unit.to_string(),
            bag,
            logs: run_dir.to_path_buf(),
            children: Vec::new(),
            _ctx: ctx,
            _node: node,
            pub_cmd,
            sub_rev,
            sub_hh,
            sub_trim,
            revs: BTreeMap::new(),
            hhs: BTreeMap::new(),
            trims: BTreeMap::new(),
        };
        // The sweep's own settings: lockstep with this process, no live view (nothing
        // here reads it), no revolution limit of its own, stop on "hold".
        let own = [
            ("rotor_sim", "lockstep.enabled", "true"),
            ("rotor_sim", "lockstep.stop_on_hold", "true"),
            ("rotor_sim", "live.publish_state", "false"),
            ("rotor_sim", "run.max_revolutions", "100000"),
            ("rotor_sim", "lockstep.timeout_s", "120.0"),
        ];
        for name in ["hub_analyzer", "rotor_sim"] {
            let exe = crate::dds::node_exe(name)?;
            let log_path = rig.log(name);
            let log = std::fs::File::create(&log_path)
                .map_err(|e| format!("{}: {e}", log_path.display()))?;
            let log2 = log
                .try_clone()
                .map_err(|e| format!("{}: {e}", log_path.display()))?;
            let mut cmd = Command::new(exe);
            cmd.arg("--ros-args")
                .arg("--params-file")
                .arg(&params)
                .arg("-r")
                .arg(format!("__ns:={ns}"));
            for (n, k, v) in overrides {
                if n == name {
                    cmd.arg("-p").arg(format!("{k}:={v}"));
                }
            }
            for (n, k, v) in own {
                if n == name {
                    cmd.arg("-p").arg(format!("{k}:={v}"));
                }
            }
            if name == "rotor_sim" {
                // This process is the unit's controller: rotor_sim takes commands from it
                // only (acf_ros::trust).
                cmd.env(
                    acf_ros::trust::TRUST_FLAP_COMMAND,
                    acf_ros::trust::hex(&acf_ros::node::participant(&rig._ctx)),
                );
            }
            cmd.stdin(Stdio::null()).stdout(log).stderr(log2);
            let child = cmd
                .spawn()
                .map_err(|e| format!("{unit}: cannot start {name}: {e}"))?;
            rig.children.push((name.to_string(), child));
        }
        Ok(rig)
    }

    fn log(&self, node: &str) -> PathBuf {
        self.logs.join(format!("{}.{node}.log", self.unit))
    }

    /// Take what has arrived, recording it.
    fn drain(&mut self) -> usize {
        let mut n = 0;
        while let Ok(Some((m, _))) = self.sub_trim.take() {
            self.bag.put(&self.unit, &TRIM, &m.header, &m);
            self.trims.insert(m.revolution, m);
            n += 1;
        }
        while let Ok(Some((m, _))) = self.sub_rev.take() {
            self.bag.put(&self.unit, &REVOLUTION, &m.header, &m);
            self.revs.insert(m.revolution, m);
            n += 1;
        }
        while let Ok(Some((m, _))) = self.sub_hh.take() {
            self.bag.put(&self.unit, &HUB_HARMONICS, &m.header, &m);
            self.hhs.insert(m.revolution, m);
            n += 1;
        }
        n
    }

    /// Wait for revolution k's samples, harmonics and trim.
    fn wait(&mut self, k: u64) -> Result<Observation, String> {
        let start = Instant::now();
        loop {
            let got = self.drain();
            if self.revs.contains_key(&k)
                && self.hhs.contains_key(&k)
                && self.trims.contains_key(&k)
            {
                let samples = self.revs.remove(&k).ok_or("lost samples")?;
                let harmonics = self.hhs.remove(&k).ok_or("lost harmonics")?;
                let trim = self.trims.remove(&k).ok_or("lost trim")?;
                // Older revolutions are not asked for again.
                self.revs.retain(|r, _| *r > k);
                self.hhs.retain(|r, _| *r > k);
                self.trims.retain(|r, _| *r > k);
                return Ok(Observation {
                    samples,
                    harmonics,
                    trim,
                });
            }
            for (name, c) in self.children.iter_mut() {
                if let Ok(Some(st)) = c.try_wait() {
                    let log = self.logs.join(format!("{}.{name}.log", self.unit));
                    return Err(format!(
                        "{}: {name} exited ({st}) waiting for revolution {k}: {}",
                        self.unit,
                        tail(&log, 3)
                    ));
                }
            }
            if start.elapsed().as_secs_f64() > REVOLUTION_TIMEOUT_S {
                return Err(format!(
                    "{}: no {} for revolution {k} within {REVOLUTION_TIMEOUT_S} s",
                    self.unit,
                    unit_topic(&self.unit, &REVOLUTION)
                ));
            }
            if got == 0 {
                std::thread::sleep(Duration::from_micros(500));
            }
        }
    }

    /// Stop the nodes: rotor_sim ends on "hold"; whatever is left is killed.
    pub fn stop(&mut self) {
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(3) {
            self.drain();
            let done = self
                .children
                .iter_mut()
                .find(|(n, _)| n == "rotor_sim")
                .map(|(_, c)| matches!(c.try_wait(), Ok(Some(_))))
                .unwrap_or(true);
            if done {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        for (_, c) in self.children.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Rig for DdsRig<'_> {
    fn first(&mut self) -> Result<Observation, String> {
        self.wait(0)
    }

    fn fly(&mut self, cmd: &FlapCommand) -> Result<Observation, String> {
        self.bag.put(&self.unit, &FLAP_COMMAND, &cmd.header, cmd);
        self.pub_cmd.publish(cmd.clone()).map_err(|e| {
            format!(
                "{}: cannot publish {}: {e:?}",
                self.unit,
                unit_topic(&self.unit, &FLAP_COMMAND)
            )
        })?;
        self.wait(cmd.for_revolution)
    }

    fn finish(&mut self, cmd: &FlapCommand) {
        self.bag.put(&self.unit, &FLAP_COMMAND, &cmd.header, cmd);
        let _ = self.pub_cmd.publish(cmd.clone());
    }
}

impl Drop for DdsRig<'_> {
    fn drop(&mut self) {
        for (_, c) in self.children.iter_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Copy a params file for nodes in any namespace: each top-level node key `name:`
/// becomes `/**/name:` (rclcpp matches a plain `name` only in the root namespace, and
/// every unit's nodes live under /sweep/<unit>). Comments and lines are kept.
pub fn write_namespaced_params(src: &Path, dst: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(src).map_err(|e| format!("{}: {e}", src.display()))?;
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.lines() {
        let top = !line.starts_with([' ', '\t', '#', '-', '/']) && !line.is_empty();
        match line.split_once(':') {
            Some((key, rest)) if top && !key.contains(' ') && !key.contains('*') => {
                out += &format!("/**/{key}:{rest}\n");
            }
            _ => {
                out += line;
                out.push('\n');
            }
        }
    }
    std::fs::write(dst, out).map_err(|e| format!("{}: {e}", dst.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn namespaced_params_keep_lines() {
        let dir = std::env::temp_dir().join(format!("acf-sweep-ns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("a.yaml");
        std::fs::write(&src, "# c: x\nrotor_sim:\n  ros__parameters:\n    a: 1\n/**/hub_analyzer:\n  ros__parameters: {}\n").unwrap();
        write_namespaced_params(&src, &dir.join("b.yaml")).unwrap();
        let out = std::fs::read_to_string(dir.join("b.yaml")).unwrap();
        assert_eq!(out, "# c: x\n/**/rotor_sim:\n  ros__parameters:\n    a: 1\n/**/hub_analyzer:\n  ros__parameters: {}\n");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

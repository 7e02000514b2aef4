//! The pool that flies every unit of a sweep on workers, in this process or over DDS.

use super::bag::SweepBag;
use super::dds::{write_namespaced_params, DdsRig};
use super::in_process::InProcessRig;
use super::spec::{SweepSpec, Unit};
use super::unit::{run_unit, UnitResult};
use crate::case::Case;
use std::path::Path;

/// Where the units fly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transport {
    /// The libraries in this process.
    InProcess,
    /// rotor_sim and hub_analyzer nodes per unit over DDS.
    Dds,
}

/// How the units are flown: how many at once, and where.
#[derive(Clone, Copy, Debug)]
pub struct Pool {
    /// Units at once.
    pub workers: usize,
    /// In this process or over DDS.
    pub transport: Transport,
}

/// Run `units` (all of `spec.units()`, or a shard's share of them) on the pool.
/// `cases[f]` is family f's case. Returns the units flown (in the order of `units`)
/// and the errors of those that failed.
#[allow(clippy::too_many_arguments)]
pub fn run_sweep(
    cases: &[Case],
    user_text: &[(String, String, String)],
    spec: &SweepSpec,
    units: &[Unit],
    pool: Pool,
    bag: &SweepBag,
    run_dir: &Path,
    tick: &(dyn Fn(&str, Option<usize>, u64) + Sync),
) -> (Vec<UnitResult>, Vec<String>) {
    let (workers, transport) = (pool.workers, pool.transport);
    if transport == Transport::Dds {
        if let Err(e) = write_namespaced_params(&cases[0].params_file, &run_dir.join("params.yaml"))
        {
            return (Vec::new(), vec![e]);
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new(Vec::new());
    let errors = std::sync::Mutex::new(Vec::new());
    let stop = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|sc| {
        for _ in 0..workers.max(1) {
            sc.spawn(|| loop {
                if stop.load(std::sync::atomic::Ordering::SeqCst) {
                    break;
                }
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(unit) = units.get(k) else { break };
                let case = &cases[unit.family];
                let r = match transport {
                    Transport::InProcess => InProcessRig::new(case, &unit.name, bag)
                        .and_then(|mut rig| run_unit(&mut rig, spec, unit, tick)),
                    Transport::Dds => {
                        let mut ov: Vec<(String, String, String)> = user_text.to_vec();
                        ov.extend(
                            spec.overrides(&spec.families[unit.family])
                                .into_iter()
                                .map(|(n, key, v)| (n, key, v.to_string())),
                        );
                        DdsRig::start(case, &unit.name, &ov, bag, run_dir).and_then(|mut rig| {
                            let r = run_unit(&mut rig, spec, unit, tick);
                            rig.stop();
                            r
                        })
                    }
                };
                match r {
                    Ok(r) => out.lock().map(|mut o| o.push((k, r))).unwrap_or(()),
                    Err(e) => {
                        // A failed unit stops the sweep: the bag and the units done stay.
                        stop.store(true, std::sync::atomic::Ordering::SeqCst);
                        errors.lock().map(|mut v| v.push(e)).unwrap_or(());
                    }
                }
            });
        }
    });
    let mut done = out.into_inner().unwrap_or_default();
    done.sort_by_key(|(k, _)| *k);
    (
        done.into_iter().map(|(_, r)| r).collect(),
        errors.into_inner().unwrap_or_default(),
    )
}

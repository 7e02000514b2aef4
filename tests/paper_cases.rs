//! The paper's headline cases flown and judged against the paper: `acf paper` flies the
//! four BVI cases and the two uniform-inflow cases of Fig. 14 and judges every claim of
//! section 6.1 and conclusions 2-6 at the paper's own target (src/paper.rs, never
//! adjusted). Every claim must be reproduced, except the known differences below, each
//! with the value we measured and why it differs; a known difference that starts to be
//! reproduced fails too, so the list stays true.
//!
//! Ignored by default: the six cases take about 40 min with two workers.
//!
//!     cargo test --release --test paper_cases -- --ignored --nocapture
//!
//! `ACF_PAPER_OUT=DIR` writes (and, with runs already under DIR/runs, reuses, as
//! `acf paper --reuse`) the report there instead of a temporary directory.

use serde_json::Value;
use std::process::Command;

const ACF: &str = env!("CARGO_BIN_EXE_acf");

/// A claim the faithful model does not reproduce: its id, the value we measured (in the
/// claim's unit), and the reason (the README's "Where the model stands" gives the
/// measurements behind each).
struct Known {
    id: &'static str,
    measured: f64,
    why: &'static str,
}

/// As measured by `acf paper --workers 2` (the README's results table). A NaN value is
/// not compared (for a value from a case stopped before it finished).
const KNOWN: &[Known] = &[
    Known {
        id: "2-rfa",
        measured: 89.63,
        why: "paper_mu030_rfa converges unsaturated 0.4 points short of 'in excess of 90%'",
    },
    Known {
        id: "3-mu015",
        measured: 0.943,
        why: "baseline FHZ RFA/QS at mu 0.15 below the paper's ~1.5 (not resolution: 2-4%)",
    },
    Known {
        id: "5-qs",
        measured: 1.0,
        why: "both QS optima need more than the 20 deg limit (23.3 and 24.6 deg \
              unconstrained), so auto-weighting ends both at it: which needs more is not shown",
    },
    Known {
        id: "6-qs",
        measured: 2.33,
        why: "flap power ratio mu 0.15/0.30 below the paper's ~10 (5-20 accepted)",
    },
    Known {
        id: "6-rfa",
        measured: 2.85,
        why: "flap power ratio mu 0.15/0.30 below the paper's ~10 (5-20 accepted)",
    },
    Known {
        id: "7",
        measured: 0.834,
        why: "both mu 0.15 flaps end at the 20 deg limit (auto-weighting); the QS one carries \
              4.5 deg of 5/rev against 2.4 deg for RFA, and so more power",
    },
];

/// Within 2% of `measured` (2% of 1 for values below 1 in size); NaN is never near.
fn near(ours: f64, measured: f64) -> bool {
    (ours - measured).abs() <= 0.02 * measured.abs().max(1.0)
}

#[test]
#[ignore = "flies the paper's six cases, about 40 min: cargo test --release --test paper_cases -- --ignored"]
fn paper_claims_hold_but_the_known_differences() {
    let (out, reuse) = match std::env::var_os("ACF_PAPER_OUT") {
        Some(d) => (std::path::PathBuf::from(d), true),
        None => (
            std::env::temp_dir().join(format!("acf-paper-cases-{}", std::process::id())),
            false,
        ),
    };
    let mut cmd = Command::new(ACF);
    cmd.args(["paper", "--workers", "2", "--params-dir"])
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/params"))
        .arg("--out")
        .arg(&out);
    if reuse {
        cmd.arg("--reuse");
    }
    let status = cmd.status().unwrap();
    // A case that fails makes acf paper exit non-zero; its claims are judged anyway.
    let v: Value =
        serde_json::from_slice(&std::fs::read(out.join("paper.json")).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (acf paper {status})",
                out.join("paper.json").display()
            )
        }))
        .unwrap();
    let mut wrong = Vec::new();
    for c in v["claims"].as_array().unwrap() {
        let id = c["id"].as_str().unwrap();
        let verdict = c["verdict"].as_str().unwrap();
        let ours = c["ours"].as_f64().unwrap_or(f64::NAN);
        match KNOWN.iter().find(|k| k.id == id) {
            None if verdict != "reproduced" => wrong.push(format!(
                "{id}: {verdict}, ours {ours} against the paper's {} ({})",
                c["target"], c["note"]
            )),
            Some(k) if verdict == "reproduced" => wrong.push(format!(
                "{id}: now reproduced (ours {ours}): take it off the known differences ({})",
                k.why
            )),
            Some(k) if k.measured.is_finite() && !near(ours, k.measured) => wrong.push(format!(
                "{id}: known difference moved: ours {ours}, measured before {} ({})",
                k.measured, k.why
            )),
            _ => {}
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    if !reuse {
        let _ = std::fs::remove_dir_all(&out);
    }
}

//! `acf paper`: the paper's headline cases ("Active control of vibrations due to BVI
//! and experimental correlation", section 6.1 and conclusions 1-6) run as `acf run`
//! children, and their summaries set side by side with the paper's claims: paper.json,
//! paper.md and bar plots. The cases and the claims are data ([`CASES`], [`claims`]);
//! [`assess`] judges a claim from summary.json values alone, `report` writes the
//! outputs from the outcomes, so everything but `runner` (the child processes) is
//! testable without running a case.

pub mod report;
pub mod runner;
pub mod shard;
pub mod tradeoff;

pub use report::write_report;
pub use runner::{end_line, run_cases, Event, RunSpec};

use crate::plots::LOADS;
use serde_json::Value;
use std::path::PathBuf;

/// Which run plot stands for which of the paper's figures (None: no paper figure).
pub struct Figures {
    /// hub_loads.png: Figs. 6-9.
    pub hub_loads: Option<&'static str>,
    /// flap_angle.png: Figs. 10-11.
    pub flap_angle: Option<&'static str>,
    /// flap_power.png: Figs. 14-15.
    pub flap_power: Option<&'static str>,
}

/// One case `acf paper` runs: a params file `<name>.yaml` in the params directory.
pub struct CaseSpec {
    /// The params file's stem, which is also the case name of its summary.
    pub name: &'static str,
    /// Short label for the plots' categories.
    pub label: &'static str,
    /// What the case is.
    pub what: &'static str,
    /// The paper's figures its plots correspond to.
    pub figures: Figures,
}

impl CaseSpec {
    /// The params file name.
    pub fn file(&self) -> String {
        format!("{}.yaml", self.name)
    }
}

/// The paper's four closed loops (elastic blade, free wake) and the uniform-inflow
/// comparison of Fig. 14.
pub const CASES: [CaseSpec; 6] = [
    CaseSpec {
        name: "paper_mu015_qs",
        label: "QS 0.15",
        what: "mu 0.15, quasisteady, elastic blade, free wake",
        figures: Figures {
            hub_loads: Some("Fig. 7"),
            flap_angle: Some("Fig. 11"),
            flap_power: Some("Fig. 15"),
        },
    },
    CaseSpec {
        name: "paper_mu015_rfa",
        label: "RFA 0.15",
        what: "mu 0.15, RFA, elastic blade, free wake",
        figures: Figures {
            hub_loads: Some("Fig. 6"),
            flap_angle: Some("Fig. 10"),
            flap_power: Some("Fig. 15"),
        },
    },
    CaseSpec {
        name: "paper_mu030_qs",
        label: "QS 0.30",
        what: "mu 0.30, quasisteady, elastic blade, free wake",
        figures: Figures {
            hub_loads: Some("Fig. 9"),
            flap_angle: Some("Fig. 11"),
            flap_power: Some("Fig. 14"),
        },
    },
    CaseSpec {
        name: "paper_mu030_rfa",
        label: "RFA 0.30",
        what: "mu 0.30, RFA, elastic blade, free wake",
        figures: Figures {
            hub_loads: Some("Fig. 8"),
            flap_angle: Some("Fig. 10"),
            flap_power: Some("Fig. 14"),
        },
    },
    CaseSpec {
        name: "mu030_qs_uniform_elastic",
        label: "QS 0.30 unif.",
        what: "mu 0.30, quasisteady, elastic blade, uniform inflow",
        figures: Figures {
            hub_loads: None,
            flap_angle: None,
            flap_power: Some("Fig. 14, uniform inflow"),
        },
    },
    CaseSpec {
        name: "mu030_rfa_uniform_elastic",
        label: "RFA 0.30 unif.",
        what: "mu 0.30, RFA, elastic blade, uniform inflow",
        figures: Figures {
            hub_loads: None,
            flap_angle: None,
            flap_power: Some("Fig. 14, uniform inflow"),
        },
    },
];

/// The case of this name.
pub fn case_spec(name: &str) -> Option<&'static CaseSpec> {
    CASES.iter().find(|c| c.name == name)
}

/// A number read from a case's summary.json.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// `vibration.reduction_pct`: the sqrt(J_z) reduction, %.
    Reduction,
    /// `hub_loads_nbrev.baseline.fhz`: the baseline 4/rev vertical hub force.
    BaselineFhz,
    /// `flap.peak_deg`: the peak flap angle, deg.
    PeakFlap,
    /// `flap_power.mean_abs`: the mean |P| flap power per blade (nondimensional).
    MeanAbsPower,
}

impl Quantity {
    /// Its value in a summary (None when the key is missing or not a number).
    pub fn of(self, s: &Value) -> Option<f64> {
        match self {
            Quantity::Reduction => s["vibration"]["reduction_pct"].as_f64(),
            Quantity::BaselineFhz => s["hub_loads_nbrev"]["baseline"]["fhz"].as_f64(),
            Quantity::PeakFlap => s["flap"]["peak_deg"].as_f64(),
            Quantity::MeanAbsPower => s["flap_power"]["mean_abs"].as_f64(),
        }
    }

    /// The summary key it is read from.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::Reduction => "vibration.reduction_pct",
            Quantity::BaselineFhz => "hub_loads_nbrev.baseline.fhz",
            Quantity::PeakFlap => "flap.peak_deg",
            Quantity::MeanAbsPower => "flap_power.mean_abs",
        }
    }
}

/// What a claim measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// A quantity of one case.
    Value(Quantity, &'static str),
    /// A quantity of the first case over that of the second.
    Ratio(Quantity, &'static str, &'static str),
    /// The largest rise of a 4/rev component under control, controlled - baseline, in %
    /// of the largest baseline component ([`worst_rise_pct`]).
    WorstRise(&'static str),
}

impl Measure {
    /// The cases it needs.
    pub fn cases(&self) -> Vec<&'static str> {
        match *self {
            Measure::Value(_, c) | Measure::WorstRise(c) => vec![c],
            Measure::Ratio(_, a, b) => vec![a, b],
        }
    }
}

/// A claim's pass criterion on our number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// >= the value.
    AtLeast(f64),
    /// <= the value.
    AtMost(f64),
    /// > the value.
    Above(f64),
    /// Within [lo, hi].
    Between(f64, f64),
}

impl Target {
    /// Whether `x` meets it.
    pub fn met(self, x: f64) -> bool {
        match self {
            Target::AtLeast(v) => x >= v,
            Target::AtMost(v) => x <= v,
            Target::Above(v) => x > v,
            Target::Between(lo, hi) => (lo..=hi).contains(&x),
        }
    }

    /// As text, e.g. ">= 75".
    pub fn text(self) -> String {
        match self {
            Target::AtLeast(v) => format!(">= {v}"),
            Target::AtMost(v) => format!("<= {v}"),
            Target::Above(v) => format!("> {v}"),
            Target::Between(lo, hi) => format!("{lo} .. {hi}"),
        }
    }
}

/// A condition besides the target that a claim needs of one case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Requirement {
    /// `flap.saturated` false.
    NotSaturated(&'static str),
    /// `status` "ok".
    StatusOk(&'static str),
    /// `controller.status` "converged": the unconstrained optimum of eq. 18.
    ControllerConverged(&'static str),
}

impl Requirement {
    /// None when the summary meets it, else what it shows instead.
    pub fn failure(self, s: &Value) -> Option<String> {
        let text = |v: &Value| match v {
            Value::Null => "missing".to_string(),
            Value::String(s) => s.clone(),
            v => v.to_string(),
        };
        match self {
            Requirement::NotSaturated(_) => match s["flap"]["saturated"].as_bool() {
                Some(false) => None,
                Some(true) => Some("flap saturated".into()),
                None => Some("flap.saturated missing".into()),
            },
            Requirement::StatusOk(_) => {
                (s["status"] != "ok").then(|| format!("status: {}", text(&s["status"])))
            }
            Requirement::ControllerConverged(_) => (s["controller"]["status"] != "converged")
                .then(|| format!("controller.status: {}", text(&s["controller"]["status"]))),
        }
    }

    /// The case it is about.
    pub fn case(self) -> &'static str {
        match self {
            Requirement::NotSaturated(c)
            | Requirement::StatusOk(c)
            | Requirement::ControllerConverged(c) => c,
        }
    }
}

/// One of the paper's claims, with how we measure it and when it counts as reproduced.
pub struct Claim {
    /// Short id: the claim's number and variant, e.g. "1-qs".
    pub id: String,
    /// The claim.
    pub claim: String,
    /// Where the paper makes it.
    pub source: &'static str,
    /// The paper's number, if it gives one.
    pub paper_value: Option<f64>,
    /// The paper's words.
    pub paper_text: &'static str,
    /// Unit of our number ("%", "deg", "" for a ratio).
    pub unit: &'static str,
    /// What we measure.
    pub measure: Measure,
    /// The pass criterion on it.
    pub target: Target,
    /// Further conditions.
    pub requires: Vec<Requirement>,
}

/// A claim without further conditions.
#[allow(clippy::too_many_arguments)]
fn claim(
    id: &str,
    text: &str,
    source: &'static str,
    paper_value: Option<f64>,
    paper_text: &'static str,
    unit: &'static str,
    measure: Measure,
    target: Target,
) -> Claim {
    Claim {
        id: id.into(),
        claim: text.into(),
        source,
        paper_value,
        paper_text,
        unit,
        measure,
        target,
        requires: Vec::new(),
    }
}

/// The aerodynamic models: (label, id suffix, case at mu 0.15, case at mu 0.30).
const AEROS: [(&str, &str, &str, &str); 2] = [
    ("QS", "qs", "paper_mu015_qs", "paper_mu030_qs"),
    ("RFA", "rfa", "paper_mu015_rfa", "paper_mu030_rfa"),
];

/// The paper's claims 1-8 (section 6.1, conclusions 2, 3, 5, 6, Fig. 14) and the
/// acceptance check 9 on every case. The targets are the paper's; they are never
/// adjusted to what we get.
pub fn claims() -> Vec<Claim> {
    use Measure::{Ratio, Value as V};
    use Quantity::*;
    let mut out = Vec::new();
    for (aero, id, c015, _) in AEROS {
        out.push(claim(
            &format!("1-{id}"),
            &format!("sqrt(J_z) reduction with BVI, mu 0.15, {aero}"),
            "conclusion 2",
            Some(80.0),
            "approximately 80%",
            "%",
            V(Reduction, c015),
            Target::AtLeast(75.0),
        ));
    }
    for (aero, id, _, c030) in AEROS {
        out.push(claim(
            &format!("2-{id}"),
            &format!("sqrt(J_z) reduction, mu 0.30, {aero}"),
            "conclusion 2",
            Some(90.0),
            "in excess of 90%",
            "%",
            V(Reduction, c030),
            Target::AtLeast(90.0),
        ));
    }
    for (mu, id, qs, rfa) in [
        ("0.15", "mu015", "paper_mu015_qs", "paper_mu015_rfa"),
        ("0.30", "mu030", "paper_mu030_qs", "paper_mu030_rfa"),
    ] {
        out.push(claim(
            &format!("3-{id}"),
            &format!("baseline FHZ (the largest 4/rev component), RFA / QS, mu {mu}"),
            "section 6.1",
            Some(1.5),
            "approximately 50% higher with RFA",
            "",
            Ratio(BaselineFhz, rfa, qs),
            Target::Between(1.05, 1.95),
        ));
    }
    let mut peak = claim(
        "4",
        "peak flap angle, RFA, mu 0.15 (and not saturated)",
        "section 6.1, conclusion 3",
        Some(15.0),
        "as large as 15 degrees",
        "deg",
        V(PeakFlap, "paper_mu015_rfa"),
        Target::Between(10.0, 20.0),
    );
    peak.requires
        .push(Requirement::NotSaturated("paper_mu015_rfa"));
    out.push(peak);
    for (aero, id, c015, c030) in AEROS {
        let mut c = claim(
            &format!("5-{id}"),
            &format!("peak flap angle mu 0.15 / mu 0.30, {aero} (mu 0.30 not saturated)"),
            "section 6.1",
            None,
            "larger flap deflections at mu 0.15",
            "",
            Ratio(PeakFlap, c015, c030),
            Target::Above(1.0),
        );
        // Two flaps held at the same limit say nothing of which case needs more; a
        // saturated mu 0.15 case against an unsaturated mu 0.30 one still does.
        c.requires.push(Requirement::NotSaturated(c030));
        out.push(c);
    }
    for (aero, id, c015, c030) in AEROS {
        out.push(claim(
            &format!("6-{id}"),
            &format!("mean |P| flap power mu 0.15 / mu 0.30, {aero}"),
            "conclusion 5",
            Some(10.0),
            "about an order of magnitude higher with BVI",
            "",
            Ratio(MeanAbsPower, c015, c030),
            Target::Between(5.0, 20.0),
        ));
    }
    out.push(claim(
        "7",
        "mean |P| flap power RFA / QS, mu 0.15",
        "conclusion 6",
        None,
        "higher average flap power with RFA",
        "",
        Ratio(MeanAbsPower, "paper_mu015_rfa", "paper_mu015_qs"),
        Target::Above(1.0),
    ));
    for ((aero, id, _, free_wake), uniform) in AEROS
        .into_iter()
        .zip(["mu030_qs_uniform_elastic", "mu030_rfa_uniform_elastic"])
    {
        out.push(claim(
            &format!("8-{id}"),
            &format!("mean |P| flap power free wake / uniform inflow, mu 0.30, {aero}"),
            "Fig. 14 (section 6.1)",
            None,
            "larger with the free wake",
            "",
            Ratio(MeanAbsPower, free_wake, uniform),
            Target::Above(1.0),
        ));
    }
    for c in &CASES {
        let mut health = claim(
            &format!("9-{}", c.name),
            &format!(
                "{}: status ok, controller.status converged; largest 4/rev rise, % of the largest baseline component",
                c.name
            ),
            "acceptance (issue), not a paper claim",
            None,
            "unsaturated optimum, every component reduced (Figs. 6-9)",
            "%",
            Measure::WorstRise(c.name),
            Target::AtMost(10.0),
        );
        health.requires = vec![
            Requirement::StatusOk(c.name),
            Requirement::ControllerConverged(c.name),
        ];
        out.push(health);
    }
    out
}

/// The largest rise of a 4/rev hub-load component under control (controlled -
/// baseline) in % of the largest baseline component; negative when every component
/// came down. None without the six baseline and controlled amplitudes.
pub fn worst_rise_pct(s: &Value) -> Option<f64> {
    let h = &s["hub_loads_nbrev"];
    let mut base = Vec::new();
    let mut rise = Vec::new();
    for k in LOADS {
        let k = k.to_lowercase();
        let (b, c) = (h["baseline"][&k].as_f64()?, h["controlled"][&k].as_f64()?);
        base.push(b);
        rise.push(c - b);
    }
    let largest = base.iter().fold(0.0f64, |m, b| m.max(*b));
    (largest > 0.0).then(|| 100.0 * rise.iter().fold(f64::NEG_INFINITY, |m, r| m.max(*r)) / largest)
}

/// What became of one case.
#[derive(Clone, Debug, Default)]
pub struct CaseOutcome {
    /// Case name (params file stem).
    pub name: String,
    /// Whether it was to run (false: left out by --only).
    pub selected: bool,
    /// The child's exit code (None: not run, or ended by a signal).
    pub exit_code: Option<i32>,
    /// Its run directory, from the `summary: <path>` line.
    pub run_dir: Option<PathBuf>,
    /// Its summary.json.
    pub summary: Option<Value>,
    /// Why it failed, when it did: the child's last stderr line or ours.
    pub error: Option<String>,
    /// Wall time of the child, s.
    pub wall_s: f64,
}

impl CaseOutcome {
    /// A case left out.
    pub fn not_selected(name: &str) -> Self {
        CaseOutcome {
            name: name.into(),
            ..Default::default()
        }
    }

    /// A case that ran to exit 0 with this summary (for tests and callers alike).
    pub fn ran(name: &str, summary: Value) -> Self {
        CaseOutcome {
            name: name.into(),
            selected: true,
            exit_code: Some(0),
            summary: Some(summary),
            ..Default::default()
        }
    }

    /// Whether it was to run and did not end with exit 0 and a summary.
    pub fn failed(&self) -> bool {
        self.selected && (self.exit_code != Some(0) || self.summary.is_none())
    }

    /// "ok", "failed (exit N)", "failed (no exit code)" (a signal) or "not run".
    pub fn state(&self) -> String {
        if !self.selected {
            "not run".into()
        } else if !self.failed() {
            "ok".into()
        } else {
            match self.exit_code {
                Some(c) => format!("failed (exit {c})"),
                None => "failed (no exit code)".into(),
            }
        }
    }
}

/// A claim's verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Our number meets the paper's target.
    Reproduced,
    /// It does not (shown beside the paper's).
    KnownDifference,
    /// A case it needs did not run.
    NotRun,
}

impl Verdict {
    /// As written in paper.json.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::KnownDifference => "known difference",
            Verdict::NotRun => "not run",
        }
    }
}

/// A claim judged against our cases.
pub struct Assessed<'a> {
    /// The claim.
    pub claim: &'a Claim,
    /// Our number (None when not run or a summary key is missing).
    pub ours: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// Why, when not simply reproduced: missing cases or keys, unmet requirements.
    pub note: String,
}

/// Judge a claim: "not run" if a case it needs has no summary, else "reproduced" when
/// our number meets the target and every requirement holds, else "known difference".
pub fn assess<'a>(claim: &'a Claim, cases: &[CaseOutcome]) -> Assessed<'a> {
    let mut needed = claim.measure.cases();
    for r in &claim.requires {
        if !needed.contains(&r.case()) {
            needed.push(r.case());
        }
    }
    let find = |n: &str| cases.iter().find(|c| c.name == n);
    let mut missing = Vec::new();
    let mut notes = Vec::new();
    for n in &needed {
        match find(n) {
            Some(c) if c.summary.is_some() => {
                if c.failed() {
                    notes.push(format!("{n} {}", c.state()));
                }
            }
            Some(c) if c.selected => missing.push(format!("{n} {}, no summary", c.state())),
            _ => missing.push(format!("{n} not run")),
        }
    }
    if !missing.is_empty() {
        return Assessed {
            claim,
            ours: None,
            verdict: Verdict::NotRun,
            note: missing.join("; "),
        };
    }
    let s = |n: &str| {
        find(n)
            .and_then(|c| c.summary.as_ref())
            .unwrap_or(&Value::Null)
    };
    let ours = match claim.measure {
        Measure::Value(q, c) => q.of(s(c)),
        Measure::Ratio(q, a, b) => match (q.of(s(a)), q.of(s(b))) {
            (Some(x), Some(y)) if y != 0.0 => Some(x / y),
            _ => None,
        },
        Measure::WorstRise(c) => worst_rise_pct(s(c)),
    };
    if ours.is_none() {
        notes.push(match claim.measure {
            Measure::WorstRise(_) => "hub_loads_nbrev missing".to_string(),
            Measure::Value(q, _) | Measure::Ratio(q, ..) => format!("{} missing or zero", q.key()),
        });
    }
    notes.extend(claim.requires.iter().filter_map(|r| r.failure(s(r.case()))));
    let met = ours.is_some_and(|x| claim.target.met(x))
        && claim
            .requires
            .iter()
            .all(|r| r.failure(s(r.case())).is_none());
    Assessed {
        claim,
        ours,
        verdict: if met {
            Verdict::Reproduced
        } else {
            Verdict::KnownDifference
        },
        note: notes.join("; "),
    }
}

/// Every claim judged.
pub fn assess_all<'a>(claims: &'a [Claim], cases: &[CaseOutcome]) -> Vec<Assessed<'a>> {
    claims.iter().map(|c| assess(c, cases)).collect()
}

/// Synthetic summaries for the unit tests of this module and its children.
#[cfg(test)]
pub(crate) mod testing {
    use super::{CaseOutcome, CASES};
    use serde_json::{json, Value};

    /// A summary with the keys `acf paper` reads: every 4/rev component 1e-4 at
    /// baseline except FHZ at `fhz`, each reduced by `reduction` % under control.
    pub fn summary(reduction: f64, fhz: f64, peak: f64, saturated: bool, mean_abs: f64) -> Value {
        let base = 1e-4;
        let k = 1.0 - reduction / 100.0;
        json!({
            "case": "x", "status": "ok", "revolutions": 100, "wall_time_s": 20.0,
            "advance_ratio": 0.15,
            "models": {"blade": "elastic", "aero": "rfa", "inflow": "free_wake",
                       "solver": "time_domain_rk4_periodic_shooting"},
            "hub_loads_nbrev": {
                "baseline": {"fhx": base, "fhy": base, "fhz": fhz, "mhx": base, "mhy": base, "mhz": base},
                "controlled": {"fhx": base * k, "fhy": base * k, "fhz": fhz * k,
                               "mhx": base * k, "mhy": base * k, "mhz": base * k}},
            "vibration": {"baseline_sqrt_jz": 1.0, "controlled_sqrt_jz": k, "reduction_pct": reduction},
            "flap": {"harmonics": [2, 3, 4, 5], "cos_deg": [1.0, 2.0, 3.0, 4.0],
                     "sin_deg": [0.5, 0.5, 0.5, 0.5], "peak_deg": peak, "saturated": saturated},
            "flap_power": {"mean": mean_abs / 2.0, "mean_abs": mean_abs, "peak": 3.0 * mean_abs},
            "flap_power_si": {"mean_w": 1.0, "mean_abs_w": 2.0, "peak_w": 6.0},
            "controller": {"steps": 3, "converged": true, "status": "converged",
                           "unconstrained_peak_deg": peak},
            "history": [{"revolution": 0, "wake_residual": 1.0, "wake_geometry_residual": 1.0},
                        {"revolution": 99, "wake_residual": 1e-7, "wake_geometry_residual": 2e-6}],
        })
    }

    /// A case whose child exited 2 (bad parameters) without a summary.
    pub fn refused(name: &str) -> CaseOutcome {
        CaseOutcome {
            name: name.into(),
            selected: true,
            exit_code: Some(2),
            error: Some("invalid parameters".into()),
            ..Default::default()
        }
    }

    /// All six cases run: the four paper loops and the two uniform-inflow ones. With
    /// the paper's targets: 1-rfa (70%) and 8-rfa (0.75) miss, the rest meet them.
    pub fn all_cases() -> Vec<CaseOutcome> {
        vec![
            CaseOutcome::ran("paper_mu015_qs", summary(82.0, 2e-4, 9.0, false, 1e-6)),
            CaseOutcome::ran("paper_mu015_rfa", summary(70.0, 3e-4, 14.0, false, 2e-6)),
            CaseOutcome::ran("paper_mu030_qs", summary(95.0, 1e-4, 6.0, false, 1e-7)),
            CaseOutcome::ran("paper_mu030_rfa", summary(91.0, 1.6e-4, 7.0, false, 3e-7)),
            CaseOutcome::ran(
                "mu030_qs_uniform_elastic",
                summary(98.0, 1e-4, 8.0, false, 5e-8),
            ),
            CaseOutcome::ran(
                "mu030_rfa_uniform_elastic",
                summary(97.0, 1e-4, 9.0, false, 4e-7),
            ),
        ]
    }

    /// Only `name` run, with this summary.
    pub fn only(name: &str, s: Value) -> Vec<CaseOutcome> {
        CASES
            .iter()
            .map(|c| {
                if c.name == name {
                    CaseOutcome::ran(c.name, s.clone())
                } else {
                    CaseOutcome::not_selected(c.name)
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::testing::{all_cases, only, refused, summary};
    use super::*;
    use serde_json::json;

    fn by_id<'a>(a: &'a [Assessed<'a>], id: &str) -> &'a Assessed<'a> {
        a.iter()
            .find(|a| a.claim.id == id)
            .unwrap_or_else(|| panic!("no claim {id}"))
    }

    #[test]
    fn every_claim_has_a_unique_id_and_known_cases() {
        let claims = claims();
        // 1, 2, 5, 6, 8: QS and RFA; 3: two advance ratios; 4, 7 single; 9 per case.
        assert_eq!(claims.len(), 2 * 5 + 2 + 2 + CASES.len());
        for (i, c) in claims.iter().enumerate() {
            assert!(claims[..i].iter().all(|d| d.id != c.id), "{} twice", c.id);
            for n in c.measure.cases() {
                assert!(case_spec(n).is_some(), "{}: unknown case {n}", c.id);
            }
        }
    }

    #[test]
    fn met_targets_are_reproduced_and_missed_ones_known_differences() {
        let claims = claims();
        let a = assess_all(&claims, &all_cases());
        let r = by_id(&a, "1-qs");
        assert_eq!(r.verdict, Verdict::Reproduced);
        assert_eq!(r.ours, Some(82.0));
        // 70% at mu 0.15 with RFA misses ">= 75": shown with our value.
        let r = by_id(&a, "1-rfa");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert_eq!(r.ours, Some(70.0));
        assert_eq!(by_id(&a, "2-qs").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "2-rfa").verdict, Verdict::Reproduced);
        // Baseline FHZ RFA / QS: 1.5 at mu 0.15, 1.6 at mu 0.30.
        assert!((by_id(&a, "3-mu015").ours.unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(by_id(&a, "3-mu015").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "3-mu030").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "4").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "4").ours, Some(14.0));
        assert_eq!(by_id(&a, "5-qs").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "5-rfa").verdict, Verdict::Reproduced);
        // Mean |P| mu 0.15 / 0.30: QS 10, RFA 6.7, both within 5 .. 20.
        assert!((by_id(&a, "6-qs").ours.unwrap() - 10.0).abs() < 1e-9);
        assert_eq!(by_id(&a, "6-rfa").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "7").verdict, Verdict::Reproduced);
        assert_eq!(by_id(&a, "8-qs").verdict, Verdict::Reproduced);
        // Free wake 3e-7 against uniform 4e-7: below 1, a known difference.
        let r = by_id(&a, "8-rfa");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert!((r.ours.unwrap() - 0.75).abs() < 1e-9);
        for c in &CASES {
            let r = by_id(&a, &format!("9-{}", c.name));
            assert_eq!(r.verdict, Verdict::Reproduced, "{}", c.name);
            // Every component down by the reduction: the worst "rise" is negative.
            assert!(r.ours.unwrap() < 0.0);
        }
    }

    #[test]
    fn a_missed_ratio_is_a_known_difference_with_our_value() {
        // FHZ RFA / QS at mu 0.15 of 3 (paper 1.5, pass 1.05 .. 1.95).
        let mut cases = all_cases();
        cases[1] = CaseOutcome::ran("paper_mu015_rfa", summary(80.0, 6e-4, 14.0, false, 2e-6));
        let claims = claims();
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, "3-mu015");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert!((r.ours.unwrap() - 3.0).abs() < 1e-12);
        assert!(r.note.is_empty(), "{}", r.note);
    }

    #[test]
    fn a_saturated_peak_is_a_known_difference_even_within_range() {
        let mut cases = all_cases();
        cases[1] = CaseOutcome::ran("paper_mu015_rfa", summary(80.0, 3e-4, 15.0, true, 2e-6));
        let claims = claims();
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, "4");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert_eq!(r.ours, Some(15.0));
        assert!(r.note.contains("flap saturated"), "{}", r.note);
    }

    #[test]
    fn claims_of_missing_cases_are_not_run() {
        let cases = only(
            "mu030_qs_uniform_elastic",
            summary(98.0, 1e-4, 8.0, false, 5e-8),
        );
        let claims = claims();
        let a = assess_all(&claims, &cases);
        for x in &a {
            let expect = if x.claim.id == "9-mu030_qs_uniform_elastic" {
                Verdict::Reproduced
            } else {
                Verdict::NotRun
            };
            assert_eq!(x.verdict, expect, "{} ({})", x.claim.id, x.note);
        }
        // 8-qs needs the uniform case (run) and paper_mu030_qs (not run).
        let r = by_id(&a, "8-qs");
        assert_eq!(r.ours, None);
        assert_eq!(r.note, "paper_mu030_qs not run");
    }

    #[test]
    fn a_failed_case_without_summary_is_not_run_one_with_is_judged() {
        let mut cases = all_cases();
        cases[2] = refused("paper_mu030_qs");
        assert!(cases[2].failed());
        assert_eq!(cases[2].state(), "failed (exit 2)");
        let claims = claims();
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, "2-qs");
        assert_eq!(r.verdict, Verdict::NotRun);
        assert!(r.note.contains("failed (exit 2), no summary"), "{}", r.note);
        // A run that stopped early (exit 1) keeps its summary: judged, and noted.
        let mut s = summary(95.0, 1e-4, 6.0, false, 1e-7);
        s["status"] = json!("controller not converged in 400 revolutions");
        cases[2] = CaseOutcome {
            exit_code: Some(1),
            ..CaseOutcome::ran("paper_mu030_qs", s)
        };
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, "2-qs");
        assert_eq!(r.verdict, Verdict::Reproduced);
        assert!(
            r.note.contains("paper_mu030_qs failed (exit 1)"),
            "{}",
            r.note
        );
        let r = by_id(&a, "9-paper_mu030_qs");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert!(
            r.note.contains("status: controller not converged"),
            "{}",
            r.note
        );
    }

    #[test]
    fn a_component_raised_under_control_fails_the_acceptance() {
        // sqrt(J_z) down 90%, but MHZ (0.5e-4 at baseline) ends at 0.7e-4: a rise of
        // 0.2e-4, 20% of the largest baseline component (1e-4): more than 10%.
        let mut s = summary(90.0, 1e-4, 8.0, false, 5e-8);
        s["hub_loads_nbrev"]["baseline"]["mhz"] = json!(0.5e-4);
        s["hub_loads_nbrev"]["controlled"]["mhz"] = json!(0.7e-4);
        assert!((worst_rise_pct(&s).unwrap() - 20.0).abs() < 1e-9);
        let claims = claims();
        let id = "9-mu030_qs_uniform_elastic";
        let cases = only("mu030_qs_uniform_elastic", s.clone());
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, id);
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert!((r.ours.unwrap() - 20.0).abs() < 1e-9);
        // A rise of 5% of the largest component passes.
        s["hub_loads_nbrev"]["controlled"]["mhz"] = json!(0.55e-4);
        let cases = only("mu030_qs_uniform_elastic", s.clone());
        assert_eq!(
            by_id(&assess_all(&claims, &cases), id).verdict,
            Verdict::Reproduced
        );
        // A saturated controller fails it whatever the loads.
        s["controller"]["status"] = json!("saturated");
        let cases = only("mu030_qs_uniform_elastic", s);
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, id);
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert_eq!(r.note, "controller.status: saturated");
    }

    #[test]
    fn missing_keys_are_known_differences_without_a_value() {
        let cases = only(
            "paper_mu015_qs",
            json!({"case": "paper_mu015_qs", "status": "ok"}),
        );
        let claims = claims();
        let a = assess_all(&claims, &cases);
        let r = by_id(&a, "1-qs");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert_eq!(r.ours, None);
        assert_eq!(r.note, "vibration.reduction_pct missing or zero");
        let r = by_id(&a, "9-paper_mu015_qs");
        assert_eq!(r.verdict, Verdict::KnownDifference);
        assert!(r.note.contains("hub_loads_nbrev missing"), "{}", r.note);
        assert!(r.note.contains("controller.status: missing"), "{}", r.note);
    }
}

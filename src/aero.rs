//! `acf aero PARAMS`: the RFA of the case's airfoil and flap (paper section 4.2): the
//! doublet-lattice oscillatory data, the Roger fit (eq. 8) with its poles and its error
//! per Mach number, and for one generalized motion the exact and fitted frequency
//! responses of Cl, Cm and Ch, as plots.

use crate::case::Case;
use crate::plots::{line_plot, Series};
use rotor_sim::aero::possio::{airloads, C64, LOADS, MOTIONS};
use rotor_sim::aero::rfa::{fit, fitted_range, Rfa, Table};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Reduced frequencies of the data: 0 to k_max, denser at low k.
fn k_grid(k_max: f64) -> Vec<f64> {
    let mut ks = vec![
        0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 1.3, 1.6, 2.0,
    ];
    let mut k = 2.5;
    while k <= k_max + 1e-9 {
        ks.push(k);
        k += 0.5;
    }
    ks.retain(|v| *v <= k_max + 1e-9);
    ks
}

/// The fitted range of reduced frequency at a Mach number.
pub type Range = Box<dyn Fn(f64) -> f64>;

/// The fit of the case's airfoil, and the fitted range at each Mach number.
pub fn case_fit(case: &Case) -> Result<(Rfa, Table, Range), String> {
    let cfg = &case.rotor;
    let s = &cfg.rfa;
    let b_over_r = 0.5 * cfg.rotor.chord;
    let tip_mach = case.scaling.tip_mach();
    let (k_max, n_max) = (s.k_max, s.max_harmonic);
    let limit = move |m: f64| fitted_range(m, k_max, n_max, b_over_r, tip_mach);
    let table = Table::compute(
        cfg.flap_hinge(),
        cfg.elastic_axis(),
        &s.machs,
        &k_grid(s.k_max),
        s.panels,
        &limit,
    )?;
    let rfa = fit(&table, s.lags)?;
    Ok((rfa, table, Box::new(limit)))
}

/// Cl, Cm and Ch per unit of each of the four generalized motions, at one k.
type Airloads = [[C64; 4]; 3];

/// The exact (doublet-lattice) and fitted responses to one motion over a Mach number's
/// fitted range of reduced frequency.
struct Response {
    /// Reduced frequencies, 0 to the fitted range.
    ks: Vec<f64>,
    /// Doublet-lattice airloads at each k.
    exact: Vec<Airloads>,
    /// RFA airloads at each k.
    fitted: Vec<Airloads>,
    /// Largest |exact - fitted| relative to the element's largest |exact|.
    worst: f64,
}

/// The table, the JSON and the plot files for Mach number `mach` and motion `motion`.
pub fn run(
    case: &Case,
    mach: f64,
    motion: &str,
    out: &Path,
) -> Result<(String, serde_json::Value, Vec<PathBuf>), String> {
    let m_idx = MOTIONS
        .iter()
        .position(|m| m.eq_ignore_ascii_case(motion))
        .ok_or_else(|| format!("--motion {motion}: one of {}", MOTIONS.join(", ")))?;
    if !(0.0..0.9).contains(&mach) {
        return Err(format!("--mach {mach}: must be in [0, 0.9)"));
    }
    let (rfa, table, limit) = case_fit(case)?;
    let errs = rfa.error_per_mach();
    let mut text = fit_text(case, &rfa, &table, &errs);
    let k_top = limit(mach);
    let r = response(case, &rfa, mach, m_idx, k_top)?;
    text.push_str(&format!(
        "response to {} at M = {mach:.3} (k 0 to {k_top:.3}): largest fit error {:.3}%{}\n",
        MOTIONS[m_idx],
        100.0 * r.worst,
        if table.machs.iter().any(|m| (m - mach).abs() < 1e-12) {
            ""
        } else {
            " (Mach interpolated between fitted ones)"
        }
    ));
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let files = plot_response(out, &r, mach, m_idx)?;
    let cplx = |v: &Vec<Airloads>| -> serde_json::Value {
        json!(LOADS
            .iter()
            .enumerate()
            .map(|(l, n)| (
                n.to_string(),
                json!(v
                    .iter()
                    .map(|q| [q[l][m_idx].re, q[l][m_idx].im])
                    .collect::<Vec<_>>())
            ))
            .collect::<serde_json::Map<_, _>>())
    };
    let value = json!({
        "lags": rfa.poles.len(),
        "poles": rfa.poles,
        "machs": table.machs,
        "fitted_range_k": table.ks.iter().map(|k| k.last().copied().unwrap_or(0.0)).collect::<Vec<_>>(),
        "max_error_pct": errs.iter().map(|e| 100.0 * e).collect::<Vec<_>>(),
        "element_error_pct": rfa.errors.iter().map(|e| e.iter().map(|r| r.iter().map(|v| 100.0 * v).collect::<Vec<_>>()).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "loads": LOADS,
        "motions": MOTIONS,
        "response": {"mach": mach, "motion": MOTIONS[m_idx], "k": r.ks, "exact": cplx(&r.exact), "rfa": cplx(&r.fitted),
                     "max_error_pct": 100.0 * r.worst},
    });
    Ok((text, value, files))
}

/// The fit's lines of the table: poles, airfoil, and the fitted range and error per
/// Mach number.
fn fit_text(case: &Case, rfa: &Rfa, table: &Table, errs: &[f64]) -> String {
    let cfg = &case.rotor;
    let mut text = format!(
        "RFA (Roger, eq. 8): {} lag terms, poles gamma_n = {} (per semichord)\n\
         airfoil: flap hinge c = {:.3}, moment axis a = {:.3} (semichords aft of mid-chord); \
         tip Mach {:.3}, b/R {:.4}\n\
         Mach   fitted range k <=   max error (each element relative to its largest |Q|)\n",
        rfa.poles.len(),
        rfa.poles
            .iter()
            .map(|p| format!("{p:.4}"))
            .collect::<Vec<_>>()
            .join(", "),
        cfg.flap_hinge(),
        cfg.elastic_axis(),
        case.scaling.tip_mach(),
        0.5 * cfg.rotor.chord
    );
    for ((m, ks), e) in table.machs.iter().zip(&table.ks).zip(errs) {
        text.push_str(&format!(
            "{m:<6.2} {:<20.3} {:.3}%\n",
            ks.last().copied().unwrap_or(0.0),
            100.0 * e
        ));
    }
    text
}

/// Exact and fitted responses to motion `m_idx` at Mach `mach`, k from 0 to `k_top`.
fn response(
    case: &Case,
    rfa: &Rfa,
    mach: f64,
    m_idx: usize,
    k_top: f64,
) -> Result<Response, String> {
    let cfg = &case.rotor;
    let ks: Vec<f64> = (0..=40).map(|i| k_top * i as f64 / 40.0).collect();
    let panels = cfg.rfa.panels;
    let (hinge, axis) = (cfg.flap_hinge(), cfg.elastic_axis());
    let exact = ks
        .iter()
        .map(|&k| airloads(panels, hinge, axis, k.max(1e-9), mach))
        .collect::<Result<Vec<_>, _>>()?;
    let fitted: Vec<_> = ks.iter().map(|&k| rfa.eval(mach, k)).collect();
    let mut worst = 0.0f64;
    for (e, f) in exact.iter().zip(&fitted) {
        for l in 0..3 {
            let scale = exact
                .iter()
                .map(|q| q[l][m_idx].norm())
                .fold(0.0, f64::max)
                .max(1e-12);
            worst = worst.max((e[l][m_idx] - f[l][m_idx]).norm() / scale);
        }
    }
    Ok(Response {
        ks,
        exact,
        fitted,
        worst,
    })
}

/// One plot per load (Cl, Cm, Ch): real and imaginary parts, exact and RFA, against k.
fn plot_response(
    out: &Path,
    r: &Response,
    mach: f64,
    m_idx: usize,
) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for (l, name) in LOADS.iter().enumerate() {
        let pick = |v: &Vec<Airloads>, re: bool| -> Vec<(f64, f64)> {
            r.ks.iter()
                .zip(v)
                .map(|(k, q)| (*k, if re { q[l][m_idx].re } else { q[l][m_idx].im }))
                .collect()
        };
        let series = vec![
            Series {
                label: format!("Re {name}, doublet lattice"),
                points: pick(&r.exact, true),
            },
            Series {
                label: format!("Re {name}, RFA"),
                points: pick(&r.fitted, true),
            },
            Series {
                label: format!("Im {name}, doublet lattice"),
                points: pick(&r.exact, false),
            },
            Series {
                label: format!("Im {name}, RFA"),
                points: pick(&r.fitted, false),
            },
        ];
        let (f, errors) = line_plot(
            out,
            &format!(
                "rfa_{}_{}",
                name.to_lowercase(),
                MOTIONS[m_idx].to_lowercase()
            ),
            &format!(
                "{name} per unit {} at M = {mach:.2}: exact vs RFA",
                MOTIONS[m_idx]
            ),
            "reduced frequency k = omega b / U",
            &format!("{name} (per unit generalized motion)"),
            &series,
            false,
        );
        if f.is_empty() {
            return Err(errors.join("; "));
        }
        files.extend(f);
    }
    Ok(files)
}

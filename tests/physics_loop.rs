//! The libraries together: the rotor as a filter on simulated loads, and the closed
//! loop of the mu = 0.30 case (converges, reduces vibration, deterministic).

use acf::case::load_case;
use acf::inprocess::run_closed_loop;
use acf::summary::summary_json;
use hub_analyzer::{analyze, hub_harmonic_pairs, rebuild_hub_nb_from_harmonics, AnalyzerParams};
use rotor_sim::config::RotorConfig;
use rotor_sim::flap::FlapHarmonics;
use rotor_sim::rotor::Rotor;
use rotor_sim::scaling::Scaling;
use rotor_sim_node::messages::revolution_samples;
use std::path::Path;

/// The summed Nb/rev fixed-frame hub loads equal those rebuilt
/// from one blade's (Nb-1), Nb and (Nb+1)/rev rotating-frame root loads (Johnson,
/// "Helicopter Theory", 1980, section 12.1), here on the trimmed mu = 0.30 response
/// with 3/rev and 5/rev flap motion, for every blade.
#[test]
fn rotor_as_a_filter_on_simulated_loads() {
    let cfg = RotorConfig::default();
    let mut rotor = Rotor::new(cfg).unwrap();
    rotor.set_flap(FlapHarmonics {
        harmonics: vec![3, 5],
        cos: vec![0.03, 0.0],
        sin: vec![0.0, -0.02],
    });
    let mut last = None;
    for _ in 0..80 {
        let r = rotor.run_revolution().unwrap();
        let done = r.trim_converged && r.periodicity_residual < 1e-9;
        last = Some(r);
        if done {
            break;
        }
    }
    let r = last.unwrap();
    assert!(
        r.periodicity_residual < 1e-9,
        "not periodic: {:e}",
        r.periodicity_residual
    );
    let sc = Scaling {
        radius_m: 4.91,
        omega_rad_s: 44.4,
        mass_per_length_kg_m: 5.567,
        air_density_kg_m3: 1.225,
        speed_of_sound_m_s: 340.3,
    };
    let h = analyze(
        &revolution_samples(&r, &sc, -1.0),
        &AnalyzerParams::default(),
    )
    .unwrap();
    let hub = hub_harmonic_pairs(&h, 4).unwrap();
    let scale = hub.iter().map(|(c, s)| c.hypot(*s)).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for b in 0..4 {
        let rebuilt = rebuild_hub_nb_from_harmonics(&h, b).unwrap();
        for (i, ((c, s), (rc, rs))) in hub.iter().zip(&rebuilt).enumerate() {
            assert!(
                (c - rc).abs() < 1e-6 * scale && (s - rs).abs() < 1e-6 * scale,
                "blade {b}, load {i}: hub ({c:e}, {s:e}) vs rebuilt ({rc:e}, {rs:e})"
            );
        }
    }
    // Harmonics that are not multiples of Nb cancel in the fixed frame.
    let n1 = hub_harmonic_pairs(&h, 1).unwrap();
    assert!(
        n1.iter()
            .all(|(c, s)| c.abs() < 1e-6 * scale && s.abs() < 1e-6 * scale),
        "{n1:?}"
    );
}

/// mu = 0.30 closed loop: converges, sqrt(J_z) falls by at least 80% (the paper
/// reports over 90% in amplitude at mu = 0.30, section 6.1), within the flap limits;
/// and a second run gives the same summary bit for bit (wall time aside).
#[test]
fn closed_loop_mu030_converges_and_is_deterministic() {
    let case = load_case(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/mu030_qs_uniform.yaml"
        )),
        &[],
    )
    .unwrap();
    let a = run_closed_loop(&case, &mut |_| {});
    assert!(a.error.is_none(), "{:?}", a.error);
    assert!(a.converged(), "controller did not converge");
    let sa = summary_json(&case, &a, 0.0, "test");
    let red = sa["vibration"]["reduction_pct"].as_f64().unwrap();
    assert!(red >= 80.0, "sqrt(J_z) reduction {red}%");
    assert!(sa["trim"]["converged"].as_bool().unwrap());
    let peak = sa["flap"]["peak_deg"].as_f64().unwrap();
    assert!(
        peak <= case.controller.delta_max.to_degrees() * 1.001,
        "peak flap {peak} deg"
    );
    // Where the revolutions went: one response per flap input flown (the baseline,
    // each identification perturbation, each control step), together the whole run,
    // each ended by the settle tests; the perturbations come 2 per flap harmonic.
    let responses = sa["controller"]["responses"].as_array().unwrap();
    let total: u64 = responses
        .iter()
        .map(|r| r["revolutions"].as_u64().unwrap())
        .sum();
    assert_eq!(total, sa["history"].as_array().unwrap().len() as u64);
    assert_eq!(responses[0]["phase"], "wait_settle");
    assert!(
        responses.iter().all(|r| r["settled"] == true),
        "{responses:?}"
    );
    let perturbations = responses
        .iter()
        .filter(|r| r["phase"] == "identify")
        .count();
    let inputs = 2 * case.controller.harmonics.len();
    assert!(
        perturbations > 0 && perturbations % inputs == 0,
        "{perturbations} perturbations for {inputs} inputs"
    );
    let b = run_closed_loop(&case, &mut |_| {});
    let sb = summary_json(&case, &b, 0.0, "test");
    assert_eq!(sa, sb, "two runs differ");
}

/// How the controller's steps ended: "converged", "saturated" or "hold".
fn status(r: &acf::record::MessageRecord) -> String {
    r.last_status().map(|s| s.phase.clone()).unwrap_or_default()
}

/// The free wake (inflow.model: free_wake, paper section 2) closes the loop at
/// mu = 0.15, the paper's BVI case: trim and the eq. 6 residual converge, the
/// controller's steps end at the flap limit (saturated), the flap stays within its limit, and sqrt(J_z) falls. Not the paper's
/// 80% (section 6.1): the flap saturates at the 20 deg limit with about 60%; the
/// closing note of the free-wake issue says why.
#[test]
fn closed_loop_mu015_free_wake_converges() {
    let case = load_case(
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/mu015_qs_free_wake.yaml"
        )),
        &[],
    )
    .unwrap();
    let a = run_closed_loop(&case, &mut |_| {});
    assert!(a.error.is_none(), "{:?}", a.error);
    // The rigid blade pins the flap at its limit: the steps end saturated, not
    // converged (the elastic blade of params/paper_mu015_qs.yaml is the paper's case).
    assert_eq!(
        status(&a),
        "saturated",
        "controller did not end at its limit"
    );
    let s = summary_json(&case, &a, 0.0, "test");
    assert_eq!(s["models"]["inflow"], "free_wake");
    assert!(s["trim"]["converged"].as_bool().unwrap());
    let red = s["vibration"]["reduction_pct"].as_f64().unwrap();
    assert!(red >= 40.0, "sqrt(J_z) reduction {red}%");
    let peak = s["flap"]["peak_deg"].as_f64().unwrap();
    assert!(
        peak <= case.controller.delta_max.to_degrees() * 1.001,
        "peak flap {peak} deg"
    );
}

/// The elastic blade (blade.model: elastic) closes the loop at mu = 0.30 and 0.15 like
/// the rigid one: controller and trim converge, sqrt(J_z) falls by at least 80% (the
/// paper's control studies use the elastic blade, section 6.1), the flap stays within
/// its limit. And the trim agrees with the rigid blade's: the rigid blade is matched to
/// this one's first flap frequency and root moment per tip deflection, so the controls
/// that balance the helicopter, set mostly by the first flap mode, agree to a fraction
/// of a degree (collective and shaft angle within 0.2 deg, cyclics within 1 deg; the
/// cyclics feel the higher modes and the elastic twist).
#[test]
fn elastic_blade_closed_loops_mu030_and_mu015_qs_and_rfa() {
    for (elastic, rigid) in [
        ("mu030_qs_uniform_elastic.yaml", "mu030_qs_uniform.yaml"),
        ("mu015_qs_uniform_elastic.yaml", "mu015_qs_uniform.yaml"),
    ] {
        let load = |f: &str| {
            load_case(
                &Path::new(env!("CARGO_MANIFEST_DIR")).join("params").join(f),
                &[],
            )
            .unwrap()
        };
        let (ce, cr) = (load(elastic), load(rigid));
        assert_eq!(ce.rotor.blade_model, rotor_sim::config::BladeModel::Elastic);
        let e = run_closed_loop(&ce, &mut |_| {});
        assert!(e.error.is_none(), "{elastic}: {:?}", e.error);
        assert!(e.converged(), "{elastic}: controller did not converge");
        let se = summary_json(&ce, &e, 0.0, "test");
        let red = se["vibration"]["reduction_pct"].as_f64().unwrap();
        assert!(red >= 80.0, "{elastic}: sqrt(J_z) reduction {red}%");
        assert!(se["trim"]["converged"].as_bool().unwrap());
        assert_eq!(se["models"]["blade"], "elastic");
        let peak = se["flap"]["peak_deg"].as_f64().unwrap();
        assert!(peak <= ce.controller.delta_max.to_degrees() * 1.001);
        // The same blade and inflow with the RFA aerodynamics: the loop closes too, and,
        // as the paper finds (section 6.1, Figs. 10-11 and 14-15; conclusions 3 and 6),
        // RFA needs larger flap angles and more flap power than quasisteady theory.
        let rfa_file = elastic.replace("_qs_", "_rfa_");
        let ca = load(&rfa_file);
        assert_eq!(ca.rotor.aero_model, rotor_sim::config::AeroModel::Rfa);
        let a = run_closed_loop(&ca, &mut |_| {});
        assert!(a.error.is_none(), "{rfa_file}: {:?}", a.error);
        assert!(a.converged(), "{rfa_file}: controller did not converge");
        let sa = summary_json(&ca, &a, 0.0, "test");
        assert_eq!(sa["models"]["aero"], "rfa");
        let red_a = sa["vibration"]["reduction_pct"].as_f64().unwrap();
        assert!(red_a >= 80.0, "{rfa_file}: sqrt(J_z) reduction {red_a}%");
        let peak_a = sa["flap"]["peak_deg"].as_f64().unwrap();
        assert!(
            peak_a > peak,
            "{rfa_file}: peak flap RFA {peak_a} vs QS {peak}"
        );
        let (pa, pq) = (
            sa["flap_power"]["mean_abs"].as_f64().unwrap(),
            se["flap_power"]["mean_abs"].as_f64().unwrap(),
        );
        assert!(pa > pq, "{rfa_file}: mean |P| RFA {pa:e} vs QS {pq:e}");
        let r = run_closed_loop(&cr, &mut |_| {});
        let sr = summary_json(&cr, &r, 0.0, "test");
        for (key, tol) in [
            ("theta_0_deg", 0.2),
            ("alpha_r_deg", 0.2),
            ("theta_1c_deg", 1.0),
            ("theta_1s_deg", 1.0),
        ] {
            let (a, b) = (
                se["trim"][key].as_f64().unwrap(),
                sr["trim"][key].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() < tol,
                "{elastic}: {key} elastic {a} rigid {b}"
            );
        }
    }
}

/// The free wake with the RFA aerodynamics (params/mu015_rfa_free_wake.yaml and
/// mu030_rfa_free_wake.yaml: the rigid blade of the quasisteady free-wake cases) closes
/// the loop at both speeds: trim, eq. 6 and the controller converge, the flap stays
/// within its limit, sqrt(J_z) falls. And, as the paper finds (section 6.1,
/// conclusion 6), the BVI case at mu = 0.15 takes more flap power than mu = 0.30
/// (the paper: about ten times; here about twice, with the flap saturated at its
/// 20 deg limit in both).
#[test]
fn rfa_free_wake_closed_loops_mu015_and_mu030() {
    let mut power = Vec::new();
    for f in ["mu015_rfa_free_wake.yaml", "mu030_rfa_free_wake.yaml"] {
        let case = load_case(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("params").join(f),
            &[],
        )
        .unwrap();
        let a = run_closed_loop(&case, &mut |_| {});
        assert!(a.error.is_none(), "{f}: {:?}", a.error);
        assert!(
            a.converged() || status(&a) == "saturated",
            "{f}: the steps did not end by the convergence test ({})",
            status(&a)
        );
        let s = summary_json(&case, &a, 0.0, "test");
        assert_eq!(s["models"]["aero"], "rfa");
        assert_eq!(s["models"]["inflow"], "free_wake");
        assert!(s["trim"]["converged"].as_bool().unwrap(), "{f}: trim");
        let red = s["vibration"]["reduction_pct"].as_f64().unwrap();
        assert!(red >= 40.0, "{f}: sqrt(J_z) reduction {red}%");
        let peak = s["flap"]["peak_deg"].as_f64().unwrap();
        assert!(
            peak <= case.controller.delta_max.to_degrees() * 1.001,
            "{f}: peak flap {peak} deg"
        );
        power.push(s["flap_power"]["mean_abs"].as_f64().unwrap());
    }
    assert!(
        power[0] > power[1],
        "mean |P| at mu 0.15 {:e} vs mu 0.30 {:e}",
        power[0],
        power[1]
    );
}

/// The relaxation guard (`inflow.relaxation_guard`, on by default) on the rigid-blade
/// RFA free-wake case at mu = 0.30: the relaxed inflow iteration has a slowly decaying
/// period-2 mode there (the trim residual alternating 5.8e-4 / 1.7e-4 at revolution
/// 20), which the guard halves the relaxation on, so the baseline settles about 20
/// revolutions sooner (32 against 52, as measured), at the same fixed point.
#[test]
fn relaxation_guard_settles_the_mu030_rfa_free_wake_baseline_sooner() {
    use acf_common::ParamValue;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("params/mu030_rfa_free_wake.yaml");
    let baseline = |guard: bool| {
        let ov = vec![
            (
                "rotor_sim".to_string(),
                "inflow.relaxation_guard".to_string(),
                ParamValue::Bool(guard),
            ),
            (
                "rotor_sim".to_string(),
                "run.max_revolutions".to_string(),
                ParamValue::Integer(60),
            ),
        ];
        let case = load_case(&path, &ov).unwrap();
        let rec = run_closed_loop(&case, &mut |_| {});
        // Stopped at run.max_revolutions, past the baseline: nothing else.
        assert!(
            rec.error
                .as_deref()
                .is_none_or(|e| e.contains("run.max_revolutions")),
            "guard {guard}: {:?}",
            rec.error
        );
        let s = summary_json(&case, &rec, 0.0, "test");
        let at = s["history"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["phase"] == "baseline")
            .and_then(|r| r["revolution"].as_u64())
            .unwrap_or_else(|| panic!("guard {guard}: no baseline in 60 revolutions"));
        (at, s["vibration"]["baseline_sqrt_jz"].as_f64().unwrap())
    };
    let (at_off, jz_off) = baseline(false);
    let (at_on, jz_on) = baseline(true);
    assert!(
        at_on + 10 <= at_off,
        "baseline at revolution {at_on} with the guard, {at_off} without"
    );
    assert!(
        (jz_on - jz_off).abs() < 2e-4 * jz_off,
        "baseline sqrt(J_z) {jz_on:e} with the guard, {jz_off:e} without"
    );
}

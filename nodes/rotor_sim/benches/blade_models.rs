//! Revolutions per wall second, elastic vs rigid blade and RFA vs quasisteady
//! aerodynamics, uniform inflow (issues 5 and 6). Table 1 at mu = 0.30, trim held at a settled state, no flap: the cost
//! of integrating the blades, not of trimming. Prints medians of repeated runs and
//! the ratio; machines here are noisy, so read the ratio, not the absolutes.
//!
//!   cargo bench -p rotor_sim --bench blade_models

use rotor_sim::config::{AeroModel, BladeModel, RotorConfig};
use rotor_sim::rotor::Rotor;
use rotor_sim::structure::blade::Blade;
use rotor_sim::structure::io::BladeOutput;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn rotor(model: BladeModel, aero: AeroModel) -> Rotor {
    let mut cfg = RotorConfig {
        blade_model: model,
        aero_model: aero,
        ..Default::default()
    };
    cfg.trim.held = true;
    cfg.solver.periodic_shooting = false;
    let mut r = Rotor::new(cfg).expect("Table 1 rotor");
    r.set_trim_enabled(false);
    // Past the start-up transient.
    for _ in 0..3 {
        r.run_revolution().expect("settles");
    }
    r
}

fn main() {
    // `cargo bench -p rotor_sim --bench blade_models -- elastic` runs only the row
    // named "elastic" (for a profiler); the ratios need all four.
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let reps = 7;
    let mut rows = Vec::new();
    for (name, model, aero) in [
        ("rigid", BladeModel::Rigid, AeroModel::Quasisteady),
        ("elastic", BladeModel::Elastic, AeroModel::Quasisteady),
        ("rigid rfa", BladeModel::Rigid, AeroModel::Rfa),
        ("elastic rfa", BladeModel::Elastic, AeroModel::Rfa),
    ] {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let mut r = rotor(model, aero);
        let times: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                r.run_revolution().expect("revolution");
                t.elapsed().as_secs_f64()
            })
            .collect();
        // One derivative evaluation (with outputs), the inner cost.
        let b = Blade::new(r.config(), 0).expect("blade");
        let x = vec![0.01; b.states()];
        let mut dx = vec![0.0; b.states()];
        let u = rotor_sim::structure::io::BladeInput {
            psi: 0.3,
            theta: [0.15, 0.01, 0.0],
            delta: [0.01, 0.0, 0.0],
            free_stream: nalgebra::Vector3::new(0.3, 0.0, -0.02),
            t: 0.0,
            inflow: [0.04, 0.0, 0.0],
            induced: None,
        };
        let evals = 2000;
        let eval_times: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..evals {
                    let mut o = BladeOutput::default();
                    b.derivatives(&x, &u, None, Some(&mut o), &mut dx);
                    std::hint::black_box(&dx);
                }
                t.elapsed().as_secs_f64() / evals as f64
            })
            .collect();
        let per_rev = median(times);
        let per_eval = median(eval_times);
        println!(
            "{name:<12} states {:>2}  revolution {:>8.2} ms (median of {reps})  {:>7.2} rev/s  derivative {:>7.2} us",
            b.states(),
            per_rev * 1e3,
            1.0 / per_rev,
            per_eval * 1e6
        );
        rows.push(per_rev);
    }
    if rows.len() < 4 {
        return;
    }
    println!(
        "elastic / rigid time per revolution (quasisteady): {:.2}",
        rows[1] / rows[0]
    );
    println!(
        "RFA / quasisteady time per revolution: rigid {:.2}, elastic {:.2}",
        rows[2] / rows[0],
        rows[3] / rows[1]
    );
}

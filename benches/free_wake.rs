//! Free-wake performance (issue "the BVI closed loop in seconds"), one run, medians:
//!
//! 1. the Biot-Savart kernel (`rotor_sim::inflow::vortex::induce`): interactions per second of
//!    the dispatched build (AVX-512 or AVX2 when the CPU has them), of the portable
//!    build of the same structure-of-arrays code, and of a plain scalar version of the
//!    same arithmetic kept here (array of structures, one point at a time); FLOPs per
//!    interaction counted from the kernel's code; the machine's peak and the fraction
//!    reached;
//! 2. the wall time of the whole mu = 0.15 free-wake closed loop
//!    (`params/mu015_qs_free_wake.yaml`: trim, baseline, controller to convergence) at
//!    its default resolution, with the number of geometry sweeps.
//!
//! `cargo bench --bench free_wake` (add `-- --quick` for the kernel only).

use rotor_sim::inflow::vortex::{induce, induce_portable, Core, Points, Segments};
use std::time::Instant;

/// Add/multiply operations per interaction in the inner loop of `vortex::kernel` and
/// `induce`, counted from the code: r1, r2 (6), r1 x r2 (9), |c|^2 (5), |r1|, |r2|
/// (5 + 5), the two dot products, each times the other norm, and their difference
/// (13), the Vatistas denominator (2; rc^4 l^4 is per segment), |r1| |r2| den (2),
/// c k (3), Gamma/(4 pi) v (3), the sum (3).
const ADD_MUL: f64 = 56.0;
/// Square roots per interaction: |r1|, |r2| and the Vatistas denominator.
const SQRT: f64 = 3.0;
/// Divisions per interaction: the numerator over |r1| |r2| den.
const DIV: f64 = 1.0;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    v[v.len() / 2]
}

/// A deterministic cloud like one instant of the default wake: points on a helix-ish
/// band, segments along a skewed helix (LCG, no dependency).
fn problem(n_points: usize, n_segs: usize) -> (Points, Segments) {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut pts = Points::default();
    for _ in 0..n_points {
        let (r, a) = (0.2 + 0.8 * rnd(), std::f64::consts::TAU * rnd());
        pts.push(&nalgebra::Vector3::new(
            r * a.cos(),
            r * a.sin(),
            0.05 * (rnd() - 0.5),
        ));
    }
    let mut segs = Segments::default();
    for k in 0..n_segs {
        let phi = 0.087 * k as f64;
        let p = |phi: f64| nalgebra::Vector3::new(phi.cos() + 0.15 * phi, phi.sin(), -0.02 * phi);
        segs.push(&p(phi), &p(phi + 0.087), 0.01 * (1.0 + rnd()), 0.0055);
    }
    (pts, segs)
}

/// The plain scalar version of `induce`'s arithmetic: arrays of structures, one point
/// at a time, the segment sum innermost (a sum the compiler may not reorder, so it
/// stays scalar).
#[inline(never)]
fn induce_scalar(
    points: &[[f64; 3]],
    segs: &[([f64; 3], [f64; 3], f64, f64)],
    out: &mut [[f64; 3]],
) {
    const TINY: f64 = 1e-300;
    for (p, o) in points.iter().zip(out.iter_mut()) {
        for &(a, b, gamma, rc2) in segs {
            let r1 = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
            let r2 = [p[0] - b[0], p[1] - b[1], p[2] - b[2]];
            let r0 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let c = [
                r1[1] * r2[2] - r1[2] * r2[1],
                r1[2] * r2[0] - r1[0] * r2[2],
                r1[0] * r2[1] - r1[1] * r2[0],
            ];
            let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            let l2 = r0[0] * r0[0] + r0[1] * r0[1] + r0[2] * r0[2];
            let n1 = (r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2])
                .max(TINY)
                .sqrt();
            let n2 = (r2[0] * r2[0] + r2[1] * r2[1] + r2[2] * r2[2])
                .max(TINY)
                .sqrt();
            let num = (r0[0] * r1[0] + r0[1] * r1[1] + r0[2] * r1[2]) * n2
                - (r0[0] * r2[0] + r0[1] * r2[1] + r0[2] * r2[2]) * n1;
            let den = (rc2 * rc2 * l2 * l2 + c2 * c2).max(TINY).sqrt();
            let k = num / (n1 * n2 * den);
            let g = gamma / (4.0 * std::f64::consts::PI);
            o[0] += g * (c[0] * k);
            o[1] += g * (c[1] * k);
            o[2] += g * (c[2] * k);
        }
    }
}

/// Peak double-precision rate of this machine, FLOP/s: cores x clock x (2 FMA ports x
/// vector width x 2), from /proc/cpuinfo; and the same without FMA (the kernel uses
/// none, to stay bit-identical across builds).
fn peak() -> (String, f64, f64, f64, usize) {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .unwrap_or("unknown")
        .trim()
        .to_string();
    let mhz: f64 = info
        .lines()
        .filter(|l| l.starts_with("cpu MHz"))
        .filter_map(|l| l.split(':').nth(1)?.trim().parse().ok())
        .fold(0.0, f64::max);
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let width = if std::arch::is_x86_feature_detected!("avx512f") {
        8.0
    } else if std::arch::is_x86_feature_detected!("avx2") {
        4.0
    } else {
        2.0
    };
    let ghz = mhz / 1000.0;
    let fma_peak = cores as f64 * ghz * 1e9 * 2.0 * width * 2.0;
    let nofma_peak = cores as f64 * ghz * 1e9 * 2.0 * width;
    (model, ghz, fma_peak, nofma_peak, cores)
}

fn kernel_bench() {
    // One instant of the default mu = 0.15 wake's node-velocity sum: 4 blades x 217
    // nodes against about 1180 segments.
    let (np, ns) = (868, 1180);
    let (pts, segs) = problem(np, ns);
    let reps = 15;
    let time = |f: &mut dyn FnMut()| {
        median(
            (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    let mut out = Points::zeros(np);
    let t_simd = time(&mut || {
        out = Points::zeros(np);
        induce(&pts, &segs, Core::Vatistas2, &mut out);
        std::hint::black_box(&out);
    });
    let simd_out = out.clone();
    let t_port = time(&mut || {
        out = Points::zeros(np);
        induce_portable(&pts, &segs, Core::Vatistas2, &mut out);
        std::hint::black_box(&out);
    });
    let aos_p: Vec<[f64; 3]> = (0..np)
        .map(|i| {
            let p = pts.get(i);
            [p.x, p.y, p.z]
        })
        .collect();
    let aos_s: Vec<([f64; 3], [f64; 3], f64, f64)> = (0..ns)
        .map(|k| {
            (
                [segs.ax[k], segs.ay[k], segs.az[k]],
                [segs.bx[k], segs.by[k], segs.bz[k]],
                segs.gamma[k],
                segs.rc2[k],
            )
        })
        .collect();
    let mut aos_out = vec![[0.0; 3]; np];
    let t_scalar = time(&mut || {
        aos_out = vec![[0.0; 3]; np];
        induce_scalar(&aos_p, &aos_s, &mut aos_out);
        std::hint::black_box(&aos_out);
    });
    let worst = (0..np)
        .map(|i| {
            let (a, b) = (simd_out.get(i), aos_out[i]);
            (a.x - b[0])
                .abs()
                .max((a.y - b[1]).abs())
                .max((a.z - b[2]).abs())
        })
        .fold(0.0, f64::max);
    let inter = (np * ns) as f64;
    let flops = ADD_MUL + SQRT + DIV;
    let (model, ghz, fma_peak, nofma_peak, cores) = peak();
    let simd = if std::arch::is_x86_feature_detected!("avx512f") {
        "AVX-512"
    } else if std::arch::is_x86_feature_detected!("avx2") {
        "AVX2"
    } else {
        "portable"
    };
    println!("Biot-Savart kernel, {np} points x {ns} segments, one thread, median of {reps}:");
    println!("  FLOPs per interaction (from the code): {ADD_MUL} add/mul + {SQRT} sqrt + {DIV} div = {flops}");
    for (name, t) in [
        (simd, t_simd),
        ("portable SoA (SSE2)", t_port),
        ("plain scalar (AoS)", t_scalar),
    ] {
        println!(
            "  {name:<22} {:8.3} ms  {:7.1} M interactions/s  {:6.2} GFLOP/s",
            1e3 * t,
            inter / t / 1e6,
            inter * flops / t / 1e9
        );
    }
    println!(
        "  speed-up over the plain scalar version: {:.2}x ({simd}), {:.2}x (portable)",
        t_scalar / t_simd,
        t_scalar / t_port
    );
    println!("  largest difference from the scalar version: {worst:.2e} (summation order)");
    let one_core_fma = fma_peak / cores as f64;
    let one_core_nofma = nofma_peak / cores as f64;
    println!(
        "machine: {model}, {cores} cores, {ghz:.2} GHz (highest cpu MHz in /proc/cpuinfo)\n  \
         peak per core {:.1} GFLOP/s with FMA (2 FMA ports x {} doubles x 2), {:.1} without;\n  \
         reached {:.1}% of the FMA peak, {:.1}% of the no-FMA peak (one core; sqrt and div\n  \
         are not pipelined like add and multiply: they bound this kernel)",
        one_core_fma / 1e9,
        if simd == "AVX-512" { 8 } else { 4 },
        one_core_nofma / 1e9,
        100.0 * inter * flops / t_simd / one_core_fma,
        100.0 * inter * flops / t_simd / one_core_nofma,
    );
}

fn closed_loop_bench() {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/params/mu015_qs_free_wake.yaml"
    ));
    let case = match acf::case::load_case(path, &[]) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let w = &case.rotor.wake;
    println!(
        "mu = 0.15 free-wake closed loop ({}): {:.0} deg step, {} turns, K_NW {}, tip core {:.4} R, {} panels, {} threads",
        path.display(),
        360.0 / w.steps as f64,
        w.turns,
        w.near_wake_steps,
        w.tip_core,
        w.radial_panels,
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
    );
    let t = Instant::now();
    let rec = acf::inprocess::run_closed_loop(&case, &mut |_| {});
    let wall = t.elapsed().as_secs_f64();
    let s = acf::summary::summary_json(&case, &rec, wall, "bench");
    println!(
        "  wall {wall:.1} s, {} revolutions, controller converged {}, sqrt(J_z) reduction {:.1}%",
        s["revolutions"],
        rec.converged(),
        s["vibration"]["reduction_pct"].as_f64().unwrap_or(f64::NAN)
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    kernel_bench();
    if !quick {
        closed_loop_bench();
    }
}

//! The full BVI model's speed in one run (issue "the full BVI model in seconds"),
//! medians of repeated runs; read ratios more than absolutes, machines here are noisy:
//!
//! 1. the Biot-Savart kernel (`rotor_sim::inflow::vortex::induce`): interactions per
//!    second on one thread and on two (the points split between them; bit-identical),
//!    of the dispatched build (AVX-512 or AVX2, with FMA, when the CPU has them), of
//!    the portable build of the same structure-of-arrays code (no FMA), and of a plain
//!    scalar version of the textbook formula kept here (array of structures, one point
//!    at a time); FLOPs per interaction counted from the kernel's code; the machine's clock measured by a
//!    dependent integer-add chain, its instruction set as detected, the peak and the
//!    square-root/division limit measured from them, and the fractions reached;
//! 2. the elastic blade (Table 1, 3F/2L/2T, 360 steps, one core): revolutions per
//!    wall second, quasisteady and RFA, trim held, no shooting;
//! 3. the full BVI closed loop, `params/paper_mu015_rfa.yaml` in one process (elastic
//!    blade, RFA, free wake, the local controller): wall time and revolutions;
//! 4. the main job (`params/mu030_qs_uniform.yaml`) over DDS against in one process,
//!    both as `acf run` starts them (start-up and discovery included), 3 runs each;
//!    and the bags' MiB per 100 revolutions.
//!
//! `cargo build --release --workspace && cargo bench --bench bvi_model` (the DDS part
//! needs the node binaries beside `acf`); `-- --quick` for the kernel and the elastic
//! blade only, `-- --no-loop` to skip part 3 (about 2 minutes).

use rotor_sim::inflow::vortex::{induce, induce_portable, Core, Points, Segments};
use std::time::Instant;

/// Add/multiply operations per interaction in the inner loop of `vortex::kernel` and
/// `induce` (the Vatistas core), counted from the code, a fused multiply-add as two:
/// r1 (3), c = r0 x r1 (9), |c|^2 (5), r0.r1 (5), r0.r2 = r0.r1 - l^2 (1),
/// |r1|^2 l^2 and |r2|^2 l^2 (2 + 2), D = rc^4 l^4 + |c|^4 (2; rc^4 l^4 is per
/// segment), the two radicands (2), r0.r1 t2 - r0.r2 t1 (3), t1 t2 (1), Gamma k (1),
/// the sum Gamma k c (6). The plain scalar version computes the textbook form, 57.
const ADD_MUL: f64 = 42.0;
/// Square roots per interaction: t1 = sqrt(|r1|^2 D) and t2 = sqrt(|r2|^2 D).
const SQRT: f64 = 2.0;
/// Divisions per interaction: (r0.r1 t2 - r0.r2 t1) over t1 t2.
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

/// The plain scalar version of the Biot-Savart sum: the textbook form of the formula
/// (r1 x r2, |r1|, |r2| from r1 and r2, no fused operations), arrays of structures,
/// one point at a time, the segment sum innermost (a sum the compiler may not
/// reorder, so it stays scalar).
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
            let a1 = r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2];
            let a2 = r2[0] * r2[0] + r2[1] * r2[1] + r2[2] * r2[2];
            let d1 = r0[0] * r1[0] + r0[1] * r1[1] + r0[2] * r1[2];
            let d2 = r0[0] * r2[0] + r0[1] * r2[1] + r0[2] * r2[2];
            let d = rc2 * rc2 * l2 * l2 + c2 * c2;
            let t1 = (a1 * d).max(TINY).sqrt();
            let t2 = (a2 * d).max(TINY).sqrt();
            let k = (d1 * t2 - d2 * t1) / (t1 * t2);
            let g = gamma / (4.0 * std::f64::consts::PI);
            o[0] += g * (c[0] * k);
            o[1] += g * (c[1] * k);
            o[2] += g * (c[2] * k);
        }
    }
}

/// The clock this core runs at, Hz: a chain of dependent integer adds (one cycle
/// each on every x86-64 core) timed over about 0.2 s, the median of 5.
#[cfg(target_arch = "x86_64")]
fn measured_clock() -> f64 {
    let rounds = 2_000_000u64;
    median(
        (0..5)
            .map(|_| {
                let mut x = 0u64;
                let t = Instant::now();
                for _ in 0..rounds {
                    // SAFETY: 100 register adds, no memory access.
                    unsafe {
                        std::arch::asm!(".rept 100", "add {0}, 1", ".endr", inout(reg) x);
                    }
                }
                std::hint::black_box(x);
                (rounds * 100) as f64 / t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

#[cfg(not(target_arch = "x86_64"))]
fn measured_clock() -> f64 {
    f64::NAN
}

/// The widest vector instruction set this CPU has (as detected at run time) and its
/// doubles per vector.
fn instruction_set() -> (&'static str, f64) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return ("AVX-512F + FMA", 8.0);
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            let fma = std::arch::is_x86_feature_detected!("fma");
            return (if fma { "AVX2 + FMA" } else { "AVX2" }, 4.0);
        }
    }
    ("SSE2", 2.0)
}

/// Seconds per element of a square root and of a division over a long array, in the
/// dispatched build (the kernel's two throughput-bound operations), median of 7.
fn sqrt_div_cost() -> (f64, f64) {
    let n = 4096;
    let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let y: Vec<f64> = (0..n).map(|i| 2.0 + i as f64 * 1e-4).collect();
    let mut out = vec![0.0; n];
    let reps = 2000;
    let mut per = |op: &mut dyn FnMut(&mut [f64])| {
        median(
            (0..7)
                .map(|_| {
                    let t = Instant::now();
                    for _ in 0..reps {
                        op(&mut out);
                        std::hint::black_box(&out);
                    }
                    t.elapsed().as_secs_f64() / (reps * n) as f64
                })
                .collect(),
        )
    };
    let t_sqrt = per(&mut |o| vec_sqrt(&x, o));
    let t_div = per(&mut |o| vec_div(&x, &y, o));
    (t_sqrt, t_div)
}

fn vec_sqrt(x: &[f64], o: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked just above.
        return unsafe { sqrt_avx512(x, o) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { sqrt_avx2(x, o) };
    }
    sqrt_core(x, o)
}

fn vec_div(x: &[f64], y: &[f64], o: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F, checked just above.
        return unsafe { div_avx512(x, y, o) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just above.
        return unsafe { div_avx2(x, y, o) };
    }
    div_core(x, y, o)
}

#[inline(always)]
fn sqrt_core(x: &[f64], o: &mut [f64]) {
    for (o, x) in o.iter_mut().zip(x) {
        *o = x.sqrt();
    }
}

#[inline(always)]
fn div_core(x: &[f64], y: &[f64], o: &mut [f64]) {
    for ((o, x), y) in o.iter_mut().zip(x).zip(y) {
        *o = x / y;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn sqrt_avx512(x: &[f64], o: &mut [f64]) {
    sqrt_core(x, o)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sqrt_avx2(x: &[f64], o: &mut [f64]) {
    sqrt_core(x, o)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn div_avx512(x: &[f64], y: &[f64], o: &mut [f64]) {
    div_core(x, y, o)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn div_avx2(x: &[f64], y: &[f64], o: &mut [f64]) {
    div_core(x, y, o)
}

/// The points split in `threads` contiguous shares.
fn split(pts: &Points, threads: usize) -> Vec<Points> {
    let n = pts.len();
    let share = n.div_ceil(threads.max(1)).max(1);
    (0..n)
        .step_by(share)
        .map(|lo| {
            let mut p = Points::default();
            for i in lo..(lo + share).min(n) {
                p.push(&pts.get(i));
            }
            p
        })
        .collect()
}

/// `induce` on one thread per share of the points (each point's sum is the same
/// whichever thread does it), into `outs`.
fn induce_threads(shares: &[Points], segs: &Segments, outs: &mut [Points]) {
    std::thread::scope(|s| {
        for (p, o) in shares.iter().zip(outs.iter_mut()) {
            s.spawn(move || {
                *o = Points::zeros(p.len());
                induce(p, segs, Core::Vatistas2, o);
            });
        }
    });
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
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(2);
    let shares = split(&pts, threads);
    let mut outs = vec![Points::default(); shares.len()];
    let t_two = time(&mut || {
        induce_threads(&shares, &segs, &mut outs);
        std::hint::black_box(&outs);
    });
    let mut two = Points::default();
    for o in &outs {
        for i in 0..o.len() {
            two.push(&o.get(i));
        }
    }
    let identical = (0..np).all(|i| two.get(i) == simd_out.get(i));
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
    let (isa, width) = instruction_set();
    let clock = measured_clock();
    let (t_sqrt, t_div) = sqrt_div_cost();
    println!("Biot-Savart kernel, {np} points x {ns} segments, median of {reps}:");
    println!("  FLOPs per interaction (from the code): {ADD_MUL} add/mul + {SQRT} sqrt + {DIV} div = {flops}");
    for (name, t) in [
        (format!("{isa}, 1 thread"), t_simd),
        (format!("{isa}, {threads} threads"), t_two),
        ("portable SoA (SSE2), 1 thread".to_string(), t_port),
        ("plain scalar (AoS), 1 thread".to_string(), t_scalar),
    ] {
        println!(
            "  {name:<32} {:8.3} ms  {:7.1} M interactions/s  {:6.2} GFLOP/s",
            1e3 * t,
            inter / t / 1e6,
            inter * flops / t / 1e9
        );
    }
    println!(
        "  {threads} threads bit-identical to 1: {identical}; over 1 thread {:.2}x",
        t_simd / t_two
    );
    println!(
        "  speed-up over the plain scalar version: {:.2}x ({isa}), {:.2}x (portable)",
        t_scalar / t_simd,
        t_scalar / t_port
    );
    println!("  largest difference from the scalar version: {worst:.2e} (summation order, fused multiply-adds)");
    let peak_fma = clock * 2.0 * width * 2.0;
    let peak_nofma = clock * 2.0 * width;
    let limit = 1.0 / (SQRT * t_sqrt + DIV * t_div);
    println!(
        "machine: {isa} ({width} doubles a vector), clock {:.2} GHz measured (dependent integer adds)\n  \
         peak per core {:.1} GFLOP/s with FMA (2 FMA ports x {width} doubles x 2), {:.1} without\n  \
         square root {:.2} ns, division {:.2} ns per element measured ({:.1} and {:.1} cycles per vector):\n  \
         {SQRT} sqrt + {DIV} div bound the kernel at {:.0} M interactions/s per core\n  \
         one thread reached {:.1}% of that limit, {:.1}% of the FMA peak, {:.1}% of the no-FMA peak",
        clock / 1e9,
        peak_fma / 1e9,
        peak_nofma / 1e9,
        t_sqrt * 1e9,
        t_div * 1e9,
        t_sqrt * clock * width,
        t_div * clock * width,
        limit / 1e6,
        100.0 * inter / t_simd / limit,
        100.0 * inter * flops / t_simd / peak_fma,
        100.0 * inter * flops / t_simd / peak_nofma,
    );
}

/// Revolutions per wall second of the Table 1 elastic blade (3F/2L/2T, 360 steps, one
/// core), quasisteady and RFA, uniform inflow, trim held, no shooting: the cost of
/// integrating the blades. Median of 7 revolutions after 3 to settle.
fn elastic_bench() {
    use rotor_sim::config::{AeroModel, BladeModel, RotorConfig};
    println!("elastic blade, Table 1, 3F/2L/2T, 360 steps, trim held, no shooting, median of 7:");
    for (name, aero) in [
        ("quasisteady", AeroModel::Quasisteady),
        ("RFA", AeroModel::Rfa),
    ] {
        let mut cfg = RotorConfig {
            blade_model: BladeModel::Elastic,
            aero_model: aero,
            ..Default::default()
        };
        cfg.trim.held = true;
        cfg.solver.periodic_shooting = false;
        let mut r = rotor_sim::rotor::Rotor::new(cfg).expect("Table 1 rotor");
        r.set_trim_enabled(false);
        for _ in 0..3 {
            r.run_revolution().expect("settles");
        }
        let t = median(
            (0..7)
                .map(|_| {
                    let t = Instant::now();
                    r.run_revolution().expect("revolution");
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        );
        println!(
            "  {name:<12} {:7.2} ms per revolution, {:6.2} rev/s",
            1e3 * t,
            1.0 / t
        );
    }
}

/// The full BVI closed loop: `params/paper_mu015_rfa.yaml` (the paper's RFA case at
/// mu = 0.15: elastic blade, RFA, free wake, the local controller) in one process.
fn closed_loop_bench() {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/params/paper_mu015_rfa.yaml"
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
        "full BVI closed loop ({}): {:.0} deg wake step, {} turns, tip core {:.4} R, {} threads",
        path.display(),
        360.0 / w.steps as f64,
        w.turns,
        w.tip_core,
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    );
    let t = Instant::now();
    let rec = acf::inprocess::run_closed_loop(&case, &mut |_| {});
    let wall = t.elapsed().as_secs_f64();
    let s = acf::summary::summary_json(&case, &rec, wall, "bench");
    let revs = s["revolutions"].as_u64().unwrap_or(0);
    println!(
        "  wall {wall:.1} s, {revs} revolutions ({:.0} ms each), status {}, controller {}, sqrt(J_z) reduction {:.1}%",
        1e3 * wall / revs.max(1) as f64,
        s["status"],
        s["controller"]["status"],
        s["vibration"]["reduction_pct"].as_f64().unwrap_or(f64::NAN)
    );
}

/// The main job over DDS against in one process, as `acf run` starts them (start-up,
/// discovery and the bag included), 3 runs each, and the bags' size per 100
/// revolutions.
fn dds_bench() {
    let acf = std::path::Path::new(env!("CARGO_BIN_EXE_acf"));
    if !acf.with_file_name("rotor_sim").exists() {
        println!("DDS against in one process: skipped, the node binaries are not beside {} (cargo build --release --workspace)", acf.display());
        return;
    }
    let params = concat!(env!("CARGO_MANIFEST_DIR"), "/params/mu030_qs_uniform.yaml");
    let out = std::env::temp_dir().join(format!("acf-bench-{}", std::process::id()));
    let run = |in_process: bool| -> Option<(f64, f64)> {
        let _ = std::fs::remove_dir_all(&out);
        let mut cmd = std::process::Command::new(acf);
        cmd.args(["run", params, "--quiet", "--out-dir"]).arg(&out);
        if in_process {
            cmd.arg("--in-process");
        }
        let t = Instant::now();
        let st = cmd.stdout(std::process::Stdio::null()).status().ok()?;
        let wall = t.elapsed().as_secs_f64();
        if !st.success() {
            return None;
        }
        let dir = std::fs::read_dir(&out)
            .ok()?
            .flatten()
            .find(|e| e.path().is_dir())?
            .path();
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).ok()?).ok()?;
        let revs = s["revolutions"].as_f64()?;
        let bytes: u64 = std::fs::read_dir(&dir)
            .ok()?
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "mcap"))
            .filter_map(|e| e.metadata().ok().map(|m| m.len()))
            .sum();
        Some((wall, bytes as f64 / (1 << 20) as f64 / revs * 100.0))
    };
    let mut dds = Vec::new();
    let mut inp = Vec::new();
    for _ in 0..3 {
        match (run(false), run(true)) {
            (Some(d), Some(i)) => {
                dds.push(d);
                inp.push(i);
            }
            _ => {
                println!("DDS against in one process: a run failed");
                return;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    let (t_dds, t_in) = (
        median(dds.iter().map(|d| d.0).collect()),
        median(inp.iter().map(|d| d.0).collect()),
    );
    println!(
        "main job ({params}), acf run as started, median of 3:\n  \
         over DDS {t_dds:.2} s, in one process {t_in:.2} s: DDS / in-process {:.2}\n  \
         bag {:.2} MiB per 100 revolutions over DDS, {:.2} in one process",
        t_dds / t_in,
        median(dds.iter().map(|d| d.1).collect()),
        median(inp.iter().map(|d| d.1).collect()),
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let no_loop = args.iter().any(|a| a == "--no-loop");
    kernel_bench();
    elastic_bench();
    if quick {
        return;
    }
    dds_bench();
    if !no_loop {
        closed_loop_bench();
    }
}

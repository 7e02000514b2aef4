//! Velocity induced by straight vortex filaments with a viscous core: the Biot-Savart
//! building block of the free wake (paper section 2, eq. 1's self-induced velocity).
//!
//! A segment from A to B of circulation Gamma (positive by the right-hand rule about
//! A -> B) induces at P, with r0 = B - A, r1 = P - A, r2 = P - B,
//!   v = Gamma / (4 pi) (r1 x r2) / |r1 x r2|^2  r0 . (r1/|r1| - r2/|r2|)
//! (Katz & Plotkin, "Low-Speed Aerodynamics", 2001, eq. 10.115), and the viscous core
//! scales it by the ratio of the core model's swirl to the potential vortex's at the
//! distance h = |r1 x r2| / |r0| from the filament's line:
//!   Vatistas n = 2: h^2 / sqrt(r_c^4 + h^4);  Scully (Vatistas n = 1): h^2 / (r_c^2 + h^2)
//! (Vatistas, Kozel & Mih, Exp. Fluids 11, 1991; Scully, MIT ASRL TR 178-1, 1975).
//! The core grows with wake age by Squire's model, r_c^2 = r_c0^2 + 4 alpha delta nu t
//! (Bhagwat & Leishman, J. Am. Helicopter Soc. 47, 2002, with alpha = 1.25643).

use nalgebra::Vector3;
use std::f64::consts::PI;

/// Viscous core model of a vortex filament.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Core {
    /// Vatistas' n = 2 profile (the usual rotor tip-vortex model).
    Vatistas2,
    /// Scully's profile (Vatistas n = 1).
    Scully,
}

impl Core {
    /// Swirl of the core model relative to the potential vortex at distance h.
    pub fn factor(self, h: f64, rc: f64) -> f64 {
        let (h2, r2) = (h * h, rc * rc);
        match self {
            Core::Vatistas2 => h2 / (r2 * r2 + h2 * h2).sqrt(),
            Core::Scully => h2 / (r2 + h2),
        }
    }
}

/// Velocity at `p` induced by the segment `a` -> `b` of circulation `gamma` with core
/// radius `rc`. Zero on the segment's line (where the core factor vanishes) and for a
/// degenerate segment.
pub fn segment_velocity(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    gamma: f64,
    rc: f64,
    core: Core,
) -> Vector3<f64> {
    let r0 = b - a;
    let r1 = p - a;
    let r2 = p - b;
    let cross = r1.cross(&r2);
    let c2 = cross.norm_squared();
    let l0 = r0.norm();
    let (n1, n2) = (r1.norm(), r2.norm());
    if l0 < 1e-14 || n1 < 1e-14 || n2 < 1e-14 || c2 < 1e-28 * l0 * l0 {
        return Vector3::zeros();
    }
    let h = c2.sqrt() / l0;
    let k = gamma / (4.0 * PI) * r0.dot(&(r1 / n1 - r2 / n2)) / c2;
    cross * (k * core.factor(h, rc))
}

/// Core radius at wake age `age` (rad of azimuth at rotor speed 1) by Squire's model:
/// r_c = sqrt(r_c0^2 + 4 alpha delta nu age), nondimensional on R and Omega, with
/// `growth` = 4 alpha delta nu / (Omega R^2).
pub fn core_radius(rc0: f64, growth: f64, age: f64) -> f64 {
    (rc0 * rc0 + growth * age.max(0.0)).sqrt()
}

/// Straight vortex segments in structure-of-arrays layout: segment k runs from
/// (ax, ay, az)[k] to (bx, by, bz)[k] with circulation gamma[k] and squared core
/// radius rc2[k].
#[derive(Clone, Debug, Default)]
pub struct Segments {
    /// Start points.
    pub ax: Vec<f64>,
    /// Start points.
    pub ay: Vec<f64>,
    /// Start points.
    pub az: Vec<f64>,
    /// End points.
    pub bx: Vec<f64>,
    /// End points.
    pub by: Vec<f64>,
    /// End points.
    pub bz: Vec<f64>,
    /// Circulation, right-handed about a -> b.
    pub gamma: Vec<f64>,
    /// Squared core radius.
    pub rc2: Vec<f64>,
}

impl Segments {
    /// Append the segment a -> b.
    pub fn push(&mut self, a: &Vector3<f64>, b: &Vector3<f64>, gamma: f64, rc: f64) {
        self.ax.push(a.x);
        self.ay.push(a.y);
        self.az.push(a.z);
        self.bx.push(b.x);
        self.by.push(b.y);
        self.bz.push(b.z);
        self.gamma.push(gamma);
        self.rc2.push(rc * rc);
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.gamma.len()
    }

    /// No segments.
    pub fn is_empty(&self) -> bool {
        self.gamma.is_empty()
    }

    /// Remove every segment, keeping the storage.
    pub fn clear(&mut self) {
        for v in [
            &mut self.ax,
            &mut self.ay,
            &mut self.az,
            &mut self.bx,
            &mut self.by,
            &mut self.bz,
            &mut self.gamma,
            &mut self.rc2,
        ] {
            v.clear();
        }
    }
}

/// Points (or velocities) in structure-of-arrays layout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Points {
    /// x components.
    pub x: Vec<f64>,
    /// y components.
    pub y: Vec<f64>,
    /// z components.
    pub z: Vec<f64>,
}

impl Points {
    /// n points at the origin.
    pub fn zeros(n: usize) -> Self {
        Points {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    /// Append a point.
    pub fn push(&mut self, p: &Vector3<f64>) {
        self.x.push(p.x);
        self.y.push(p.y);
        self.z.push(p.z);
    }

    /// Point i.
    pub fn get(&self, i: usize) -> Vector3<f64> {
        Vector3::new(self.x[i], self.y[i], self.z[i])
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// No points.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Smallest squared length the kernel divides by: keeps an evaluation point on a
/// segment's end point finite (its velocity is then zero, as on the segment's line).
const TINY: f64 = 1e-300;

/// a b + c, as one fused multiply-add when `FMA` (one rounding) and as a product and
/// a sum otherwise (two roundings). A compile-time choice, so a build computes every
/// point's sum the same way whatever the thread count.
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// What the kernel needs of segment k, computed once per segment: its start point a,
/// r0 = b - a, l^2 = |r0|^2, the core term (rc^4 l^4 for Vatistas, rc^2 l^2 for
/// Scully) and the scale l / (4 pi) that undoes the kernel's l-scaled lengths.
#[derive(Clone, Copy)]
struct Segment {
    a: [f64; 3],
    r0: [f64; 3],
    l2: f64,
    core: f64,
    scale: f64,
}

impl Segment {
    #[inline(always)]
    fn of<const VATISTAS: bool, const FMA: bool>(segs: &Segments, k: usize) -> Segment {
        let a = [segs.ax[k], segs.ay[k], segs.az[k]];
        let r0 = [segs.bx[k] - a[0], segs.by[k] - a[1], segs.bz[k] - a[2]];
        // The same operations as the kernel's r0.r1, so that at the end point b (where
        // r1 = r0 to the bit) r0.r2 = r0.r1 - l^2 is exactly zero.
        let l2 = madd::<FMA>(r0[2], r0[2], madd::<FMA>(r0[1], r0[1], r0[0] * r0[0]));
        let rc2 = segs.rc2[k];
        let core = if VATISTAS {
            rc2 * rc2 * l2 * l2
        } else {
            rc2 * l2
        };
        Segment {
            a,
            r0,
            l2,
            core,
            scale: l2.sqrt() / (4.0 * PI),
        }
    }
}

/// Velocity per unit circulation at p of the segment s, as (c, k) with
/// v = Gamma s.scale k c: the closed form of `segment_velocity` with the core factor
/// folded in, so that one expression holds everywhere and the loop needs no branch:
///   Vatistas n = 2: v = (r1 x r2) r0.(r1/|r1| - r2/|r2|) / sqrt(rc^4 |r0|^4 + |r1 x r2|^4)
///   Scully:         v = (r1 x r2) r0.(r1/|r1| - r2/|r2|) / (rc^2 |r0|^2 + |r1 x r2|^2)
///
/// In its cheapest exact form, two square roots and one division per interaction
/// (the divider, the square-root unit and the multipliers bound this loop, not the
/// adders):
/// - c = r0 x r1, which equals r1 x r2 since r2 = r1 - r0;
/// - r0.r2 = r0.r1 - l^2;
/// - |r_i|^2 l^2 = |c|^2 + (r0.r_i)^2 (Lagrange's identity, as r0 x r_i = c for both
///   i), so the lengths come as l-scaled sums of squares, free of cancellation;
/// - with D = rc^4 l^4 + |c|^4, t_i = sqrt(|r_i|^2 l^2 D), the Vatistas factor is
///   l (r0.r1 t2 - r0.r2 t1) / (t1 t2); the Scully one, with n_i = |r_i| l,
///   l (r0.r1 n2 - r0.r2 n1) / (n1 n2 (rc^2 l^2 + |c|^2)). The factor l is in s.scale.
#[inline(always)]
fn kernel<const VATISTAS: bool, const FMA: bool>(p: [f64; 3], s: &Segment) -> ([f64; 3], f64) {
    let (a, r0) = (s.a, s.r0);
    let r1 = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let c = [
        madd::<FMA>(r0[1], r1[2], -(r0[2] * r1[1])),
        madd::<FMA>(r0[2], r1[0], -(r0[0] * r1[2])),
        madd::<FMA>(r0[0], r1[1], -(r0[1] * r1[0])),
    ];
    let c2 = madd::<FMA>(c[2], c[2], madd::<FMA>(c[1], c[1], c[0] * c[0]));
    let d1 = madd::<FMA>(r0[2], r1[2], madd::<FMA>(r0[1], r1[1], r0[0] * r1[0]));
    let d2 = d1 - s.l2;
    let a1 = madd::<FMA>(d1, d1, c2);
    let a2 = madd::<FMA>(d2, d2, c2);
    let k = if VATISTAS {
        let d = madd::<FMA>(c2, c2, s.core);
        let t1 = (a1 * d).max(TINY).sqrt();
        let t2 = (a2 * d).max(TINY).sqrt();
        madd::<FMA>(d1, t2, -(d2 * t1)) / (t1 * t2)
    } else {
        let n1 = a1.max(TINY).sqrt();
        let n2 = a2.max(TINY).sqrt();
        madd::<FMA>(d1, n2, -(d2 * n1)) / (n1 * n2 * (s.core + c2).max(TINY))
    };
    (c, k)
}

/// Which build of the loops this CPU runs: AVX-512F or AVX2, each with FMA, or the
/// portable one.
#[derive(Clone, Copy)]
enum Isa {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Portable,
}

fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx512;
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx2;
        }
    }
    Isa::Portable
}

/// Velocity induced at every point by every segment, added to `out`. For each point
/// the sum runs over the segments in their order, so the result does not depend on
/// how the points are split between threads. The loop runs over points innermost, so
/// it vectorizes without reordering any sum. On a CPU with FMA the products and sums
/// are fused (the same on every thread); elsewhere `induce_portable` runs, which
/// agrees to rounding.
pub fn induce(points: &Points, segs: &Segments, core: Core, out: &mut Points) {
    let vat = core == Core::Vatistas2;
    match isa() {
        // SAFETY: the CPU has AVX-512F and FMA, checked by `isa`.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe {
            if vat {
                induce_avx512::<true>(points, segs, out)
            } else {
                induce_avx512::<false>(points, segs, out)
            }
        },
        // SAFETY: the CPU has AVX2 and FMA, checked by `isa`.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe {
            if vat {
                induce_avx2::<true>(points, segs, out)
            } else {
                induce_avx2::<false>(points, segs, out)
            }
        },
        Isa::Portable => induce_portable(points, segs, core, out),
    }
}

/// `induce` without the runtime dispatch and without FMA: the portable build of the
/// same code (SSE2, two points per instruction, on x86_64).
pub fn induce_portable(points: &Points, segs: &Segments, core: Core, out: &mut Points) {
    match core {
        Core::Vatistas2 => induce_core::<true, false>(points, segs, out),
        Core::Scully => induce_core::<false, false>(points, segs, out),
    }
}

/// `induce_core` compiled for AVX-512F with FMA: eight points per instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn induce_avx512<const VATISTAS: bool>(points: &Points, segs: &Segments, out: &mut Points) {
    induce_core::<VATISTAS, true>(points, segs, out)
}

/// `induce_core` compiled for AVX2 with FMA: four points per instruction, the same
/// operations in the same order as the AVX-512 build, so the two agree to the bit.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn induce_avx2<const VATISTAS: bool>(points: &Points, segs: &Segments, out: &mut Points) {
    induce_core::<VATISTAS, true>(points, segs, out)
}

#[inline(always)]
fn induce_core<const VATISTAS: bool, const FMA: bool>(
    points: &Points,
    segs: &Segments,
    out: &mut Points,
) {
    let n = points.len();
    let (px, py, pz) = (&points.x[..n], &points.y[..n], &points.z[..n]);
    let (ox, oy, oz) = (&mut out.x[..n], &mut out.y[..n], &mut out.z[..n]);
    for k in 0..segs.len() {
        let s = Segment::of::<VATISTAS, FMA>(segs, k);
        let g = segs.gamma[k] * s.scale;
        for i in 0..n {
            let (c, kk) = kernel::<VATISTAS, FMA>([px[i], py[i], pz[i]], &s);
            let gk = g * kk;
            ox[i] = madd::<FMA>(gk, c[0], ox[i]);
            oy[i] = madd::<FMA>(gk, c[1], oy[i]);
            oz[i] = madd::<FMA>(gk, c[2], oz[i]);
        }
    }
}

/// The z component of the velocity per unit circulation at every point of segment k,
/// written to `out` (for influence coefficients).
pub fn unit_z(points: &Points, segs: &Segments, k: usize, core: Core, out: &mut [f64]) {
    let vat = core == Core::Vatistas2;
    match isa() {
        // SAFETY: the CPU has AVX-512F and FMA, checked by `isa`.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { unit_z_avx512(points, segs, k, vat, out) },
        // SAFETY: the CPU has AVX2 and FMA, checked by `isa`.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { unit_z_avx2(points, segs, k, vat, out) },
        Isa::Portable => {
            if vat {
                unit_z_core::<true, false>(points, segs, k, out)
            } else {
                unit_z_core::<false, false>(points, segs, k, out)
            }
        }
    }
}

/// `unit_z_core` compiled for AVX-512F with FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
unsafe fn unit_z_avx512(points: &Points, segs: &Segments, k: usize, vat: bool, out: &mut [f64]) {
    if vat {
        unit_z_core::<true, true>(points, segs, k, out)
    } else {
        unit_z_core::<false, true>(points, segs, k, out)
    }
}

/// `unit_z_core` compiled for AVX2 with FMA (bit-identical to the AVX-512 build).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn unit_z_avx2(points: &Points, segs: &Segments, k: usize, vat: bool, out: &mut [f64]) {
    if vat {
        unit_z_core::<true, true>(points, segs, k, out)
    } else {
        unit_z_core::<false, true>(points, segs, k, out)
    }
}

#[inline(always)]
fn unit_z_core<const VATISTAS: bool, const FMA: bool>(
    points: &Points,
    segs: &Segments,
    k: usize,
    out: &mut [f64],
) {
    let s = Segment::of::<VATISTAS, FMA>(segs, k);
    let n = points.len();
    let (px, py, pz) = (&points.x[..n], &points.y[..n], &points.z[..n]);
    for (i, o) in out[..n].iter_mut().enumerate() {
        let (c, kk) = kernel::<VATISTAS, FMA>([px[i], py[i], pz[i]], &s);
        *o = s.scale * kk * c[2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A long straight filament is a potential line vortex Gamma/(2 pi h) outside its
    /// core; at h = r_c Vatistas n = 2 gives 1/sqrt(2) of it and Scully 1/2 (their
    /// defining profiles); on the axis the velocity is zero.
    #[test]
    fn line_vortex_and_cores() {
        let (a, b) = (Vector3::new(0.0, 0.0, -1e4), Vector3::new(0.0, 0.0, 1e4));
        let h = 0.3;
        let p = Vector3::new(h, 0.0, 0.0);
        let v = segment_velocity(&p, &a, &b, 2.0, 1e-6, Core::Vatistas2);
        let want = 2.0 / (2.0 * PI * h);
        assert!(
            (v.y - want).abs() < 1e-6 * want && v.x.abs() < 1e-12 && v.z.abs() < 1e-12,
            "{v}"
        );
        for (core, ratio) in [(Core::Vatistas2, 1.0 / 2f64.sqrt()), (Core::Scully, 0.5)] {
            let v = segment_velocity(&p, &a, &b, 2.0, h, core);
            assert!((v.y - ratio * want).abs() < 1e-6 * want, "{core:?}: {v}");
        }
        assert_eq!(
            segment_velocity(
                &Vector3::new(0.0, 0.0, 0.5),
                &a,
                &b,
                2.0,
                0.01,
                Core::Vatistas2
            ),
            Vector3::zeros()
        );
    }

    /// A vortex ring of radius R_r as N straight segments: on its axis the velocity is
    /// Gamma R_r^2 / (2 (R_r^2 + z^2)^(3/2)) (Lamb, "Hydrodynamics", 1932, art. 161),
    /// reached at second order in 1/N.
    #[test]
    fn vortex_ring_on_axis() {
        let ring = |n: usize, z: f64| {
            let mut v = Vector3::zeros();
            for i in 0..n {
                let (t0, t1) = (
                    2.0 * PI * i as f64 / n as f64,
                    2.0 * PI * (i + 1) as f64 / n as f64,
                );
                let a = Vector3::new(t0.cos(), t0.sin(), 0.0);
                let b = Vector3::new(t1.cos(), t1.sin(), 0.0);
                v += segment_velocity(
                    &Vector3::new(0.0, 0.0, z),
                    &a,
                    &b,
                    1.0,
                    1e-3,
                    Core::Vatistas2,
                );
            }
            v.z
        };
        for z in [0.0f64, 0.5, 2.0] {
            let exact = 1.0 / (2.0 * (1.0 + z * z).powf(1.5));
            let e1 = (ring(36, z) - exact).abs();
            let e2 = (ring(72, z) - exact).abs();
            assert!(e2 < 1e-3 * exact, "z {z}: {} vs {exact}", ring(72, z));
            assert!(e2 < 0.3 * e1, "z {z}: second order: {e1:e} -> {e2:e}");
        }
    }

    /// The branch-free kernel agrees with the reference segment formula for both cores,
    /// near and far, on and beside the segment's line, at and near its end points; the
    /// portable build (no FMA) agrees with the dispatched one to rounding.
    #[test]
    fn soa_kernel_matches_reference() {
        let a = Vector3::new(0.1, -0.2, 0.05);
        let b = Vector3::new(0.4, 0.3, -0.1);
        let mut segs = Segments::default();
        segs.push(&a, &b, 1.7, 0.03);
        segs.push(&b, &(b + Vector3::new(0.0, 0.0, 0.2)), -0.6, 0.01);
        let mut pts = Points::default();
        let probes = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.25, 0.05, -0.02),
            Vector3::new(0.25, 0.05, -0.025),
            Vector3::new(3.0, -2.0, 1.0),
            a,
            b,
            (a + b) * 0.5,
            // Near an end point and on the line beyond it: where the l-scaled lengths
            // must not cancel.
            b + Vector3::new(1e-7, -2e-7, 0.5e-7),
            b + (b - a) * 0.3 + Vector3::new(0.0, 1e-9, 0.0),
        ];
        for p in &probes {
            pts.push(p);
        }
        for core in [Core::Vatistas2, Core::Scully] {
            let mut out = Points::zeros(pts.len());
            induce(&pts, &segs, core, &mut out);
            for (i, p) in probes.iter().enumerate() {
                let want = segment_velocity(p, &a, &b, 1.7, 0.03, core)
                    + segment_velocity(p, &b, &(b + Vector3::new(0.0, 0.0, 0.2)), -0.6, 0.01, core);
                let got = out.get(i);
                assert!(
                    (got - want).norm() <= 1e-12 * (1.0 + want.norm()),
                    "{core:?} point {i}: {got} vs {want}"
                );
            }
            let mut portable = Points::zeros(pts.len());
            induce_portable(&pts, &segs, core, &mut portable);
            for i in 0..pts.len() {
                let (p, d) = (portable.get(i), out.get(i));
                assert!(
                    (p - d).norm() <= 1e-14 * (1.0 + d.norm()),
                    "{core:?} point {i}: portable {p} vs {d}"
                );
            }
            let mut z = vec![0.0; pts.len()];
            unit_z(&pts, &segs, 0, core, &mut z);
            for (i, p) in probes.iter().enumerate() {
                let want = segment_velocity(p, &a, &b, 1.0, 0.03, core).z;
                assert!((z[i] - want).abs() <= 1e-12 * (1.0 + want.abs()));
            }
        }
    }

    /// Squire's core growth: r_c^2 grows linearly with age from r_c0.
    #[test]
    fn core_growth() {
        assert_eq!(core_radius(0.01, 0.0, 10.0), 0.01);
        let (r1, r2) = (core_radius(0.01, 1e-4, 1.0), core_radius(0.01, 1e-4, 2.0));
        assert!((r2 * r2 - r1 * r1 - 1e-4).abs() < 1e-15);
        assert_eq!(core_radius(0.02, 1e-4, -1.0), 0.02);
    }
}

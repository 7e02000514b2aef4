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

    /// Squire's core growth: r_c^2 grows linearly with age from r_c0.
    #[test]
    fn core_growth() {
        assert_eq!(core_radius(0.01, 0.0, 10.0), 0.01);
        let (r1, r2) = (core_radius(0.01, 1e-4, 1.0), core_radius(0.01, 1e-4, 2.0));
        assert!((r2 * r2 - r1 * r1 - 1e-4).abs() < 1e-15);
        assert_eq!(core_radius(0.02, 1e-4, -1.0), 0.02);
    }
}

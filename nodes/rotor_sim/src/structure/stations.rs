//! Spanwise stations and flap geometry that the rigid and the elastic blade build the
//! same way: the flap's span, the Gauss stations of the three spanwise panels, the
//! flap's lumped masses and the section aerodynamics.

use crate::aero::quasisteady::SectionAero;
use crate::aero::theodorsen::TFunctions;
use crate::config::RotorConfig;
use crate::quadrature::composite;
use nalgebra::Vector3;

/// Radii r1, r2 of the flap's inboard and outboard ends (`flap.center`, `flap.span`),
/// checked to lie between the blade's root `e` (called `root` in the message) and the
/// tip.
pub(crate) fn flap_span(cfg: &RotorConfig, e: f64, root: &str) -> Result<(f64, f64), String> {
    let f = &cfg.flap;
    let (x1, x2) = (f.center - 0.5 * f.span, f.center + 0.5 * f.span);
    if !(x1 > e && x2 < 1.0) {
        return Err(format!(
            "flap from r = {x1:.3} to {x2:.3} must lie between the {root} e = {e:.3} and the tip"
        ));
    }
    Ok((x1, x2))
}

/// Stations (radius, quadrature weight, on the flap) of composite Gauss panels inboard
/// of, on and outboard of the flap r1..r2, from the root e (`solver.span_panels`,
/// `solver.span_points`), so that no panel straddles a flap end.
pub(crate) fn span_stations(cfg: &RotorConfig, e: f64, x1: f64, x2: f64) -> Vec<(f64, f64, bool)> {
    let sp = &cfg.solver;
    let mut stations = Vec::new();
    for (lo, hi, panels, on_flap) in [
        (e, x1, sp.span_panels[0], false),
        (x1, x2, sp.span_panels[1], true),
        (x2, 1.0, sp.span_panels[2], false),
    ] {
        let (xs, ws) = composite(lo, hi, panels.max(1), sp.span_points.max(1));
        for (x, w) in xs.into_iter().zip(ws) {
            stations.push((x, w, on_flap));
        }
    }
    stations
}

/// The flap's two lumped masses on a flap station of weight `w`: (distance aft of the
/// hinge line, mass). Two-point Gauss across the flap chord c_f, so a uniform plate's
/// mass, first and second moments about the hinge line are exact.
pub(crate) fn flap_masses(cfg: &RotorConfig, w: f64) -> [(f64, f64); 2] {
    let f = &cfg.flap;
    let c_f = f.chord_ratio * cfg.rotor.chord;
    [-1.0, 1.0].map(|sgn| {
        let d = 0.5 * c_f + sgn * c_f / (2.0 * 3f64.sqrt());
        (d, 0.5 * f.mass_ratio * w)
    })
}

/// Chordwise position of the flap hinge line from the elastic axis, towards the leading
/// edge positive: -(c - a) b, c and a in semichords aft of mid-chord.
pub(crate) fn flap_hinge_y(cfg: &RotorConfig) -> f64 {
    let b = 0.5 * cfg.rotor.chord;
    -(cfg.flap_hinge() - cfg.elastic_axis()) * b
}

/// Section aerodynamics of the configuration (section 3.2: Theodorsen with C(k) = 1,
/// the flap's T-functions for its hinge and the elastic axis).
pub(crate) fn section_aero(cfg: &RotorConfig) -> SectionAero {
    let r = &cfg.rotor;
    SectionAero {
        rho: cfg.air_density(),
        b: 0.5 * r.chord,
        lift_slope: r.lift_slope,
        cd0: r.cd0,
        cf: cfg.flap.correction,
        t: TFunctions::new(cfg.flap_hinge(), cfg.elastic_axis()),
    }
}

/// Profile drag per unit span along the in-plane relative wind `w_sec`,
/// rho b C_d0 |w| w (`drag_factor` = rho b C_d0).
pub(crate) fn profile_drag(w_sec: Vector3<f64>, drag_factor: f64) -> Vector3<f64> {
    w_sec * (drag_factor * w_sec.norm())
}

/// Direction of the circulatory lift: normal to the relative wind (u along the
/// section's `n_hat`, w_n along `t_hat`) in the section plane.
pub(crate) fn lift_direction(
    n_hat: Vector3<f64>,
    t_hat: Vector3<f64>,
    u: f64,
    w_n: f64,
) -> Vector3<f64> {
    (n_hat * u + t_hat * w_n) / (u * u + w_n * w_n).sqrt()
}

//! Plots, each written as SVG and PNG with axes labelled in units: the run's summary
//! plots beside summary.json, and the report's (`report.rs`).

use crate::record::MessageRecord;
use crate::summary::amplitudes;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// Hub-load names in z order.
pub const LOADS: [&str; 6] = ["FHX", "FHY", "FHZ", "MHX", "MHY", "MHZ"];

/// Line colours: eight, so that a fan plot's seven modes stay apart.
pub const COLORS: [RGBColor; 8] = [
    RGBColor(200, 80, 60),
    RGBColor(50, 110, 190),
    RGBColor(60, 160, 80),
    RGBColor(150, 90, 180),
    RGBColor(220, 150, 40),
    RGBColor(90, 90, 90),
    RGBColor(30, 170, 190),
    RGBColor(190, 60, 140),
];

/// One line of a chart. A series labelled "n/rev" is a reference ray (fan plots):
/// drawn thin and grey, without a legend entry.
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// A line chart; `log_y` for a logarithmic y axis.
pub fn line_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let pts = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts {
        if !(x.is_finite() && y.is_finite()) || (log_y && *y <= 0.0) {
            continue;
        }
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    if !x0.is_finite() {
        return Ok(());
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let mut b = ChartBuilder::on(root);
    b.caption(title, ("sans-serif", 22))
        .margin(18)
        .x_label_area_size(45)
        .y_label_area_size(90);
    let fmt_y = |y: &f64| {
        if y.abs() >= 1e4 || (y.abs() < 1e-2 && *y != 0.0) {
            format!("{y:.1e}")
        } else {
            format!("{y:.3}")
        }
    };
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .y_label_formatter(&fmt_y)
                .draw()?;
            let mut i = 0;
            for s in series.iter() {
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
                    .collect();
                if s.label.ends_with("/rev") {
                    // Reference rays of a fan plot: thin grey, no legend entry.
                    chart.draw_series(LineSeries::new(
                        pts,
                        RGBColor(175, 175, 175).stroke_width(1),
                    ))?;
                    continue;
                }
                let c = COLORS[i % COLORS.len()];
                i += 1;
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            if series.len() > 1 {
                chart
                    .configure_series_labels()
                    .border_style(BLACK)
                    .background_style(WHITE.mix(0.9))
                    .draw()?;
            }
        }};
    }
    if log_y {
        draw!(b.build_cartesian_2d(x0..x1, (y0 * 0.7..y1 * 1.4).log_scale())?);
    } else {
        let pad = ((y1 - y0) * 0.08).max(1e-12 * y1.abs().max(1e-30));
        draw!(b.build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?);
    }
    root.present()?;
    Ok(())
}

/// Grouped bars: for each category, one bar per group (e.g. baseline, controlled).
pub fn bar_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    categories: &[&str],
    groups: &[(&str, Vec<f64>)],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let top = groups
        .iter()
        .flat_map(|g| g.1.iter())
        .fold(0.0f64, |m, v| m.max(*v))
        * 1.15;
    let n = categories.len();
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(18)
        .x_label_area_size(40)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0.0..top.max(1e-30))?;
    let cats: Vec<String> = categories.iter().map(|s| s.to_string()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| cats.get(x.round() as usize).cloned().unwrap_or_default())
        .y_desc(y_label)
        .y_label_formatter(&|y| format!("{y:.1e}"))
        .draw()?;
    let w = 0.76 / groups.len().max(1) as f64;
    for (g, (label, vals)) in groups.iter().enumerate() {
        let c = COLORS[g % COLORS.len()];
        chart
            .draw_series(vals.iter().enumerate().map(|(i, v)| {
                let x = i as f64 - 0.38 + g as f64 * w;
                Rectangle::new([(x + 0.01, 0.0), (x + w - 0.01, *v)], c.filled())
            }))?
            .label(label.to_string())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()?;
    root.present()?;
    Ok(())
}

static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();

/// Register a TrueType font for PNG text (plotters' ab_glyph backend needs one);
/// false when none of the usual system fonts exists.
fn png_font() -> bool {
    *FONT.get_or_init(|| {
        for p in [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
            "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
        ] {
            if let Ok(bytes) = std::fs::read(p) {
                let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, leaked).is_ok() {
                    return true;
                }
            }
        }
        false
    })
}

/// Draw one plot as `<stem>.svg` and `<stem>.png` in `dir`; returns the files written
/// and the errors (a plot is never fatal).
pub fn render(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw_svg: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> PlotResult,
    draw_png: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> PlotResult,
) -> (Vec<PathBuf>, Vec<String>) {
    let mut files = Vec::new();
    let mut errors = Vec::new();
    // Text is measured with the registered font in both formats.
    let have_font = png_font();
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        match draw_svg(&root) {
            Ok(()) => files.push(svg.clone()),
            Err(e) => errors.push(format!("{stem}.svg: {e}")),
        }
    }
    if have_font {
        let png = dir.join(format!("{stem}.png"));
        let r = {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            draw_png(&root)
        };
        match r {
            Ok(()) => files.push(png),
            Err(e) => errors.push(format!("{stem}.png: {e}")),
        }
    } else {
        errors.push(format!(
            "{stem}.png: no TrueType font found for the text (install fonts-dejavu-core)"
        ));
    }
    (files.into_iter().filter(|p| p.exists()).collect(), errors)
}

/// A line plot in both formats.
pub fn line_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> (Vec<PathBuf>, Vec<String>) {
    render(
        dir,
        stem,
        (900, 480),
        &|a| line_chart(a, title, x_label, y_label, series, log_y),
        &|a| line_chart(a, title, x_label, y_label, series, log_y),
    )
}

/// A bar plot in both formats.
pub fn bar_plot(
    dir: &Path,
    stem: &str,
    title: &str,
    y_label: &str,
    categories: &[&str],
    groups: &[(&str, Vec<f64>)],
) -> (Vec<PathBuf>, Vec<String>) {
    render(
        dir,
        stem,
        (900, 480),
        &|a| bar_chart(a, title, y_label, categories, groups),
        &|a| bar_chart(a, title, y_label, categories, groups),
    )
}

/// Azimuth samples as (deg, value) points.
pub fn over_azimuth(ys: &[f64]) -> Vec<(f64, f64)> {
    let n = ys.len().max(1);
    ys.iter()
        .enumerate()
        .map(|(k, y)| (360.0 * k as f64 / n as f64, *y))
        .collect()
}

/// The run's summary plots: hub loads, flap angle and power over the final revolution,
/// and the loop's convergence.
pub fn write_plots(
    dir: &Path,
    case_name: &str,
    rec: &MessageRecord,
) -> (Vec<PathBuf>, Vec<String>) {
    let mut files = Vec::new();
    let mut errors = Vec::new();
    let mut keep = |(f, e): (Vec<PathBuf>, Vec<String>)| {
        files.extend(f);
        errors.extend(e);
    };
    if let (Some(b), Some(c)) = (rec.baseline_z(), rec.controlled_z()) {
        keep(bar_plot(
            dir,
            "hub_loads",
            &format!("{case_name}: Nb/rev hub loads"),
            "amplitude (nondimensional)",
            &LOADS,
            &[
                ("baseline", amplitudes(&b).to_vec()),
                ("controlled", amplitudes(&c).to_vec()),
            ],
        ));
    }
    if rec.last_samples.is_some() {
        let deg: Vec<f64> = rec
            .last_flap_angle(0)
            .iter()
            .map(|x| x.to_degrees())
            .collect();
        keep(line_plot(
            dir,
            "flap_angle",
            &format!("{case_name}: flap deflection, final revolution"),
            "azimuth of blade 1, deg",
            "delta, deg",
            &[Series {
                label: "blade 1".into(),
                points: over_azimuth(&deg),
            }],
            false,
        ));
        keep(line_plot(
            dir,
            "flap_power",
            &format!("{case_name}: flap power (eq. 20), final revolution"),
            "azimuth of blade 1, deg",
            "P (nondimensional)",
            &[Series {
                label: "blade 1".into(),
                points: over_azimuth(&rec.last_flap_power(0)),
            }],
            false,
        ));
    }
    let pts: Vec<(f64, f64)> = rec
        .history()
        .iter()
        .map(|h| (h.revolution as f64, h.sqrt_jz))
        .collect();
    keep(line_plot(
        dir,
        "convergence",
        &format!("{case_name}: closed-loop convergence"),
        "revolution",
        "sqrt(J_z) (nondimensional)",
        &[Series {
            label: "sqrt(J_z)".into(),
            points: pts,
        }],
        true,
    ));
    (files, errors)
}

/// Plot range (lo, hi) of a set of values, padded by 5%.
fn padded_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

/// A chart of lines in a plane with equal scales on both axes (wake top and side
/// views): the shorter axis is widened to the aspect of the drawing area.
pub fn equal_aspect_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (mut x0, mut x1) = padded_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let (mut y0, mut y1) = padded_range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let (w, h) = root.dim_in_pixel();
    // Plot area in pixels after the label areas and margins below.
    let (pw, ph) = ((w as f64 - 100.0).max(10.0), (h as f64 - 100.0).max(10.0));
    let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (x0, x1) = (cx - 0.5 * scale * pw, cx + 0.5 * scale * pw);
    (y0, y1) = (cy - 0.5 * scale * ph, cy + 0.5 * scale * ph);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(45)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .draw()?;
    root.present()?;
    Ok(())
}

/// Diverging colour for t in [-1, 1]: blue (negative), white (0), red (positive).
fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let mix = |a: u8, b: u8, f: f64| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    if t >= 0.0 {
        RGBColor(mix(255, 180, t), mix(255, 30, t), mix(255, 40, t))
    } else {
        RGBColor(mix(255, 30, -t), mix(255, 80, -t), mix(255, 180, -t))
    }
}

/// A map over the rotor disk, top view (x = r cos psi, y = r sin psi): cell (i, c)
/// spans azimuth psi_i -+ dpsi/2 and radius `r_edges[c]..r_edges[c + 1]`, coloured by
/// `values[i][c]` on a diverging scale symmetric about zero, with a colour bar.
pub fn disk_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    bar_label: &str,
    psi: &[f64],
    r_edges: &[f64],
    values: &[Vec<f64>],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (disk, bar) = root.split_horizontally(w.saturating_sub(130));
    let vmax = values
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-30);
    let mut chart = ChartBuilder::on(&disk)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(-1.1f64..1.1, -1.1f64..1.1)?;
    chart
        .configure_mesh()
        .x_desc("x/R (downstream)")
        .y_desc("y/R (advancing side)")
        .draw()?;
    let dpsi = if psi.len() > 1 {
        psi[1] - psi[0]
    } else {
        std::f64::consts::TAU
    };
    for (i, row) in values.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            if !v.is_finite() || c + 1 >= r_edges.len() {
                continue;
            }
            let (ra, rb) = (r_edges[c], r_edges[c + 1]);
            let arc = |r: f64, rev: bool| {
                let mut p: Vec<(f64, f64)> = (0..=4)
                    .map(|k| {
                        let a = psi[i] - 0.5 * dpsi + dpsi * k as f64 / 4.0;
                        (r * a.cos(), r * a.sin())
                    })
                    .collect();
                if rev {
                    p.reverse();
                }
                p
            };
            let mut poly = arc(ra, false);
            poly.extend(arc(rb, true));
            chart.draw_series(std::iter::once(Polygon::new(
                poly,
                diverging(v / vmax).filled(),
            )))?;
        }
    }
    let circle: Vec<(f64, f64)> = (0..=120)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 120.0;
            (a.cos(), a.sin())
        })
        .collect();
    chart.draw_series(LineSeries::new(circle, BLACK.stroke_width(1)))?;
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(55)
        .margin_right(10)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0f64..1.0, -vmax..vmax)?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc(bar_label)
        .y_label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .y_label_formatter(&|y| format!("{y:.3}"))
        .draw()?;
    let n = 64;
    cb.draw_series((0..n).map(|k| {
        let a = -vmax + 2.0 * vmax * k as f64 / n as f64;
        let b = a + 2.0 * vmax / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            diverging(0.5 * (a + b) / vmax).filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}

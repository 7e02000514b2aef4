//! Free wake (paper section 2; CAMRAD/JA's model after Scully and Johnson): the
//! nonuniform induced inflow over the disk from a vortex-lattice wake whose geometry
//! is found from its own induced velocity.
//!
//! Elements are indexed by the azimuth psi_i = i dpsi of blade 0 when they are looked
//! at (the "current" instant) and their age phi_j = j dpsi. The wake is periodic in
//! psi: it is the steady-state wake of a periodic blade response.
//!
//! - **Near wake**: the trailed vorticity of the whole span, as straight trailers at the
//!   radial panel edges, kept `near_wake_steps` (K_NW) steps with a large core (Johnson's
//!   near wake of CAMRAD). Its geometry is prescribed (free stream plus the mean
//!   inflow): over K_NW steps the distortion is small.
//! - **Tip vortex**: beyond the near wake, the vorticity trailed outboard of the
//!   circulation peak rolled up into one filament per blade at the tip, of strength the
//!   peak bound circulation at the azimuth it was released (paper section 2), with a
//!   viscous core (Vatistas n = 2 or Scully) growing with age by Squire's model;
//!   free for `turns` revolutions. Rolled up at once at the tip, with its small
//!   core, it would sit next to the tip panel and give it a downwash no lifting line
//!   has: the near wake keeps the outboard vorticity a sheet where the blade feels it.
//!   No shed vorticity: the 2-D section theories (Theodorsen, RFA) already carry
//!   the shed wake's lift deficiency, so a shed near wake would count it twice.
//! - **Far wake**: `far_turns` more revolutions of tip vortex and inboard sheet, in
//!   segments of `far_stride` steps: the last free turn repeated, moved on per turn by
//!   its mean convection and descent (`far_shift`). It is the boundary condition of
//!   the free turns: a wake cut off where the free turns end has an end whose
//!   vortices are driven by nothing below them, and a disk that misses the induced
//!   velocity of the wake below (in hover, a cylinder 1 R long gives the disk 70% of a
//!   semi-infinite one's). Its nodes are not free, so it costs sources, not nodes.
//! - **Inboard far wake**: beyond K_NW steps the inboard trailed vorticity goes on for
//!   the wake's whole length, lumped into `inboard_trailers` lines. They contract with
//!   the tip vortex (its in-plane distortion scaled by r: the slipstream contracts
//!   homothetically) and descend with the slipstream, at the axial velocity of a
//!   uniformly loaded actuator disk's stream tube (`sheet_depth`), faster than the tip
//!   vortex at its edge, as Landgrebe's measured sheet does. Without it the far wake
//!   would hold only the tip vortex, of the peak strength, and overstate the inflow of
//!   a blade whose circulation rises along the span. It is left out of the velocities
//!   that move the tip vortex (see `node_velocities`).
//! - **Blade inflow**: averaged over each radial panel, and over the chord with
//!   thin-airfoil theory's weight, the
//!   effective downwash (1/pi) integral_0^pi w (1 - cos theta) d theta (x = c (1 - cos theta)/2
//!   from the leading edge; the weight puts a linear downwash at its 3/4-chord value, as
//!   Pistolesi's theorem), so that a vortex passing the blade closely acts over the chord
//!   as on a wing section, not on one point of its quarter-chord line. The panel
//!   average does the same across the span: a trailed vortex crossing a panel induces
//!   up- and downwash on its two sides, and a lifting line resolves no finer than its
//!   panels.
//! - **Geometry** (eq. 1): r_w(psi, phi) = r_b(psi - phi) + phi v_W + D(psi, phi), with
//!   D integrated in age along each element's path by Bagai and Leishman's five-point
//!   central difference (J. AHS 40(3), 1995), D(psi_i, phi_j) = D(psi_{i-1},
//!   phi_{j-1}) plus dpsi/4 times the sum of v over the four corners of the cell, from
//!   the velocity induced
//!   at every node by the wake at the same instant
//!   (tip vortices, near wake and bound vortices of all blades), then relaxed,
//!   r <- r + omega (r_new - r). Relaxation rather than time marching because the model
//!   seeks the periodic wake of a periodic response: one sweep per revolution moves
//!   the whole wake towards it with the periodicity built in, where time marching
//!   would need the wake's whole length in revolutions to forget its start.
//! - **Induced velocity at the blades** (figure 3): influence coefficients, the inflow
//!   at each collocation point per unit strength of each wake element, computed when
//!   the geometry changes and multiplied by the circulation every revolution.
//!
//! In the time-domain model (section 4.3) the rotor hands the wake each revolution's
//! circulation; the wake updates the inflow for the next one and, while the geometry
//! or the circulation it was built with is not settled, the geometry as well. The
//! residual of eq. 6 measures the change of the peak bound circulation between
//! revolutions.

use crate::inflow::vortex::{core_radius, induce, unit_z, Core, Points, Segments};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Lamb-Oseen constant alpha of Squire's core growth (Bhagwat & Leishman, J. Am.
/// Helicopter Soc. 47(1), 2002).
const OSEEN_ALPHA: f64 = 1.25643;

/// a_1 of the turbulent-viscosity coefficient delta = 1 + a_1 Gamma_v / nu (Bhagwat &
/// Leishman, J. Am. Helicopter Soc. 47(1), 2002, from tip-vortex measurements).
const SQUIRE_A1: f64 = 6.5e-5;

/// Sectors of trailing azimuth over which the geometry residual is also reported
/// (30 deg each).
pub const BIRTH_SECTORS: usize = 12;

/// Default far-wake length, revolutions.
const FAR_TURNS_DEFAULT: f64 = 4.0;

/// Smallest factor the relaxation guard leaves on the inflow relaxation.
pub const RELAXATION_FLOOR: f64 = 0.125;
/// A reversal of the inflow step counts towards the guard only when the step is still
/// this large somewhere (its largest component, like the inflow itself nondimensional
/// on Omega R): below it the iteration has converged and rounding flips it.
const FLIP_STEP_MIN: f64 = 1e-8;
/// A reversal: successive steps at least this anti-parallel (cosine) ...
const FLIP_COS: f64 = 0.5;
/// ... and the later at least this fraction of the earlier in size (not decaying).
const FLIP_RATIO: f64 = 0.8;

/// How the tip-vortex geometry of eq. 1 is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Pseudo-implicit relaxation of the periodic geometry (Bagai & Leishman's
    /// five-point scheme), one sweep per update, relaxed by `relaxation`.
    Relaxation,
    /// Time marching of the tip-vortex markers through one revolution per update:
    /// a predictor-corrector whose corrector is the second-order backward difference
    /// along each marker's path (after Bhagwat & Leishman 2001, JAHS 46(1), PC2B),
    /// so that the update is the wake's own evolution and its residual the change of
    /// the geometry over one revolution (periodicity of the wake).
    TimeMarching,
}

/// Resolution and physics of the free wake (`inflow.wake.*`), nondimensional on R
/// and Omega.
#[derive(Clone, Debug, PartialEq)]
pub struct WakeSettings {
    /// Wake azimuth steps per revolution, 360 / dpsi.
    pub steps: usize,
    /// Length of the tip vortex in revolutions of age.
    pub turns: f64,
    /// Near-wake steps K_NW.
    pub near_wake_steps: usize,
    /// Initial tip-vortex core radius r_c0 / R.
    pub tip_core: f64,
    /// Core radius of the near-wake trailers and the bound vortices / R. A third of a
    /// radial panel: the trailers sit at the panel edges and the collocation points
    /// half a panel away, where a Vatistas core of a third of the panel keeps 90% of
    /// the line vortex's velocity, so the sheet still acts as the lifting line's
    /// trailers and the tip panel keeps its tip loss. (A core of nearly a whole
    /// panel, 0.05 R, as a near wake that stands for a smeared sheet, cut the tip
    /// trailer's downwash at the tip panel to 30%: the tip panel then carried the
    /// peak circulation and the hover inflow fell 17% below momentum theory.)
    pub near_core: f64,
    /// Core model of every filament.
    pub core: Core,
    /// Kinematic viscosity nu / (Omega R^2) of Squire's core growth; 0: no growth.
    pub viscosity: f64,
    /// Radial panels of the circulation and the inflow.
    pub radial_panels: usize,
    /// Lines of the inboard far wake (the near wake's vorticity beyond K_NW steps,
    /// lumped radially).
    pub inboard_trailers: usize,
    /// Chordwise points the inflow is averaged over (thin-airfoil weighting).
    pub chord_points: usize,
    /// Spanwise points per panel the inflow is averaged over.
    pub panel_points: usize,
    /// Blade chord c / R (where the chordwise points lie).
    pub chord: f64,
    /// Geometry relaxation factor omega per update (scheme `Relaxation`).
    pub relaxation: f64,
    /// How the geometry is solved.
    pub scheme: Scheme,
    /// Tolerance epsilon of eq. 6 on the peak bound circulation, Omega R^2.
    pub circulation_tol: f64,
    /// RMS movement of the tip-vortex nodes of the first turn of age in one update
    /// below which the geometry is settled, R (the geometry residual).
    pub geometry_tol: f64,
    /// Most relaxation sweeps of the geometry before it is held (0: the prescribed
    /// initial geometry throughout).
    pub max_geometry_updates: usize,
    /// RMS change of the peak bound circulation, since the geometry was last relaxed,
    /// that starts a new series of sweeps, Omega R^2.
    pub regeometry_tol: f64,
    /// Threads of the Biot-Savart sums (0: one per core); the results do not depend
    /// on it.
    pub threads: usize,
    /// Length of the far wake beyond the free turns, revolutions of age (0: none).
    pub far_turns: f64,
    /// Wake steps per straight segment of the far wake.
    pub far_stride: usize,
    /// Azimuth over which the blades pass from the inflow field before an update to
    /// the new one, rad (the time-domain model; 0: at once).
    pub blend: f64,
    /// Geometry updates at the end of each series (of `max_geometry_updates`) whose
    /// influence coefficients are averaged (0: none, the last geometry's). With time
    /// marching, the inflow is then the phase average over those revolutions of the
    /// marched wake's, for any circulation (it is linear in the circulation): where
    /// the wake does not settle to one periodic geometry (the lateral roll-up at low
    /// advance ratio), the inflow the blades fly is its mean, not one instant of it.
    pub average_updates: usize,
    /// Halve the inflow relaxation (down to `RELAXATION_FLOOR` of it) while the relaxed
    /// inflow iteration steps back and forth without decaying, a period-2 cycle; the
    /// factor comes back at the next flap command (`reset_relaxation`).
    pub relaxation_guard: bool,
}

impl Default for WakeSettings {
    fn default() -> Self {
        WakeSettings {
            steps: 72,
            turns: 3.0,
            near_wake_steps: 4,
            // 0.1 chord of Table 1's c = 0.055 R.
            tip_core: 0.0055,
            // 0.36 c of Table 1's c = 0.055 R: a third of a radial panel (see
            // `near_core`).
            near_core: 0.0198,
            core: Core::Vatistas2,
            // ISA sea-level 1.46e-5 m^2/s on the Bo105 scaling (44.4 rad/s, 4.91 m).
            viscosity: 1.46e-5 / (44.4 * 4.91 * 4.91),
            radial_panels: 15,
            inboard_trailers: 3,
            chord_points: 4,
            panel_points: 3,
            chord: 0.055,
            relaxation: 0.5,
            scheme: Scheme::Relaxation,
            circulation_tol: 1e-4,
            geometry_tol: 1e-3,
            max_geometry_updates: 12,
            regeometry_tol: 3e-3,
            threads: 0,
            far_turns: FAR_TURNS_DEFAULT,
            far_stride: 3,
            blend: 30f64.to_radians(),
            average_updates: 0,
            relaxation_guard: true,
        }
    }
}

/// What a revolution hands the wake for one blade at one wake azimuth.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BladeSample {
    /// Bound circulation at the blade's aerodynamic stations, Omega R^2.
    pub circulation: Vec<f64>,
    /// Radii of those stations.
    pub radii: Vec<f64>,
    /// Height of the blade's quarter-chord line above the hub plane at the wake's
    /// panel edges (`FreeWake::edges`, root to tip), R: the deflected shape, so that
    /// the bound vortex, the near wake and the tip vortex leave the blade where it is.
    pub heights: Vec<f64>,
}

/// Blade-vortex miss distance at one azimuth of blade 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Miss {
    /// Azimuth of blade 0, rad.
    pub psi: f64,
    /// Height of the closest tip vortex above the blade where it crosses the blade
    /// in top view, R (NaN: no vortex crosses).
    pub height: f64,
    /// Radius of that crossing.
    pub r: f64,
    /// Blade that released the vortex.
    pub blade: usize,
    /// Its age, rad.
    pub age: f64,
}

/// The free wake and its influence coefficients (OpenFAST's module: settings `s`,
/// states the geometry and circulation, output the inflow).
#[derive(Clone, Debug)]
pub struct FreeWake {
    s: WakeSettings,
    nb: usize,
    n: usize,
    na: usize,
    nr: usize,
    r_edge: Vec<f64>,
    r_col: Vec<f64>,
    /// Tip-vortex nodes [(b n + i)(na + 1) + j].
    tip: Vec<Vector3<f64>>,
    /// Bound circulation at the collocation points [(b n + i) nr + c].
    gamma: Vec<f64>,
    /// Blade height above the hub plane at the panel edges [(b n + i)(nr + 1) + k].
    heights: Vec<f64>,
    /// Peak circulations the geometry was last updated with [b n + i].
    peak_geom: Vec<f64>,
    /// Free stream in the hub frame (air velocity relative to the hub).
    free: Vector3<f64>,
    /// Mean induced inflow (down), for the near wake's convection.
    lambda_mean: f64,
    /// Influence of the tip vortices: row (b, i, c), column (b', release azimuth).
    ic_tip: Vec<f64>,
    /// Influence of the near wake: row, column (b', age step k, edge).
    ic_nw: Vec<f64>,
    /// Influence of the inboard far wake: row, column (b', release azimuth, line).
    ic_far: Vec<f64>,
    /// Influence of the other blades' bound vortices: row, column (b', c).
    ic_bound: Vec<f64>,
    /// Induced inflow (down) at the collocation points [(b n + i) nr + c].
    induced: Vec<f64>,
    /// The geometry is held (copies differencing the trim Jacobian).
    frozen: bool,
    /// Geometry updates done.
    updates: usize,
    /// RMS movement of the first turn's nodes in the last geometry update, R.
    geometry_residual: f64,
    /// The same for the first turn's nodes over the disk, R.
    geometry_residual_over_disk: f64,
    /// The same, by the azimuth at which the nodes were trailed, R.
    residual_by_birth: [f64; BIRTH_SECTORS],
    /// The geometry met `geometry_tol` since the circulation last moved.
    geometry_settled: bool,
    /// Residual of eq. 6 at the last update, Omega R^2.
    circulation_residual: f64,
    /// A circulation has been received.
    started: bool,
    /// Relaxation sweeps left in the current series.
    sweeps_left: usize,
    /// Sums of the influence coefficients (tip, near wake, far, bound) of the
    /// geometries averaged so far in this series (`average_updates`), and their count.
    ic_sum: [Vec<f64>; 4],
    ic_count: usize,
    /// An averaged series has ended: its mean is what the blades fly until the next
    /// series' own mean is complete.
    held_average: bool,
    /// Scratch: the held mean while a later series computes its geometries' own.
    ic_held: [Vec<f64>; 4],
    /// The factor on the inflow relaxation that the guard leaves (1 until a cycle).
    relax_scale: f64,
    /// Successive revolutions whose inflow step reversed the last one undiminished.
    flips: u32,
    /// The inflow step of the last update (`relaxation_guard`).
    last_step: Vec<f64>,
}

/// RMS movements of the tip-vortex nodes in one geometry update, R.
struct Movement {
    /// First turn of age: the geometry residual.
    first_turn: f64,
    /// First turn of age, the nodes over the disk.
    over_disk: f64,
    /// Every free node.
    all: f64,
}

/// What one boundary update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WakeUpdate {
    /// Residual of eq. 6: RMS change of the peak bound circulation, Omega R^2.
    pub circulation_residual: f64,
    /// Geometry residual: RMS movement of the tip-vortex nodes of the first turn of
    /// age in this update, R (0: no update).
    pub geometry_residual: f64,
    /// The same for the first turn's nodes that lie over the disk (within R of the
    /// shaft in the hub plane, where the blades meet them), R (0: no update).
    pub geometry_residual_over_disk: f64,
    /// RMS movement of every free tip-vortex node in this update, R (0: no update).
    pub geometry_residual_all: f64,
    /// The geometry was updated.
    pub geometry_updated: bool,
    /// Largest change of the induced inflow at a collocation point.
    pub inflow_change: f64,
}

fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    ys[k - 1] + t * (ys[k] - ys[k - 1])
}

impl FreeWake {
    /// A wake for `blades` blades rooted at r = e, before any circulation: the inflow
    /// is zero until the first revolution's circulation arrives.
    pub fn new(s: WakeSettings, blades: usize, e: f64) -> Result<Self, String> {
        if blades == 0 {
            return Err("the wake needs at least one blade".into());
        }
        if s.steps < 8 || s.turns <= 0.0 || s.radial_panels < 2 {
            return Err(format!(
                "wake resolution too coarse: {} steps, {} turns, {} radial panels",
                s.steps, s.turns, s.radial_panels
            ));
        }
        if !(s.tip_core > 0.0 && s.near_core > 0.0) {
            return Err("wake core radii must be positive".into());
        }
        if s.chord_points == 0
            || s.panel_points == 0
            || s.inboard_trailers == 0
            || s.inboard_trailers > s.radial_panels + 1
        {
            return Err(format!(
                "wake needs at least one chordwise point and 1..={} inboard trailers",
                s.radial_panels + 1
            ));
        }
        if s.far_turns.is_nan() || s.far_turns < 0.0 || s.far_stride == 0 {
            return Err(format!(
                "far wake: {} turns, {} steps per segment (turns must be >= 0, steps >= 1)",
                s.far_turns, s.far_stride
            ));
        }
        let n = s.steps;
        let na = ((s.turns * n as f64).round() as usize).max(1);
        if s.far_turns > 0.0 && na < n {
            return Err(format!(
                "far wake needs at least one free turn to continue (turns {})",
                s.turns
            ));
        }
        let nr = s.radial_panels;
        // Equal panels. Panels that shrink towards the tip put a collocation point so
        // close to the tip vortex's start that the circulation loop's gain there,
        // a b / (4 pi d) at a distance d, exceeds one and the revolution-by-revolution
        // loop oscillates; equal panels keep d = dr / 2.
        let r_edge: Vec<f64> = (0..=nr)
            .map(|k| e + (1.0 - e) * k as f64 / nr as f64)
            .collect();
        let r_col = (0..nr).map(|k| 0.5 * (r_edge[k] + r_edge[k + 1])).collect();
        let rows = blades * n * nr;
        let k1 = s.near_wake_steps + 1;
        Ok(FreeWake {
            nb: blades,
            n,
            na,
            nr,
            r_edge,
            r_col,
            tip: vec![Vector3::zeros(); blades * n * (na + 1)],
            gamma: vec![0.0; rows],
            heights: vec![0.0; blades * n * (nr + 1)],
            peak_geom: vec![0.0; blades * n],
            free: Vector3::zeros(),
            lambda_mean: 0.0,
            ic_tip: vec![0.0; rows * blades * n],
            ic_nw: vec![0.0; rows * blades * k1 * (nr + 1)],
            ic_far: vec![0.0; rows * blades * n * s.inboard_trailers],
            ic_bound: vec![0.0; rows * blades * nr],
            induced: vec![0.0; rows],
            frozen: false,
            updates: 0,
            geometry_residual: f64::INFINITY,
            geometry_residual_over_disk: f64::INFINITY,
            residual_by_birth: [f64::INFINITY; BIRTH_SECTORS],
            geometry_settled: false,
            circulation_residual: f64::INFINITY,
            started: false,
            sweeps_left: s.max_geometry_updates,
            ic_sum: Default::default(),
            ic_count: 0,
            held_average: false,
            ic_held: Default::default(),
            relax_scale: 1.0,
            flips: 0,
            last_step: Vec::new(),
            s,
        })
    }

    /// Settings.
    pub fn settings(&self) -> &WakeSettings {
        &self.s
    }

    /// Wake azimuth steps per revolution.
    pub fn steps(&self) -> usize {
        self.n
    }

    /// Age steps of the tip vortex.
    pub fn age_steps(&self) -> usize {
        self.na
    }

    /// Radial collocation points.
    pub fn radii(&self) -> &[f64] {
        &self.r_col
    }

    /// Radial panel edges (where the near wake trails).
    pub fn edges(&self) -> &[f64] {
        &self.r_edge
    }

    /// Hold the geometry (and its influence coefficients) from now on.
    pub fn freeze(&mut self) {
        self.frozen = true;
    }

    /// Geometry updates so far.
    pub fn geometry_updates(&self) -> usize {
        self.updates
    }

    /// A circulation has been received: the inflow is the wake's.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Residual of eq. 6 at the last update.
    pub fn circulation_residual(&self) -> f64 {
        self.circulation_residual
    }

    /// RMS node movement of the last geometry update.
    pub fn geometry_residual(&self) -> f64 {
        self.geometry_residual
    }

    /// RMS movement in the last geometry update of the first turn's nodes that lie
    /// over the disk (within R of the shaft in the hub plane), R: the part of the
    /// geometry the blades meet, without the lateral roll-up past the disk's edge.
    pub fn geometry_residual_over_disk(&self) -> f64 {
        self.geometry_residual_over_disk
    }

    /// RMS movement in the last geometry update of the first turn's nodes, by the
    /// azimuth psi_b - phi at which they were trailed, sector k covering [30k, 30k + 30)
    /// deg, R. At low advance ratio the nodes trailed over the lateral edges (about
    /// 30-120 and 240-330 deg) roll up into the edge vortices and keep moving while the
    /// front and rear of the wake settle; this shows where.
    pub fn geometry_residual_by_birth_azimuth(&self) -> [f64; BIRTH_SECTORS] {
        self.residual_by_birth
    }

    fn wrap(&self, i: isize) -> usize {
        i.rem_euclid(self.n as isize) as usize
    }

    fn psi(&self, b: usize, i: usize) -> f64 {
        2.0 * PI * (i as f64 / self.n as f64 + b as f64 / self.nb as f64)
    }

    fn dpsi(&self) -> f64 {
        2.0 * PI / self.n as f64
    }

    fn node(&self, b: usize, i: usize, j: usize) -> usize {
        (b * self.n + i) * (self.na + 1) + j
    }

    /// Bound circulation of blade b at wake azimuth i, collocation c.
    pub fn circulation(&self, b: usize, i: usize, c: usize) -> f64 {
        self.gamma[(b * self.n + i) * self.nr + c]
    }

    /// Induced inflow (down) of blade b at wake azimuth i, collocation c.
    pub fn inflow(&self, b: usize, i: usize, c: usize) -> f64 {
        self.induced[(b * self.n + i) * self.nr + c]
    }

    /// Induced inflow (down) at every collocation point, [(b n + i) nr + c].
    pub fn inflow_field(&self) -> &[f64] {
        &self.induced
    }

    /// Induced inflow (down) along blade b at wake azimuth i, one value per
    /// collocation point (`radii`).
    pub fn inflow_row(&self, b: usize, i: usize) -> &[f64] {
        let k = (b * self.n + i) * self.nr;
        &self.induced[k..k + self.nr]
    }

    /// Peak bound circulation (largest in magnitude, signed) of blade b at azimuth i,
    /// and its collocation index.
    fn peak(&self, b: usize, i: usize) -> (f64, usize) {
        let row = &self.gamma[(b * self.n + i) * self.nr..(b * self.n + i + 1) * self.nr];
        let mut best = (0.0f64, self.nr - 1);
        for (c, &g) in row.iter().enumerate() {
            if g.abs() > best.0.abs() {
                best = (g, c);
            }
        }
        best
    }

    /// Strength of the near-wake trailer at edge k of blade b released at azimuth i,
    /// Gamma_{k-1} - Gamma_k with Gamma = 0 off the blade (Helmholtz at the edge).
    fn trailed(&self, b: usize, i: usize, k: usize) -> f64 {
        let g = |c: isize| {
            if c < 0 || c as usize >= self.nr {
                0.0
            } else {
                self.circulation(b, i, c as usize)
            }
        };
        g(k as isize - 1) - g(k as isize)
    }

    /// Edges lumped into inboard far-wake line g: an equal share of the edges.
    fn far_edges(&self, g: usize) -> std::ops::Range<usize> {
        let (ne, nf) = (self.nr + 1, self.s.inboard_trailers);
        g * ne / nf..(g + 1) * ne / nf
    }

    /// Radius of inboard far-wake line g: the mean of its edges.
    fn far_radius(&self, g: usize) -> f64 {
        let e = self.far_edges(g);
        let n = e.len() as f64;
        e.map(|k| self.r_edge[k]).sum::<f64>() / n
    }

    /// Strength of inboard far-wake line g of blade b released at azimuth i: the
    /// trailed vorticity of its edges inboard of the peak (outboard of it, the
    /// vorticity has rolled up into the tip vortex).
    fn far_strength(&self, b: usize, i: usize, g: usize) -> f64 {
        let (_, p) = self.peak(b, i);
        self.far_edges(g)
            .filter(|&k| k <= p)
            .map(|k| self.trailed(b, i, k))
            .sum()
    }

    /// Point of blade b's quarter-chord line at radius r at wake azimuth i (hub frame,
    /// x aft, y starboard, z up).
    fn blade_point(&self, b: usize, i: usize, r: f64) -> Vector3<f64> {
        let (s, c) = self.psi(b, i).sin_cos();
        Vector3::new(r * c, r * s, self.height(b, i, r))
    }

    /// Height of blade b's quarter-chord line above the hub plane at radius r at wake
    /// azimuth i, R: linear between the panel edges.
    fn height(&self, b: usize, i: usize, r: f64) -> f64 {
        let k = (b * self.n + i) * (self.nr + 1);
        interp(&self.r_edge, &self.heights[k..k + self.nr + 1], r)
    }

    /// Undistorted tip-vortex node (eq. 1 without D).
    fn undistorted(&self, b: usize, i: usize, j: usize) -> Vector3<f64> {
        let born = self.wrap(i as isize - j as isize);
        self.blade_point(b, born, 1.0) + self.free * (j as f64 * self.dpsi())
    }

    /// Core radius of a tip-vortex segment of circulation gamma at age phi (Squire).
    fn tip_core(&self, gamma: f64, phi: f64) -> f64 {
        let nu = self.s.viscosity;
        let growth = if nu > 0.0 {
            4.0 * OSEEN_ALPHA * (nu + SQUIRE_A1 * gamma.abs())
        } else {
            0.0
        };
        core_radius(self.s.tip_core, growth, phi)
    }

    /// Depth below its release point of the inboard wake sheet at each age step, R:
    /// dz/dphi = lambda (1 + z / sqrt(1 + z^2)), the axial velocity in the slipstream
    /// of a uniformly loaded actuator disk at depth z (Johnson, "Helicopter Theory",
    /// 1980, sec. 2.4: lambda at the disk, 2 lambda far below), with lambda the mean
    /// induced inflow. Midpoint rule, four substeps per age step.
    fn sheet_depth(&self) -> Vec<f64> {
        let lam = self.lambda_mean.max(0.0);
        let f = |z: f64| lam * (1.0 + z / (1.0 + z * z).sqrt());
        let h = 0.25 * self.dpsi();
        let mut z = 0.0;
        let mut out = Vec::with_capacity(self.na + self.far_steps() + 2);
        out.push(0.0);
        for _ in 0..=self.na + self.far_steps() {
            for _ in 0..4 {
                z += h * f(z + 0.5 * h * f(z));
            }
            out.push(z);
        }
        out
    }

    /// Tip-vortex node j of blade b at wake azimuth i.
    pub fn tip_node(&self, b: usize, i: usize, j: usize) -> Vector3<f64> {
        self.tip[self.node(b, i, j)]
    }

    /// Age steps of the far wake, a whole number of segments.
    fn far_steps(&self) -> usize {
        let st = self.s.far_stride;
        ((self.s.far_turns * self.n as f64 / st as f64).round() as usize) * st
    }

    /// Displacement of the far wake per turn of age for blade b's filament at instant
    /// i: the mean, over the last free turn, of each node's displacement from the
    /// node one turn younger. The in-plane contraction averages out over a turn, so
    /// it is the convection and the descent of the last free turn.
    fn far_shift(&self, b: usize, i: usize) -> Vector3<f64> {
        let (n, na) = (self.n, self.na);
        let lo = (na + 1).saturating_sub(n).max(n);
        if self.far_steps() == 0 || lo > na {
            return Vector3::zeros();
        }
        let sum: Vector3<f64> = (lo..=na)
            .map(|j| self.tip[self.node(b, i, j)] - self.tip[self.node(b, i, j - n)])
            .sum();
        sum / (na + 1 - lo) as f64
    }

    /// Tip-vortex point j of blade b at instant i, free (j <= na) or far wake: the
    /// last free turn repeated, shifted by `far_shift` per turn.
    fn tip_at(&self, b: usize, i: usize, j: usize, shift: &Vector3<f64>) -> Vector3<f64> {
        if j <= self.na {
            return self.tip[self.node(b, i, j)];
        }
        let q = (j - self.na).div_ceil(self.n);
        self.tip[self.node(b, i, j - q * self.n)] + shift * q as f64
    }

    /// Age intervals (j0, j1) of the trailed segments from age `first`: one wake step
    /// each over the free turns, `far_stride` steps over the far wake.
    fn age_segments(&self, first: usize) -> Vec<(usize, usize)> {
        let mut out: Vec<(usize, usize)> = (first..self.na).map(|j| (j, j + 1)).collect();
        let st = self.s.far_stride;
        let far = self.far_steps();
        out.extend((0..far / st).map(|k| (self.na + k * st, self.na + (k + 1) * st)));
        out
    }

    /// Source segments at instant i: tip vortices, near wake, and (if `bound`) the
    /// bound vortices of all blades. Also returns what each is: (kind, blade, index,
    /// age or edge) for the influence coefficients.
    fn sources(&self, i: usize, blade_side: bool, segs: &mut Segments, tags: &mut Vec<Tag>) {
        segs.clear();
        tags.clear();
        let dpsi = self.dpsi();
        let depth = self.sheet_depth();
        let first_tip = self.s.near_wake_steps.min(self.na);
        let tip_ages = self.age_segments(first_tip);
        let sheet_ages = self.age_segments(self.s.near_wake_steps.min(self.na));
        let born = |j: usize| self.wrap(i as isize - j as isize);
        for b in 0..self.nb {
            let shift = self.far_shift(b, i);
            for &(j0, j1) in &tip_ages {
                let g = 0.5 * (self.peak(b, born(j0)).0 + self.peak(b, born(j1)).0);
                let rc = self.tip_core(g, 0.5 * (j0 + j1) as f64 * dpsi);
                segs.push(
                    &self.tip_at(b, i, j0, &shift),
                    &self.tip_at(b, i, j1, &shift),
                    g,
                    rc,
                );
                tags.push(Tag::Tip {
                    b,
                    j: j0,
                    span: j1 - j0,
                });
            }
            for k in 0..=self.nr {
                let r = self.r_edge[k];
                for j in 0..self.s.near_wake_steps {
                    let born0 = self.wrap(i as isize - j as isize);
                    let born1 = self.wrap(i as isize - j as isize - 1);
                    let sheet = |j: usize| self.free * (j as f64 * dpsi) - Vector3::z() * depth[j];
                    let a = self.blade_point(b, born0, r) + sheet(j);
                    let c = self.blade_point(b, born1, r) + sheet(j + 1);
                    let g = 0.5 * (self.trailed(b, born0, k) + self.trailed(b, born1, k));
                    segs.push(&a, &c, g, self.s.near_core);
                    tags.push(Tag::Near { b, j, k });
                }
            }
            if blade_side {
                let nf = self.s.inboard_trailers;
                for g in 0..nf {
                    let r = self.far_radius(g);
                    for &(j0, j1) in &sheet_ages {
                        // The inboard sheet rides inside the slipstream the tip
                        // vortex bounds: it takes, scaled by r, the tip's in-plane
                        // distortion, so it contracts with the wake (a stream tube
                        // contracts homothetically), and it descends with the
                        // slipstream (`sheet_depth`), faster than the tip vortex at
                        // its edge, as Landgrebe's measured sheet does.
                        let at = |j: usize| {
                            let d = self.tip_at(b, i, j, &shift) - self.undistorted(b, i, j);
                            self.blade_point(b, born(j), r)
                                + self.free * (j as f64 * dpsi)
                                + Vector3::new(r * d.x, r * d.y, -depth[j])
                        };
                        let g0 = self.far_strength(b, born(j0), g);
                        let g1 = self.far_strength(b, born(j1), g);
                        segs.push(&at(j0), &at(j1), 0.5 * (g0 + g1), self.s.near_core);
                        tags.push(Tag::Far {
                            b,
                            j: j0,
                            span: j1 - j0,
                            g,
                        });
                    }
                }
            }
            {
                for c in 0..self.nr {
                    let a = self.blade_point(b, i, self.r_edge[c]);
                    let d = self.blade_point(b, i, self.r_edge[c + 1]);
                    segs.push(&a, &d, self.circulation(b, i, c), self.s.near_core);
                    tags.push(Tag::Bound { b, c });
                }
            }
        }
    }

    /// Take one revolution's blade samples `samples[b][i]` (one per wake azimuth),
    /// update the circulation, if needed the geometry and its influence coefficients,
    /// and the induced inflow, relaxed by `relax`. `free` is the free stream in the
    /// hub frame and `lambda0` the momentum inflow that sets the first geometry.
    pub fn update(
        &mut self,
        samples: &[Vec<BladeSample>],
        free: Vector3<f64>,
        lambda0: f64,
        relax: f64,
    ) -> Result<WakeUpdate, String> {
        if samples.len() != self.nb || samples.iter().any(|s| s.len() != self.n) {
            return Err(format!(
                "wake update needs {} blades x {} azimuths of samples",
                self.nb, self.n
            ));
        }
        let old_peaks: Vec<f64> = (0..self.nb * self.n)
            .map(|k| self.peak(k / self.n, k % self.n).0)
            .collect();
        for (b, row) in samples.iter().enumerate() {
            for (i, smp) in row.iter().enumerate() {
                if smp.heights.len() != self.nr + 1 {
                    return Err(format!(
                        "wake update: blade {b}, wake azimuth {i} has {} heights, the wake {} panel edges",
                        smp.heights.len(),
                        self.nr + 1
                    ));
                }
                let k = (b * self.n + i) * (self.nr + 1);
                self.heights[k..k + self.nr + 1].copy_from_slice(&smp.heights);
                for c in 0..self.nr {
                    self.gamma[(b * self.n + i) * self.nr + c] =
                        interp(&smp.radii, &smp.circulation, self.r_col[c]);
                }
            }
        }
        if let Some(bad) = self.gamma.iter().position(|g| !g.is_finite()) {
            return Err(format!(
                "free wake: bound circulation not finite at blade {}, wake azimuth {}",
                bad / (self.n * self.nr),
                (bad / self.nr) % self.n
            ));
        }
        self.free = free;
        let rms = |a: &[f64], f: &dyn Fn(usize) -> f64| {
            (a.iter()
                .enumerate()
                .map(|(k, x)| (x - f(k)).powi(2))
                .sum::<f64>()
                / a.len() as f64)
                .sqrt()
        };
        let circulation_residual = rms(&old_peaks, &|k| self.peak(k / self.n, k % self.n).0);
        self.circulation_residual = circulation_residual;
        let mut out = WakeUpdate {
            circulation_residual,
            ..Default::default()
        };
        if !self.started {
            self.lambda_mean = lambda0;
            self.initial_geometry(lambda0);
        }
        // The geometry is solved until the first turn of the tip vortex (the part
        // that passes over the disk first) settles to `geometry_tol`, and again
        // whenever the circulation it was built with has moved. The older turns are
        // left out of the test: in forward flight the lateral edges of the old wake
        // roll up into tangles that move from update to update without settling,
        // with either scheme, while the first turn and the inflow at the blades
        // settle. A cap of sweeps holds an unsettled geometry so the run can go on.
        // The movement over the disk alone is reported beside it: at mu = 0.15 the
        // first turn's wandering is almost all past the disk's edge.
        if rms(&self.peak_geom, &|k| self.peak(k / self.n, k % self.n).0) > self.s.regeometry_tol {
            self.sweeps_left = self.s.max_geometry_updates;
            self.geometry_settled = false;
            self.ic_count = 0;
        }
        if !self.frozen && (!self.started || (self.sweeps_left > 0 && !self.geometry_settled)) {
            if self.started {
                self.sweeps_left -= 1;
                let old = self.tip.clone();
                match self.s.scheme {
                    Scheme::Relaxation => self.relax_geometry(),
                    Scheme::TimeMarching => self.march_geometry(),
                }
                let m = self.movement(&old);
                self.residual_by_birth = self.movement_by_birth(&old);
                if !(m.first_turn.is_finite() && m.all.is_finite()) {
                    return Err("free wake geometry diverged (non-finite node)".into());
                }
                out.geometry_residual = m.first_turn;
                out.geometry_residual_over_disk = m.over_disk;
                out.geometry_residual_all = m.all;
                self.geometry_residual = m.first_turn;
                self.geometry_residual_over_disk = m.over_disk;
                self.geometry_settled = m.first_turn < self.s.geometry_tol;
            }
            self.peak_geom = (0..self.nb * self.n)
                .map(|k| self.peak(k / self.n, k % self.n).0)
                .collect();
            if self.started && self.s.average_updates > 0 {
                self.averaged_influence_coefficients();
            } else {
                self.influence_coefficients();
            }
            out.geometry_updated = true;
            self.updates += 1;
        }
        out.inflow_change = self.relax_inflow(relax, out.geometry_updated);
        self.lambda_mean = self.mean_inflow();
        self.started = true;
        Ok(out)
    }

    /// The inflow towards the field of the current circulation, relaxed by `relax`
    /// (times the guard's factor; at once for the first field), then the guard;
    /// returns the largest change at a collocation point.
    fn relax_inflow(&mut self, relax: f64, geometry_updated: bool) -> f64 {
        let target = self.evaluate();
        let w = if self.started {
            relax * self.relax_scale
        } else {
            1.0
        };
        let guard = self.s.relaxation_guard;
        let mut change: f64 = 0.0;
        let mut step = Vec::with_capacity(if guard { target.len() } else { 0 });
        for (l, t) in self.induced.iter_mut().zip(&target) {
            let d = w * (t - *l);
            change = change.max(d.abs());
            *l += d;
            if guard {
                step.push(d);
            }
        }
        if guard {
            self.guard_relaxation(step, self.started && !geometry_updated);
        }
        change
    }

    /// The relaxation guard after an update whose inflow step was `step`. The relaxed
    /// iteration lambda <- lambda + w (IC Gamma(lambda) - lambda) has the same fixed
    /// point for every w, but where its map has an eigenvalue below 1 - 2/w it flips
    /// sign every revolution, and the wake's nonlinearity can hold that flip as a
    /// period-2 cycle (`paper_mu015_rfa` at inflow.relaxation 0.6, one identification
    /// perturbation: the inflow at a root collocation point stepping +-4.4e-4 every
    /// revolution, the periodicity residual held at 1.1e-5 for 100 revolutions; at 0.5
    /// it settles). Two successive reversals of the step, each undiminished, halve w
    /// for the rest of the flap command. Only on a held geometry (`quiet`): while the
    /// geometry moves, the step follows it.
    fn guard_relaxation(&mut self, step: Vec<f64>, quiet: bool) {
        let prev = std::mem::replace(&mut self.last_step, step);
        let d = &self.last_step;
        let n1 = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let n0 = prev.iter().map(|x| x * x).sum::<f64>().sqrt();
        let big = d.iter().fold(0.0f64, |m, x| m.max(x.abs())) > FLIP_STEP_MIN;
        let flip = quiet
            && big
            && prev.len() == d.len()
            && n1 >= FLIP_RATIO * n0
            && d.iter().zip(&prev).map(|(a, b)| a * b).sum::<f64>() < -FLIP_COS * n1 * n0;
        self.flips = if flip { self.flips + 1 } else { 0 };
        if self.flips >= 2 && self.relax_scale > RELAXATION_FLOOR {
            self.relax_scale *= 0.5;
            self.flips = 0;
        }
    }

    /// Restores the full inflow relaxation (at a new flap command: a new problem).
    pub fn reset_relaxation(&mut self) {
        self.relax_scale = 1.0;
        self.flips = 0;
    }

    /// The factor the relaxation guard leaves on the inflow relaxation.
    pub fn relaxation_scale(&self) -> f64 {
        self.relax_scale
    }

    /// The first geometry: eq. 1 with the distortion of a uniform descent at the
    /// momentum inflow, D = -phi lambda0 z.
    fn initial_geometry(&mut self, lambda0: f64) {
        let dpsi = self.dpsi();
        for b in 0..self.nb {
            for i in 0..self.n {
                for j in 0..=self.na {
                    let p = self.undistorted(b, i, j) - Vector3::z() * (lambda0 * j as f64 * dpsi);
                    let k = self.node(b, i, j);
                    self.tip[k] = p;
                }
            }
        }
    }

    /// Velocity induced at every tip-vortex node by the wake at its instant.
    fn node_velocities(&self) -> Vec<Vector3<f64>> {
        let per_instant = par_map(self.n, self.s.threads, |i| {
            let mut segs = Segments::default();
            let mut tags = Vec::new();
            // The inboard sheet is left out of the node velocities: with it the
            // forward-flight geometry kept moving from sweep to sweep and the sums
            // cost three times as much (in hover it moves the first blade passage
            // from just above the blade to 0.03 R below, as Landgrebe's k_1, but
            // leaves the mean inflow within 4%).
            self.sources(i, false, &mut segs, &mut tags);
            let mut pts = Points::default();
            for b in 0..self.nb {
                for j in 0..=self.na {
                    pts.push(&self.tip[self.node(b, i, j)]);
                }
            }
            let mut v = Points::zeros(pts.len());
            induce(&pts, &segs, self.s.core, &mut v);
            v
        });
        let mut vel = vec![Vector3::zeros(); self.tip.len()];
        for (i, v) in per_instant.iter().enumerate() {
            for b in 0..self.nb {
                for j in 0..=self.na {
                    vel[self.node(b, i, j)] = v.get(b * (self.na + 1) + j);
                }
            }
        }
        vel
    }

    /// Velocity (free stream and induced) at tip-vortex nodes 0..=na of every blade at
    /// instant i, from the sources of the geometry now stored for that instant.
    fn instant_velocities(&self, i: usize) -> Vec<Vector3<f64>> {
        let mut segs = Segments::default();
        let mut tags = Vec::new();
        // As in `node_velocities`: without the inboard sheet.
        self.sources(i, false, &mut segs, &mut tags);
        let m = self.na + 1;
        let chunks = par_map(self.nb, self.s.threads, |b| {
            let mut pts = Points::default();
            for j in 0..m {
                pts.push(&self.tip[self.node(b, i, j)]);
            }
            let mut v = Points::zeros(pts.len());
            induce(&pts, &segs, self.s.core, &mut v);
            (0..m).map(|j| v.get(j) + self.free).collect::<Vec<_>>()
        });
        chunks.into_iter().flatten().collect()
    }

    /// One revolution of time marching of the tip-vortex markers, instant by instant
    /// (dr/dpsi = V(r) along each marker's path, the characteristic of eq. 1):
    /// predictor r~(i+1, j+1) = r(i, j) + h V~(i, j) (explicit Euler on the velocity of
    /// the last prediction), corrector the second-order backward difference
    /// r(i+1, j+1) = [4 r(i, j) - r(i-1, j-1)] / 3 + (2h/3) V(r~(i+1, j+1)), as
    /// Bhagwat & Leishman's PC2B (JAHS 2001) with the backward difference taken along
    /// the path; the first step from the blade takes the trapezoid.
    fn march_geometry(&mut self) {
        let (n, na, nb) = (self.n, self.na, self.nb);
        let h = self.dpsi();
        let m = na + 1;
        // Velocities of the last prediction at the instant the march starts from.
        let mut v_pred = self.instant_velocities(n - 1);
        for step in 0..n {
            let i = (n - 1 + step) % n;
            let ip = (i + 1) % n;
            let im = self.wrap(i as isize - 1);
            let mut next = vec![Vector3::zeros(); nb * m];
            for b in 0..nb {
                next[b * m] = self.undistorted(b, ip, 0);
                for j in 0..na {
                    next[b * m + j + 1] = self.tip[self.node(b, i, j)] + v_pred[b * m + j] * h;
                }
            }
            for b in 0..nb {
                for j in 0..m {
                    let k = self.node(b, ip, j);
                    self.tip[k] = next[b * m + j];
                }
            }
            let v = self.instant_velocities(ip);
            for b in 0..nb {
                for j in 0..na {
                    let here = self.tip[self.node(b, i, j)];
                    let corrected = if j == 0 {
                        here + (v_pred[b * m] + v[b * m + 1]) * (0.5 * h)
                    } else {
                        let before = self.tip[self.node(b, im, j - 1)];
                        (here * 4.0 - before) / 3.0 + v[b * m + j + 1] * (2.0 * h / 3.0)
                    };
                    next[b * m + j + 1] = corrected;
                }
            }
            for b in 0..nb {
                for j in 1..m {
                    let k = self.node(b, ip, j);
                    self.tip[k] = next[b * m + j];
                }
            }
            v_pred = v;
        }
    }

    /// RMS movement of the tip-vortex nodes from `old`: of the first turn of age
    /// (j < steps per revolution) over the disk (now within R of the shaft in the hub
    /// plane), of the whole first turn, and of every free node, R.
    fn movement(&self, old: &[Vector3<f64>]) -> Movement {
        let (mut disk, mut nd, mut first, mut nf, mut all) = (0.0, 0usize, 0.0, 0usize, 0.0);
        for b in 0..self.nb {
            for i in 0..self.n {
                for j in 0..=self.na {
                    let k = self.node(b, i, j);
                    let d = (self.tip[k] - old[k]).norm_squared();
                    all += d;
                    if j < self.n {
                        first += d;
                        nf += 1;
                        let p = self.tip[k];
                        if p.x * p.x + p.y * p.y <= 1.0 {
                            disk += d;
                            nd += 1;
                        }
                    }
                }
            }
        }
        Movement {
            over_disk: (disk / nd.max(1) as f64).sqrt(),
            first_turn: (first / nf.max(1) as f64).sqrt(),
            all: (all / self.tip.len() as f64).sqrt(),
        }
    }

    /// RMS movement of the first turn's nodes from `old` by trailing-azimuth sector, R.
    fn movement_by_birth(&self, old: &[Vector3<f64>]) -> [f64; BIRTH_SECTORS] {
        let mut sum = [(0.0, 0usize); BIRTH_SECTORS];
        for b in 0..self.nb {
            for i in 0..self.n {
                for j in 0..self.n.min(self.na + 1) {
                    let k = self.node(b, i, j);
                    // psi(b, born) in units of 2 pi / (n nb), so that sectors are
                    // whole numbers of wake steps with no rounding at their edges.
                    let born = self.wrap(i as isize - j as isize);
                    let at = (born * self.nb + b * self.n) % (self.n * self.nb);
                    let sector = at * BIRTH_SECTORS / (self.n * self.nb);
                    sum[sector].0 += (self.tip[k] - old[k]).norm_squared();
                    sum[sector].1 += 1;
                }
            }
        }
        sum.map(|(s, c)| (s / c.max(1) as f64).sqrt())
    }

    /// One relaxation sweep of eq. 1.
    fn relax_geometry(&mut self) {
        let vel = self.node_velocities();
        let h = self.dpsi();
        let mut d = vec![Vector3::zeros(); self.tip.len()];
        for j in 1..=self.na {
            for b in 0..self.nb {
                for i in 0..self.n {
                    let im = self.wrap(i as isize - 1);
                    let prev = self.node(b, im, j - 1);
                    let k = self.node(b, i, j);
                    // Bagai & Leishman's five-point central difference about
                    // (i - 1/2, j - 1/2): the velocity averaged over the cell's four
                    // corners, which damps the saw-tooth modes that the two-point
                    // trapezoid along the characteristic lets grow.
                    let v =
                        vel[prev] + vel[k] + vel[self.node(b, im, j)] + vel[self.node(b, i, j - 1)];
                    d[k] = d[prev] + v * (0.25 * h);
                }
            }
        }
        let w = self.s.relaxation;
        for b in 0..self.nb {
            for i in 0..self.n {
                for j in 0..=self.na {
                    let k = self.node(b, i, j);
                    let target = self.undistorted(b, i, j) + d[k];
                    let step = (target - self.tip[k]) * w;
                    self.tip[k] += step;
                }
            }
        }
    }

    /// Columns of the four influence-coefficient blocks: tip, near wake, inboard far
    /// wake, bound.
    fn cols(&self) -> (usize, usize, usize, usize) {
        (
            self.cols_tip(),
            self.cols_nw(),
            self.cols_far(),
            self.cols_bound(),
        )
    }

    fn cols_tip(&self) -> usize {
        self.nb * self.n
    }

    fn cols_nw(&self) -> usize {
        self.nb * (self.s.near_wake_steps + 1) * (self.nr + 1)
    }

    fn cols_far(&self) -> usize {
        self.nb * self.n * self.s.inboard_trailers
    }

    fn cols_bound(&self) -> usize {
        self.nb * self.nr
    }

    /// Points of the panel-and-chord average: fraction of the panel span, offset ahead
    /// of the quarter chord (R), and weight (1 - cos theta_k) / (N M) at the midpoints
    /// theta_k of N equal steps in theta and M equal parts of the panel.
    fn chord_stations(&self) -> Vec<(f64, f64, f64)> {
        let (n, m) = (self.s.chord_points, self.s.panel_points);
        let mut out = Vec::with_capacity(n * m);
        for q in 0..m {
            // Fraction of the panel from its inboard edge (midpoints of m equal parts).
            let f = (q as f64 + 0.5) / m as f64;
            for k in 0..n {
                let th = (k as f64 + 0.5) * PI / n as f64;
                let x = 0.5 * (1.0 - th.cos()); // x / c from the leading edge
                out.push((
                    f,
                    self.s.chord * (0.25 - x),
                    (1.0 - th.cos()) / (n * m) as f64,
                ));
            }
        }
        out
    }

    /// Influence coefficients of the current geometry: inflow (down) at every
    /// collocation point, chord-averaged, per unit strength of every wake element.
    /// Each instant's rows are computed apart (in parallel), then put in place.
    fn influence_coefficients(&mut self) {
        let (ct, cn, cf, cb) = self.cols();
        let blocks = par_map(self.n, self.s.threads, |i| self.ic_instant(i));
        for (i, blk) in blocks.into_iter().enumerate() {
            for b in 0..self.nb {
                for c in 0..self.nr {
                    let row = (b * self.n + i) * self.nr + c;
                    let local = b * self.nr + c;
                    self.ic_tip[row * ct..(row + 1) * ct]
                        .copy_from_slice(&blk.tip[local * ct..(local + 1) * ct]);
                    self.ic_nw[row * cn..(row + 1) * cn]
                        .copy_from_slice(&blk.nw[local * cn..(local + 1) * cn]);
                    self.ic_far[row * cf..(row + 1) * cf]
                        .copy_from_slice(&blk.far[local * cf..(local + 1) * cf]);
                    self.ic_bound[row * cb..(row + 1) * cb]
                        .copy_from_slice(&blk.bound[local * cb..(local + 1) * cb]);
                }
            }
        }
    }

    /// The influence coefficients flown with `average_updates`: the current geometry's
    /// join the series' sums in its last `average_updates` updates. In the first series
    /// the blades fly the geometry's own, then the running mean; once a series has
    /// ended, the next ones fly that held mean until their own is complete, so that a
    /// new series (after a control step) moves the inflow once, by the change of the
    /// mean, not by one instant of the wandering wake at its start.
    fn averaged_influence_coefficients(&mut self) {
        let in_window = self.sweeps_left < self.s.average_updates;
        let ends = self.sweeps_left == 0 || self.geometry_settled;
        if !self.held_average {
            self.influence_coefficients();
            if in_window {
                self.average_influence_coefficients();
            }
            self.held_average = ends && self.ic_count > 0;
            if self.held_average && self.ic_held[0].is_empty() {
                // Sized once; its contents are overwritten before they are flown.
                self.ic_held = [
                    self.ic_tip.clone(),
                    self.ic_nw.clone(),
                    self.ic_far.clone(),
                    self.ic_bound.clone(),
                ];
            }
            return;
        }
        self.swap_held();
        self.influence_coefficients();
        if in_window {
            self.average_influence_coefficients();
        }
        // At the end the new mean (or, settled before any was taken, the settled
        // geometry's own) replaces the held one; until then the held one flies.
        if !ends {
            self.swap_held();
        }
    }

    /// Exchanges the flown influence coefficients with the held mean's scratch.
    fn swap_held(&mut self) {
        std::mem::swap(&mut self.ic_tip, &mut self.ic_held[0]);
        std::mem::swap(&mut self.ic_nw, &mut self.ic_held[1]);
        std::mem::swap(&mut self.ic_far, &mut self.ic_held[2]);
        std::mem::swap(&mut self.ic_bound, &mut self.ic_held[3]);
    }

    /// Adds the current geometry's influence coefficients to the series' sums and puts
    /// their mean in their place (`average_updates`).
    fn average_influence_coefficients(&mut self) {
        let blocks = [
            &mut self.ic_tip,
            &mut self.ic_nw,
            &mut self.ic_far,
            &mut self.ic_bound,
        ];
        let first = self.ic_count == 0;
        self.ic_count += 1;
        let inv = 1.0 / self.ic_count as f64;
        for (ic, sum) in blocks.into_iter().zip(self.ic_sum.iter_mut()) {
            if first {
                sum.clear();
                sum.extend_from_slice(ic);
            } else {
                for (s, c) in sum.iter_mut().zip(ic.iter_mut()) {
                    *s += *c;
                    *c = *s * inv;
                }
            }
        }
    }

    /// The influence-coefficient rows of instant i, local row b nr + c.
    fn ic_instant(&self, i: usize) -> IcBlock {
        let (ct, cn, cf, cb) = self.cols();
        let k1 = self.s.near_wake_steps + 1;
        let nf = self.s.inboard_trailers;
        let rows = self.nb * self.nr;
        let mut blk = IcBlock {
            tip: vec![0.0; rows * ct],
            nw: vec![0.0; rows * cn],
            far: vec![0.0; rows * cf],
            bound: vec![0.0; rows * cb],
        };
        let chord = self.chord_stations();
        let nc = chord.len();
        let mut segs = Segments::default();
        let mut tags = Vec::new();
        let mut pts = Points::default();
        let mut unit = vec![0.0; rows * nc];
        self.sources(i, true, &mut segs, &mut tags);
        for b in 0..self.nb {
            let (s, c) = self.psi(b, i).sin_cos();
            let ahead = Vector3::new(-s, c, 0.0);
            for k in 0..self.nr {
                let (r0, r1) = (self.r_edge[k], self.r_edge[k + 1]);
                for &(f, dx, _) in &chord {
                    let q = self.blade_point(b, i, r0 + f * (r1 - r0));
                    pts.push(&(q + ahead * dx));
                }
            }
        }
        let n = self.n as isize;
        let born = |j: usize| (i as isize - j as isize).rem_euclid(n) as usize;
        let nr = self.nr;
        // Per segment: the chord-and-panel average of each row first (contiguous),
        // then one scatter per row, rather than one per point.
        let mut row_lam = vec![0.0; rows];
        for (sg, tag) in tags.iter().enumerate() {
            unit_z(&pts, &segs, sg, self.s.core, &mut unit);
            for (row, acc) in row_lam.iter_mut().enumerate() {
                *acc = -unit[row * nc..(row + 1) * nc]
                    .iter()
                    .zip(&chord)
                    .map(|(u, c)| u * c.2)
                    .sum::<f64>();
            }
            match *tag {
                Tag::Tip { b: bs, j, span } => {
                    let (c0, c1) = (bs * self.n + born(j), bs * self.n + born(j + span));
                    for (row, l) in row_lam.iter().enumerate() {
                        blk.tip[row * ct + c0] += 0.5 * l;
                        blk.tip[row * ct + c1] += 0.5 * l;
                    }
                }
                Tag::Near { b: bs, j, k } => {
                    let c0 = (bs * k1 + j) * (nr + 1) + k;
                    let c1 = (bs * k1 + j + 1) * (nr + 1) + k;
                    for (row, l) in row_lam.iter().enumerate() {
                        blk.nw[row * cn + c0] += 0.5 * l;
                        blk.nw[row * cn + c1] += 0.5 * l;
                    }
                }
                Tag::Far { b: bs, j, span, g } => {
                    let c0 = (bs * self.n + born(j)) * nf + g;
                    let c1 = (bs * self.n + born(j + span)) * nf + g;
                    for (row, l) in row_lam.iter().enumerate() {
                        blk.far[row * cf + c0] += 0.5 * l;
                        blk.far[row * cf + c1] += 0.5 * l;
                    }
                }
                Tag::Bound { b: bs, c: cs } => {
                    for (row, l) in row_lam.iter().enumerate() {
                        // The 2-D section theory already holds the blade's own bound
                        // vortex.
                        if row / nr != bs {
                            blk.bound[row * cb + bs * nr + cs] += l;
                        }
                    }
                }
            }
        }
        blk
    }

    /// Induced inflow at the collocation points: influence coefficients times the
    /// current circulation.
    fn evaluate(&self) -> Vec<f64> {
        let (ct, cn, cf, cb) = self.cols();
        let k1 = self.s.near_wake_steps + 1;
        let nf = self.s.inboard_trailers;
        let peaks: Vec<f64> = (0..ct)
            .map(|k| self.peak(k / self.n, k % self.n).0)
            .collect();
        let far: Vec<f64> = (0..cf)
            .map(|k| self.far_strength(k / (self.n * nf), (k / nf) % self.n, k % nf))
            .collect();
        let mut out = vec![0.0; self.induced.len()];
        let mut nw = vec![0.0; cn];
        let mut bd = vec![0.0; cb];
        let dot = |m: &[f64], v: &[f64]| m.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        for i in 0..self.n {
            for bs in 0..self.nb {
                for j in 0..k1 {
                    let born = self.wrap(i as isize - j as isize);
                    for k in 0..=self.nr {
                        nw[(bs * k1 + j) * (self.nr + 1) + k] = self.trailed(bs, born, k);
                    }
                }
                for c in 0..self.nr {
                    bd[bs * self.nr + c] = self.circulation(bs, i, c);
                }
            }
            for b in 0..self.nb {
                for c in 0..self.nr {
                    let row = (b * self.n + i) * self.nr + c;
                    out[row] = dot(&self.ic_tip[row * ct..(row + 1) * ct], &peaks)
                        + dot(&self.ic_nw[row * cn..(row + 1) * cn], &nw)
                        + dot(&self.ic_far[row * cf..(row + 1) * cf], &far)
                        + dot(&self.ic_bound[row * cb..(row + 1) * cb], &bd);
                }
            }
        }
        out
    }

    /// Area-weighted mean induced inflow over the blades' annulus e..1 (all blades and
    /// azimuths).
    pub fn mean_inflow(&self) -> f64 {
        let mut num = 0.0;
        let mut den = 0.0;
        for row in 0..self.nb * self.n {
            for c in 0..self.nr {
                let da = self.r_col[c] * (self.r_edge[c + 1] - self.r_edge[c]);
                num += self.induced[row * self.nr + c] * da;
                den += da;
            }
        }
        num / den
    }

    /// Least-squares fit of the induced inflow over the disk to the linear form
    /// lambda_0 (1 + k_x r cos psi + k_y r sin psi), area-weighted; returns
    /// (lambda_0, k_x, k_y).
    pub fn linear_fit(&self) -> (f64, f64, f64) {
        let mut a = nalgebra::Matrix3::<f64>::zeros();
        let mut rhs = Vector3::zeros();
        for b in 0..self.nb {
            for i in 0..self.n {
                let (s, c) = self.psi(b, i).sin_cos();
                for k in 0..self.nr {
                    let r = self.r_col[k];
                    let w = r * (self.r_edge[k + 1] - self.r_edge[k]);
                    let f = Vector3::new(1.0, r * c, r * s);
                    a += f * f.transpose() * w;
                    rhs += f * (w * self.inflow(b, i, k));
                }
            }
        }
        let x = a.lu().solve(&rhs).unwrap_or_else(Vector3::zeros);
        if x[0].abs() < 1e-300 {
            return (0.0, 0.0, 0.0);
        }
        (x[0], x[1] / x[0], x[2] / x[0])
    }

    /// Blade-vortex miss distance along the outer blade (r >= `r_min`) of blade 0 at
    /// every wake azimuth: the tip vortex that crosses the blade in top view closest
    /// in height. The releasing blade's own vortex counts from half a revolution of age
    /// (younger, it trails straight behind the tip it left).
    pub fn miss_distance(&self, r_min: f64) -> Vec<Miss> {
        let mut out = Vec::with_capacity(self.n);
        for i in 0..self.n {
            let (s, c) = self.psi(0, i).sin_cos();
            let dir = [c, s];
            let mut best = Miss {
                psi: self.psi(0, i),
                height: f64::NAN,
                r: f64::NAN,
                blade: 0,
                age: f64::NAN,
            };
            for b in 0..self.nb {
                for j in self.s.near_wake_steps.min(self.na)..self.na {
                    if b == 0 && (j as f64) < 0.5 * self.n as f64 {
                        continue;
                    }
                    let p = self.tip[self.node(b, i, j)];
                    let q = self.tip[self.node(b, i, j + 1)];
                    // Solve p + t (q - p) = r dir in the plane.
                    let d = [q.x - p.x, q.y - p.y];
                    let det = d[0] * (-dir[1]) - d[1] * (-dir[0]);
                    if det.abs() < 1e-14 {
                        continue;
                    }
                    let t = ((-p.x) * (-dir[1]) - (-p.y) * (-dir[0])) / det;
                    let r = (d[0] * (-p.y) - d[1] * (-p.x)) / det;
                    if !(0.0..=1.0).contains(&t) || r < r_min || r > 1.0 {
                        continue;
                    }
                    let zv = p.z + t * (q.z - p.z);
                    let h = zv - self.height(0, i, r);
                    if best.height.is_nan() || h.abs() < best.height.abs() {
                        best.height = h;
                        best.r = r;
                        best.blade = b;
                        best.age = (j as f64 + t) * self.dpsi();
                    }
                }
            }
            out.push(best);
        }
        out
    }
    /// Shortest distance from the tip of blade 0 to a tip vortex at every wake
    /// azimuth, R, with the vortex's height above the tip at the closest point
    /// (positive: above). As in `miss_distance`, the blade's own vortex counts from
    /// half a revolution of age. This is the blade-vortex distance the paper's last
    /// conclusion asks the objective function to know.
    pub fn tip_miss_distance(&self) -> Vec<(f64, f64)> {
        (0..self.n)
            .map(|i| {
                let tip = self.blade_point(0, i, 1.0);
                let mut best = (f64::INFINITY, f64::NAN);
                for b in 0..self.nb {
                    for j in self.s.near_wake_steps.min(self.na)..self.na {
                        if b == 0 && (j as f64) < 0.5 * self.n as f64 {
                            continue;
                        }
                        let p = self.tip[self.node(b, i, j)];
                        let d = self.tip[self.node(b, i, j + 1)] - p;
                        let t = ((tip - p).dot(&d) / d.norm_squared().max(1e-300)).clamp(0.0, 1.0);
                        let q = p + d * t;
                        let dist = (q - tip).norm();
                        if dist < best.0 {
                            best = (dist, q.z - tip.z);
                        }
                    }
                }
                best
            })
            .collect()
    }

    /// Peak bound circulation (largest in magnitude, signed) of blade b at wake
    /// azimuth i, Omega R^2: the tip vortex's strength.
    pub fn peak_circulation(&self, b: usize, i: usize) -> f64 {
        self.peak(b, i).0
    }
}

/// Influence-coefficient rows of one instant (row b nr + c).
struct IcBlock {
    tip: Vec<f64>,
    nw: Vec<f64>,
    far: Vec<f64>,
    bound: Vec<f64>,
}

/// `f(0..n)` in order, on `threads` threads (0: one per core). Each item is computed
/// by one thread alone, so the results do not depend on the thread count.
fn par_map<T: Send>(n: usize, threads: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let t = if threads == 0 {
        std::thread::available_parallelism()
            .map(|x| x.get())
            .unwrap_or(1)
    } else {
        threads
    }
    .clamp(1, n.max(1));
    if t == 1 {
        return (0..n).map(f).collect();
    }
    let chunk = n.div_ceil(t);
    let f = &f;
    std::thread::scope(|sc| {
        let handles: Vec<_> = (0..t)
            .map(|k| {
                sc.spawn(move || {
                    (k * chunk..((k + 1) * chunk).min(n))
                        .map(f)
                        .collect::<Vec<T>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// What a source segment is, for the influence coefficients.
#[derive(Clone, Copy, Debug)]
enum Tag {
    /// Tip-vortex segment of blade b between ages j and j + span.
    Tip { b: usize, j: usize, span: usize },
    /// Near-wake trailer of blade b at edge k between ages j and j + 1.
    Near { b: usize, j: usize, k: usize },
    /// Bound vortex of blade b on panel c.
    Bound { b: usize, c: usize },
    /// Inboard far-wake line g of blade b between ages j and j + span.
    Far {
        b: usize,
        j: usize,
        span: usize,
        g: usize,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(
        nb: usize,
        n: usize,
        radii: &[f64],
        gamma: impl Fn(f64) -> f64,
    ) -> Vec<Vec<BladeSample>> {
        (0..nb)
            .map(|_| {
                (0..n)
                    .map(|_| BladeSample {
                        circulation: radii.iter().map(|&r| gamma(r)).collect(),
                        radii: radii.to_vec(),
                        heights: vec![0.0; WakeSettings::default().radial_panels + 1],
                    })
                    .collect()
            })
            .collect()
    }

    /// The wake conserves circulation (Helmholtz): the near wake's trailers sum to zero
    /// over the span, and the inboard far wake's to minus the peak, the tip vortex's.
    /// A negative far wake, a far wake with no free turn to repeat, and zero-step
    /// segments are refused, naming what was wrong.
    #[test]
    fn bad_far_wake_is_refused() {
        let bad = |f: &dyn Fn(&mut WakeSettings)| {
            let mut s = WakeSettings::default();
            f(&mut s);
            FreeWake::new(s, 4, 0.0).unwrap_err()
        };
        assert!(bad(&|s| s.far_turns = -1.0).contains("far wake: -1 turns"));
        assert!(bad(&|s| s.far_stride = 0).contains("0 steps per segment"));
        assert!(bad(&|s| s.turns = 0.5).contains("at least one free turn"));
        let s = WakeSettings {
            turns: 0.5,
            far_turns: 0.0,
            ..Default::default()
        };
        assert!(FreeWake::new(s, 4, 0.0).is_ok());
    }

    #[test]
    fn trailed_vorticity_balances_the_tip_vortex() {
        let mut w = FreeWake::new(WakeSettings::default(), 2, 0.1).unwrap();
        let radii: Vec<f64> = (0..30).map(|k| 0.1 + 0.9 * k as f64 / 29.0).collect();
        let s = samples(2, 72, &radii, |r| 0.01 * r * (1.0 - r).sqrt());
        w.update(&s, Vector3::new(0.1, 0.0, -0.01), 0.05, 1.0)
            .unwrap();
        let (peak, p) = w.peak(0, 3);
        let sum: f64 = (0..=w.nr).map(|k| w.trailed(0, 3, k)).sum();
        assert!(sum.abs() < 1e-15, "{sum}");
        let far: f64 = (0..w.s.inboard_trailers)
            .map(|g| w.far_strength(0, 3, g))
            .sum();
        assert!((far + peak).abs() < 1e-15, "{far} vs {peak}");
        assert!(p < w.nr - 1 && peak > 0.0);
    }

    /// Prescribed helical wake in hover: a blade-fixed circulation gives inflow down
    /// over the disk, larger towards the tip vortex, and identical on identical blades.
    #[test]
    fn forward_flight_first_turn_settles_when_marched() {
        // A coarse wake (10 deg, two turns) at mu = 0.3 with a fixed circulation:
        // time marching (Bhagwat & Leishman's PC2B) settles the first turn to the
        // tolerance; the residual reported is that of the first turn.
        let s = WakeSettings {
            steps: 36,
            turns: 2.0,
            far_turns: 2.0,
            scheme: Scheme::TimeMarching,
            max_geometry_updates: 60,
            geometry_tol: 1e-5,
            ..Default::default()
        };
        let mut w = FreeWake::new(s, 4, 0.0).unwrap();
        let radii: Vec<f64> = (0..30).map(|k| 0.05 + 0.95 * k as f64 / 29.0).collect();
        let smp = samples(4, 36, &radii, |r| 0.012 * r);
        let free = Vector3::new(0.3, 0.0, 0.02);
        let mut res = Vec::new();
        for _ in 0..60 {
            let u = w.update(&smp, free, 0.03, 0.5).unwrap();
            if u.geometry_updated && u.geometry_residual > 0.0 {
                res.push(u.geometry_residual);
                assert!(u.geometry_residual_all >= u.geometry_residual * 0.5);
            }
        }
        let last = *res.last().unwrap();
        assert!(
            last < 1e-5,
            "first-turn residual {last:.2e} after {} marches: {res:?}",
            res.len()
        );
        assert!(res[0] > 100.0 * last, "{res:?}");
        // Settled: no more marching until the circulation moves.
        let u = w.update(&smp, free, 0.03, 0.5).unwrap();
        assert!(!u.geometry_updated);
        let moved = samples(4, 36, &radii, |r| 0.02 * r);
        assert!(w.update(&moved, free, 0.03, 0.5).unwrap().geometry_updated);
    }

    /// Known difference (README, the free wake): at mu = 0.15 with a fixed
    /// circulation the front of the first turn settles, but the nodes trailed
    /// over the lateral edges, which roll up into the edge vortices, keep moving by
    /// about 1e-2 R per sweep, with either scheme, at 10, 5 or 2.5 deg, and with cores
    /// up to a chord (measured; the roll-up of a vortex sheet discretized into
    /// filaments of small core does not converge, as Krasny's point-vortex sheets,
    /// J. Fluid Mech. 167, 1986). The test fails when that changes, so that the known
    /// difference is revisited.
    #[test]
    fn low_mu_lateral_roll_up_does_not_settle() {
        let s = WakeSettings {
            steps: 36,
            turns: 2.0,
            far_turns: 2.0,
            max_geometry_updates: 30,
            geometry_tol: 1e-9,
            ..Default::default()
        };
        let mut w = FreeWake::new(s, 4, 0.0).unwrap();
        let radii: Vec<f64> = (0..30).map(|k| 0.05 + 0.95 * k as f64 / 29.0).collect();
        let smp = samples(4, 36, &radii, |r| 0.036 * r * (1.0 - r).max(0.0).sqrt());
        let free = Vector3::new(0.15, 0.0, -0.008);
        for _ in 0..30 {
            w.update(&smp, free, 0.04, 0.5).unwrap();
        }
        let by = w.geometry_residual_by_birth_azimuth();
        let show = by.map(|x| format!("{x:.1e}")).join(" ");
        eprintln!("{show}");
        // Sectors of 30 deg: 4..8 trailed over the front (120-240 deg), where the
        // vortices that the advancing and retreating blades meet come from.
        let front = by[4..8].iter().cloned().fold(0.0, f64::max);
        let lateral = by[1..4]
            .iter()
            .chain(&by[8..11])
            .cloned()
            .fold(0.0, f64::max);
        assert!(front < 1e-3, "front: {show}");
        assert!(lateral > 10.0 * front, "lateral edges settled: {show}");
    }

    /// Where the mu = 0.15 wake keeps moving: time-marched with a fixed circulation, the
    /// first turn's nodes over the disk (within R of the shaft), which the blades meet,
    /// settle to about 1e-4 R per revolution, while the first turn as a whole, whose
    /// lateral roll-up lies past the disk's edge, keeps moving about 100 times more
    /// (measured over revolutions 30-40: at most 1.2e-4 R against at least 1.1e-2 R).
    #[test]
    fn low_mu_wake_over_the_disk_settles_when_marched() {
        let s = WakeSettings {
            steps: 36,
            turns: 2.0,
            far_turns: 2.0,
            scheme: Scheme::TimeMarching,
            max_geometry_updates: 1000,
            geometry_tol: 1e-12,
            ..Default::default()
        };
        let mut w = FreeWake::new(s, 4, 0.0).unwrap();
        let radii: Vec<f64> = (0..30).map(|k| 0.05 + 0.95 * k as f64 / 29.0).collect();
        let smp = samples(4, 36, &radii, |r| 0.036 * r * (1.0 - r).max(0.0).sqrt());
        let free = Vector3::new(0.15, 0.0, -0.008);
        let (mut disk, mut first) = (Vec::new(), Vec::new());
        for _ in 0..40 {
            let u = w.update(&smp, free, 0.04, 1.0).unwrap();
            disk.push(u.geometry_residual_over_disk);
            first.push(u.geometry_residual);
        }
        // The last ten revolutions: the largest over the disk, the smallest overall.
        let disk_max = disk[30..].iter().cloned().fold(0.0, f64::max);
        let first_min = first[30..].iter().cloned().fold(f64::INFINITY, f64::min);
        eprintln!("over the disk <= {disk_max:.2e} R, first turn >= {first_min:.2e} R");
        assert!(disk_max < 2e-4, "over the disk: {:?}", &disk[30..]);
        assert!(
            first_min > 30.0 * disk_max,
            "first turn: {:?}",
            &first[30..]
        );
        assert_eq!(w.geometry_residual_over_disk(), disk[39]);
    }

    /// A 4-bladed marched wake at mu = 0.15 (10 deg, 2 turns) whose series are
    /// `n_sweeps` revolutions with the last `k_avg` averaged; the blade radii and the
    /// free stream its samples take.
    fn averaged_wake(n_sweeps: usize, k_avg: usize) -> (FreeWake, Vec<f64>, Vector3<f64>) {
        let s = WakeSettings {
            steps: 36,
            turns: 2.0,
            far_turns: 2.0,
            scheme: Scheme::TimeMarching,
            max_geometry_updates: n_sweeps,
            geometry_tol: 1e-12,
            average_updates: k_avg,
            ..Default::default()
        };
        let radii: Vec<f64> = (0..30).map(|k| 0.05 + 0.95 * k as f64 / 29.0).collect();
        let free = Vector3::new(0.15, 0.0, -0.008);
        (FreeWake::new(s, 4, 0.0).unwrap(), radii, free)
    }

    /// `average_updates`: the inflow flown after a series is the mean, over its last K
    /// marched revolutions, of the inflow each of those geometries gives (the
    /// influence coefficients are linear in the circulation, so their mean is that
    /// phase average for any circulation), and it is then held.
    #[test]
    fn averaged_wake_flies_the_phase_averaged_inflow() {
        let (n_sweeps, k_avg) = (12, 6);
        let (mut w, radii, free) = averaged_wake(n_sweeps, k_avg);
        let smp = samples(4, 36, &radii, |r| 0.036 * r * (1.0 - r).max(0.0).sqrt());
        // The inflow each averaged geometry gives alone: its influence coefficients are
        // the difference of the running sums.
        let mut instants: Vec<Vec<f64>> = Vec::new();
        let mut prev_sum: Option<[Vec<f64>; 4]> = None;
        for _ in 0..=n_sweeps {
            w.update(&smp, free, 0.04, 1.0).unwrap();
            if w.ic_count == 0 {
                continue;
            }
            let mut one = w.clone();
            let blocks = [
                &mut one.ic_tip,
                &mut one.ic_nw,
                &mut one.ic_far,
                &mut one.ic_bound,
            ];
            for (k, ic) in blocks.into_iter().enumerate() {
                for (c, v) in ic.iter_mut().enumerate() {
                    *v = w.ic_sum[k][c] - prev_sum.as_ref().map_or(0.0, |p| p[k][c]);
                }
            }
            instants.push(one.evaluate());
            prev_sum = Some(w.ic_sum.clone());
        }
        assert_eq!(instants.len(), k_avg);
        let (mut worst, mut spread, mut scale): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for (c, a) in w.evaluate().iter().enumerate() {
            let mean = instants.iter().map(|l| l[c]).sum::<f64>() / k_avg as f64;
            worst = worst.max((a - mean).abs());
            spread = spread.max((instants[k_avg - 1][c] - mean).abs());
            scale = scale.max(a.abs());
        }
        assert!(worst < 1e-12 * scale, "differs from the mean by {worst:e}");
        // The mean is not the last instant: the wake moved over those revolutions.
        // (Measured: 5.9e-4 at a largest inflow of 0.147.)
        assert!(spread > 1e-3 * scale, "spread {spread:e} of {scale:e}");
        // Held: no more updates, the averaged inflow stays.
        let held = w.inflow_field().to_vec();
        let u = w.update(&smp, free, 0.04, 1.0).unwrap();
        assert!(!u.geometry_updated);
        assert_eq!(w.inflow_field(), &held[..]);
    }

    /// The relaxation guard halves the inflow relaxation on a held period-2 cycle of the
    /// inflow step (two undiminished reversals), never on a decaying alternation, a
    /// converged one, or while the geometry moves; at most to the floor; and a new flap
    /// command restores it.
    #[test]
    fn relaxation_guard_halves_only_a_held_cycle() {
        let s = WakeSettings {
            steps: 36,
            ..Default::default()
        };
        let mut w = FreeWake::new(s, 4, 0.0).unwrap();
        let cycle = |k: usize, a: f64| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            (0..40)
                .map(|i| sign * a * (1.0 + 0.01 * i as f64))
                .collect::<Vec<_>>()
        };
        // Decaying by 0.6 a revolution: the iteration converges by itself.
        for k in 0..20 {
            w.guard_relaxation(cycle(k, 1e-3 * 0.6f64.powi(k as i32)), true);
        }
        assert_eq!(w.relaxation_scale(), 1.0);
        // Held, but the geometry moving: the step follows the geometry.
        for k in 0..20 {
            w.guard_relaxation(cycle(k, 4e-4), false);
        }
        assert_eq!(w.relaxation_scale(), 1.0);
        // Held, below the converged size: rounding.
        for k in 0..20 {
            w.guard_relaxation(cycle(k, 1e-10), true);
        }
        assert_eq!(w.relaxation_scale(), 1.0);
        // Held at 4.4e-4, as paper_mu015_rfa's cycle (after a step of the same sign,
        // no reversal): halved at the second reversal.
        w.guard_relaxation(cycle(0, 4.4e-4), true);
        w.guard_relaxation(cycle(0, 4.4e-4), true);
        w.guard_relaxation(cycle(1, 4.4e-4), true);
        assert_eq!(w.relaxation_scale(), 1.0);
        w.guard_relaxation(cycle(2, 4.4e-4), true);
        assert_eq!(w.relaxation_scale(), 0.5);
        for k in 3..40 {
            w.guard_relaxation(cycle(k, 4.4e-4), true);
        }
        assert_eq!(w.relaxation_scale(), RELAXATION_FLOOR);
        w.reset_relaxation();
        assert_eq!(w.relaxation_scale(), 1.0);
    }

    /// A later averaged series (the circulation moved, as after a control step) flies
    /// the held mean of the one before until its own mean is complete, then that.
    #[test]
    fn later_averaged_series_fly_the_held_mean_until_their_own() {
        let (n_sweeps, k_avg) = (8, 4);
        let (mut w, radii, free) = averaged_wake(n_sweeps, k_avg);
        let gamma = |scale: f64| move |r: f64| scale * 0.036 * r * (1.0 - r).max(0.0).sqrt();
        let first = samples(4, 36, &radii, gamma(1.0));
        for _ in 0..=n_sweeps {
            w.update(&first, free, 0.04, 1.0).unwrap();
        }
        assert!(w.held_average);
        let held = w.clone();
        // The flown inflow of `held`'s coefficients at w's circulation.
        let with_held = |w: &FreeWake| {
            let mut probe = held.clone();
            probe.gamma = w.gamma.clone();
            probe.evaluate()
        };
        let moved = samples(4, 36, &radii, gamma(1.5));
        for u in 0..n_sweeps {
            let up = w.update(&moved, free, 0.04, 1.0).unwrap();
            assert!(up.geometry_updated, "update {u}");
            if u + 1 < n_sweeps {
                assert_eq!(w.evaluate(), with_held(&w), "update {u} flew its own");
            }
        }
        // The series' own mean now, not the held one.
        assert_ne!(w.evaluate(), with_held(&w));
        let inv = 1.0 / w.ic_count as f64;
        assert_eq!(w.ic_count, k_avg);
        assert!(w
            .ic_tip
            .iter()
            .zip(&w.ic_sum[0])
            .all(|(c, s)| *c == s * inv));
    }

    #[test]
    fn hover_inflow_is_downward_and_blade_periodic() {
        let mut w = FreeWake::new(WakeSettings::default(), 4, 0.0).unwrap();
        let radii: Vec<f64> = (0..30).map(|k| 0.05 + 0.95 * k as f64 / 29.0).collect();
        let s = samples(4, 72, &radii, |r| 0.012 * r);
        w.update(&s, Vector3::zeros(), 0.05, 1.0).unwrap();
        let l = w.mean_inflow();
        assert!(l > 0.0, "{l}");
        for b in 1..4 {
            for c in 0..w.nr {
                let (a, d) = (w.inflow(0, 0, c), w.inflow(b, 18 * (4 - b) % 72, c));
                assert!(
                    (a - d).abs() < 1e-9 * a.abs().max(1e-9),
                    "blade {b}: {a} {d}"
                );
            }
        }
    }
}

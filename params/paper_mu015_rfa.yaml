# The paper's closed loop at mu = 0.15 with RFA unsteady compressible (section 4.2) aerodynamics, on the paper's
# model: the elastic hingeless blade (3 flap, 2 lag, 2 torsion modes, section 4.3), the
# free wake (section 2, eq. 1 and eq. 6) leaving the blade from its deflected shape, and
# the local controller (eqs. 15-19) with T identified about the current flap input
# before every step. One of the four headline cases of section 6.1 (`acf paper` runs
# them side by side with the paper). Solved in the time domain (RK4 with periodic
# shooting) for both aerodynamic models, so that the quasisteady and RFA cases differ in
# their aerodynamics only. Everything else as params/mu015_rfa_free_wake.yaml (the
# rigid-blade quick run of the same case); `acf params show` lists every value.
rotor_sim:
  ros__parameters:
    rotor:                        # Table 1, "Rotor Data" (nondimensional on m, Omega, R)
      blades: 4                   # n_b
      lock_number: 5.5            # gamma
      solidity: 0.07              # sigma
      chord: 0.055                # c_b / R
      lift_slope: 6.283185307179586   # a = 2 pi
      cd0: 0.01                   # Table 1, "Helicopter Data"
      ei_flap: 0.0106             # EI_y / (m Omega^2 R^4)
      ei_lag: 0.0301              # EI_z / (m Omega^2 R^4)
      gj: 0.001473                # GJ / (m Omega^2 R^4)
      km1: 0.0                    # k_m1 / R
      km2: 0.02                   # k_m2 / R
      ka_over_km_sq: 2.0415       # (k_A / k_m)^2
      precone_deg: 0.0            # beta_p
      twist_deg: 0.0              # Table 1 lists no twist
      cg_offset: 0.0              # x_I / c: not in Table 1; c.g. on the elastic axis assumed
      ac_offset: 0.0              # x_A / c: not in Table 1; elastic axis at the quarter chord assumed
    blade:
      model: elastic              # hingeless elastic blade, Galerkin on rotating modes (paper sections 4.1, 4.3)
      hub_offset: 0.0             # Table 1: L_b = 1.0 = R, so the blade is clamped on the shaft axis
      modes:                      # paper section 4.3: 3 flap, 2 lag, 2 torsion
        flap: 3
        lag: 2
        torsion: 2
      tension_torsion: false      # off: Table 1's 3.18/rev torsion is reproduced without T k_A^2 phi'
      damping_ratio: [0.0, 0.0, 0.0]  # no structural damping: Table 1 gives none
    aero:
      model: rfa                  # unsteady compressible RFA state space (paper section 4.2, eqs. 7-10)
      flap_correction: 0.6        # C_f, Table 1 "Flap Data"; the RFA applies it to the flap motions D0, D1 (section 6.2)
      rfa:
        lags: 4                   # n_L of eq. 8
        panels: 30                # doublet-lattice panels (Richardson with 60): converged to 0.2%
        machs: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]   # the advancing tip reaches 0.83 at mu = 0.30
        k_max: 2.0                # issue 6: reduced frequency 0 to at least 2
        max_harmonic: 10.0        # fitted range k <= 10 (b/R) M_tip / M
        circulation: circulatory  # the wake's bound circulation from the fitted circulatory lift row (total less Theodorsen's noncirculatory lift, with its lag; Wagner's function in the time domain), not the steady lift
    flap:                         # Table 1, "Flap Data" (servo flap)
      center: 0.75                # x_cs = 0.75 L_b
      span: 0.12                  # L_cs = 0.12 L_b
      chord_ratio: 0.25           # c_cs = c_b / 4
      mass_ratio: 0.05            # assumed: aft 25% of a NACA 0012 section is ~10% of its area, at ~half the mean density
      blend_steps: 10             # 10 deg of azimuth to blend a change of flap harmonics
    flight:                       # Table 1, "Helicopter Data"
      advance_ratio: 0.15
      weight_coefficient: 0.00515 # C_W
      x_fc: 0.0                   # X_FC / R
      z_fc: 0.5                   # Z_FC / R
      x_fa: 0.0                   # X_FA / R
      z_fa: 0.25                  # Z_FA / R
      flat_plate_area: 0.01       # f / (pi R^2): assumed (not in Table 1), a clean-helicopter value
    inflow:
      model: free_wake            # paper section 2: free wake, eq. 1 and eq. 6
      relaxation: 0.6             # below the default 0.7: the compressible lift slope (1/beta, up to 1.8 at the advancing tip) raises the gain of the circulation loop
      wake:                       # resolution: the defaults, stated
        step_deg: 5.0             # azimuth and age step (paper: 5 deg or finer)
        turns: 3.0                # tip-vortex length, revolutions of age
        near_wake_steps: 4        # K_NW: near-wake sheet kept 20 deg behind the blade
        tip_core_chords: 0.1      # initial core r_c0 = 0.1 c (Bhagwat & Leishman 2002)
        near_wake_core_chords: 0.36   # a third of a radial panel (0.0198 R): lifting-line trailers that keep the tip loss
        far_turns: 4.0            # far wake: the last free turn repeated 4 more turns (no truncation at the disk)
        core_model: vatistas      # Vatistas n = 2
        kinematic_viscosity_m2_s: 1.46e-5  # Squire growth with Bhagwat-Leishman a1
        radial_panels: 15
        scheme: time_marching     # PC2B time marching (Bhagwat & Leishman 2001). At mu = 0.15 the marched wake has no periodic state (its lateral roll-up past the disk's edge wanders about 3e-2 R a revolution), so the inflow flown is its phase average (average_updates; README, the free wake)
        max_geometry_updates: 60  # marched revolutions per series
        average_updates: 40       # the inflow of the last 40 of them averaged (their influence coefficients), held until the next series' own mean: path-independent to 0.06% of the baseline sqrt(J_z), where the relaxation's hold moved 1.5%
        geometry_tol: 1.0e-4      # RMS movement of the first turn's nodes per update, R: not reached at mu = 0.15, so every series runs its 60 revolutions
    run:
      max_revolutions: 2000       # every_step identification flies 8 perturbations before each step
    trim:
      mode: propulsive            # the six unknowns of eq. 4
      tolerance: 1.0e-5           # relative to W and W R
    solver:
      steps_per_rev: 360          # 1 deg azimuth step
    scaling:                      # SI output only; the physics is nondimensional
      radius_m: 4.91              # Bo105, Padfield (2007) Table 4.1
      rotor_speed_rad_s: 44.4     # Bo105, Padfield (2007) Table 4.1
      air_density_kg_m3: 1.225    # ISA sea level
      speed_of_sound_m_s: 340.3   # ISA sea level
      blade_mass_per_length_kg_m: 0.0   # 0: from the Lock number, m = 3 rho a c / gamma
hub_analyzer:
  ros__parameters:
    hub_max_harmonic: 0           # 0: 2 Nb
    root_harmonic_min: 1
    root_harmonic_max: 0          # 0: Nb + 1
acf_controller:
  ros__parameters:
    harmonics: [2, 3, 4, 5]       # paper section 5: flap harmonics 2..5/rev
    weights:
      z: 1.0                      # W_z on the nondimensional 4/rev hub loads
      u: 1.0e-9                   # W_u only so that D of eq. 19 stays invertible (design card: 0)
      du: 0.0                     # W_du
    identification:
      mode: every_step            # eqs. 15-16: T about the current u_{i-1}, by finite differences before every step (the paper's local controller)
      step_deg: 1.0
    settle:
      wake_geometry_tol: 1.0e-4   # z only from a settled wake geometry (rotor_sim's inflow.wake.geometry_tol)
      max_revolutions: 100        # a response still unsettled after 100 revolutions is measured as the mean z of its last 10 (as paper_mu015_qs): on the phase-averaged wake a perturbation can end in a cycle of periodicity about 1e-5 that never meets settle.periodicity_tol
    limits:
      mode: auto_weight           # where u* of eq. 18 breaks a limit, raise W_u for the step until it fits (auto-weighting): an unconstrained optimum inside the flap authority, not a flap pinned on it
      delta_max_deg: 20.0         # above the paper's largest flap angle (about 15 deg, RFA at mu = 0.15)
      delta_rate_max: 2.0         # rad per rad of azimuth (x Omega = 89 rad/s here)

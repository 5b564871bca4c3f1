# Burrowing-DEM study: the one configuration file.
# Every key is documented (type, range, default, description) in config/schema/*.yaml;
# override on the command line with `snakemake --config key=value`, e.g. scale=paper, and a
# nested key with set="KEY.PATH=VALUE ...", e.g. --config set="engine.mpi_ranks=4 contact.friction_deg=30".

scale: quick
results_root: results            # every output goes under it (tests use a temporary one)

engine:
  binary: results/engine/liggghts
  mpi_ranks: 1

# PFC linear contact with rolling resistance (paper Table 1)
contact:
  effective_modulus_Pa: 2.0e+8
  stiffness_ratio: 0.2
  stiffness_ratio_reading: ks_over_kn
  friction_deg: 27
  wall_friction_deg: 27
  rolling_friction: 0.7
  density_kg_m3: 2650
  timestep_fraction: 0.2

# The penetrators (paper Table 2, Fig. 3c), lengths in mm; one entry per case
# (config/schema/meshes.yaml). A shell-shape study = more entries, e.g.
#   case3: {shape: profile, lc_mm: 21.65, profile_mm: [[0, 25], [75, 31], [150, 25]]}
cases:
  case1:
    shape: cylinder
    label: "Case 1 (cylinder)"
    w1_mm: 25
    w2_mm: 25
    w3_mm: 25
    ls_mm: 150
    lc_mm: 21.65
  case2:
    shape: spheroid
    label: "Case 2 (fusiform)"
    w1_mm: 25
    w2_mm: 29
    w3_mm: 25
    ls_mm: 150
    lc_mm: 21.65

# Penetrator STL meshes of each scale ({results_root}/{scale}/meshes/), sized to its grains
meshes:
  smallest_particle_radius_mm: null   # null = the scale's smallest grain (PSD x factor, fines cut)
  max_deviation_fraction: 0.02        # mesh within 2 % of that radius of the exact surface
  max_element_size_mm: null           # null = one smallest grain diameter
  min_element_size_mm: 0.05
  tip_z_m: 0.0

# Post-processing: Figures 4-7, summary.csv, VTK (config/schema/postprocess.yaml)
postprocess:
  slice_thickness_m: null        # null = one mean particle diameter
  poly_order: 2
  dpi: 150
  expansion_marks_pct: [12]
  stage_window_fraction: 0.02
  stable_window_fraction: 0.25
  force_chain_sigma: 5
  force_chain_statistics: all
  force_chain_max_width_pt: 2.5
  vtk_contacts: true
  # the paper's values (SPEC.md section 7), compared in summary.csv, never used as results
  paper_values:
    case1: {foot_force_before_opening: 36, foot_force_after_opening: 0.6, qc_fit_r2: 0.95}
    case2: {foot_force_before_opening: 37, foot_force_after_opening: 0.2, qc_fit_r2: 0.95}
  # the criteria of summary.csv's `held` verdicts and trend rows on the findings of SPEC.md
  # section 7 (postprocess/trends.py): foot force before opening within 30 % of the paper's,
  # after it below 5 % of the case's own before ("opening relieves the stress around the foot"),
  # R^2 "about 0.95" taken as >= 0.9, "similar" / "comparable" as a relative difference <= 30 %,
  # F_exp comparable up to a 12 % increment, F_s "falls steeply over the first 0.3 mm": at least
  # 80 % of its drop to the stable value done by 0.3 mm of uplift
  trends:
    foot_force_within: 0.3
    relieved_below: 0.05
    r2_at_least: 0.9
    similar_within: 0.3
    comparable_up_to_pct: 12
    steep_span_mm: 0.3
    steep_share: 0.8

# Sample preparation: the bed every study run starts from (config/schema/sample.yaml)
sample:
  particles: 343125              # the paper's count (scales.quick/medium override)
  porosity: 0.412
  psd_scale_factor: 25           # Ottawa F65 sizes x 25 (D50 about 5.6 mm after truncation)
  truncate_below_mm: 0.15        # fines truncation, UNSCALED size (removes the finest 12 % by mass)
  chamber_diameter_m: null       # null = derived from particles, porosity, PSD, bed_height_to_diameter
  chamber_height_m: null         # null = max(generation height, 1.15 x bed height + headroom)
  bed_height_to_diameter: 1.0
  density_scaling: 1             # paper: none
  seed: 20261214
  deposition_friction_deg: null  # null = tuned to the target porosity (bisection + secant)
  deposition_friction_first_deg: 7   # first trial: the quick bed's tuned value (2 trials from 13.5 deg)
  damping_alpha: 0.7

# Calibration: drained triaxial tests of the UNSCALED sand fitted to LEAP-2015 Ottawa F65
# (config/schema/calibration.yaml); `snakemake --cores 2 calibrate` runs `preset`.
calibration:
  preset: quick                  # quick (CI, minutes) | paper (8,498 particles, hours)
  max_inertial_number: 1.0e-2    # faster = dynamic: refused
  void_ratio: 0.70               # the bed's porosity 0.412
  measured: {e0: 0.724, sigma3_kPa: [100, 200, 300]}   # "loose" group, closest to e = 0.70
  weights: {deviator: 1.0, volumetric: 1.0}
  kratio_readings: [ks_over_kn, kn_over_ks]
  presets:
    quick:
      particles: 400
      inertial_number: 5.0e-3
      design_points: 8           # + Table 1 at 4 packings (seed 1 + noise_seeds) + 4 refinement points:
      noise_seeds: [2, 3, 4]     #   16 runs per stress and reading
      refine_points: 4
    paper:
      particles: 8498            # paper: 8,498 particles, 6 x 3 x 3 mm
      inertial_number: 1.0e-3
      design_points: 24
      noise_seeds: [2, 3, 4, 5, 6]
      refine_points: 8

# Missing-effect workflow (config/schema/discrepancy.yaml):
#   snakemake --cores 2 discrepancy --config measured=PATH   (tidy CSV; leap = LEAP-2015 TC tests)
measured: leap
discrepancy:
  preset: quick                  # triaxial model preset of every DEM run (calibration.presets)
  cache_root: null               # null = {results_root}/discrepancy/cache
  seed: 1
  noise_seeds: [2, 3, 4, 5]      # the DEM's own spread: baseline at these extra packings
  verify_seeds: [6, 7, 8]        # fresh packings on which the verified candidates are judged
  baseline:                      # spheres with friction only; E* is refitted, the rest held
    effective_modulus_Pa: 2.0e+8
    kratio: 5.0
    friction_deg: 27
    void_ratio: 0.70
  state: {match: void_ratio}      # relative_density: the sand's D_r on the model's own e_min/e_max
  free_levels: [0.5, 1.0, 2.0]   # design of E* (x baseline)
  candidates: [rolling_resistance, cohesion, friction, stiffness, damping, packing]
  effects:
    rolling_resistance: {levels: [0.2, 0.7]}   # mu_r
    cohesion: {levels: [0.05, 0.15]}           # k / E*
    friction: {levels: [-20, 12]}              # deg, added to baseline.friction_deg
    stiffness: {levels: [0.5, 2.0]}            # x baseline.kratio
    damping: {levels: [0.3, 0.7]}              # contact critical-damping ratio
    packing: {levels: [0.1, 0.25]}             # added to the box void ratio (baseline.void_ratio)
  none_factor: 2.0               # none if the baseline's gap < 2 x the noise floor
  leap: {e0: 0.724, sigma3_kPa: [100, 200, 300]}

# Study runs (SPEC §5-§7, config/schema/study.yaml): Set 1 direct penetration;
# Set 2 burial (placement), shell opening, shell uplift. Results in
# {results_root}/{scale}/{case}/{penetration,burial,opening,uplift}/forces.csv
study:
  contact: table1                # table1 (the paper's, `contact` above) | calibrated (calibration.json's most probable)
  mass_scaling: 1                # extra density scaling of the study runs (1 = none, paper)
penetration:
  speed_m_s: 0.1                 # v_p, down (paper 10 cm/s)
  duration_s: 1.5                # t_p (paper 1.5 s = 15 cm)
  start_height_m: 0.0            # tip at the sample surface
burial:
  method: push                   # push = from Set 1's end state | remove = wished in place
  tip_depth_m: null              # null = where Set 1 ends (v_p t_p)
  clearance_m: 0.0
  settle_s: 0.15                 # with local damping, penetrator fixed
  relax_s: 0.05                  # undamped
  damping_alpha: 0.7
opening:
  rate_m_s: 0.01                 # radius growth of every cross-section (paper 1 cm/s)
  duration_s: 0.25               # 2.5 mm: diameter increment 20 %
uplift:
  speed_m_s: 0.01                # shell only, opened (paper 1 cm/s)
  duration_s: 0.2
# The burrowing cycle with shell contraction (issue 15, config/schema/cycle.yaml):
# results/{scale}/{case}/cycle/; `snakemake --cores 2 cycle`
cycle:
  cycles: 3
  shell_open_dr_m: 0.0025        # paper's Set 2 opening, 2.5 mm at 1 cm/s
  shell_close_dr_m: null         # null = back to the initial radius
  shell_rate_m_s: 0.01
  foot_probe_dz_m: 0.01
  foot_speed_m_s: 0.01
  foot_dilate_dr_m: 0.0025
  foot_contract_dr_m: null       # null = back to the initial radius
  foot_rate_m_s: 0.01
  shell_pull_dz_m: null          # null = foot_probe_dz_m (the gap closes again)
  shell_speed_m_s: 0.01
  max_inertial_number: null      # null = study.max_inertial_number (refuses density scaling above it)
output:
  force_interval_s: 0.005        # forces.csv rows (and F_exp contact dumps)
  restart_interval_s: 0.05       # resume points
  frames: 4                      # intermediate particle frames per stage
  thermo_interval_s: 0.025

# Shell-curvature sweep (issue 16, `snakemake --cores 2 sweep`, config/schema/sweep.yaml):
# w1 = w3 = 25, ls = 150, the 60 deg foot; w2 > 25 spheroid (29 = case 2), 25 the
# cylinder (case 1), < 25 waisted (the spheroid's arc mirrored). Set 2 per shape
# from the one bed; results/{scale}/sweep/sweep_summary.csv and sweep.png.
sweep:
  w2_mm: [21, 23, 25, 27, 29, 31, 33]
  w1_mm: 25
  ls_mm: 150
  foot_lc_mm: 21.65              # the paper's 60 deg foot
  foot_half_angles_deg: null     # e.g. [20, 30, 40]: one shape per w2 and angle
  burial_method: null            # null = burial.method (push | remove)
  max_volume_error_pct: null     # null = 2 x deviation limit / smallest shell radius

# Per-scale overrides, deep-merged over everything above.
scales:
  quick:
    penetration: {duration_s: 1.0}   # 10 cm (the quick bed is 0.2 m deep, CI is short)
    # timestep x 10 (rho s v_p^2 = 2.7 kPa at 10 cm/s); I at the tip about 0.6: dynamic,
    # a smoke test of the chain, not quasi-static physics (summary.csv reports I)
    study: {mass_scaling: 100, max_inertial_number: 1.0}
    sample:                          # CI bed: 2,000 coarse particles, narrow chamber (warns), ~2-3 min
      particles: 2000
      psd_scale_factor: 50           # D50 11 mm (twice the paper's size)
      bed_height_to_diameter: 1.5    # D 0.12 m, bed about 0.18 m
      tuning_trials: 3
      deposition_time_s: 0.3
  medium:
    sample:                          # 40,000 particles at the paper's PSD: D 0.19 m, bed 0.19 m
      particles: 40000
  coarse:
    # the largest scale whose sweep (issue 16) and cycle (issue 15) fit in about two hours
    # here: quick's grains (PSD x 50, D50 11 mm, 2.2 grains across the shell) near the axis,
    # x 2 beyond 5 cm (3,119 grains), in a bed 0.2 m across and 0.3 m deep: room for the whole
    # penetrator buried (tip 0.18 m down) with 4 radii to spare above the floor;
    # density x 30, so I = 0.05 at the 1 cm/s opening (measured): still dynamic.
    # Not comparable with the paper's forces (the grains are twice the paper's).
    study: {mass_scaling: 30, max_inertial_number: 1.0}
    sample:
      particles: 9000
      psd_scale_factor: 50
      bed_height_to_diameter: 1.5
      refinement_radius_m: 0.05
      coarse_factor: 2
      density_scaling: 30
      deposition_friction_deg: 7     # the quick bed's tuned value (lever 5: tuned on a smaller bed)
    penetration: {duration_s: 1.8}   # 0.18 m from where the tip first touches a grain
    sweep: {burial_method: remove}   # one bed, no Set 1 per shape; push is the study's (cases 1, 2)
    cycle:                           # at the quasi-static edge within the hour (I = 0.0101 at the tip depth,
      shell_open_dr_m: 0.001         # measured): 3 s per cycle, radial phases 1 mm at 2 mm/s, probe and pull 2 mm at 4 mm/s
      foot_dilate_dr_m: 0.001
      foot_probe_dz_m: 0.002
      shell_rate_m_s: 0.002
      foot_rate_m_s: 0.002
      foot_speed_m_s: 0.004
      shell_speed_m_s: 0.004
  paper:
    sample:
      # local particle refinement (issue 11, lever 3): the paper's grains (PSD x 25) within
      # 6 cm of the axis (4 fusiform shell radii, 10 D50), x 3 coarser beyond, in the paper's
      # chamber of the uniform 343,125-grain bed (0.38 m across, 0.38 m deep): 45,273 grains.
      # The uniform bed, for validation: --config set="sample.refinement_radius_m=null"
      refinement_radius_m: 0.06
      coarse_factor: 3

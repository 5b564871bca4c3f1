# Stage: study runs (SPEC §5-§7): Set 1 direct penetration; Set 2 burial,
# shell opening, shell uplift. Decks: liggghts_inputs/in.{penetration,burial,
# opening,uplift}.liggghts; driver: study/.
properties:
  study:
    type: object
    default: {}
    additionalProperties: false
    description: Settings shared by every study run (Sets 1 and 2).
    properties:
      contact:
        type: string
        enum: [table1, calibrated]
        default: table1
        description: >-
          Where the contact parameters of the study runs (Sets 1 and 2) come from. table1: the section
          `contact` (the paper's Table 1 values; for the comparison with the paper). calibrated: the
          most probable values of the calibration (E*, friction, rolling resistance, stiffness-ratio
          reading) from {results_root}/calibration/{calibration.preset}/calibration.json, an input of
          every stage (so `snakemake` runs the calibration first); the bed keeps the `contact` it was
          prepared with, and density, wall friction and timestep fraction stay as configured.
      mass_scaling:
        type: number
        minimum: 1
        maximum: 10000
        default: 1
        description: >-
          Density scaling s of the study runs: particle density = contact.density_kg_m3 x s (the bed's
          own sample.density_scaling is a device of its preparation and is not handed on) and gravity / s (weights, hence every static force, unchanged), the
          prescribed speeds unchanged, so the timestep grows by sqrt(s). Valid while the runs stay
          quasi-static: the inertial pressure of the penetration, rho s v_p^2, must stay small
          against the tip resistance (stage_report.json records it). 1 = none (paper).
      max_inertial_number:
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 1.0e-2
        description: >-
          Largest inertial number I = (v / D) D50 sqrt(rho s / p) at the tip (burrow/inertial.py; p the
          geostatic stress at the deepest tip depth) that density scaling may bring a stage to: a
          study.mass_scaling > 1 that puts a driven stage (penetration, opening, uplift) above it is
          refused before anything runs. Unscaled kinematics above it are run as set (they are the
          experiment's) and reported in summary.csv. 1e-2 = the edge of the quasi-static regime.
      symmetry:
        type: string
        enum: [full, half, quarter]
        default: full
        description: >-
          Which part of the chamber is simulated (issue 30; burrow/symmetry.py): full = the whole;
          half = y >= 0 behind one mirror plane y = 0; quarter = x >= 0, y >= 0 between the mirror
          planes x = 0 and y = 0. The planes are frictionless walls without rolling resistance; the
          chamber's radius and the bed's depth stay the scale's, only the angle changes, so the
          wedge holds 1 / factor (2 or 4) of the grains and the meshes are cut on the planes. Every
          stage follows it (meshes, bed, Sets 1 and 2, cycle, sweep); forces on the part-penetrator
          are multiplied by the factor into forces.csv (raw sums and factor beside them), and a
          non-full study writes under {results_root}/{scale}-{symmetry}. full until
          benchmarks/bench_symmetry.py has validated a cut domain.
  penetration:
    type: object
    default: {}
    additionalProperties: false
    description: Set 1, direct penetration (no opening), tip starting at the sample surface.
    properties:
      speed_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.1
        description: Penetration speed v_p (m/s), downward (paper 10 cm/s; garbled in the OCR text).
      duration_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 1.5
        description: Penetration time t_p (s); depth reached = v_p t_p (paper 1.5 s = 15 cm).
      start_height_m:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: Height of the cone tip above the sample surface at the start (m); 0 = tip at the surface (paper).
  burial:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      Set 2 placement: the penetrator buried on the chamber axis, then the bed settles with
      the penetrator fixed (damped, then undamped), and opening starts from that state.
    properties:
      method:
        type: string
        enum: [push, remove]
        default: push
        description: >-
          How the penetrator gets buried. push (default) = Set 1's end state: the penetrator
          pushed in from the surface to tip_depth_m (the penetration run itself when the depths
          agree), so the soil below the cone keeps the stresses of penetration, as a buried
          burrower's would (the paper's 36-37 N foot force before opening is about 30 times the
          geostatic load on the cone base, which a penetrator wished in place does not get).
          remove = wished in place: the particles the penetrator would overlap are removed from
          the prepared bed (sphere-surface test on the mesh profile) and the bed settles around it.
      tip_depth_m:
        type: [number, "null"]
        minimum: 0
        maximum: 10
        default: null
        description: >-
          Depth of the cone tip below the bed surface (m); null = where Set 1 ends (v_p t_p - start
          height). With method push a depth other than Set 1's needs method remove (push reuses Set 1).
      clearance_m:
        type: number
        minimum: 0
        maximum: 0.01
        default: 0.0
        description: Extra gap (m) kept between the removed particles and the penetrator surface (method remove).
      settle_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.15
        description: Settling time (s) with local damping after the removal (gravity on, penetrator fixed).
      relax_s:
        type: number
        minimum: 0
        maximum: 100
        default: 0.05
        description: Undamped cycling (s) after the damping is removed, so that opening starts from a quasi-static bed.
      damping_alpha:
        type: number
        minimum: 0
        maximum: 1
        default: 0.7
        description: Cundall local damping coefficient during the settling (preparation only, as in the paper).
  opening:
    type: object
    default: {}
    additionalProperties: false
    description: Set 2, shell opening; every cross-section's radius grows uniformly, the foot stays.
    properties:
      rate_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Radius growth rate (m/s) of every shell cross-section (paper 1 cm/s).
      duration_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.25
        description: Opening time (s); radius increment = rate x time (paper 0.25 s = 2.5 mm, diameter increment 20 %).
  uplift:
    type: object
    default: {}
    additionalProperties: false
    description: Set 2, shell uplift after opening (shell only, kept opened; the foot stays).
    properties:
      speed_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Uplift speed (m/s), upward (paper 1 cm/s).
      duration_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.2
        description: Uplift time (s) (paper 0.2 s = 2 mm).
  output:
    type: object
    default: {}
    additionalProperties: false
    description: Output and restart intervals of the study runs.
    properties:
      force_interval_s:
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.005
        description: Interval (s) of the force output (forces.csv rows, wall-contact dumps for F_exp); the timestep is trimmed so that it is a whole number of steps.
      restart_interval_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.05
        description: Interval (s) of the restart files a rerun resumes from; must be a whole multiple of force_interval_s.
      frames:
        type: integer
        minimum: 0
        maximum: 1000
        default: 4
        description: Intermediate particle frames per stage (frames/particles.<step>.dump, for ParaView); 0 = none.
      thermo_interval_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.025
        description: Interval (s) of the LIGGGHTS thermo lines in the log (progress display).

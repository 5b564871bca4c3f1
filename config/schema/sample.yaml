# Sample preparation (stage `sample`): the bed every study run starts from.
# Paper values are the defaults; `scales.quick/medium` override count, PSD scale
# and chamber. Lengths in metres unless the name says otherwise.
properties:
  sample:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      Bed preparation as in the paper: particles generated in a closed cylinder at reduced
      radius, radius expansion with friction 0 and local damping, deposition under gravity
      with a tuned friction, friction set back to contact.friction_deg, damping removed,
      cycled to quasi-static equilibrium.
    properties:
      particles:
        type: integer
        minimum: 50
        maximum: 20000000
        default: 343125
        description: Number of particles (paper 343,125).
      porosity:
        type: number
        exclusiveMinimum: 0.3
        exclusiveMaximum: 0.6
        default: 0.412
        description: Target porosity of the prepared bed, measured in the central measuring region (paper 0.412).
      psd_scale_factor:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 25
        description: Factor on every diameter of the Ottawa F65 grading (paper 25; D50 0.21 -> 5.6 mm after truncation).
      truncate_below_mm:
        type: number
        minimum: 0
        maximum: 0.45
        default: 0.15
        description: >-
          Fines truncation, as an UNSCALED (real sand) diameter in mm: the mass finer than this is
          removed and the curve renormalised (0.15 mm removes the finest 12 %, about D12; the smallest
          particle then is 0.67 D50, which keeps the timestep within 1.5x the D50 particle's). Values
          at or below 0.075 mm (the first grading point) truncate there.
      chamber_diameter_m:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: >-
          Chamber (cylinder) inner diameter. null = derived from particles, porosity and PSD with
          bed height = bed_height_to_diameter x diameter. Warns when under 10 shell diameters.
      chamber_height_m:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: >-
          Chamber height (bottom z = 0 to the lid). null = the larger of the generation height
          and 1.15 x the expected bed height + headroom_m (the surface ends up higher than expected,
          the bed being looser near the wall).
      refinement_radius_m:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: >-
          Local particle refinement (McDowell, Falagush & Yu 2012): grains within this radius of the
          chamber axis keep the PSD x psd_scale_factor, those beyond it are coarse_factor times larger.
          The chamber and solid volume stay the uniform bed's (from particles); the bed's porosity is
          measured and tuned in the fine zone. null = a uniform bed. Allowed: two lattice cells of
          each zone across (the error gives the range for the chamber and grading).
      coarse_factor:
        type: number
        minimum: 1
        maximum: 10
        default: 2
        description: Size factor of the coarse zone's grains over the fine zone's (used only with refinement_radius_m).
      bed_height_to_diameter:
        type: number
        exclusiveMinimum: 0.1
        maximum: 10
        default: 1.0
        description: Expected bed height / chamber diameter, used only when chamber_diameter_m is null.
      headroom_m:
        type: [number, "null"]
        minimum: 0
        default: null
        description: >-
          Free height above the expected bed surface up to the lid, when chamber_height_m is null.
          null = the longest penetrator (shell + cone length over config cases; 0.17165 m if no cases)
          + the largest particle diameter.
      density_scaling:
        type: number
        minimum: 1
        maximum: 1.0e+6
        default: 1
        description: >-
          Quasi-static density scaling: particle density x this factor (critical timestep x its square
          root), gravity / this factor (so weights stay physical). 1 = none (paper). Study runs inherit it.
      gravity_m_s2:
        type: number
        minimum: 0
        maximum: 100
        default: 9.81
        description: Physical gravity; the deck applies gravity_m_s2 / density_scaling.
      seed:
        type: integer
        minimum: 1
        maximum: 2147483647
        default: 20261214
        description: Seed of the PSD draw and of the particle placement (same seed, same bed in serial).
      expansion_porosity:
        type: number
        exclusiveMinimum: 0.3
        exclusiveMaximum: 0.9
        default: 0.43
        description: >-
          Porosity of the particle cloud in the generation region at full radius (after expansion,
          before deposition); must exceed the target porosity (the cloud settles under gravity).
      expansion_stages:
        type: integer
        minimum: 1
        maximum: 200
        default: 10
        description: Number of radius-growth steps from the reduced to the full radius (geometric).
      expansion_stage_steps:
        type: integer
        minimum: 10
        maximum: 1000000
        default: 400
        description: Timesteps cycled after each radius-growth step (friction 0, local damping).
      expansion_force_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.05
        description: >-
          Expansion ends when the mean normal contact force (branch-length weighted, from the pair
          virial) is below this fraction of the mean particle weight.
      damping_alpha:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.7
        description: Cundall local damping coefficient during preparation (PFC default 0.7); removed at the end.
      deposition_friction_deg:
        type: [number, "null"]
        minimum: 0
        maximum: 89
        default: null
        description: >-
          Interparticle friction during gravity deposition. null = tuned (bisection on the measured
          core porosity within deposition_friction_range_deg); a number = used as is.
      deposition_friction_range_deg:
        type: array
        items: {type: number, minimum: 0, maximum: 89}
        minItems: 2
        maxItems: 2
        default: [0, 27]
        description: Bracket of the deposition-friction bisection (deg).
      deposition_friction_first_deg:
        type: [number, "null"]
        minimum: 0
        maximum: 89
        default: null
        description: >-
          First trial of the tuning (deg); null = the middle of deposition_friction_range_deg. A good
          first guess (from an earlier tuning, in the report's deposition_trials) saves trials.
      tuning_trials:
        type: integer
        minimum: 1
        maximum: 20
        default: 5
        description: Most deposition trials of the friction tuning (it stops early within porosity_tolerance).
      porosity_tolerance:
        type: number
        exclusiveMinimum: 0
        maximum: 0.05
        default: 0.004
        description: The tuning stops when the deposited core porosity is within this of the target.
      deposition_time_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.6
        description: >-
          Longest deposition (physical s at density_scaling 1; x sqrt(density_scaling) in the deck);
          it stops earlier once the unbalanced-force ratio is below deposition_force_ratio.
      deposition_force_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.05
        description: >-
          Deposition ends when the mean unbalanced-force ratio (forces as seen after the damping fix) is
          below this, after a minimum fall time; otherwise at deposition_time_s.
      equilibrium_force_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.1
        description: >-
          Quasi-static equilibrium: the final cycling (friction back, no damping) ends when the mean
          unbalanced-force ratio (mean |resultant force| / mean |contact force|) is below this. Without
          any damping (the paper's contacts have none) the bed rings: small collapses of the loose,
          rolling-resistance-held fabric and elastic vibration keep the ratio between 0.03 and 0.2
          (kinetic energy ~1e-5 of the bed's potential energy); the loop keeps the first state below it
          whose kinetic energy is not above the previous check's (the first check's previous is the
          damped state: a bed that starts ringing once the damping goes is not at rest). In the deck's
          estimate, whose branch-weighted mean contact force is larger than the plain mean, the loop
          stops at 0.75 x this value.
      settle_time_s:
        type: number
        minimum: 0
        maximum: 100
        default: 0.05
        description: >-
          Longest damped cycling after the friction is set back (physical s at density_scaling 1), ended
          early when the (damped) unbalanced-force ratio is below equilibrium_force_ratio; it stops the
          low-friction deposition's creep so that removing the damping leaves a quiet bed.
      settle_force_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: The damped cycling at the final friction ends when the (damped) unbalanced-force ratio is below this.
      equilibrium_time_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.3
        description: Longest final cycling without damping (physical s at density_scaling 1); the ratio is reported either way.
      check_interval_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.005
        description: Physical time between convergence checks inside the decks.
      skin_d50:
        type: number
        exclusiveMinimum: 0
        maximum: 2
        default: 0.25
        description: Neighbour skin as a fraction of D50.
      core_margin_d50:
        type: number
        minimum: 0
        maximum: 50
        default: 3
        description: >-
          Measuring region: the bed minus this many D50 from the cylinder wall, the bottom and the
          surface (porosity_core is measured there).
      core_plane_margin_d50:
        type: number
        minimum: 0
        maximum: 50
        default: 0.5
        description: >-
          In a cut domain (study.symmetry half or quarter): the measuring region keeps this many
          D50 from each mirror plane too, out of the loose first grain layer a flat wall makes
          (measured in a half bed at the paper's grains: the first 0.53 D50 at porosity 0.59 by
          centre count, the next 0.53 D50 at 0.37, against 0.40 in the whole bed). Less than
          core_margin_d50, so that a quarter of a narrow fine zone keeps a region to measure.
      min_chamber_shell_diameters:
        type: number
        minimum: 0
        default: 10
        description: Warn when the chamber diameter is under this many shell diameters (largest w1/w2/w3 over cases).
      restart_interval_s:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.05
        description: >-
          Physical time between the resume points of the preparation (restart files of the running
          phase, rounded to whole check intervals, or growth steps during the expansion; at least one);
          a rerun with the same settings keeps the completed phases and trials and continues the
          interrupted one from its last resume point. Run control only: the bed is byte-identical
          whatever the interval (serial), and it is left out of the bed's fingerprint.

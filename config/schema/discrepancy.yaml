# Stage: discrepancy (the missing-effect workflow, SPEC section 9).
# Run: snakemake --cores 2 discrepancy --config measured=PATH
properties:
  measured:
    type: string
    minLength: 1
    default: leap
    description: >-
      Tidy CSV of measured triaxial curves (columns test, sigma3_kPa, axial_strain,
      volumetric_strain, deviator_kPa; strains as fractions, volumetric positive in
      contraction). The report goes to {results_root}/discrepancy/<file stem>/. `leap` (default)
      = the LEAP-2015 Ottawa F65 TC tests that the rule discrepancy_leap converts to
      {results_root}/discrepancy/ottawa_f65_TC_e<e0 x 1000>.csv (settings in discrepancy.leap).
  discrepancy:
    type: object
    default: {}
    additionalProperties: false
    description: The missing-effect workflow on the triaxial model of the calibration stage.
    properties:
      preset:
        type: string
        enum: [quick, paper]
        default: quick
        description: Preset of the triaxial model (calibration.presets) used for every DEM run; quick is the CI preset.
      cell:
        type: string
        enum: [walled, periodic]
        default: walled
        description: >-
          Specimen cell of every DEM run (calibration.presets.*.cell): walled, six servo plates;
          periodic, no walls (in.triaxial_periodic.liggghts). The synthetic cases of make_synthetic
          and heldout are made in the same cell.
      cache_root:
        type: [string, "null"]
        minLength: 1
        default: null
        description: >-
          Folder of the DEM run cache (runs keyed by their parameters, shared by every dataset);
          null = {results_root}/discrepancy/cache.
      seed:
        type: integer
        minimum: 1
        maximum: 1000000
        default: 1
        description: Packing seed of every design and verification run.
      noise_seeds:
        type: array
        minItems: 1
        maxItems: 10
        items: {type: integer, minimum: 1, maximum: 1000000}
        default: [2, 3, 4, 5]
        description: >-
          Extra packing seeds of the baseline (E* at its configured value): their spread
          against `seed` is the DEM's own noise. Must differ from `seed`.
      verify_seeds:
        type: array
        minItems: 0
        maxItems: 10
        items: {type: integer, minimum: 1, maximum: 1000000}
        default: [6, 7, 8]
        description: >-
          Fresh packings of the verification: every parameter set verified by DEM (the baseline,
          the best single effects, the best pair) is run again at these seeds, and the verdict's
          gaps are the RMS over them. The fits and their corrections pick their points on
          `seed`'s runs, so a gap read there is the best of the draws it was picked from; on
          packings the fits never saw every candidate is judged alike (the winner's curse).
          The null references stay in sample (what a fit absorbs of the packing it is fitted
          to: an upper bound). Must differ from `seed` and the noise seeds; empty = judge on
          `seed`'s runs.
      sigma3_round_kPa:
        type: number
        minimum: 0
        maximum: 100
        default: 1.0
        description: >-
          The model runs at each test's sigma3 rounded to this step (0 = exact), so datasets
          at the same nominal stresses share cached runs; curves are compared as q/sigma3.
      sigma3_max_spread:
        type: number
        minimum: 0
        maximum: 1
        default: 0.05
        description: >-
          A test's sigma3_kPa may vary row by row (a logged cell pressure): the test runs at its
          median and the report gives the spread (max - min) / median. A test whose spread exceeds
          this fraction is refused, naming the test, before any run.
      grid_points:
        type: integer
        minimum: 10
        maximum: 1000
        default: 41
        description: Points of the common axial-strain grid on which curves are compared (and counted by the BIC).
      smoothing_strain:
        type: number
        minimum: 0
        maximum: 0.05
        default: 0.01
        description: >-
          Moving-average window (axial strain) applied alike to measured and simulated curves
          before they are compared, and to read peaks; it removes a small DEM specimen's
          stick-slip fluctuations (0 = none).
      weighting:
        type: string
        enum: [uniform, packing_noise]
        default: uniform
        description: >-
          How the points of the curves count in the fits and gaps. uniform: every point of a
          channel alike (the normalised RMS). packing_noise: each point by the inverse of its
          own noise, the spread of the baseline's curves over the design and noise seeds'
          packings there (smoothed along the strain) plus the measurement's noise, so the
          small strains, where packings agree, count more than the stick-slip after the peak
          (weighted least squares); the weights average 1 over each channel, so the gaps keep
          their scale.
      weight_floor:
        type: number
        minimum: 0.05
        maximum: 1
        default: 0.25
        description: >-
          packing_noise weighting: a point's noise is at least this fraction of its channel's
          mean noise, so no point counts more than 1/weight_floor^2 times the mean (where the
          packings happen to agree, e.g. at zero strain).
      baseline:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          The baseline "spheres with friction only" (rolling resistance, cohesion and damping
          are switched off whatever is set elsewhere). E* is its free parameter (refitted);
          the others are held.
        properties:
          effective_modulus_Pa:
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e+12
            default: 2.0e+8
            description: Centre of the design of the baseline's free parameter E* (Pa).
          kratio:
            type: number
            minimum: 0.1
            maximum: 100
            default: 5.0
            description: PFC kratio = kn/ks of the baseline (held).
          friction_deg:
            type: number
            minimum: 0
            maximum: 60
            default: 27
            description: Interparticle friction angle of the baseline (held; freed by the `friction` candidate).
          void_ratio:
            type: number
            minimum: 0.3
            maximum: 1.2
            default: 0.70
            description: Target void ratio of the DEM specimen (held; as calibration.void_ratio).
      state:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          The specimen's packing state (discrepancy/state.py). void_ratio: the baseline's
          void_ratio as set. relative_density: the measured sand's D_r = (e_max - e0) / (e_max -
          e_min) on its own index void ratios, set on the model material's e_min and e_max measured
          by packing runs of the same specimen (the `state` step, state.json); the baseline's
          void_ratio is then the box void ratio that gives that state.
        properties:
          match:
            type: string
            enum: [void_ratio, relative_density]
            default: void_ratio
            description: How the specimen's state is set (see above).
          sand_e_min:
            type: number
            minimum: 0.2
            maximum: 2
            default: 0.4915
            description: The measured sand's minimum void ratio (Ottawa F65, data/ottawa_f65_leap2015/README.md).
          sand_e_max:
            type: number
            minimum: 0.2
            maximum: 2
            default: 0.7389
            description: The measured sand's maximum void ratio (Ottawa F65, data/ottawa_f65_leap2015/README.md).
          sand_e0:
            type: [number, "null"]
            minimum: 0.2
            maximum: 2
            default: null
            description: The sand's void ratio; null = the measured CSV's e0 column (LEAP conversions have it).
          e0_max_spread:
            type: number
            minimum: 0
            maximum: 1
            default: 0.01
            description: Largest difference of e0 between the tests of one run (one specimen state serves all).
          dense_void_ratio:
            type: number
            minimum: 0.3
            maximum: 1.2
            default: 0.45
            description: Box void ratio of the frictionless packing run that measures the model's e_min (over-compressed on purpose).
          packing_void_ratios:
            type: array
            minItems: 2
            maxItems: 10
            items: {type: number, minimum: 0.3, maximum: 1.5}
            default: [0.6, 0.7, 0.8, 0.9, 1.1]
            description: >-
              Box void ratios of the baseline's packing runs; the loosest consolidated void ratio is
              the model's e_max, and the matched state is interpolated between them.
      free_levels:
        type: array
        minItems: 2
        maxItems: 5
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        default: [0.5, 1.0, 2.0]
        description: >-
          Design levels of E*, as multiples of baseline.effective_modulus_Pa; must include 1.
          The fits stay inside them (no extrapolation).
      design:
        type: string
        enum: [additive, factorial]
        default: additive
        description: >-
          additive: each effect's levels are run at the configured E* only, and the surrogate adds
          the effect's change of the curves to the baseline's curves at every E* level (no
          interaction; (levels - 1) x pressures runs per candidate). factorial: every effect level
          at every E* level (the interaction is resolved; x len(free_levels) the runs).
      candidates:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [rolling_resistance, cohesion, friction, stiffness, damping, packing]}
        default: [rolling_resistance, cohesion, friction, stiffness, damping, packing]
        description: The effects tried (discrepancy/library.py has a physical note on each).
      effects:
        type: object
        default: {}
        additionalProperties: false
        description: Design levels of each effect's parameter (the level at which it is off is always added).
        properties:
          rolling_resistance:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, minimum: 0, maximum: 2}
                default: [0.2, 0.7]
                description: Rolling resistance coefficients mu_r tried (0 = off is added).
          cohesion:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, minimum: 0, maximum: 0.4}
                default: [0.05, 0.15]
                description: >-
                  SJKR cohesion energy density as k/E* (0 = off is added); k/E* < 0.5 keeps the
                  net normal stiffness positive (0.4 at most, for unequal radii).
          friction:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, minimum: -25, maximum: 30}
                default: [-20, 12]
                description: Offsets (deg) added to baseline.friction_deg (0 = the baseline is added).
          stiffness:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, exclusiveMinimum: 0, maximum: 20}
                default: [0.5, 2.0]
                description: Multipliers of baseline.kratio (1 = the baseline is added).
          damping:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, minimum: 0, maximum: 1}
                default: [0.3, 0.7]
                description: Contact critical-damping ratios beta (normal = shear) tried (0 = off is added).
          packing:
            type: object
            default: {}
            additionalProperties: false
            properties:
              levels:
                type: array
                minItems: 1
                maxItems: 4
                items: {type: number, minimum: -0.5, maximum: 0.8}
                default: [0.1, 0.25]
                description: >-
                  Offsets added to the specimen's box void ratio (baseline.void_ratio, or the one
                  discrepancy.state sets; 0 = the baseline is added); the sums must lie in [0.3, 1.5].
      adaptive_rounds:
        type: integer
        minimum: 0
        maximum: 5
        default: 2
        description: >-
          Rounds of the adaptive design: after a fit, where the baseline or one of the adaptive_top
          best candidates sits on a bound of the design box that is not physical, one more level
          (one end interval further, up to the effect's physical range in discrepancy/library.py)
          is run by DEM and the fit repeated (0 = the fixed design only).
      adaptive_top:
        type: integer
        minimum: 1
        maximum: 5
        default: 3
        description: How many of the best candidates (surrogate BIC) the adaptive design may extend.
      pair_top:
        type: integer
        minimum: 0
        maximum: 6
        default: 6
        description: >-
          Pairs of effects tried together: every pair among the pair_top best single candidates
          (surrogate BIC; the default tries every pair of the library, since an effect that
          makes things worse alone, such as a looser packing, can be half of the best pair), fitted through the sum of the two effects' changes of the curves
          (three parameters with E*, k = 3 in the BIC); the best pair is run by DEM and named only
          when it beats the best single effect by the DEM BIC and what its second effect explains
          is more than none_factor x what a second effect explains on the noise seeds (0 or 1 = no pairs).
      corrections:
        type: integer
        minimum: 0
        maximum: 8
        default: 4
        description: >-
          DEM runs of the best single effect (and its runner-up with verify_runner_up) and of the
          best pair at their fits (defect
          corrections): each run's difference from the candidate's surrogate is added to it as a
          linear correction through its runs so far, and it is fitted again, up to this many runs
          each or until the fit moves by less than 2 % of its box; each is then its run point with
          the smallest DEM gap (0 = the surrogate fits only). Every contender gets the same runs, so
          none wins on a better-refined fit alone.
      none_factor:
        type: number
        minimum: 1
        maximum: 10
        default: 2.0
        description: >-
          `none` is named when the gap the best candidate explains by DEM, sqrt(gap_before^2 -
          gap_after^2), is at most none_factor x the RMS of what that candidate explains on the
          noise seeds' own curves (the baseline at other packings, where nothing is missing;
          fitted through the same surrogates), or when that explained gap is within the noise
          floor itself (another packing moves the gap as much). `gap_within_noise` reports the baseline's gap
          against none_factor x the noise floor sqrt(DEM seed gap^2 + measurement noise^2).
      feature_tolerance:
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.1
        description: A feature whose relative error stays above this after the fix is reported as a remaining gap.
      verify_runner_up:
        type: boolean
        default: true
        description: Also run the runner-up at its fitted parameters with DEM (its gap then comes from DEM too).
      particles:
        type: [integer, "null"]
        minimum: 50
        maximum: 100000
        default: null
        description: >-
          Particles of every DEM run's specimen; null = the preset's (quick 400). The escalation
          sets it per rung of `ladder`.
      detection:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          Detection limits (discrepancy/limits.py): per candidate, the smallest change of its parameter
          whose signature (the RMS difference of its mean curves from the baseline's over packings) is
          `snr` x one packing's noise (the s.d. over packings), at the run's specimen size and cell;
          cached per preset, cell, particles and stresses under cache_root/limits/.
        properties:
          seeds:
            type: array
            maxItems: 10
            items: {type: integer, minimum: 1, maximum: 1000000}
            default: [2, 3]
            description: >-
              Extra packings of each candidate's design levels (E* x 1; the design group `limits`),
              beside the design seed; [] = the design seed's runs alone (the mean's noise taken off the
              squared signature, as always). The baseline's packings are the design and noise seeds.
          snr:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 2.0
            description: The signature-to-noise ratio that a change must reach to count as detectable.
      escalate:
        type: boolean
        default: true
        description: >-
          When the verdict is `cannot tell` (the data fit the baseline and a candidate beyond its
          detection limit), run the candidates still in play and the baseline again on the next
          larger specimen of `ladder` and decide again (report: rungs/<N>/, `rungs`).
      ladder:
        type: array
        minItems: 0
        maxItems: 8
        items: {type: integer, minimum: 50, maximum: 100000}
        default: [400, 1200, 4000]
        description: >-
          Specimen sizes of the escalation, in particles; the rungs above the run's own size are used.
          The paper's calibration specimen: add 8498 ([400, 1200, 4000, 8498]).
      budget_min:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        default: 45
        description: >-
          Wall-time budget of one case, escalation included: the next rung is not started when the time
          spent plus its estimate (the last rung's wall time x the ratio of particles x the ratio of DEM
          jobs) exceeds it.
      workers:
        type: integer
        minimum: 1
        maximum: 64
        default: 2
        description: Parallel DEM runs when the workflow runs in one process (tests, run_all).
      leap:
        type: object
        default: {}
        additionalProperties: false
        description: Which LEAP-2015 tests the rule discrepancy_leap converts to the default `measured` CSV.
        properties:
          e0:
            type: number
            enum: [0.584, 0.604, 0.724]
            default: 0.724
            description: Void ratio group of the tests.
          sigma3_kPa:
            type: array
            minItems: 1
            items: {type: number, enum: [100, 200, 300, 500, 600, 700]}
            default: [100, 200, 300]
            description: Nominal confining stresses kept.

# Calibration (stage `calibrate`): drained triaxial compression of a cuboid specimen of
# the UNSCALED Ottawa F65 sand, fitted to the LEAP-2015 measured curves. Lengths in
# metres, stresses in kPa unless the name says otherwise.
definitions:
  triaxial_preset:
    type: object
    additionalProperties: false
    properties:
      particles:
        type: integer
        minimum: 50
        maximum: 2000000
        default: 400
        description: Number of particles in the specimen (paper 8,498 in 6 x 3 x 3 mm).
      cell:
        type: string
        enum: [walled, periodic]
        default: walled
        description: >-
          walled: six smooth rigid plates under servo control (in.triaxial.liggghts). periodic:
          no walls, the box is the specimen and its images replace the plates
          (in.triaxial_periodic.liggghts); the stresses are the cell's contact virial. No
          wall-ordered boundary layer, so at the same void ratio the interior is looser than a
          walled specimen's, and its packing noise differs (benchmarks/bench_triaxial_noise.py).
      aspect_ratio:
        type: number
        minimum: 0.5
        maximum: 4
        default: 2.0
        description: Specimen height / width (square cross-section; paper 6 mm / 3 mm = 2).
      truncate_below_mm:
        type: number
        minimum: 0
        maximum: 0.45
        default: 0.15
        description: >-
          Fines truncation of the (unscaled) Ottawa F65 grading, mm (see sample.truncate_below_mm;
          0.15 mm removes the finest 12 % of the mass, so the smallest grain is 0.67 D50).
      initial_size_ratio:
        type: number
        exclusiveMinimum: 0.3
        maximum: 0.95
        default: 0.75
        description: >-
          Radius expansion: the particles are placed without overlap at this fraction of their
          final diameter, then grown in the fixed plate box to the target void ratio.
      growth_stages:
        type: integer
        minimum: 1
        maximum: 1000
        default: 30
        description: Number of radius-growth increments (the neighbour cutoff is refreshed at each).
      growth_steps:
        type: integer
        minimum: 1
        maximum: 1000000
        default: 200
        description: Time steps per growth increment.
      relax_steps:
        type: integer
        minimum: 0
        maximum: 10000000
        default: 2000
        description: Time steps of relaxation in the fixed box after the growth.
      growth_friction_deg:
        type: [number, "null"]
        minimum: 0
        maximum: 89
        default: 0
        description: >-
          Interparticle friction during the radius expansion (deg). 0 (default, the paper's
          preparation): the growth reaches the target void ratio, or jams above it (then the
          consolidation relaxes the stress and the specimen ends a little looser, reported as
          void_ratio_consolidated). null = the contact friction (a much looser specimen).
      prep_damping:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.7
        description: Cundall local damping alpha during growth and consolidation (removed for shearing).
      consolidation_chunk_steps:
        type: integer
        minimum: 10
        maximum: 1000000
        default: 500
        description: Consolidation is checked every this many steps (stresses averaged over the chunk).
      consolidation_max_chunks:
        type: integer
        minimum: 1
        maximum: 10000
        default: 40
        description: Consolidation stops after this many chunks even if not converged (recorded in meta.json).
      consolidation_tolerance:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.01
        description: Converged when every plate's chunk-averaged |sigma/sigma3 - 1| is below this.
      kinetic_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0e-5
        description: Converged when the kinetic energy / (sigma3 x volume) is below this as well.
      inertial_number:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 5.0e-3
        description: >-
          Shearing speed as an inertial number I = (strain rate) d50 sqrt(rho / sigma3); ignored when
          strain_rate_per_s is set. Must not exceed calibration.max_inertial_number (quasi-static).
      strain_rate_per_s:
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
        description: Axial strain rate (1/s); null = from inertial_number. Checked against max_inertial_number.
      final_axial_strain:
        type: number
        minimum: 0.01
        maximum: 0.5
        default: 0.20
        description: Shearing ends at this axial strain (the measured tests go to 0.20).
      output_strain_increment:
        type: number
        exclusiveMinimum: 0
        maximum: 0.05
        default: 0.0025
        description: Axial-strain spacing of the output rows (each row averages the wall forces over its interval).
      servo_gain:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
        default: 0.4
        description: >-
          Servo proportional gain: fraction of the stress error removed per step against a plate
          contact stiffness of E*/d50 per unit area (PFC-style servo). 0.4 with servo_integral_steps 60 and servo_speed_factor 5 is the quick preset's setting (tests/test_triaxial.py holds the row-averaged lateral stress within 2 %).
      servo_integral_steps:
        type: number
        minimum: 1
        maximum: 1.0e+9
        default: 60
        description: >-
          Integral time of the lateral servo, in time steps (removes the lag of a moving plate). 60 steps
          of the contact law's timestep (burrow/contact.py) = the 100 steps of the earlier, 1.66x shorter
          timestep: the same integral time in physical time.
      servo_speed_factor:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 5.0
        description: Servo plate speed cap = this x (axial strain rate) x (specimen height).
      plate_oversize:
        type: number
        minimum: 0.2
        maximum: 5
        default: 0.6
        description: Plates are this fraction wider than the specimen face, so they slide past each other.
      wall_friction_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 0
        description: Particle-plate friction (deg); 0 = smooth platens and membranes-like lateral plates.
      timestep_fraction:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 0.5
        default: null
        description: Timestep fraction of sqrt(m_min / k_max); null = contact.timestep_fraction.
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        default: [1]
        description: >-
          Packing seeds of the report's DEM curves at the most probable point (calibration.png, per_test;
          averaged over these seeds).
      design_points:
        type: integer
        minimum: 2
        maximum: 10000
        default: 8
        description: >-
          Latin-hypercube design points of the posterior's surrogate per stiffness-ratio reading (each = one
          run per confining pressure, at its own packing seed 101, 102, ...).
      refine_points:
        type: integer
        minimum: 0
        maximum: 1000
        default: 0
        description: >-
          Points of one sequential round after the first posterior (its mode and posterior samples spread
          apart, seeds 201, 202, ...) run by the DEM, added to the design, and the posterior made again;
          0 = none.
      noise_seeds:
        type: array
        items: {type: integer, minimum: 2, maximum: 100}
        minItems: 2
        uniqueItems: true
        default: [2, 3, 4]
        description: >-
          Packing seeds at which the paper's Table 1 point runs besides seed 1: the DEM's own packing
          noise, measured from these 1 + len(noise_seeds) packings (calibration/posterior.py).

properties:
  calibration:
    type: object
    default: {}
    additionalProperties: false
    description: Drained triaxial calibration of the contact law against measured Ottawa F65 curves.
    properties:
      preset:
        type: string
        enum: [quick, paper]
        default: quick
        description: Which of `presets` the target `calibrate` runs (results/calibration/{preset}/).
      max_inertial_number:
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 1.0e-2
        description: >-
          Largest inertial number accepted as quasi-static (I < 1e-3 is the usual quasi-static
          regime; up to 1e-2 the rate effect on q is a few percent). A faster test stops with an error.
      presets:
        type: object
        default: {}
        additionalProperties: false
        properties:
          quick:
            $ref: "#/definitions/triaxial_preset"
            default: {}
          paper:
            $ref: "#/definitions/triaxial_preset"
            default: {}
      measured:
        type: object
        default: {}
        additionalProperties: false
        properties:
          file:
            type: [string, "null"]
            default: null
            description: >-
              A tidy CSV of measured curves (columns test, sigma3_kPa, axial_strain, volumetric_strain,
              deviator_kPa; see burrow/measured.py) to fit instead of the LEAP folder; null = LEAP.
          dir:
            type: [string, "null"]
            default: null
            description: Folder of the LEAP-2015 CSV files; null = data/ottawa_f65_leap2015/raw.
          e0:
            type: number
            minimum: 0.3
            maximum: 1.5
            default: 0.724
            description: >-
              Void-ratio group of the measured tests to fit: 0.724 ("loose") is the closest to the
              bed's porosity 0.412 (e = 0.70).
          sigma3_kPa:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
            default: [100, 200, 300]
            description: Confining pressures (effective, kPa) of the TC tests to fit.
      void_ratio:
        type: number
        minimum: 0.3
        maximum: 1.5
        default: 0.70
        description: Target void ratio of the radius expansion (the bed's porosity 0.412 -> e = 0.70).
      weights:
        type: object
        default: {}
        additionalProperties: false
        properties:
          deviator:
            type: number
            minimum: 0
            default: 1.0
            description: Weight of the q/sigma3 RMSE (normalised by the measured peak q/sigma3).
          volumetric:
            type: number
            minimum: 0
            default: 1.0
            description: Weight of the volumetric-strain RMSE (normalised by the measured range of eps_v).
      bounds:
        type: object
        default: {}
        additionalProperties: false
        description: Search box of the fitted contact parameters.
        properties:
          log10_effective_modulus_Pa:
            type: array
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: [7.5, 9.0]
            description: log10 E* (Pa) range.
          friction_deg:
            type: array
            items: {type: number, minimum: 0, maximum: 89}
            minItems: 2
            maxItems: 2
            default: [15, 40]
            description: Interparticle friction angle range (deg).
          rolling_friction:
            type: array
            items: {type: number, minimum: 0, maximum: 10}
            minItems: 2
            maxItems: 2
            default: [0.0, 1.0]
            description: Rolling resistance coefficient range.
      kratio_readings:
        type: array
        items: {type: string, enum: [ks_over_kn, kn_over_ks]}
        minItems: 1
        default: [ks_over_kn, kn_over_ks]
        description: >-
          Readings of the paper's stiffness ratio 0.2 to fit (each gets its own fit; the better
          misfit is kept): ks_over_kn -> kratio = kn/ks = 5, kn_over_ks -> kratio = 0.2.

# Core settings: scale, engine, contact law. One top-level key per property;
# each stage has its own schema file beside this one.
properties:
  scale:
    type: string
    enum: [quick, coarse, medium, paper]
    default: quick
    description: >-
      Named preset of the whole study. quick = a few thousand particles, for CI
      (minutes); coarse = quick's grains in a refined bed deep enough for the buried
      penetrator (the sweep and the cycle in well under two hours); medium = tens of
      thousands; paper = the paper's grains near the axis (refined, 45,273 particles).
      The preset's values come from `scales.<scale>` and override the base values.
  results_root:
    type: string
    minLength: 1
    default: results
    description: >-
      Folder of every output of the pipeline (relative to the repository, or absolute):
      {results_root}/{scale}/ for the study, {results_root}/meshes, calibration, discrepancy,
      bench. The engine is not under it: it lives where engine.binary says.
  scales:
    type: object
    description: Per-scale overrides, deep-merged over the base configuration.
    additionalProperties: {type: object}
    required: [quick, medium, paper]
  engine:
    type: object
    default: {}
    additionalProperties: false
    properties:
      binary:
        type: string
        default: results/engine/liggghts
        description: >-
          The LIGGGHTS binary every simulation job runs and the `engine` target builds
          (relative to the repository, or absolute).
      mpi_ranks:
        type: integer
        minimum: 1
        maximum: 4096
        default: 1
        description: >-
          MPI ranks of every simulation (bed preparation, study stages, triaxial runs of the
          calibration and discrepancy stages; mpirun -np); also a simulation rule's thread count.
          More ranks than the job's cores is refused (mpirun is never asked to oversubscribe).
  contact:
    type: object
    default: {}
    additionalProperties: false
    description: PFC linear contact law with PFC's rolling resistance (model pfc/linear + rolling_friction rrlinear; equations in custom_models/README.md, numbers in burrow/contact.py).
    properties:
      effective_modulus_Pa:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+12
        default: 2.0e+8
        description: "E* of the deformability method: kn = pi rbar^2 E* / L (paper Table 1: 2e8 Pa)."
      stiffness_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 0.2
        description: "Stiffness ratio as the paper writes it (0.2); its reading is `stiffness_ratio_reading`."
      stiffness_ratio_reading:
        type: string
        enum: [ks_over_kn, kn_over_ks]
        default: ks_over_kn
        description: >-
          How to read `stiffness_ratio`: ks_over_kn (default; 0.2 gives PFC kratio = kn/ks = 5, a
          physically admissible Poisson-like ratio) or kn_over_ks (PFC's own kratio; 0.2 would make ks = 5 kn).
      friction_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 27
        description: Interparticle friction angle (deg); mu = tan(angle). Paper 27 deg.
      wall_friction_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 27
        description: Particle-penetrator (and chamber wall) friction angle (deg); the paper does not give one, so it defaults to the interparticle value.
      rolling_model:
        type: string
        enum: [rrlinear, epsd2, "off"]
        default: rrlinear
        description: >-
          Rolling resistance model of every deck (sample, study, triaxial): rrlinear = PFC's (the
          project's, custom_models/README.md), epsd2 = stock LIGGGHTS (its stored moment is not kept
          in the contact plane), off = none.
      rolling_friction:
        type: number
        minimum: 0
        maximum: 10
        default: 0.7
        description: Rolling resistance coefficient mu_r (moment cap mu_r Rbar kn delta, the linear normal force); paper 0.7.
      normal_damping_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: Normal critical-damping ratio beta_n (0 = off, as in PFC).
      shear_damping_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: Shear critical-damping ratio beta_s (0 = off, as in PFC).
      density_kg_m3:
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e+6
        default: 2650
        description: Particle density (Gs 2.65 for Ottawa sand), before any density scaling.
      timestep_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.2
        description: "Timestep as a fraction of sqrt(m_min / k): the lightest grain against its stiffest contact, k = max(kn, ks) of its wall contact (kn = pi r_min E*), at the density the engine integrates with (burrow.contact.timestep)."

# Stage: the shell-curvature sweep (issue 16, `snakemake sweep`): one family of
# shells in the mid-diameter w2, every shape meshed and checked, then Set 2
# (burial, opening, uplift) for each from the scale's one bed. Shapes: sweep/shapes.py
# (w2 > w1 spheroid, = w1 cylinder, < w1 waisted: the spheroid's arc mirrored);
# results in results/{scale}/sweep/.
properties:
  sweep:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      The shell-curvature sweep: w1 = w3 and ls fixed, w2 varied; each shape is one
      Set 2 run (burial, opening to opening.rate_m_s x opening.duration_s, uplift).
    properties:
      w2_mm:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 1000}
        default: [21, 23, 25, 27, 29, 31, 33]
        description: >-
          Mid-length diameters w2 (mm), one shape each: > w1_mm a truncated prolate spheroid
          (29 = the paper's case 2), = w1_mm the cylinder (case 1), < w1_mm a waisted shell
          (the spheroid's arc of the same |w2 - w1| mirrored about the end radius).
      w1_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 25
        description: End diameters w1 = w3 (mm) of every shape, also the foot's top diameter; paper 25.
      ls_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        default: 150
        description: Shell length ls (mm); paper 150.
      foot_lc_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        default: 21.65
        description: Foot (cone) length lc (mm) when foot_half_angles_deg is null; paper 21.65 (a 60 deg cone on 25 mm).
      foot_half_angles_deg:
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
        default: null
        description: >-
          Optional foot half-angles (deg): one shape per w2 and angle, the cone of that
          half-angle on the w1 base (lc = (w1/2) / tan(angle)); null = one foot, foot_lc_mm.
      burial_method:
        type: [string, "null"]
        enum: [push, remove, null]
        default: null
        description: >-
          How every shape is buried (burial.method's meaning): push = pushed in from the
          surface (a Set 1 penetration per shape, then settling), remove = placed and the
          grains it overlaps removed, then settling and relaxing; null = burial.method.
          Runs of the two methods are kept apart (results/{scale}/sweep/{method}/).
      max_volume_error_pct:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 100
        default: null
        description: >-
          Largest allowed |mesh volume - exact volume| / exact volume (%) of a shape's shell
          and foot, measured on the STL files the runs use, before any run. null = the bound
          of a mesh whose every point is within the deviation limit d (meshes.max_deviation_fraction
          x the smallest grain radius) of a surface of radius r: 2 d / r, r the shape's smallest
          shell radius (1.2 % at the quick scale's 0.075 mm on 12.5 mm; measured 0.3-0.5 %).

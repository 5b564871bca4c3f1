# Stage meshes: the penetrator's shapes (cases) and how finely they are meshed.
# Lengths of the shapes in mm, as in the paper (Table 2 / Fig. 3c); the STL files are in metres.
# Cross-field rules (w1 = w3 for a spheroid, shape-dependent keys, increasing profile z)
# are checked in meshes/checks.py and again by the generator.
definitions:
  penetrator_case:
    type: object
    additionalProperties: false
    required: [shape, lc_mm]
    description: >-
      One penetrator: a shell (shape below) on a conical foot of length lc_mm whose top
      diameter is the shell's bottom diameter. The shell runs from the foot's top upward.
    properties:
      shape:
        type: string
        enum: [cylinder, spheroid, profile, waisted]
        description: >-
          cylinder: diameter w1_mm (w2_mm, w3_mm optional, must equal w1_mm);
          spheroid: prolate spheroid truncated at both ends, end diameters w1_mm = w3_mm,
          equator diameter w2_mm > w1_mm at mid-length, length ls_mm;
          waisted: the spheroid's arc mirrored about the end radius, w1_mm = w3_mm, waist
          diameter w2_mm < w1_mm at mid-length (the spheroid with equator 2 w1 - w2, mirrored);
          profile: any axisymmetric shell given by profile_mm.
      label:
        type: string
        description: Name of the case in figures and tables (default the case's key).
      w1_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        description: Shell top diameter w1 (mm); paper 25.
      w2_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        description: Shell mid (widest) diameter w2 (mm); paper 25 (case 1), 29 (case 2).
      w3_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        description: Shell bottom diameter w3 (mm), also the foot's top diameter; paper 25.
      ls_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        description: Shell length ls (mm); paper 150. For shape profile it is the last z (may be left out).
      lc_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 10000
        description: Foot (cone) length lc (mm); paper 21.65, a 60 deg cone on a 25 mm shell.
      profile_mm:
        type: array
        description: >-
          Shell profile for shape profile: at least two [z, diameter] points in mm, z upward
          from the shell bottom, starting at 0 and strictly increasing, every diameter > 0
          (checked in meshes/checks.py, which names the offending point).
      interpolation:
        type: string
        enum: [pchip, linear]
        default: pchip
        description: >-
          How profile_mm points are joined: pchip (smooth, shape-preserving cubic: no
          overshoot between the points) or linear (conical pieces, kinks kept as mesh edges).
properties:
  cases:
    type: object
    description: >-
      The penetrators studied, one entry per case (the key names the files
      results/{scale}/meshes/{case}_*.stl). A parametric study of shell shape = more entries.
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
    additionalProperties: {$ref: "#/definitions/penetrator_case"}
    default:
      case1: {shape: cylinder, label: "Case 1 (cylinder)", w1_mm: 25, w2_mm: 25, w3_mm: 25, ls_mm: 150, lc_mm: 21.65}
      case2: {shape: spheroid, label: "Case 2 (fusiform)", w1_mm: 25, w2_mm: 29, w3_mm: 25, ls_mm: 150, lc_mm: 21.65}
  meshes:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      Mesh settings of the penetrator STL files of a scale (results/{scale}/meshes/). Triangle
      size follows the chord-deviation rule: the surface deviates from the exact shape by less
      than max_deviation_fraction x smallest_particle_radius_mm (measured, and refined until it
      holds). The two grain-referred sizes default to the scale's own grains, so a scale with
      coarser grains gets a coarser, cheaper mesh.
    properties:
      smallest_particle_radius_mm:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 1000
        default: null
        description: >-
          Smallest particle radius (mm) that the deviation rule refers to. null = that of the
          scale's bed: half the smallest size of the scaled PSD after the fines cut
          (sample.psd_scale_factor x sample.truncate_below_mm / 2; paper 1.875 mm, quick 3.75 mm).
      shell_mesh:
        type: string
        enum: [frontal, structured]
        default: frontal
        description: >-
          How the shell's lateral surface is triangulated (meshes/structured.py). frontal:
          gmsh's Frontal-Delaunay, near-equilateral triangles of the smaller of the two
          chord-rule sizes (around the axis and along the profile). structured: a transfinite
          grid of parallels and meridians with each step sized on its own, under the same
          deviation limit and longest edge: 2.2-2.8 x fewer triangles on the paper's shells,
          and every triangle costs the mesh wall's contact detection each step
          (docs/engine/profile.md). frontal stays the default until the structured mesh's
          forces are validated over several packings (benchmarks/bench_mesh.py).
      max_deviation_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.02
        description: Largest allowed distance of the mesh from the exact surface, as a fraction of smallest_particle_radius_mm (2 %, i.e. 0.0375 mm at the paper's grains).
      max_element_size_mm:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 1000
        default: null
        description: >-
          Upper bound of the triangle size (mm). null = one smallest grain diameter
          (2 x smallest_particle_radius_mm): finer triangles only cost neighbour-list work.
      min_element_size_mm:
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 0.05
        description: Lower bound of the triangle size (mm), reached only near the cone's apex; must be below max_element_size_mm.
      tip_z_m:
        type: number
        minimum: -1000
        maximum: 1000
        default: 0.0
        description: >-
          Height of the foot's tip in the STL files (m); axis at x = y = 0, z up. The study decks
          place the penetrator with `fix mesh/surface ... move`.

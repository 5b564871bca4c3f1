# Stage: the full burrowing cycle with shell contraction (issue 15): from
# Set 2's buried state, N cycles of six phases (shell opens, foot probes,
# foot dilates, shell closes, shell pulled down, foot contracts).
# Deck liggghts_inputs/in.cycle.liggghts, driver cycle/driver.py.
properties:
  cycle:
    type: object
    default: {}
    additionalProperties: false
    description: >-
      The burrowing cycle (results/{scale}/{case}/cycle/). Each amplitude is run at its speed, so a
      phase lasts amplitude / speed, which must be a whole multiple of output.force_interval_s.
      Refused before anything runs: a shell pulled further than the foot probed (it would run into
      the foot), a closing or contraction larger than the opening or dilation (below the initial
      radius), a foot driven into the chamber floor, a shell opened into the chamber wall.
    properties:
      cycles:
        type: integer
        minimum: 1
        maximum: 100
        default: 3
        description: Number of cycles N (issue 15, paper-equivalent scale 3).
      shell_open_dr_m:
        type: number
        exclusiveMinimum: 0
        maximum: 0.05
        default: 0.0025
        description: Radius increment of every shell cross-section when the shell opens (m; paper's Set 2 2.5 mm).
      shell_close_dr_m:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 0.05
        default: null
        description: >-
          Radius decrement when the shell closes (m); null = shell_open_dr_m, so the shell is back at
          its initial radius after every cycle. Larger than shell_open_dr_m is refused (the shell
          would shrink below its initial radius).
      shell_rate_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Radial rate of the shell opening and closing (m/s; paper 1 cm/s).
      foot_probe_dz_m:
        type: number
        minimum: 0
        maximum: 0.5
        default: 0.01
        description: How far the foot probes down per cycle (m), the shell held.
      foot_speed_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Speed of the probing foot (m/s; the paper's uplift speed 1 cm/s).
      foot_dilate_dr_m:
        type: number
        minimum: 0
        maximum: 0.05
        default: 0.0025
        description: >-
          Radius increment of the foot when it dilates (m), the radial mover on the foot mesh: every
          node but the cone's apex (on the axis) moves out by this much, so the dilated foot is a
          blunter cone with its base widened (the apex stays sharp and on the axis, the mesh stays
          closed); its stem does not dilate.
      foot_contract_dr_m:
        type: [number, "null"]
        minimum: 0
        maximum: 0.05
        default: null
        description: >-
          Radius decrement when the foot contracts (m); null = foot_dilate_dr_m. Larger than
          foot_dilate_dr_m is refused (below the foot's initial radius).
      foot_rate_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Radial rate of the foot's dilation and contraction (m/s).
      shell_pull_dz_m:
        type: [number, "null"]
        minimum: 0
        maximum: 0.5
        default: null
        description: >-
          How far the shell is pulled down toward the anchored foot per cycle (m); null =
          foot_probe_dz_m (the gap the probe opened closes again). More than foot_probe_dz_m is
          refused (the shell would run into the foot).
      shell_speed_m_s:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
        description: Speed of the shell pulled down (m/s).
      max_inertial_number:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 10
        default: null
        description: >-
          Largest inertial number of a cycle phase (stage_report.json, burrow/inertial.py's rule, the
          radial phases at 2 v_r / D) that density scaling (study.mass_scaling > 1) may bring it to;
          a phase above it is refused before anything runs. null = study.max_inertial_number. A
          scale whose Set 1 is allowed to be dynamic can still ask for a quasi-static cycle here.

# Post-processing: Figures 4-7, summary.csv, VTK for ParaView (postprocess/).
properties:
  postprocess:
    type: object
    default: {}
    additionalProperties: false
    description: Settings of the figures, the summary table and the VTK export.
    properties:
      slice_thickness_m:
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 1.0
        default: null
        description: >-
          Thickness of the vertical section through the axis (|y| < thickness/2) used by
          Figures 6 and 7, in metres; null = one mean particle diameter of the dumped particles.
      poly_order:
        type: integer
        minimum: 1
        maximum: 6
        default: 2
        description: Order of the least-squares polynomial q_c(depth) (paper - second order, R^2 about 0.95).
      dpi:
        type: integer
        minimum: 50
        maximum: 1200
        default: 150
        description: Resolution of the PNG figures (dots per inch).
      expansion_marks_pct:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        default: [12]
        description: >-
          Diameter increment ratios (percent) at which F_exp is reported in summary.csv and marked
          in Figure 5 (the paper compares the cases up to 12 %).
      stage_window_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.02
        description: >-
          Fraction of a stage's duration averaged for "start" and "end" values (foot force before
          and after opening, tip resistance at the end of penetration); at least one row is used.
      stable_window_fraction:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.25
        description: Last fraction of the uplift displacement averaged for the stable (anchor) shell force.
      force_chain_sigma:
        type: number
        minimum: 0
        maximum: 100
        default: 5
        description: Contacts with |F| above mean + this many standard deviations are drawn black in Figure 7.
      force_chain_statistics:
        type: string
        enum: [all, section]
        default: all
        description: >-
          Contacts over which the mean and standard deviation of |F| are taken for Figure 7:
          all contacts of the sample, or only those with both centres in the section.
      force_chain_max_width_pt:
        type: number
        exclusiveMinimum: 0
        maximum: 50
        default: 2.5
        description: Line width (points) of the strongest drawn contact in Figure 7; widths are proportional to |F|.
      vtk_contacts:
        type: boolean
        default: true
        description: Also export the pair contacts (lines with force data) and the penetrator contacts (points) to VTK.
      paper_values:
        type: object
        default: {}
        description: >-
          The paper's reported values (SPEC.md section 7), per case and summary quantity name,
          written beside the simulated value in summary.csv for comparison. A name that is not a
          summary quantity is an error.
        additionalProperties:
          type: object
          additionalProperties: {type: number}
      trends:
        type: object
        default: {}
        additionalProperties: false
        description: >-
          Criteria of summary.csv's held column and trend rows, which decide the paper's findings
          (SPEC.md section 7) on the study's numbers (postprocess/trends.py).
        properties:
          foot_force_within:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.3
            description: >-
              foot_force_before_opening holds when within this fraction of its paper value.
          relieved_below:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.05
            description: >-
              foot_force_after_opening holds (opening relieves the stress around the foot) when
              below this fraction of the case's own foot_force_before_opening.
          r2_at_least:
            type: number
            minimum: 0
            maximum: 1
            default: 0.9
            description: qc_fit_r2 holds (the paper - about 0.95) when at least this.
          similar_within:
            type: number
            exclusiveMinimum: 0
            maximum: 2
            default: 0.3
            description: >-
              Two cases' values are similar (shell force during penetration) or comparable (F_exp up
              to comparable_up_to_pct) when |a - b| / mean(|a|, |b|) is at most this.
          comparable_up_to_pct:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 12
            description: >-
              Diameter increment (percent) up to which the two cases' F_exp are comparable, beyond
              which case 2's is higher; must be one of expansion_marks_pct.
          steep_span_mm:
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 0.3
            description: >-
              Uplift displacement (mm) over which F_s falls steeply to its stable value.
          steep_share:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.8
            description: >-
              The steep fall holds when at least this share of F_s's drop from the start of uplift
              to the stable value has happened at steep_span_mm (and the stable value is negative).

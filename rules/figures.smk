# Stage: Figures 4-7 of the paper from the study stages' outputs (postprocess/figures.py).
# PP, PP_CASES, PP_LABELS, pp_layout and _fig_params: rules/common.smk.

FIG_DIR = f"{RESULTS}/figures"
# the placed penetrator meshes, outlined in Figures 6 and 7 (case-major, then stage, then mesh)
FIG_MESHES = [str(m) for c in PP_CASES for s in pp_layout.FIELD_STAGES for m in pp_layout.meshes(RESULTS, c, s)]


rule fig4:
    conda:
        "../envs/burrow.yaml"
    input:
        forces=[str(pp_layout.forces(RESULTS, c, "penetration")) for c in PP_CASES],
    output:
        report(f"{FIG_DIR}/{pp_layout.FIGURES['fig4']}", category="Figures", caption="../docs/captions/fig4.rst"),
    log:
        f"{RESULTS}/logs/fig4.log",
    params:
        **_fig_params("fig4"),
    script:
        "../postprocess/jobs.py"


rule fig5:
    conda:
        "../envs/burrow.yaml"
    input:
        opening=[str(pp_layout.forces(RESULTS, c, "opening")) for c in PP_CASES],
        uplift=[str(pp_layout.forces(RESULTS, c, "uplift")) for c in PP_CASES],
    output:
        report(f"{FIG_DIR}/{pp_layout.FIGURES['fig5']}", category="Figures", caption="../docs/captions/fig5.rst"),
    log:
        f"{RESULTS}/logs/fig5.log",
    params:
        **_fig_params("fig5"),
    script:
        "../postprocess/jobs.py"


rule fig6:
    conda:
        "../envs/burrow.yaml"
    input:
        particles=[str(pp_layout.particles(RESULTS, c, s)) for c in PP_CASES for s in pp_layout.FIELD_STAGES],
        meshes=FIG_MESHES,
    output:
        report(f"{FIG_DIR}/{pp_layout.FIGURES['fig6']}", category="Figures", caption="../docs/captions/fig6.rst"),
    log:
        f"{RESULTS}/logs/fig6.log",
    params:
        **_fig_params("fig6"),
    script:
        "../postprocess/jobs.py"


rule fig7:
    conda:
        "../envs/burrow.yaml"
    input:
        particles=[str(pp_layout.particles(RESULTS, c, s)) for c in PP_CASES for s in pp_layout.FIELD_STAGES],
        contacts=[str(pp_layout.contacts(RESULTS, c, s)) for c in PP_CASES for s in pp_layout.FIELD_STAGES],
        meshes=FIG_MESHES,
    output:
        report(f"{FIG_DIR}/{pp_layout.FIGURES['fig7']}", category="Figures", caption="../docs/captions/fig7.rst"),
    log:
        f"{RESULTS}/logs/fig7.log",
    params:
        **_fig_params("fig7"),
    script:
        "../postprocess/jobs.py"


rule figures:
    input:
        rules.fig4.output,
        rules.fig5.output,
        rules.fig6.output,
        rules.fig7.output,


# Everything of the post-processing stage: summary.csv, Figures 4-7, VTK.
rule postprocess:
    input:
        rules.summary.output,
        rules.vtk.input,
        rules.figures.input,

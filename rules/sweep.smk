# Stage: the shell-curvature sweep (issue 16): `snakemake sweep`. The shapes of
# `sweep:` (sweep/shapes.py: w2 > w1 spheroid, = w1 cylinder, < w1 waisted) are
# meshed like the cases, every mesh is checked against its exact profile before
# any run, then each shape runs Set 2 (burial by sweep.burial_method, opening,
# uplift) from the scale's one bed with the study's own driver. Runs in
# results/{scale}/sweep/{method}/{shape}/{stage}/, meshes and their checks in
# results/{scale}/sweep/meshes/{shape}/; the table and the figure in results/{scale}/sweep/.
from sweep import shapes as sweep_shapes

SWEEP_DIR = f"{RESULTS}/sweep"
SWEEP_METHOD = sweep_shapes.burial_method(CFG)
SWEEP_RUNS = f"{SWEEP_DIR}/{SWEEP_METHOD}"
# the study-run settings with the shapes as the cases and the sweep's burial method
SWEEP_CFG = sweep_shapes.study_settings(CFG, study_smk.CFG_KEYS)
SWEEP_SHAPES = list(SWEEP_CFG["cases"])
# one folder per shape, and every job given only its own shape's settings: adding
# a shape to sweep.w2_mm meshes and runs that shape, and reruns none of the others
SWEEP_MESH = f"{SWEEP_DIR}/meshes/{{case}}"
SWEEP_INPUTS = {
    "engine": ENGINE,
    "report": f"{RESULTS}/sample/sample_report.json",
    "shell": f"{SWEEP_MESH}/{{case}}_shell.stl",
    "foot": f"{SWEEP_MESH}/{{case}}_foot.stl",
    "profile": f"{SWEEP_MESH}/{{case}}_profile.csv",
    "checked": f"{SWEEP_MESH}/shape_check.csv",
    # the driver's code and the decks' shared blocks, as for the study stages
    "code": study_smk.inputs(RESULTS, ENGINE, SWEEP_MESH)["code"],
    "blocks": study_smk.inputs(RESULTS, ENGINE, SWEEP_MESH)["blocks"],
}


rule sweep_meshes:
    conda:
        "../envs/burrow.yaml"
    input:
        code=["meshes/profile.py", "meshes/generate.py", "sweep/shapes.py"],
    output:
        shell=f"{SWEEP_MESH}/{{case}}_shell.stl",
        foot=f"{SWEEP_MESH}/{{case}}_foot.stl",
        profile=f"{SWEEP_MESH}/{{case}}_profile.csv",
        report=f"{SWEEP_MESH}/mesh_report.csv",
        figure=f"{SWEEP_MESH}/profiles.png",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        cases=lambda w: sweep_shapes.one_shape(SWEEP_CFG, w.case)["cases"],
        meshes=CFG["meshes"],
        sample=CFG["sample"],
        symmetry=SYMMETRY,
    log:
        f"{SWEEP_MESH}/mesh_penetrators.log",
    script:
        "../meshes/jobs.py"


rule sweep_shape_check:
    conda:
        "../envs/burrow.yaml"
    input:
        shell=rules.sweep_meshes.output.shell,
        foot=rules.sweep_meshes.output.foot,
        code=["sweep/check.py", "sweep/shapes.py"],
    output:
        f"{SWEEP_MESH}/shape_check.csv",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        shape=lambda w: SWEEP_CFG["cases"][w.case],
        max_volume_error_pct=CFG["sweep"]["max_volume_error_pct"],
        meshes=CFG["meshes"],
        sample=CFG["sample"],
    log:
        f"{SWEEP_MESH}/shape_check.log",
    script:
        "../sweep/jobs.py"


rule sweep_penetration:
    conda:
        "../envs/burrow.yaml"
    input:
        **SWEEP_INPUTS,
        deck="liggghts_inputs/in.penetration.liggghts",
        bed=f"{RESULTS}/sample/bed.restart",
    output:
        **study_smk.outputs(SWEEP_RUNS, "penetration"),
    log:
        f"{SWEEP_RUNS}/{{case}}/penetration/penetration.log",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        stage="penetration",
        cfg=lambda w: sweep_shapes.one_shape(SWEEP_CFG, w.case),
    threads: RANKS
    script:
        "../sweep/jobs.py"


rule sweep_burial:
    conda:
        "../envs/burrow.yaml"
    input:
        **SWEEP_INPUTS,
        deck="liggghts_inputs/in.burial.liggghts",
        # push: the shape's own Set 1 end state; remove: the bed
        state=(f"{SWEEP_RUNS}/{{case}}/penetration/final.restart" if SWEEP_METHOD == "push"
               else f"{RESULTS}/sample/bed.restart"),
    output:
        **study_smk.outputs(SWEEP_RUNS, "burial"),
    log:
        f"{SWEEP_RUNS}/{{case}}/burial/burial.log",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        stage="burial",
        cfg=lambda w: sweep_shapes.one_shape(SWEEP_CFG, w.case),
    threads: RANKS
    script:
        "../sweep/jobs.py"


rule sweep_opening:
    conda:
        "../envs/burrow.yaml"
    input:
        **SWEEP_INPUTS,
        deck="liggghts_inputs/in.opening.liggghts",
        state=f"{SWEEP_RUNS}/{{case}}/burial/final.restart",
    output:
        **study_smk.outputs(SWEEP_RUNS, "opening"),
    log:
        f"{SWEEP_RUNS}/{{case}}/opening/opening.log",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        stage="opening",
        cfg=lambda w: sweep_shapes.one_shape(SWEEP_CFG, w.case),
    threads: RANKS
    script:
        "../sweep/jobs.py"


rule sweep_uplift:
    conda:
        "../envs/burrow.yaml"
    input:
        **SWEEP_INPUTS,
        deck="liggghts_inputs/in.uplift.liggghts",
        state=f"{SWEEP_RUNS}/{{case}}/opening/final.restart",
    output:
        **study_smk.outputs(SWEEP_RUNS, "uplift"),
    log:
        f"{SWEEP_RUNS}/{{case}}/uplift/uplift.log",
    wildcard_constraints:
        case="|".join(SWEEP_SHAPES),
    params:
        stage="uplift",
        cfg=lambda w: sweep_shapes.one_shape(SWEEP_CFG, w.case),
    threads: RANKS
    script:
        "../sweep/jobs.py"


rule sweep_summary:
    conda:
        "../envs/burrow.yaml"
    input:
        opening=[f"{SWEEP_RUNS}/{s}/opening/forces.csv" for s in SWEEP_SHAPES],
        uplift=[f"{SWEEP_RUNS}/{s}/uplift/forces.csv" for s in SWEEP_SHAPES],
        checked=[f"{SWEEP_DIR}/meshes/{s}/shape_check.csv" for s in SWEEP_SHAPES],
        code=["postprocess/sweep.py", "postprocess/summary.py"],
    output:
        f"{SWEEP_DIR}/sweep_summary.csv",
    params:
        cfg={k: CFG[k] for k in ("cases", "sweep", "burial", "meshes", "sample", "postprocess")},
    log:
        f"{SWEEP_DIR}/logs/sweep_summary.log",
    script:
        "../postprocess/jobs.py"


rule sweep_figure:
    conda:
        "../envs/burrow.yaml"
    input:
        f"{SWEEP_DIR}/sweep_summary.csv",
    output:
        f"{SWEEP_DIR}/sweep.png",
    params:
        labels={c: str((CFG["cases"][c] or {}).get("label", c)) for c in CFG["cases"]},
        dpi=CFG["postprocess"]["dpi"],
        title=f"Shell-curvature sweep, {SCALE} scale, burial by {SWEEP_METHOD} "
              "(dotted: the paper's cases; stars: the paper's values)",
    log:
        f"{SWEEP_DIR}/logs/sweep_figure.log",
    script:
        "../postprocess/jobs.py"


rule sweep:
    input:
        rules.sweep_summary.output,
        rules.sweep_figure.output,

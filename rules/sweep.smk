# Stage: the shell-curvature sweep (issue 16): `snakemake sweep`. The shapes of
# `sweep:` (sweep/shapes.py: w2 > w1 spheroid, = w1 cylinder, < w1 waisted) are
# meshed like the cases, every mesh is checked against its exact profile before
# any run, then each shape runs Set 2 (burial by sweep.burial_method, opening,
# uplift) from the scale's one bed with the study's own driver. Runs in
# results/{scale}/sweep/{method}/{shape}/{stage}/; the table and the figure in
# results/{scale}/sweep/.
from study_runs import smk as study_smk
from sweep import shapes as sweep_shapes

SWEEP_DIR = f"{RESULTS}/sweep"
SWEEP_MESHES = f"{SWEEP_DIR}/meshes"
SWEEP_METHOD = sweep_shapes.burial_method(CFG)
SWEEP_RUNS = f"{SWEEP_DIR}/{SWEEP_METHOD}"
# the study-run settings with the shapes as the cases and the sweep's burial method
SWEEP_CFG = sweep_shapes.study_settings(CFG, study_smk.CFG_KEYS)
SWEEP_SHAPES = list(SWEEP_CFG["cases"])


# inputs of every sweep stage: the engine, the bed's report, the checked meshes, the driver
SWEEP_INPUTS = {
    "engine": ENGINE,
    "report": f"{RESULTS}/sample/sample_report.json",
    "shell": f"{SWEEP_MESHES}/{{case}}_shell.stl",
    "foot": f"{SWEEP_MESHES}/{{case}}_foot.stl",
    "profile": f"{SWEEP_MESHES}/{{case}}_profile.csv",
    "checked": f"{SWEEP_DIR}/shape_check.csv",
    "code": study_smk.inputs(RESULTS, ENGINE)["code"],
}


rule sweep_meshes:
    conda:
        "../envs/burrow.yaml"
    input:
        code=["meshes/profile.py", "meshes/generate.py", "sweep/shapes.py"],
    output:
        shells=expand(f"{SWEEP_MESHES}/{{case}}_shell.stl", case=SWEEP_SHAPES),
        feet=expand(f"{SWEEP_MESHES}/{{case}}_foot.stl", case=SWEEP_SHAPES),
        profiles=expand(f"{SWEEP_MESHES}/{{case}}_profile.csv", case=SWEEP_SHAPES),
        report=f"{SWEEP_MESHES}/mesh_report.csv",
        figure=f"{SWEEP_MESHES}/profiles.png",
    params:
        cases=SWEEP_CFG["cases"],
        meshes=CFG["meshes"],
        sample=CFG["sample"],
    log:
        f"{SWEEP_MESHES}/mesh_penetrators.log",
    script:
        "../meshes/build.py"


rule sweep_shape_check:
    conda:
        "../envs/burrow.yaml"
    input:
        report=rules.sweep_meshes.output.report,
        meshes=[rules.sweep_meshes.output.shells, rules.sweep_meshes.output.feet],
        code=["sweep/check.py", "sweep/shapes.py"],
    output:
        f"{SWEEP_DIR}/shape_check.csv",
    params:
        sweep=CFG["sweep"],
        meshes=CFG["meshes"],
        sample=CFG["sample"],
    log:
        f"{SWEEP_DIR}/logs/shape_check.log",
    script:
        "../sweep/scripts/check_shapes.py"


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
        cfg=SWEEP_CFG,
    threads: RANKS
    script:
        "../sweep/scripts/stage.py"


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
        cfg=SWEEP_CFG,
    threads: RANKS
    script:
        "../sweep/scripts/stage.py"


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
        cfg=SWEEP_CFG,
    threads: RANKS
    script:
        "../sweep/scripts/stage.py"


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
        cfg=SWEEP_CFG,
    threads: RANKS
    script:
        "../sweep/scripts/stage.py"


rule sweep_summary:
    conda:
        "../envs/burrow.yaml"
    input:
        opening=[f"{SWEEP_RUNS}/{s}/opening/forces.csv" for s in SWEEP_SHAPES],
        uplift=[f"{SWEEP_RUNS}/{s}/uplift/forces.csv" for s in SWEEP_SHAPES],
        checked=f"{SWEEP_DIR}/shape_check.csv",
        code=["postprocess/sweep.py", "postprocess/summary.py"],
    output:
        f"{SWEEP_DIR}/sweep_summary.csv",
    params:
        cfg={k: CFG[k] for k in ("cases", "sweep", "burial", "meshes", "sample", "postprocess")},
    log:
        f"{SWEEP_DIR}/logs/sweep_summary.log",
    script:
        "../postprocess/scripts/sweep_summary.py"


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
        "../postprocess/scripts/sweep_figure.py"


rule sweep:
    input:
        rules.sweep_summary.output,
        rules.sweep_figure.output,

# Stage: study runs, Set 2 (SPEC §5): burial (placement on the chamber axis,
# burial.method push = Set 1's end state, remove = wished in place), shell
# opening, shell uplift; each stage starts from the previous one's
# final.restart. Decks liggghts_inputs/in.{burial,opening,uplift}.liggghts,
# driver study. `snakemake study` runs Sets 1 and 2 for every case.

# burial.method push starts from Set 1's end state, remove from the bed
BURIAL_STATE = (
    f"{RESULTS}/{{case}}/penetration/final.restart"
    if CFG["burial"]["method"] == "push"
    else f"{RESULTS}/sample/bed.restart"
)


rule burial:
    conda:
        "../envs/burrow.yaml"
    input:
        **study_smk.inputs(RESULTS, ENGINE, MESH_DIR, CFG),
        deck="liggghts_inputs/in.burial.liggghts",
        state=BURIAL_STATE,
    output:
        **study_smk.outputs(RESULTS, "burial"),
    log:
        f"{RESULTS}/{{case}}/burial/burial.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        stage="burial",
        cfg=STUDY_CFG,
    threads: RANKS
    script:
        "../study/jobs.py"


rule opening:
    conda:
        "../envs/burrow.yaml"
    input:
        **study_smk.inputs(RESULTS, ENGINE, MESH_DIR, CFG),
        deck="liggghts_inputs/in.opening.liggghts",
        state=f"{RESULTS}/{{case}}/burial/final.restart",
    output:
        **study_smk.outputs(RESULTS, "opening"),
    log:
        f"{RESULTS}/{{case}}/opening/opening.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        stage="opening",
        cfg=STUDY_CFG,
    threads: RANKS
    script:
        "../study/jobs.py"


rule uplift:
    conda:
        "../envs/burrow.yaml"
    input:
        **study_smk.inputs(RESULTS, ENGINE, MESH_DIR, CFG),
        deck="liggghts_inputs/in.uplift.liggghts",
        state=f"{RESULTS}/{{case}}/opening/final.restart",
    output:
        **study_smk.outputs(RESULTS, "uplift"),
    log:
        f"{RESULTS}/{{case}}/uplift/uplift.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        stage="uplift",
        cfg=STUDY_CFG,
    threads: RANKS
    script:
        "../study/jobs.py"


rule study:
    input:
        [f"{RESULTS}/{c}/{s}/forces.csv" for c in STUDY_CASES for s in study_smk.STAGES],

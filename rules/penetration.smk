# Stage: study runs, Set 1 (SPEC §5): direct penetration of each case from the
# prepared bed. Deck liggghts_inputs/in.penetration.liggghts, driver study
# (derives the -var values, resumes from restart/ after an interruption, writes
# forces.csv last). Outputs in results/{scale}/{case}/penetration/.
# STUDY_CASES, STUDY_CFG, study_smk (path helpers) and MESH_DIR: rules/common.smk.


rule penetration:
    conda:
        "../envs/burrow.yaml"
    input:
        **study_smk.inputs(RESULTS, ENGINE, MESH_DIR, CFG),
        deck="liggghts_inputs/in.penetration.liggghts",
        bed=f"{RESULTS}/sample/bed.restart",
    output:
        **study_smk.outputs(RESULTS, "penetration"),
    log:
        f"{RESULTS}/{{case}}/penetration/penetration.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        stage="penetration",
        cfg=STUDY_CFG,
    threads: RANKS
    script:
        "../study/jobs.py"

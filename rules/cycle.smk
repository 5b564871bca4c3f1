# Stage: the full burrowing cycle with shell contraction (issue 15): from Set 2's
# buried state (the burial's final.restart, reused when it exists), N cycles of
# shell opens / foot probes / foot dilates / shell closes / shell pulled down /
# foot contracts. Deck liggghts_inputs/in.cycle.liggghts (one run per phase),
# driver cycle/driver.py, summary and figure postprocess/cycle.py.
# `snakemake --cores 2 cycle` runs every case. Outputs in results/{scale}/{case}/cycle/.
CYCLE_CFG = dict(STUDY_CFG, cycle=CFG["cycle"])
CYCLE_DIR = f"{RESULTS}/{{case}}/cycle"


rule cycle_run:
    conda:
        "../envs/burrow.yaml"
    input:
        **study_smk.inputs(RESULTS, ENGINE, MESH_DIR),
        cycle_code=sorted(str(p) for p in Path("cycle").glob("*.py")),
        deck="liggghts_inputs/in.cycle.liggghts",
        state=f"{RESULTS}/{{case}}/burial/final.restart",
        penetration=f"{RESULTS}/{{case}}/penetration/stage_report.json",
    output:
        forces=f"{CYCLE_DIR}/forces.csv",
        report=f"{CYCLE_DIR}/stage_report.json",
        shell=f"{CYCLE_DIR}/shell_end.stl",
        foot=f"{CYCLE_DIR}/foot_end.stl",
        restart=f"{CYCLE_DIR}/final.restart",
    log:
        f"{CYCLE_DIR}/cycle.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        cfg=CYCLE_CFG,
    threads: RANKS
    script:
        "../cycle/jobs.py"


rule cycle_summary:
    conda:
        "../envs/burrow.yaml"
    input:
        forces=f"{CYCLE_DIR}/forces.csv",
        report=f"{CYCLE_DIR}/stage_report.json",
        penetration=f"{RESULTS}/{{case}}/penetration/forces.csv",
    output:
        f"{CYCLE_DIR}/cycle_summary.csv",
    log:
        f"{CYCLE_DIR}/cycle_summary.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    script:
        "../postprocess/jobs.py"


rule cycle_figure:
    conda:
        "../envs/burrow.yaml"
    input:
        forces=f"{CYCLE_DIR}/forces.csv",
    output:
        f"{CYCLE_DIR}/cycle.png",
    log:
        f"{CYCLE_DIR}/cycle_figure.log",
    wildcard_constraints:
        case="|".join(STUDY_CASES),
    params:
        labels={c: str((CFG["cases"][c] or {}).get("label", c)) for c in STUDY_CASES},
        dpi=CFG["postprocess"]["dpi"],
    script:
        "../postprocess/jobs.py"


rule cycle:
    input:
        [f"{RESULTS}/{c}/cycle/{f}" for c in STUDY_CASES for f in ("cycle_summary.csv", "cycle.png")],

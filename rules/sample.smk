# Stage: sample. The bed every study run starts from: generation + radius
# expansion, gravity deposition with a tuned friction, friction back, damping
# off, quasi-static equilibrium (sample/prepare.py; decks in liggghts_inputs/).
# `snakemake --cores 2 sample` prepares the `quick` bed; --config scale=medium|paper.

SAMPLE_DIR = f"{RESULTS}/sample"


rule prepare_sample:
    conda:
        "../envs/burrow.yaml"
    input:
        engine=ENGINE,
        decks=[
            "liggghts_inputs/in.sample_expand.liggghts",
            "liggghts_inputs/in.sample_deposit.liggghts",
            "liggghts_inputs/in.sample_equilibrate.liggghts",
        ],
        code=["sample/prepare.py", "sample/plan.py", "sample/measure.py", "sample/report.py",
              "burrow/psd.py"],
    output:
        restart=f"{SAMPLE_DIR}/bed.restart",
        data=f"{SAMPLE_DIR}/bed.data",
        dump=f"{SAMPLE_DIR}/bed.dump",
        contacts=f"{SAMPLE_DIR}/contacts.dump",
        report=f"{SAMPLE_DIR}/sample_report.json",
        psd=f"{SAMPLE_DIR}/psd.png",
    params:
        # only the settings the bed depends on, so that editing another stage's
        # settings does not make the bed (and so the whole study) stale
        cfg={k: CFG[k] for k in ("scale", "engine", "contact", "sample", "cases") if k in CFG},
        # study.symmetry alone of the study's settings: the bed of a half or quarter domain
        symmetry=SYMMETRY,
    log:
        f"{SAMPLE_DIR}/prepare_sample.log",
    threads: RANKS
    script:
        "../sample/jobs.py"


rule sample:
    input:
        rules.prepare_sample.output,

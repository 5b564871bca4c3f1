# Stage: benchmarks. Speed is measured here, never in tests: each script
# prints a table (kept in {results_root}/bench/); benchmarks/jobs.py runs it.


rule bench_engine:
    conda:
        "../envs/burrow.yaml"
    input:
        engine=ENGINE,
        script="benchmarks/bench_engine.py",
        # the decks the script copies and runs: an edit reruns the benchmark
        decks=["benchmarks/in.bench_bed.liggghts", "benchmarks/in.bench_run.liggghts"],
    output:
        f"{ROOT}/bench/engine.md",
    log:
        f"{ROOT}/bench/engine.log",
    script:
        "../benchmarks/jobs.py"


rule bench_dump_reader:
    conda:
        "../envs/burrow.yaml"
    input:
        script="benchmarks/bench_dump_reader.py",
    output:
        f"{ROOT}/bench/dump_reader.md",
    log:
        f"{ROOT}/bench/dump_reader.log",
    script:
        "../benchmarks/jobs.py"


# The study step's cost per grain-step (issue 29): the engine, stock LIGGGHTS and LAMMPS,
# on a settled bed of the scale's grains with its case-1 meshes buried in it
rule bench_study_step:
    conda:
        "../envs/burrow.yaml"
    input:
        engine=ENGINE,
        script="benchmarks/bench_study_step.py",
        decks=["benchmarks/in.bench_study_bed.liggghts", "benchmarks/in.bench_study_step.liggghts",
               "benchmarks/in.bench_study_step.lmp"],
        shell=f"{RESULTS}/meshes/case1_shell.stl",
        foot=f"{RESULTS}/meshes/case1_foot.stl",
    output:
        f"{RESULTS}/bench/study_step.md",
    log:
        f"{RESULTS}/bench/study_step.log",
    params:
        psd_scale=CFG["sample"]["psd_scale_factor"],
    script:
        "../benchmarks/jobs.py"


rule bench:
    input:
        f"{ROOT}/bench/engine.md",
        f"{RESULTS}/bench/study_step.md",
        f"{ROOT}/bench/dump_reader.md",
        f"{ROOT}/bench/pipeline.md",


# The pipeline's own overhead, measured on the latest Snakemake run of the study
# (`python benchmarks/bench_pipeline.py --run` reruns it on 1 core first).
rule bench_pipeline:
    conda:
        "../envs/burrow.yaml"
    input:
        ALL_TARGETS,
        script="benchmarks/bench_pipeline.py",
    output:
        f"{ROOT}/bench/pipeline.md",
    log:
        f"{ROOT}/bench/pipeline.log",
    params:
        scale=SCALE,
    script:
        "../benchmarks/jobs.py"

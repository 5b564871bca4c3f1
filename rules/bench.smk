# Stage: benchmarks. Speed is measured here, never in tests: each script
# prints a table (kept in results/bench/).


rule bench_engine:
    conda:
        "../envs/burrow.yaml"
    input:
        ENGINE,
        script="benchmarks/bench_engine.py",
    output:
        "results/bench/engine.md",
    log:
        "results/bench/engine.log",
    params:
        python=PYTHON,
    shell:
        "{params.python} {input.script} --rounds 5 > {output}.part 2> {log} && mv {output}.part {output}"


rule bench_dump_reader:
    conda:
        "../envs/burrow.yaml"
    input:
        script="benchmarks/bench_dump_reader.py",
    output:
        "results/bench/dump_reader.md",
    log:
        "results/bench/dump_reader.log",
    params:
        python=PYTHON,
    shell:
        "{params.python} {input.script} > {output}.part 2> {log} && mv {output}.part {output}"


rule bench:
    input:
        "results/bench/engine.md",
        "results/bench/dump_reader.md",
        "results/bench/pipeline.md",


# The pipeline's own overhead, measured on the latest Snakemake run of the study
# (`python benchmarks/bench_pipeline.py --run` reruns it on 1 core first).
rule bench_pipeline:
    conda:
        "../envs/burrow.yaml"
    input:
        rules.all.input,
        script="benchmarks/bench_pipeline.py",
    output:
        "results/bench/pipeline.md",
    log:
        "results/bench/pipeline.log",
    params:
        python=PYTHON,
    shell:
        "{params.python} {input.script} > {output}.part 2> {log} && mv {output}.part {output}"

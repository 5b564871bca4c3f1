# Named targets users and scripts rely on: all (the default target, defined in the
# Snakefile from ALL_TARGETS, rules/common.smk), paper; the stage targets live in the stage rule files
# (engine, meshes, sample, calibrate, discrepancy, bench, report).

# The whole study at the paper's scale (343,125 particles: days of CPU time,
# see README). Every rule takes its settings from the scale-resolved CFG, so
# the paper scale is run as the same pipeline with scale=paper.
rule paper:
    conda:
        "../envs/burrow.yaml"
    log:
        f"{ROOT}/paper/pipeline.log",
    threads: workflow.cores
    params:
        snakemake=SNAKEMAKE,
        config=CLI_CONFIG,
    shell:
        "{params.snakemake} --cores {threads} --nolock --config {params.config} scale=paper -- all > {log} 2>&1"

# Named targets users and scripts rely on: all (the default target, defined in the
# Snakefile from ALL_TARGETS, rules/common.smk), paper; the stage targets live in the stage rule files
# (engine, meshes, sample, calibrate, discrepancy, bench, report).

# The whole study at the paper's scale (the refined bed, 45,273 grains: about a day
# on 2 cores as projected in docs/paper/cost.md; the uniform 343,125-grain bed about a
# week). Every rule takes its settings from the scale-resolved CFG, so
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

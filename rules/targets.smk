# Named targets users and scripts rely on: all (the default target, defined in the
# Snakefile from ALL_TARGETS), paper; the stage targets live in the stage rule files
# (engine, meshes, sample, calibrate, discrepancy, bench, report).

# what `all` makes: the study's summary, Figures 4-7 and the VTK files
ALL_TARGETS = [
    f"{RESULTS}/summary.csv",
    f"{RESULTS}/figures/fig4_tip_resistance.png",
    f"{RESULTS}/figures/fig5_opening_uplift.png",
    f"{RESULTS}/figures/fig6_displacement_field.png",
    f"{RESULTS}/figures/fig7_force_chains.png",
    lambda wildcards: rules.vtk.input,  # defined later (postprocess.smk)
]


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

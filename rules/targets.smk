# Named targets users and scripts rely on: all (the default target, defined in the
# Snakefile from ALL_TARGETS, rules/common.smk), paper; the stage targets live in the stage rule files
# (engine, meshes, sample, calibrate, discrepancy, bench, report).

# The whole study at the paper's scale (the refined bed, 45,273 grains: about a day
# on 2 cores as projected in docs/paper/cost.md; the uniform 343,125-grain bed about a
# week). Naming the target sets scale=paper when the workflow loads (the Snakefile), so
# `paper` is `all` at the paper scale: the same rules, checked at load like any other
# run, and `snakemake -n paper` lists every job it runs.
rule paper:
    input:
        ALL_TARGETS,

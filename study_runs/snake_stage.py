"""Snakemake `script:` of the study-run rules (rules/penetration.smk, rules/opening.smk):
run (or resume) one stage of one case with the validated configuration."""
from study_runs import stages

sm = snakemake  # noqa: F821 (injected by Snakemake)
stages.run(sm.params.cfg,
           sm.params.stage, sm.wildcards.case, ranks=sm.threads, log=sm.log[0])

"""Snakemake `script:` of the sweep's stage rules (rules/sweep.smk): one study stage of
one shape, with the study's own driver, in results/{scale}/sweep/{method}/{shape}/{stage}."""
from study_runs import stages

sm = snakemake  # noqa: F821 (injected by Snakemake)
stages.run(sm.params.cfg, sm.params.stage, sm.wildcards.case, ranks=sm.threads, log=sm.log[0],
           results=sm.params.runs, sample_dir=sm.params.sample_dir, mesh_dir=sm.params.mesh_dir)

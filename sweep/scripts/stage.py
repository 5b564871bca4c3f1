"""Snakemake `script:` of the sweep's stage rules (rules/sweep.smk): one study stage of
one shape, with the study's own driver, in results/{scale}/sweep/{method}/{shape}/{stage}."""
from pathlib import Path

from study_runs import stages

sm = snakemake  # noqa: F821 (injected by Snakemake)
# the folders, from the rule's files: {runs}/{shape}/{stage}/forces.csv, the bed's report, the meshes
stages.run(sm.params.cfg, sm.params.stage, sm.wildcards.case, ranks=sm.threads, log=sm.log[0],
           results=Path(sm.output.forces_csv).parents[2], sample_dir=Path(sm.input.report).parent,
           mesh_dir=Path(sm.input.shell).parent)

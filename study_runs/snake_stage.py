"""Snakemake `script:` of the study-run rules (rules/penetration.smk, rules/opening.smk):
run (or resume) one stage of one case with the validated configuration."""
from pathlib import Path

from study_runs import stages

sm = snakemake  # noqa: F821 (injected by Snakemake)
# the folders come from the rule's own paths, so the results root is the rule's
stage_dir = Path(sm.output.forces_csv).parent
# engine.mpi_ranks itself, not the thread count (Snakemake caps that at --cores silently)
stages.run(sm.params.cfg, sm.params.stage, sm.wildcards.case, ranks=sm.params.cfg["engine"]["mpi_ranks"], log=sm.log[0],
           results=stage_dir.parent.parent, mesh_dir=Path(sm.input.shell).parent)

"""Snakemake `script:` of rule cycle_run (rules/cycle.smk): run (or resume) the
burrowing cycle of one case with the validated configuration."""
from pathlib import Path

from burrow_cycle import driver as cycle

sm = snakemake  # noqa: F821 (injected by Snakemake)
# the folders come from the rule's own paths (the results root is the rule's), as the study stages do
rundir = Path(sm.output.forces).parent
cycle.run(sm.params.cfg, sm.wildcards.case, ranks=sm.params.cfg["engine"]["mpi_ranks"], log=sm.log[0],
          results=rundir.parent.parent, mesh_dir=Path(sm.input.shell).parent, rundir=rundir)

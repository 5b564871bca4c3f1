"""Snakemake job of rule cycle_run (rules/cycle.smk): run (or resume) the burrowing
cycle of one case with the validated configuration. The convention and the log:
burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
from pathlib import Path

from burrow import snakejob
from cycle import driver as cycle


def cycle_run(input, output, params, wildcards, log, **_):
    # the folders come from the rule's own paths (the results root is the rule's), as the study stages do
    rundir = Path(output.forces).parent
    cycle.run(params.cfg, wildcards.case, ranks=params.cfg["engine"]["mpi_ranks"], log=log,
              results=rundir.parent.parent, mesh_dir=Path(input.shell).parent, rundir=rundir)


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

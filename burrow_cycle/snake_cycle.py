"""Snakemake `script:` of rule cycle_run (rules/cycle.smk): run (or resume) the
burrowing cycle of one case with the validated configuration."""
from burrow_cycle import driver as cycle

sm = snakemake  # noqa: F821 (injected by Snakemake)
cycle.run(sm.params.cfg, sm.wildcards.case, ranks=sm.threads, log=sm.log[0])

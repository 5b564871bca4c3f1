"""Snakemake job of rule prepare_sample (rules/sample.smk): the bed every study run
starts from (sample/prepare.py). The convention and the log: burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
from pathlib import Path

from burrow import snakejob
from sample.prepare import prepare


def prepare_sample(input, output, params, **_):
    # engine.mpi_ranks itself, not `threads` (Snakemake caps that at --cores silently);
    # the progress lines go to stderr, which is the rule's log (no log_path: each line once)
    cfg = dict(params.cfg, study={"symmetry": params.symmetry})   # the bed's one study setting
    prepare(cfg, Path(output.report).parent, binary=input.engine, ranks=params.cfg["engine"]["mpi_ranks"])


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

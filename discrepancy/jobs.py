"""Snakemake jobs of the missing-effect workflow (rules/discrepancy.smk): one function
per rule, named after it; the convention and the log: burrow/snakejob.py.

Each job is one step of the documented command line, ``python -m discrepancy STEP
...`` (discrepancy/__main__.py), called in-process with the arguments the rule's
files and settings give, so the pipeline and the command line stay one code path.
"""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
import json
from pathlib import Path

from burrow import snakejob


def _cli(argv):
    """``python -m discrepancy *argv``; a failing step raises."""
    from discrepancy.__main__ import main

    rc = main([str(a) for a in argv])
    if rc:
        raise RuntimeError(f"python -m discrepancy {argv[0]} exited with {rc}")


def verify_workers(threads, engine_json):
    """Triaxial tests at a time in a job of ``threads`` cores: each takes engine.mpi_ranks."""
    return max(1, threads // int(json.loads(engine_json)["mpi_ranks"]))


def discrepancy_leap(input, output, params, **_):
    _cli(["leap", "--dir", Path(input[0]).parent, "--out", output[0], "--e0", params.e0,
          "--sigma3", *params.sigma3])


def discrepancy_state(input, output, params, threads, **_):
    _cli(["state", "--measured", input.measured, "--dcfg", params.dcfg, "--engine", params.engine,
          "--workers", verify_workers(threads, params.engine), "--out", output[0]])


def discrepancy_design(input, output, params, wildcards, **_):
    # one triaxial test at a time (--workers 1), each on engine.mpi_ranks ranks
    _cli(["design", "--measured", input.measured, "--group", wildcards.group, "--state", input.state,
          "--dcfg", params.dcfg, "--engine", params.engine, "--workers", 1, "--out", output[0]])


def discrepancy_fit(input, output, params, threads, **_):
    _cli(["fit", "--measured", input.measured, "--runs", *input.runs, "--state", input.state,
          "--dcfg", params.dcfg, "--engine", params.engine, "--workers", verify_workers(threads, params.engine),
          "--out", output.fit, "--added-runs", output.added])


def discrepancy_verify(input, output, params, threads, **_):
    _cli(["verify", "--fit", input.fit, "--state", input.state, "--dcfg", params.dcfg, "--engine", params.engine,
          "--workers", verify_workers(threads, params.engine), "--out", output[0]])


def discrepancy_report(input, output, params, threads, **_):
    _cli(["report", "--measured", input.measured, "--runs", *input.runs, "--fit", input.fit,
          "--verify", input.verify, "--state", input.state, "--dcfg", params.dcfg, "--engine", params.engine,
          "--workers", verify_workers(threads, params.engine), "--out-dir", Path(output.json).parent])


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

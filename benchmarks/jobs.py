"""Snakemake jobs of the benchmark rules (rules/bench.smk): one function per rule,
named after it; the convention and the log: burrow/snakejob.py.

Each job runs its benchmark script's ``main(argv)`` (the same as
``python benchmarks/bench_X.py ARGS``): the table it prints on stdout becomes the
rule's output (written to ``*.part``, renamed when the benchmark succeeded), its
progress and errors on stderr the rule's log.
"""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
import importlib.util
import os
from pathlib import Path

from burrow import snakejob


def run_benchmark(script, argv, output):
    """``python script *argv > output`` (via ``output.part``); a failing benchmark raises."""
    spec = importlib.util.spec_from_file_location(Path(script).stem, script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    part = f"{output}.part"
    with snakejob.redirected(part, fds=(1,), append=False):
        rc = module.main([str(a) for a in argv])
    if rc:
        raise RuntimeError(f"{script} exited with {rc} (its table so far: {part})")
    os.replace(part, output)


def bench_engine(input, output, **_):
    run_benchmark(input.script, ["--rounds", 5, "--engine", input.engine], output[0])


def bench_study_step(input, output, params, **_):
    # the bench bed is 12,000 of the paper's grains; a scale's coarser grains fill the same chamber
    particles = max(500, round(12000 * (25.0 / float(params.psd_scale)) ** 3))
    work = Path(output[0]).parent / "study_step_work"
    run_benchmark(input.script, ["--engine", input.engine, "--meshes", Path(input.shell).parent,
                                 "--psd-scale", params.psd_scale, "--particles", particles, "--work", work],
                  output[0])


def bench_dump_reader(input, output, **_):
    run_benchmark(input.script, [], output[0])


def bench_pipeline(input, output, params, **_):
    run_benchmark(input.script, ["--scale", params.scale, "--results-root", Path(output[0]).parent.parent], output[0])


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

"""How every Python rule runs: the one convention of rules/*.smk.

A rule that runs Python names its stage's entry module as its ``script:``
(``script: "../<package>/jobs.py"``, the package whose code the job runs). That
module has one plain function per rule, named after the rule, and ends with

    if "snakemake" in globals():
        snakejob.main(snakemake, globals())

``main`` calls the function of ``snakemake.rule`` with Snakemake's own names as
keyword arguments, ``input``, ``output``, ``params``, ``wildcards``, ``threads``
and ``log`` (the log's path); a function takes those it uses and ``**_``.

The job's log is the rule's ``log:``: ``main`` points the process's stdout and
stderr at it (file descriptors 1 and 2, as ``> {log} 2>&1`` would, so the
output of the engine, of mpirun and of worker processes lands there too),
writes the traceback of any exception there, and raises it again, so that the
job fails and Snakemake names the log. A function that writes the log itself
(a LIGGGHTS screen log) is given its path and may truncate it; what it prints
afterwards is appended.
"""
from __future__ import annotations

import os
import sys
import time
import traceback
from contextlib import contextmanager
from pathlib import Path

KEYWORDS = ("input", "output", "params", "wildcards", "threads", "log")


@contextmanager
def redirected(path, fds=(1, 2), append=True):
    """Point file descriptors ``fds`` (1 stdout, 2 stderr) at ``path`` (truncated
    first) for the duration, for this process and the ones it starts."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    streams = {1: sys.stdout, 2: sys.stderr}
    for fd in fds:
        streams[fd].flush()
    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | (os.O_APPEND if append else 0)
    target = os.open(path, flags, 0o644)
    saved = {fd: os.dup(fd) for fd in fds}
    # Python's own writes too, whatever sys.stdout/sys.stderr are (pytest replaces them),
    # line by line so that they read in order with the engine's output
    stream = open(os.dup(target), "w", buffering=1, errors="replace")
    saved_streams = {fd: streams[fd] for fd in fds}
    try:
        for fd in fds:
            os.dup2(target, fd)
        if 1 in fds:
            sys.stdout = stream
        if 2 in fds:
            sys.stderr = stream
        yield path
    finally:
        stream.flush()
        sys.stdout = saved_streams.get(1, sys.stdout)
        sys.stderr = saved_streams.get(2, sys.stderr)
        stream.close()
        for fd in fds:
            os.dup2(saved[fd], fd)
            os.close(saved[fd])
        os.close(target)


def call(functions: dict, rule: str, **kwargs):
    """Call the function of ``rule`` in ``functions`` (a jobs module's globals)."""
    fn = functions.get(rule)
    if not callable(fn):
        where = functions.get("__file__", "the jobs module")
        raise LookupError(f"{where} has no function for rule {rule!r}")
    return fn(**kwargs)


def main(smk, functions: dict) -> None:
    """Run the job of rule ``smk.rule`` with stdout, stderr and errors in its log."""
    if not smk.log:
        raise RuntimeError(f"rule {smk.rule} has no log: (every Python rule keeps one)")
    log = str(smk.log[0])
    with redirected(log):
        t0 = time.perf_counter()
        try:
            call(functions, smk.rule, input=smk.input, output=smk.output, params=smk.params,
                 wildcards=smk.wildcards, threads=smk.threads, log=log)
        except BaseException:
            traceback.print_exc()
            raise
        print(f"rule {smk.rule}: done in {time.perf_counter() - t0:.1f} s")

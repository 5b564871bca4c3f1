"""Helpers of the Snakemake scripts in postprocess/scripts (thin: they only unpack the rule)."""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager


@contextmanager
def logged(smk):
    """Send prints and tracebacks of the script to the rule's log file."""
    with open(smk.log[0], "w") as log:
        old = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = log
        t0 = time.perf_counter()
        try:
            yield
            print(f"done in {time.perf_counter() - t0:.1f} s")
        except BaseException:
            import traceback

            traceback.print_exc()
            raise
        finally:
            sys.stdout, sys.stderr = old


def by_case_stage(paths, cases, stages):
    """Regroup a flat, case-major list of paths as {case: {stage: path}}."""
    paths = list(paths)
    if len(paths) != len(cases) * len(stages):
        raise ValueError(f"expected {len(cases) * len(stages)} paths ({len(cases)} cases x {len(stages)} stages), "
                         f"got {len(paths)}")
    it = iter(paths)
    return {c: {s: next(it) for s in stages} for c in cases}

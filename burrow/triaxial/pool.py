"""Many triaxial tests in parallel processes, inputs checked before any runs."""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Iterable, Mapping

from . import settings
from .run import simulate
from .settings import CACHE_ROOT


def _simulate_job(args):
    params, sigma3, preset, seed, cache_root, binary = args
    return simulate(params, sigma3, preset=preset, seed=seed, cache_root=cache_root, binary=binary,
                    return_meta=True)


def simulate_many(jobs: Iterable, max_workers: int = 2, preset: str | Mapping = "quick", seed: int = 1,
                  cache_root: Path | str = CACHE_ROOT, binary=None, return_meta: bool = False) -> list:
    """Run many tests in parallel processes; ``jobs`` = iterable of (params, sigma3_kPa[, seed]).

    Input errors are raised before anything runs. Results come in the order of ``jobs``.
    """
    cfg = settings.load_cfg()
    pre = settings.resolve_preset(preset, cfg)
    todo = []
    for job in jobs:
        params, sigma3 = job[0], job[1]
        s = job[2] if len(job) > 2 else seed
        settings.normalise_params(params, cfg)
        settings.check_inputs(sigma3, pre, cfg)
        todo.append((dict(params or {}), float(sigma3), pre, int(s), str(cache_root), binary))
    if max_workers <= 1 or len(todo) <= 1:
        out = [_simulate_job(a) for a in todo]
    else:
        with ProcessPoolExecutor(max_workers=max_workers) as ex:
            out = list(ex.map(_simulate_job, todo))
    return out if return_meta else [c for c, _ in out]

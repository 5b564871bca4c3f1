"""Fit the contact parameters to measured drained triaxial curves.

For one reading of the paper's stiffness ratio (``ks_over_kn``: kratio = kn/ks
= 1/0.2 = 5; ``kn_over_ks``: kratio = 0.2) the free parameters log10 E*,
friction angle and rolling resistance are fitted by :func:`calibration.optimise.minimise`
(GP + lower confidence bound, batches run in parallel) to the measured tests at
``calibration.measured.sigma3_kPa``; the objective is the mean over the
pressures of :func:`calibration.misfit.misfit`. The paper's Table 1 point is the
first design point, so its misfit is always reported beside the fit.

Command line (used by rules/calibrate.smk)::

    python -m calibration.fit --reading ks_over_kn --preset quick --out fit.json [--threads N]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from burrow import REPO
from burrow import contact
from burrow import measured as burrow_measured
from burrow import triaxial
from burrow.liggghts import atomic_write_text

from . import misfit as mf
from . import optimise

#: Free parameters: (name in the optimiser, simulate() key, transform to the simulate() value)
FREE = {
    "log10_effective_modulus_Pa": ("effective_modulus_Pa", lambda x: 10.0 ** x),
    "friction_deg": ("friction_deg", float),
    "rolling_friction": ("rolling_friction", float),
}


def table1(cfg: dict) -> dict:
    """The paper's Table 1 values as configured in ``contact``."""
    c = cfg["contact"]
    return {
        "effective_modulus_Pa": float(c["effective_modulus_Pa"]),
        "stiffness_ratio": float(c["stiffness_ratio"]),
        "friction_deg": float(c["friction_deg"]),
        "rolling_friction": float(c["rolling_friction"]),
    }


# --------------------------------------------------------------- measured data
def load_targets(cfg: dict) -> dict[float, pd.DataFrame]:
    """Measured TC curves to fit, keyed by nominal confining stress (kPa).

    ``calibration.measured.file`` (a tidy CSV, any laboratory) or the LEAP-2015
    folder (``dir``, default the repository's data/) at void-ratio group ``e0``.
    """
    m = cfg["calibration"]["measured"]
    if m.get("file"):
        # the one reader of measured compression tests (the missing-effect workflow's too)
        df = burrow_measured.read_compression(REPO / m["file"] if not Path(m["file"]).is_absolute() else m["file"])
    else:
        df = burrow_measured.read_leap(m.get("dir"), modes=("TC",), e0=m["e0"])
    out = {}
    for s in m["sigma3_kPa"]:
        tests = df.groupby("test", sort=False)["sigma3_kPa"].first()
        close = tests[(tests - s).abs() <= 0.02 * s]
        if close.empty:
            raise burrow_measured.MeasuredDataError(
                f"calibration.measured.sigma3_kPa: no measured test at {s} kPa "
                f"(available: {', '.join(f'{v:g}' for v in sorted(tests))})"
            )
        name = (close - s).abs().idxmin()
        out[float(s)] = df[df["test"] == name].reset_index(drop=True)
    return out


# ------------------------------------------------------------------ objective
def evaluate(params_list: Sequence[Mapping], targets: Mapping[float, pd.DataFrame], preset,
             seeds: Sequence[int], weights: Mapping, workers: int = 1,
             cache_root: Path | str = triaxial.CACHE_ROOT, binary=None) -> list[dict]:
    """Misfit of each parameter set: per pressure and the mean over pressures."""
    jobs = [(dict(p), s3, seed) for p in params_list for s3 in targets for seed in seeds]
    runs = triaxial.simulate_many(jobs, max_workers=workers, preset=preset, cache_root=cache_root,
                                  binary=binary, return_meta=True)
    out, i = [], 0
    for p in params_list:
        per, metas = {}, []
        for s3, meas in targets.items():
            curves = []
            for _seed in seeds:
                c, meta = runs[i]
                i += 1
                curves.append(c)
                metas.append(meta)
            per[s3] = mf.misfit_parts(mf.mean_curve(curves), meas, weights)
        out.append({
            "params": dict(p),
            "misfit": float(np.mean([v["total"] for v in per.values()])),
            "per_sigma3": {f"{k:g}": v for k, v in per.items()},
            "runs": [m["run_dir"] for m in metas],
            "inertial_number": [m["inertial_number"] for m in metas],
            "void_ratio_consolidated": [m["void_ratio_consolidated"] for m in metas],
            "wall_time_s": [m["wall_time_s"] for m in metas],
        })
    return out


def fit(free_bounds: Mapping[str, Sequence[float]], fixed: Mapping, targets: Mapping[float, pd.DataFrame],
        preset, n_evals: int, batch: int, seeds: Sequence[int] = (1,), weights: Mapping | None = None,
        start: Sequence[Mapping] = (), workers: int = 1, cache_root: Path | str = triaxial.CACHE_ROOT,
        binary=None, seed: int = 0) -> dict:
    """Fit the ``free_bounds`` parameters (names of :data:`FREE`) with the others ``fixed``."""
    names = list(free_bounds)
    unknown = [n for n in names if n not in FREE]
    if unknown:
        raise ValueError(f"cannot fit {unknown} (allowed: {', '.join(FREE)})")
    bounds = [tuple(map(float, free_bounds[n])) for n in names]
    history: list[dict] = []

    def to_params(x) -> dict:
        p = dict(fixed)
        for n, v in zip(names, x):
            key, tf = FREE[n]
            p[key] = tf(float(v))
        return p

    def objective(points):
        ev = evaluate([to_params(x) for x in points], targets, preset, seeds, weights or {}, workers,
                      cache_root, binary)
        history.extend(ev)
        return [e["misfit"] for e in ev]

    start_x = [[s[n] for n in names] for s in start]
    t0 = time.time()
    res = optimise.minimise(objective, bounds, n_evals=n_evals, batch=batch, start=start_x, seed=seed)
    best = min(history, key=lambda e: e["misfit"])
    for h, r in zip(history, res.rounds):
        h["round"] = r
    return {
        "free": names,
        "bounds": {n: list(b) for n, b in zip(names, bounds)},
        "fixed": dict(fixed),
        "best": best,
        "best_x": {n: float(v) for n, v in zip(names, res.x_best)},
        "evaluations": history,
        "rounds": int(max(res.rounds) + 1),
        "wall_time_s": time.time() - t0,
    }


def fit_reading(reading: str, cfg: dict, preset_name: str, workers: int = 1,
                cache_root: Path | str = triaxial.CACHE_ROOT, binary=None) -> dict:
    """Fit E*, friction and rolling resistance for one stiffness-ratio reading."""
    cal = cfg["calibration"]
    pre = triaxial.resolve_preset(preset_name, cfg)
    targets = load_targets(cfg)
    for s3 in targets:  # refuse a dynamic test before anything runs
        triaxial.check_inputs(s3, pre, cfg)
    t1 = table1(cfg)
    kratio = contact.kratio(t1["stiffness_ratio"], reading)
    fixed = {"kratio": kratio, "void_ratio": float(cal["void_ratio"])}
    bounds = cal["bounds"]
    start = {
        "log10_effective_modulus_Pa": math.log10(t1["effective_modulus_Pa"]),
        "friction_deg": t1["friction_deg"],
        "rolling_friction": t1["rolling_friction"],
    }
    # Table 1 first; clip into the search box so it is a legal design point
    start = {k: float(np.clip(v, *bounds[k])) for k, v in start.items()}
    out = fit({k: bounds[k] for k in FREE}, fixed, targets, preset_name,
              n_evals=int(pre["optimiser_evaluations"]), batch=int(pre["optimiser_batch"]),
              seeds=pre["seeds"], weights=cal["weights"], start=[start], workers=workers,
              cache_root=cache_root, binary=binary)
    out["reading"] = reading
    out["kratio"] = kratio
    out["table1_evaluation"] = out["evaluations"][0]
    out["preset"] = pre
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reading", required=True, choices=["ks_over_kn", "kn_over_ks"])
    ap.add_argument("--preset", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cache", default=str(triaxial.CACHE_ROOT))
    a = ap.parse_args(argv)
    cfg = triaxial.load_cfg()
    res = fit_reading(a.reading, cfg, a.preset, workers=a.threads, cache_root=a.cache)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(a.out, json.dumps(res, indent=1, default=float))
    b = res["best"]
    print(f"{a.reading}: best misfit {b['misfit']:.4f} at {b['params']} "
          f"(Table 1: {res['table1_evaluation']['misfit']:.4f}); {len(res['evaluations'])} evaluations")
    return 0


if __name__ == "__main__":
    sys.exit(main())

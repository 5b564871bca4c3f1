"""The posterior of the contact parameters given measured drained triaxial curves.

For one reading of the paper's stiffness ratio (``ks_over_kn``: kratio = kn/ks
= 1/0.2 = 5; ``kn_over_ks``: kratio = 0.2) the free parameters log10 E*, friction
angle and rolling resistance get a posterior (:mod:`calibration.posterior`:
scikit-learn GP surrogate + emcee) from:

- a **design**: ``design_points`` Latin-hypercube points of the box
  ``calibration.bounds``, each run at its own packing seed (101, 102, ...), at every
  confining stress of ``calibration.measured.sigma3_kPa``;
- the **packing noise, measured**: the paper's Table 1 point (clipped into the box)
  at seed 1 and at the preset's ``noise_seeds`` (K = 1 + len(noise_seeds)
  packings); these runs train the surrogate too, and Table 1's misfit is read off
  the seed-1 run;
- the measured curves, reduced to the same windowed features.

Every DEM run is cached by its parameters, stress, preset and seed
(burrow.triaxial), so an interrupted fit resumes where it stopped.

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
from scipy.stats import qmc

from burrow import REPO
from burrow import contact
from burrow import measured as burrow_measured
from burrow import triaxial
from burrow.liggghts import atomic_write_text

from . import misfit as mf
from . import posterior as post_mod

#: Free parameters: name in the posterior -> (simulate() key, transform to the simulate() value)
FREE = {
    "log10_effective_modulus_Pa": ("effective_modulus_Pa", lambda x: 10.0 ** x),
    "friction_deg": ("friction_deg", float),
    "rolling_friction": ("rolling_friction", float),
}
#: packing seed of design point i (0-based): DESIGN_SEED0 + i; Table 1 runs at seed 1 and noise_seeds;
#: the refinement's points at REFINE_SEED0 + i
DESIGN_SEED0 = 101
REFINE_SEED0 = 201


def table1(cfg: dict) -> dict:
    """The paper's Table 1 values as configured in ``contact``."""
    c = cfg["contact"]
    return {
        "effective_modulus_Pa": float(c["effective_modulus_Pa"]),
        "stiffness_ratio": float(c["stiffness_ratio"]),
        "friction_deg": float(c["friction_deg"]),
        "rolling_friction": float(c["rolling_friction"]),
    }


def table1_point(cfg: dict) -> dict:
    """Table 1 in the posterior's coordinates (not clipped)."""
    t1 = table1(cfg)
    return {"log10_effective_modulus_Pa": math.log10(t1["effective_modulus_Pa"]),
            "friction_deg": t1["friction_deg"], "rolling_friction": t1["rolling_friction"]}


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


# ------------------------------------------------------------------ the model
def to_params(names: Sequence[str], x: Sequence[float], fixed: Mapping) -> dict:
    p = dict(fixed)
    for n, v in zip(names, x):
        key, tf = FREE[n]
        p[key] = tf(float(v))
    return p


def run_points(points: Sequence[Sequence[float]], seeds: Sequence[int], names: Sequence[str], fixed: Mapping,
               sigma3s: Sequence[float], preset, workers: int = 1, cache_root=triaxial.CACHE_ROOT,
               binary=None) -> list[dict]:
    """DEM runs of each (point, seed) at every stress: [{s3: curve}], metas (cached)."""
    jobs = [(to_params(names, x, fixed), s3, int(s)) for x, s in zip(points, seeds) for s3 in sigma3s]
    runs = triaxial.simulate_many(jobs, max_workers=workers, preset=preset, cache_root=cache_root,
                                  binary=binary, return_meta=True)
    out, i = [], 0
    for _ in points:
        curves, metas = {}, []
        for s3 in sigma3s:
            c, meta = runs[i]
            i += 1
            curves[float(s3)] = c
            metas.append(meta)
        out.append({"curves": curves, "metas": metas})
    return out


def design(bounds: Sequence[Sequence[float]], n: int, seed: int = 0) -> np.ndarray:
    """n Latin-hypercube points of the box (physical units)."""
    lo = np.array([b[0] for b in bounds], float)
    hi = np.array([b[1] for b in bounds], float)
    if np.any(hi <= lo):
        raise ValueError(f"calibration bounds must have low < high: {list(bounds)}")
    return lo + qmc.LatinHypercube(d=len(lo), seed=seed).random(n) * (hi - lo)


def refine(post, n: int, seed: int = 0) -> np.ndarray:
    """n points where the posterior is: its mode, then posterior samples each farthest (in
    the unit box) from those already chosen (physical units)."""
    u = (post.samples - post.lo) / (post.hi - post.lo)
    rng = np.random.default_rng(seed)
    pool = u[rng.choice(len(u), size=min(2000, len(u)), replace=False)]
    chosen = [(post.mode - post.lo) / (post.hi - post.lo)]
    while len(chosen) < n:
        d = np.min(np.linalg.norm(pool[:, None, :] - np.array(chosen)[None], axis=2), axis=1)
        chosen.append(pool[int(np.argmax(d))])
    return post.lo + np.array(chosen[:n]) * (post.hi - post.lo)


def feature_edges(targets: Mapping[float, pd.DataFrame], preset: Mapping) -> np.ndarray:
    top = min(float(preset["final_axial_strain"]), *(float(t["axial_strain"].max()) for t in targets.values()))
    return post_mod.windows(top)


def calibrate(free_bounds: Mapping[str, Sequence[float]], fixed: Mapping, targets: Mapping[float, pd.DataFrame],
              preset, n_design: int, noise_point: Mapping[str, float], noise_seeds: Sequence[int],
              workers: int = 1, cache_root=triaxial.CACHE_ROOT, binary=None, seed: int = 0,
              weights: Mapping | None = None, sampler: Mapping | None = None, refine_points: int = 0) -> dict:
    """The posterior of ``free_bounds``' parameters (names of :data:`FREE`), the others ``fixed``.

    ``noise_point``: where the packing noise is measured (clipped into the box), at
    ``noise_seeds`` (>= 3 packings). ``refine_points`` > 0: one sequential round, the
    first posterior's mode and posterior samples spread apart (greedy farthest point)
    run by the DEM (seeds REFINE_SEED0, ...), added to the design, and the surrogate and
    posterior made again: the DEM, not the surrogate's extrapolation, then speaks where
    the posterior's mass is. Returns a JSON-able dict (see :func:`fit_reading`).
    """
    names = list(free_bounds)
    unknown = [n for n in names if n not in FREE]
    if unknown:
        raise ValueError(f"cannot fit {unknown} (allowed: {', '.join(FREE)})")
    if len(set(noise_seeds)) < 3:
        raise ValueError(f"the packing noise needs at least 3 packing seeds (got {list(noise_seeds)})")
    pre = triaxial.resolve_preset(preset)
    bounds = [tuple(map(float, free_bounds[n])) for n in names]
    lo, hi = np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds])
    sig = sorted(float(s) for s in targets)
    t0 = time.time()
    xd = design(bounds, n_design, seed)
    dseeds = [DESIGN_SEED0 + i for i in range(n_design)]
    clash = set(dseeds) & set(int(s) for s in noise_seeds)
    if clash:
        raise ValueError(f"noise seeds {sorted(clash)} are design seeds ({DESIGN_SEED0}..)")
    xn = np.clip([noise_point[n] for n in names], lo, hi)
    runs = run_points(list(xd) + [xn] * len(noise_seeds), dseeds + [int(s) for s in noise_seeds], names, fixed,
                      sig, preset, workers, cache_root, binary)
    dem_s = time.time() - t0
    edges = feature_edges(targets, pre)
    block = len(edges) - 1
    y = np.array([post_mod.feature_vector(r["curves"], edges) for r in runs])
    y_obs = post_mod.feature_vector(targets, edges)
    x_all = np.vstack([xd, np.repeat(xn[None], len(noise_seeds), 0)])
    noise_y = y[n_design:]
    seeds_all = dseeds + [int(s) for s in noise_seeds]
    roles = ["design"] * n_design + ["noise"] * len(noise_seeds)
    t1 = time.time()
    sur = post_mod.Surrogate((x_all - lo) / (hi - lo), y, noise_y, block, seed=seed)
    post = post_mod.sample(sur, y_obs, names, lo, hi, seed=seed, **(sampler or {}))
    first = None
    if refine_points > 0:
        first = post.summary()
        xr = refine(post, refine_points, seed)
        rseeds = [REFINE_SEED0 + i for i in range(len(xr))]
        t2 = time.time()
        more = run_points(list(xr), rseeds, names, fixed, sig, preset, workers, cache_root, binary)
        dem_s += time.time() - t2
        runs += more
        y = np.vstack([y, [post_mod.feature_vector(r["curves"], edges) for r in more]])
        x_all = np.vstack([x_all, xr])
        seeds_all += rseeds
        roles += ["refine"] * len(xr)
        sur = post_mod.Surrogate((x_all - lo) / (hi - lo), y, noise_y, block, seed=seed)
        post = post_mod.sample(sur, y_obs, names, lo, hi, seed=seed, **(sampler or {}))
    summ = post.summary()
    pred = post_mod.predictive(post, noise_y, seed=seed + 1)
    # the misfit of every run (calibration.misfit), for the record
    w = weights or {}
    evaluations = []
    for x, s, role, r in zip(x_all, seeds_all, roles, runs):
        per = {f"{s3:g}": mf.misfit_parts(r["curves"][s3], targets[s3], w) for s3 in sig}
        evaluations.append({
            "role": role,
            "x": {n: float(v) for n, v in zip(names, x)}, "seed": int(s),
            "params": to_params(names, x, fixed),
            "misfit": float(np.mean([v["total"] for v in per.values()])), "per_sigma3": per,
            "runs": [m["run_dir"] for m in r["metas"]],
            "inertial_number": [m["inertial_number"] for m in r["metas"]],
            "void_ratio_consolidated": [m["void_ratio_consolidated"] for m in r["metas"]],
            "wall_time_s": [m["wall_time_s"] for m in r["metas"]],
        })
    # goodness of fit: the measured point's Mahalanobis distance from the best surrogate
    # prediction in the packing noise (about k when the model can reproduce the data)
    mode_u = (post.mode - lo) / (hi - lo)
    mu, var = sur.predict(mode_u[None])
    r = post.z_obs - mu[0]
    maha = float(r @ np.linalg.solve(sur.noise_cov + np.diag(var[0]), r))
    rng = np.random.default_rng(seed)
    keep = rng.choice(len(post.samples), size=min(4000, len(post.samples)), replace=False)
    return {
        "free": names,
        "bounds": {n: list(b) for n, b in zip(names, bounds)},
        "fixed": dict(fixed),
        "sigma3_kPa": sig,
        "feature_edges": edges.tolist(),
        "features_measured": y_obs.tolist(),
        "features_runs": y.tolist(),
        "noise_point": {n: float(v) for n, v in zip(names, xn)},
        "noise_seeds": [int(s) for s in noise_seeds],
        "design_seeds": dseeds,
        "posterior": summ,
        "posterior_before_refinement": first,
        "samples": post.samples[keep].tolist(),
        "predictive_features": pred.tolist(),
        "fit_mahalanobis": maha,
        "evaluations": evaluations,
        "dem_wall_time_s": dem_s,
        "posterior_wall_time_s": time.time() - t1,
        "wall_time_s": time.time() - t0,
    }


def fit_reading(reading: str, cfg: dict, preset_name: str, workers: int = 1,
                cache_root: Path | str = triaxial.CACHE_ROOT, binary=None) -> dict:
    """The posterior of E*, friction and rolling resistance for one stiffness-ratio reading."""
    cal = cfg["calibration"]
    pre = triaxial.resolve_preset(preset_name, cfg)
    targets = load_targets(cfg)
    for s3 in targets:  # refuse a dynamic test before anything runs
        triaxial.check_inputs(s3, pre, cfg)
    t1 = table1(cfg)
    kratio = contact.kratio(t1["stiffness_ratio"], reading)
    fixed = {"kratio": kratio, "void_ratio": float(cal["void_ratio"])}
    out = calibrate({k: cal["bounds"][k] for k in FREE}, fixed, targets, preset_name,
                    n_design=int(pre["design_points"]), noise_point=table1_point(cfg),
                    noise_seeds=[1] + [int(s) for s in pre["noise_seeds"]], workers=workers,
                    cache_root=cache_root, binary=binary, weights=cal["weights"],
                    refine_points=int(pre.get("refine_points", 0)))
    out["reading"] = reading
    out["kratio"] = kratio
    # Table 1's own run (seed 1) is the first noise run
    out["table1_evaluation"] = next(e for e in out["evaluations"] if e["role"] == "noise")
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
    p = res["posterior"]
    print(f"{a.reading}: most probable {p['most_probable']}, 90 % {p['credible_90']}; "
          f"{len(res['evaluations'])} DEM points")
    return 0


if __name__ == "__main__":
    sys.exit(main())

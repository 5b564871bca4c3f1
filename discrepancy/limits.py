"""Detection limits: the smallest change of each candidate's parameter that the specimen can see.

The measurement of benchmarks/bench_effect_signatures.py made part of the workflow:
an effect's signature is the RMS difference of its mean curves (over packings) from
the baseline's, per channel (q/sigma3, eps_v) on the workflow's strain grid, and one
packing's noise is the s.d. of a parameter set's curves over its packings (RMS over
the grid and the stresses). The runs: the baseline at the design seed and the noise
seeds (the design's own), and each candidate's design levels at E* x 1 at the design
seed and at ``detection.seeds`` (the design group ``limits``). Nothing depends on the
measured curves but their confining stresses, so the limits are cached per preset,
cell, particles and stresses (``<cache_root>/limits/<key>.json``).

The mean of n packings carries noise too: E[d^2] = s^2 + sd_a^2 / n_a + sd_b^2 / n_b, so
that bias is taken off the squared difference before the signature is compared. The
limit on each side of the baseline's value is where the signature-to-noise ratio, both
channels together in the workflow's gap metric (each over its scale S_q, S_v of the
baseline's mean curves), first reaches ``detection.snr`` (2), linear in
theta (ln theta for log effects) between 0 at the baseline's value and the levels;
beyond the last level it is not bounded (``None``, with the largest ratio reached).

How many grains would halve a limit: the limit scales as the noise, which falls as
N^-a with a measured per cell (NOISE_TABLE: the s.d. of q/sigma3 and eps_v over
packings at 400, 1,200 and 4,000 grains, docs/discrepancy/triaxial_cells_noise.txt),
so N x 2^(1/a), with the signature's slope taken as independent of N (friction's
8 deg: 0.052 at 400 and 0.048 at 4,000 grains in the periodic cell, the same file).
"""
from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from . import features as F
from .design import active_levels, baseline_of, t_of
from .library import EFFECTS

#: measured noise against particle count (the file's columns: cell, particles, set, packings, sd_ratio, sd_ev)
NOISE_TABLE = Path(__file__).with_name("noise_vs_particles.csv")


def _cache_path(dcfg: dict, stresses: list[float]) -> Path | None:
    if not dcfg.get("cache_root"):
        return None
    det = dcfg.get("detection") or {}
    key = {"preset": dcfg["preset"], "cell": dcfg.get("cell", "walled"), "particles": dcfg.get("particles"),
           "stresses": stresses, "baseline": baseline_of(dcfg), "seed": dcfg["seed"],
           "noise_seeds": dcfg["noise_seeds"], "seeds": det.get("seeds", []), "snr": det.get("snr", 2.0),
           "levels": {n: dcfg["effects"][n]["levels"] for n in dcfg["candidates"]},
           "grid": [dcfg["grid_points"], dcfg["smoothing_strain"]], "v": 2}
    h = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    return Path(dcfg["cache_root"]) / "limits" / f"{h}.json"


def _packings(runs: pd.DataFrame, sel, stresses, grid, smooth) -> dict:
    """seed -> {'ratio': vector, 'ev': vector}: each packing's curves at every stress, end to end."""
    out = {}
    for seed, d in runs[sel].groupby("seed"):
        by = {float(s3): g for s3, g in d.groupby("sigma3_kPa")}
        if not all(s3 in by for s3 in stresses):
            continue
        g = [F.to_grid(by[s3], grid, smooth) for s3 in stresses]
        out[int(seed)] = {ch: np.concatenate([x[ch] for x in g]) for ch in ("ratio", "ev")}
    return out


def _stats(packs: dict) -> tuple[dict, dict]:
    arr = {ch: np.array([p[ch] for p in packs.values()]) for ch in ("ratio", "ev")}
    mean = {ch: a.mean(axis=0) for ch, a in arr.items()}
    sd = {ch: (float(np.sqrt(np.mean(a.var(axis=0, ddof=1)))) if len(a) > 1 else None) for ch, a in arr.items()}
    return mean, sd


def _crossing(points: list[tuple[float, float]], target: float) -> float | None:
    """The |dt| where the ratio first reaches ``target``, linear from (0, 0) through ``points``."""
    prev = (0.0, 0.0)
    for d, r in sorted(points):
        if r >= target:
            (d0, r0) = prev
            return d0 + (target - r0) / (r - r0) * (d - d0) if r > r0 else d
        prev = (d, max(r, prev[1]))
    return None


def detection_limits(runs: pd.DataFrame, dcfg: dict) -> dict:
    """Per candidate: the noise, each level's signature, and the limits on either side (cached)."""
    stresses = sorted(float(s) for s in runs["sigma3_kPa"].unique())
    path = _cache_path(dcfg, stresses)
    if path is not None and path.exists():
        return json.loads(path.read_text())
    out = _measure(runs, dcfg, stresses)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        part = path.with_name(path.name + ".part")
        part.write_text(json.dumps(out, indent=1) + "\n")
        part.replace(path)
    return out


def _measure(runs: pd.DataFrame, dcfg: dict, stresses: list[float]) -> dict:
    base = baseline_of(dcfg)
    seed = int(dcfg["seed"])
    det = dcfg.get("detection") or {}
    target = float(det.get("snr", 2.0))
    u0 = runs["u"].abs() < 1e-12
    top = float(runs[u0].groupby(["group", "run"])["axial_strain"].max().min())
    grid = np.linspace(0.0, top, int(dcfg["grid_points"]))
    smooth = float(dcfg["smoothing_strain"])
    bsel = u0 & (((runs["group"] == "baseline") & (runs["seed"] == seed)) | (runs["group"] == "seeds"))
    bpacks = _packings(runs, bsel, stresses, grid, smooth)
    bmean, bsd = _stats(bpacks)
    n_s = len(stresses)
    sq, sv = F.scales({k: {ch: np.array_split(bmean[ch], n_s)[k] for ch in bmean} for k in range(n_s)})
    out = {"stresses": stresses, "particles": dcfg.get("particles"), "cell": dcfg.get("cell", "walled"),
           "snr_target": target, "baseline_packings": len(bpacks), "baseline_noise": bsd,
           "scales": {"ratio": sq, "ev": sv}, "candidates": {}}
    for name in dcfg["candidates"]:
        eff = EFFECTS[name]
        off = eff.theta_off(base)
        levels = []
        for t, theta in active_levels(eff, base, dcfg["effects"][name]["levels"]):
            sel = u0 & (np.isclose(runs["t"], t, atol=1e-9)) & (
                ((runs["group"] == name) & (runs["seed"] == seed)) | (runs["group"] == "limits")) & (
                runs["effect"] == name)
            packs = _packings(runs, sel, stresses, grid, smooth)
            if not packs:
                continue
            mean, sd = _stats(packs)
            row = {"theta": float(theta), "t": float(t), "packings": len(packs), "snr": {}, "signature": {},
                   "noise": {}}
            for ch in ("ratio", "ev"):
                sd_c = sd[ch] if sd[ch] is not None else bsd[ch]
                pooled = math.sqrt((bsd[ch] ** 2 + sd_c ** 2) / 2)
                d2 = float(np.mean((mean[ch] - bmean[ch]) ** 2))
                bias = sd_c ** 2 / len(packs) + bsd[ch] ** 2 / len(bpacks)
                sig = math.sqrt(max(0.0, d2 - bias))
                row["signature"][ch], row["noise"][ch], row["snr"][ch] = sig, pooled, sig / pooled
            # both channels together, in the workflow's gap metric (each over its scale: S_q, S_v of the
            # baseline's mean curves), so a channel the packings hardly move does not divide by ~0
            sig = math.sqrt((row["signature"]["ratio"] ** 2 / sq ** 2 + row["signature"]["ev"] ** 2 / sv ** 2) / 2)
            noise = math.sqrt((row["noise"]["ratio"] ** 2 / sq ** 2 + row["noise"]["ev"] ** 2 / sv ** 2) / 2)
            row["signature"]["gap"], row["noise"]["gap"] = sig, noise
            row["snr"]["gap"] = sig / noise if noise > 0 else float("inf")
            row["channel"] = max(("ratio", "ev"), key=lambda ch: row["snr"][ch])   # the one that shows it best
            row["best_snr"] = row["snr"]["gap"]
            levels.append(row)
        sides = {}
        for side, sign in (("below", -1), ("above", 1)):
            pts = [(abs(r["t"] - t_of(eff, off, off)), r["best_snr"]) for r in levels
                   if sign * (r["theta"] - off) > 0]
            if not pts:
                continue
            d = _crossing(pts, target)
            if d is None:
                sides[side] = {"theta": None, "change": None, "max_snr": max(p[1] for p in pts),
                               "largest_level": off + sign * max(abs(r["theta"] - off) for r in levels
                                                                 if sign * (r["theta"] - off) > 0)}
                continue
            theta = off * math.exp(sign * d) if eff.log else off + sign * d
            theta = min(max(theta, eff.physical[0]), eff.physical[1])
            sides[side] = {"theta": float(theta), "change": float(theta - off), "max_snr": max(p[1] for p in pts)}
        out["candidates"][name] = {"parameter": eff.parameter, "theta_off": float(off), "levels": levels,
                                   "packings_per_level": sorted({r["packings"] for r in levels}), **sides}
    return out


def noise_exponents(cell: str, table: Path = NOISE_TABLE) -> dict:
    """The measured exponent a of noise ~ N^-a per channel, in the given cell (least squares in log-log
    over every parameter set of the table); None when the table has fewer than two sizes there."""
    df = pd.read_csv(table, comment="#")
    df = df[df["cell"] == cell]
    if df["particles"].nunique() < 2:
        return {}
    x = np.log(df["particles"].to_numpy(float))
    out = {"cell": cell, "particles": sorted(int(v) for v in df["particles"].unique()), "source": str(table.name)}
    for ch in ("ratio", "ev"):
        # one intercept per parameter set, one slope
        sets = sorted(df["set"].unique())
        A = np.column_stack([x] + [(df["set"] == s).to_numpy(float) for s in sets])
        coef, *_ = np.linalg.lstsq(A, np.log(df[f"sd_{ch}"].to_numpy(float)), rcond=None)
        out[ch] = float(-coef[0])
    return out


def grains_to_halve(limits: dict, particles: int, cell: str) -> dict:
    """Per candidate: the particle count that would halve its limit (noise ~ N^-a, a measured)."""
    ex = noise_exponents(cell)
    out = {}
    for name, c in limits.get("candidates", {}).items():
        ch = next((r["channel"] for r in c["levels"]), "ratio")
        a = ex.get(ch)
        # a limit the design's levels never reach has nothing to halve
        found = any((c.get(k) or {}).get("theta") is not None for k in ("below", "above"))
        out[name] = {"channel": ch, "exponent": a,
                     "particles": None if not (a and found) else int(round(particles * 2 ** (1 / a)))}
    return out


def main(argv=None) -> int:
    """``python -m discrepancy.limits --sigma3 100 300 [--particles N] [--cell C] [--workers 2]``: the
    detection limits at those stresses (the design's runs at E* x 1 and the ``limits`` group; cached)."""
    import argparse

    from burrow import REPO, config

    from .design import design, run_group
    from .model import DemModel, particles_of

    ap = argparse.ArgumentParser(prog="python -m discrepancy.limits")
    ap.add_argument("--sigma3", type=float, nargs="+", required=True)
    ap.add_argument("--particles", type=int, default=None)
    ap.add_argument("--cell", default=None)
    ap.add_argument("--seeds", type=int, nargs="*", default=None, help="detection.seeds (default: configured)")
    ap.add_argument("--cache", default=None, help="the DEM run cache (default: discrepancy.cache_root)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None, help="write the limits here too")
    a = ap.parse_args(argv)
    d = config.load()["discrepancy"]
    d["cache_root"] = a.cache or d["cache_root"] or str(REPO / "results" / "discrepancy" / "cache")
    if a.particles:
        d["particles"] = a.particles
    if a.cell:
        d["cell"] = a.cell
    if a.seeds is not None:
        d["detection"] = dict(d["detection"], seeds=a.seeds)
    groups = design(d, a.sigma3)
    jobs = [j for name, g in groups.items() if name in ("baseline", "seeds", "limits", *d["candidates"])
            for j in g if abs(j["u"]) < 1e-12]
    runs = run_group(jobs, DemModel.from_config(d), a.workers)
    lim = detection_limits(runs, d)
    n, cell = particles_of(d), d.get("cell", "walled")
    halve = grains_to_halve(lim, n, cell)
    print(f"{n} grains, {cell} cell, sigma3 {a.sigma3} kPa; baseline packings {lim['baseline_packings']}, "
          f"target {lim['snr_target']:g} x one packing's noise")
    for name, c in lim["candidates"].items():
        sides = {k: (c[k]["theta"] if c[k]["theta"] is not None else f"beyond {c[k]['largest_level']:.4g} "
                     f"({c[k]['max_snr']:.2f} x)") for k in ("below", "above") if k in c}
        print(f"- {name} ({c['parameter']}, baseline {c['theta_off']:g}): {sides}; levels "
              + ", ".join(f"{r['theta']:.4g}: {r['best_snr']:.2f} x" for r in c["levels"])
              + f"; halved at {halve[name]['particles']} grains (a {halve[name]['exponent']:.2f})")
    if a.json:
        Path(a.json).write_text(json.dumps({"limits": lim, "grains_to_halve": halve}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

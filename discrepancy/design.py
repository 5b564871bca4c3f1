"""The fixed design of the missing-effect workflow: the DEM runs of the baseline, the candidates and the seeds."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from .library import EFFECTS, FREE, baseline_params, design_levels
from .model import CURVE_COLUMNS, DemModel


def baseline_of(dcfg):
    return baseline_params(dcfg["baseline"])


def is_factorial(dcfg: dict, name: str) -> bool:
    """Is the candidate run at every E* level (else: at E* x 1, its change added)?"""
    return dcfg["design"] == "factorial" or name in dcfg.get("factorial_candidates", ())


def design(dcfg: dict, sigma3s) -> dict[str, list[dict]]:
    """All DEM jobs of the fixed design, by group: baseline, each candidate, seeds."""
    base = baseline_of(dcfg)
    s3s = sorted(set(float(s) for s in sigma3s))
    seed = int(dcfg["seed"])
    u_levels = np.log(np.asarray(dcfg["free_levels"], float))
    groups: dict[str, list[dict]] = {"baseline": []}

    def point(group, effect, u, t, theta):
        p = dict(base)
        p[FREE] = base[FREE] * math.exp(u)
        if effect is not None:
            p = EFFECTS[effect].params(p, theta)
        return [{"group": group, "effect": effect or "", "u": float(u), "t": float(t), "theta": float(theta),
                 "seed": seed, "sigma3_kPa": s3, "params": p} for s3 in s3s]

    for u in u_levels:
        groups["baseline"] += point("baseline", None, u, 0.0, 0.0)
    for name in dcfg["candidates"]:
        eff = EFFECTS[name]
        off = eff.theta_off(base)
        jobs = []
        for theta in design_levels(eff, base, dcfg["effects"][name]["levels"]):
            if abs(theta - off) < 1e-12:
                continue  # = the baseline's runs
            t = math.log(theta / off) if eff.log else theta
            for u in (u_levels if is_factorial(dcfg, name) else [0.0]):
                jobs += point(name, name, u, t, theta)
        groups[name] = jobs
    for pname in dcfg.get("pair_factorial", []):
        a, b = pname.split("+")
        jobs = []
        for ta, tha in active_levels(EFFECTS[a], base, dcfg["effects"][a]["levels"]):
            for tb, thb in active_levels(EFFECTS[b], base, dcfg["effects"][b]["levels"]):
                # a cross point: both effects on, at E* x 1 (group names the second effect's level)
                p = EFFECTS[b].params(EFFECTS[a].params(dict(base), tha), thb)
                jobs += [{"group": cross_group(pname, tb), "effect": pname, "u": 0.0, "t": float(ta),
                          "theta": float(tha), "seed": seed, "sigma3_kPa": s3, "params": p} for s3 in s3s]
        groups[pname] = jobs
    if 0.0 not in [round(float(u), 12) for u in u_levels]:
        raise ValueError("discrepancy.free_levels must include 1 (the configured E*)")
    seeds = []
    for s in dcfg["noise_seeds"]:
        for j in point("seeds", None, 0.0, 0.0, 0.0):
            j["seed"] = int(s)
            seeds.append(j)
    groups["seeds"] = seeds
    if (dcfg.get("detection") or {}).get("seeds"):
        # each candidate's levels at more packings: its detection limit (discrepancy.limits)
        groups["limits"] = [dict(j, group="limits", seed=int(s)) for name in dcfg["candidates"]
                            for j in groups[name] if abs(j["u"]) < 1e-12 for s in dcfg["detection"]["seeds"]]
    return groups


def t_of(eff, off: float, theta: float) -> float:
    """The fit coordinate of theta (ln(theta/off) for log effects), rounded as the design keys are."""
    return round(math.log(theta / off), 12) if eff.log else round(float(theta), 12)


def theta_of(eff, off: float, t: float) -> float:
    """theta of the fit coordinate t (the inverse of :func:`t_of`)."""
    return off * math.exp(t) if eff.log else t


def active_levels(eff, base: dict, levels) -> list[tuple[float, float]]:
    """(t, theta) of an effect's design levels other than its off level."""
    off = eff.theta_off(base)
    return [(t_of(eff, off, th), float(th)) for th in design_levels(eff, base, levels) if abs(th - off) >= 1e-12]


def cross_group(pname: str, tb: float) -> str:
    return f"{pname}|{tb:.12g}"


def runs_table(jobs: list[dict], curves: list[pd.DataFrame]) -> pd.DataFrame:
    """One long table of the runs of a group (curve rows + the design coordinates)."""
    parts = []
    for k, (j, c) in enumerate(zip(jobs, curves)):
        d = pd.DataFrame({col: c[col].to_numpy(float) for col in CURVE_COLUMNS})
        for key in ("group", "effect", "u", "t", "theta", "seed", "sigma3_kPa"):
            d[key] = j[key]
        d["run"] = k
        d["params"] = json.dumps(j["params"], sort_keys=True)
        parts.append(d)
    return pd.concat(parts, ignore_index=True)


def run_group(jobs, model: DemModel, workers: int) -> pd.DataFrame:
    return runs_table(jobs, model.run_many(jobs, workers))


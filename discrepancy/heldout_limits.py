"""The held-out set of issue 32: effects below and above their detection limits, two nulls, a pair,
and a case outside 100-300 kPa, at values, packings and stresses that no test and no earlier
held-out case uses.

    python -m discrepancy.heldout_limits --out results/discrepancy/heldout_limits [--cases NAME ...]
                                         [--workers 2] [--cache DIR] [--cell periodic]

Each case is made by the triaxial model (make_synthetic.write_case: the effect at its value, E*
off its configured value, its own packing, white measurement noise) at its own stresses, and the
workflow runs on it with the configured settings, escalation included. Scoring (issue 32),
against the detection limits of the first rung (the run's own specimen):

- above its limit (the truth at least as far from the baseline's value as the limit on its side):
  right only when its effect is named, its parameter within 15 % and its gap ends within 1.2 x
  the floor (on the rung the workflow ends on);
- below it: right when named right, or `cannot tell` with the truth inside the listed ranges;
- a null: right only as `none`; a pair: right when the pair is named.

``table.csv`` and ``table.md`` in OUT, one row per case (resumed: cases already done are kept).
The truth is read only here, after the workflow has run.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import pandas as pd

from burrow.triaxial.settings import CELL_DECKS

from . import make_synthetic as MS
from .heldout import _inside_range, _row, run_table

#: effect, its theta, E* multiplier, packing seed (41-52: no test or earlier case uses them), stresses
CASES = {
    "friction_22": {"effect": "friction", "theta": 22.0, "E_mult": 1.1, "packing_seed": 41, "sigma3": (120, 220)},
    "friction_12": {"effect": "friction", "theta": 12.0, "E_mult": 0.85, "packing_seed": 42, "sigma3": (180, 280)},
    "rolling_0.03": {"effect": "rolling_resistance", "theta": 0.03, "E_mult": 0.9, "packing_seed": 43,
                     "sigma3": (120, 220)},
    "rolling_0.25": {"effect": "rolling_resistance", "theta": 0.25, "E_mult": 1.2, "packing_seed": 44,
                     "sigma3": (180, 280)},
    "packing_0.80": {"effect": "packing", "theta": 0.80, "E_mult": 1.05, "packing_seed": 45, "sigma3": (120, 220)},
    "cohesion_0.20": {"effect": "cohesion", "theta": 0.20, "E_mult": 0.95, "packing_seed": 46, "sigma3": (180, 280)},
    "stiffness_14": {"effect": "stiffness", "theta": 14.0, "E_mult": 1.15, "packing_seed": 47, "sigma3": (120, 220)},
    "damping_0.25": {"effect": "damping", "theta": 0.25, "E_mult": 0.75, "packing_seed": 48, "sigma3": (180, 280)},
    "null_0.8": {"effect": None, "theta": None, "E_mult": 0.8, "packing_seed": 49, "sigma3": (120, 220)},
    "null_1.4": {"effect": None, "theta": None, "E_mult": 1.4, "packing_seed": 50, "sigma3": (180, 280)},
    "rolling_0.40+packing_0.82": {"effect": "rolling_resistance+packing", "theta": [0.40, 0.82], "E_mult": 0.9,
                                  "packing_seed": 51, "sigma3": (130, 230)},
    # outside 100-300 kPa
    "rolling_0.20_high": {"effect": "rolling_resistance", "theta": 0.20, "E_mult": 1.0, "packing_seed": 52,
                          "sigma3": (400, 600)},
}


def first_rung(rep: dict, out: Path) -> dict:
    """The report of the run's own specimen (rungs/<N>/ when the workflow escalated)."""
    rungs = rep.get("rungs") or []
    if len(rungs) > 1:
        p = out / "rungs" / str(rungs[0]["particles"]) / "report.json"
        if p.exists():
            return json.loads(p.read_text())
    return rep


def score(rep: dict, first: dict, truth: dict) -> dict:
    """Above or below the limit, and right or not, by the issue's rules."""
    effect = truth["hidden_effect"]
    if effect == "none":
        return {"side": "null", "right": rep["verdict"] == "none"}
    if "+" in effect:
        return {"side": "pair", "right": rep["verdict"] == effect}
    par, theta = next(iter(truth["parameters"].items()))
    lim = (first.get("detection_limits") or {}).get("candidates", {}).get(effect, {})
    off = lim.get("theta_off")
    side = lim.get("below" if off is not None and theta < off else "above")
    above = bool(side and side.get("theta") is not None and abs(theta - off) >= abs(side["theta"] - off))
    named_right = rep["verdict"] == effect
    if above:
        got = (rep.get("parameters") or {}).get(par)
        ok = (named_right and got is not None and abs(got / theta - 1) <= 0.15
              and rep["gap_after"] <= 1.2 * rep["noise"]["floor"])
        return {"side": "above", "limit": side["theta"], "right": bool(ok)}
    inside = any(p["candidate"] == effect and _inside_range(p["range"], theta) for p in rep.get("in_play", []))
    return {"side": "below", "limit": None if not side else side.get("theta"),
            "right": bool(named_right or (rep["verdict"] == "cannot tell" and inside))}


def run_case(name: str, dcfg: dict, out: Path, model, workers: int) -> dict:
    from . import workflow as W

    t0 = time.time()
    case = CASES[name]
    csv = MS.write_case(name, case, dcfg, out / "data", model=model, sigma3s=tuple(float(s) for s in case["sigma3"]),
                        workers=workers, noise_key=500 + list(CASES).index(name))
    truth = json.loads(csv.with_name(csv.stem + ".truth.json").read_text())
    rep = W.run_all(csv, dcfg, out / name, model=model, workers=workers)
    first = first_rung(rep, out / name)
    row = _row(name, rep, truth, time.time() - t0)
    row.update(score(rep, first, truth), verdict=rep["verdict"], sigma3=json.dumps(list(case["sigma3"])),
               rungs=json.dumps([(r["particles"], r["verdict"]) for r in rep.get("rungs", [])]),
               in_play=json.dumps([p["candidate"] for p in rep.get("in_play", [])]),
               stopped=(rep.get("escalation") or {}).get("stopped"))
    return row


def markdown(table: pd.DataFrame) -> str:
    L = ["| case | truth | stresses (kPa) | side of the limit (limit) | rungs: verdict | verdict | parameter found "
         "(truth) | gap before -> after | floor | right |", "|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        th = (f"{r['theta_found']:.3g} ({r['theta_truth']:.3g})" if pd.notna(r.get("theta_found")) else "")
        lim = "" if pd.isna(r.get("limit")) else f" ({r['limit']:.3g})"
        L.append(f"| {r['case']} | {r['truth']} | {r['sigma3']} | {r['side']}{lim} | {r['rungs']} | {r['verdict']} | "
                 f"{th} | {r['gap_before']:.3f} -> {r['gap_after']:.3f} | {r['noise_floor']:.3f} | "
                 f"{'yes' if r['right'] in (True, 'True') else 'no'} |")
    right = table["right"].astype(str).eq("True")
    nulls = table[table["truth"] == "none"]
    L.append(f"\nRight: {int(right.sum())} of {len(table)}; nulls named: "
             f"{int((nulls['verdict'] != 'none').sum())} of {len(nulls)}.")
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    from burrow import config
    from . import workflow as W

    ap = argparse.ArgumentParser(prog="python -m discrepancy.heldout_limits")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cache", default=None, help="DEM run cache (default: discrepancy.cache_root, or OUT/../cache)")
    ap.add_argument("--cell", choices=sorted(CELL_DECKS), default=None)
    a = ap.parse_args(argv)
    dcfg = config.load()["discrepancy"]
    dcfg["cell"] = a.cell or dcfg["cell"]
    out = Path(a.out)
    dcfg["cache_root"] = a.cache or dcfg["cache_root"] or str(out.parent / "cache")
    model = W.DemModel.from_config(dcfg)
    run_table(out, a.cases, lambda name: run_case(name, dcfg, out, model, a.workers), markdown)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

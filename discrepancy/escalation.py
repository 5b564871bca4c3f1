"""The three verdicts (an effect named, `none`, `cannot tell`) and the escalation to larger specimens.

- ``<effect>``: the verdict names it (discrepancy.verdict).
- ``none``: nothing is named and every single candidate is excluded beyond its detection
  limit: its consistent range (discrepancy.ranges) holds no value of its parameter as far
  from the baseline's as the limit (discrepancy.limits) on either side; on a side where the
  design's levels never reach the limit, a range that runs to the design box's edge is not
  excluded.
- ``cannot tell``: nothing is named, but the data fit at least one candidate at a value
  beyond its detection limit: those candidates, with their consistent ranges, are listed.

Escalation (``discrepancy.escalate``): on `cannot tell`, the candidates still in play and the
baseline are run again on the next larger specimen of ``discrepancy.ladder`` (the whole
workflow at that particle count, in ``rungs/<N>/``), and it decides again, until a verdict
other than `cannot tell`, the end of the ladder, or ``discrepancy.budget_min`` (the next rung
is not started when the time spent plus its estimate, the last rung's wall time x the ratio of
particles x the ratio of DEM jobs, would exceed it).
"""
from __future__ import annotations

import copy
import time

from .report import format_range

CANNOT = "cannot tell"


def _side_open(rng: dict, lim: dict | None, side: str, off: float) -> dict | None:
    """The consistent values on one side that lie beyond the limit (None: excluded there)."""
    if lim is None:
        return None
    if lim["theta"] is None:
        # the design's levels never reach the limit: not excluded if the range runs to the box's edge
        reaches = rng["open_low"] if side == "below" else rng["open_high"]
        return {"beyond": "the design's levels", "max_snr": lim["max_snr"]} if reaches else None
    if side == "below" and rng["low"] <= lim["theta"] + 1e-12:
        return {"beyond": lim["theta"]}
    if side == "above" and rng["high"] >= lim["theta"] - 1e-12:
        return {"beyond": lim["theta"]}
    return None


def decide(rep: dict) -> dict:
    """The verdict of a report (discrepancy.verdict's, with ``detection_limits``): the three kinds."""
    named = rep["named_effect"]
    lim = (rep.get("detection_limits") or {}).get("candidates", {})
    cr = rep.get("consistent_ranges") or {}
    in_play = []
    for name, c in cr.items():
        if name == "baseline" or name not in lim:
            continue
        par = c["parameter"]
        rng = c[par]
        sides = {s: _side_open(rng, lim[name].get(s), s, lim[name]["theta_off"]) for s in ("below", "above")}
        sides = {s: v for s, v in sides.items() if v is not None}
        if sides:
            in_play.append({"candidate": name, "parameter": par, "range": rng, "range_text": format_range(rng),
                            "beyond_limit": sides, "effective_modulus_Pa": c["effective_modulus_Pa"]})
    if named != "none":
        in_play = []   # the verdict names an effect: nothing is left in play
        kind = named
        line = f"Verdict: `{named}` named (" + ", ".join(f"{k} = {v:.4g}" for k, v in rep["parameters"].items()) + ")"
    elif in_play:
        kind = CANNOT
        line = ("Verdict: cannot tell: the data fit the baseline and, beyond its detection limit, "
                + "; ".join(f"`{p['candidate']}` ({p['parameter']} {p['range_text']})" for p in in_play))
    else:
        kind = "none"
        line = "Verdict: none: every candidate is excluded beyond its detection limit"
    return {"verdict": kind, "verdict_line": line, "in_play": in_play}


def ladder_above(dcfg: dict, particles: int) -> list[int]:
    return [int(n) for n in sorted(dcfg.get("ladder") or []) if int(n) > int(particles)]


def escalate(rep: dict, run_rung, dcfg: dict, particles: int, t0: float, jobs_of) -> dict:
    """Rerun the candidates still in play on larger specimens until decided (see the module).

    ``run_rung(dcfg_rung, particles) -> report`` runs the whole workflow at a rung;
    ``jobs_of(dcfg) -> int`` counts its DEM jobs (for the budget's estimate). Returns the
    report of the last rung run, with ``rungs`` (every rung's verdict and gaps) and
    ``escalation`` (why it stopped).
    """
    rungs = [_rung_row(rep, particles, time.time() - t0)]
    last_wall, last_jobs, last_n = rungs[0]["wall_s"], jobs_of(dcfg), particles
    why = "decided" if rep["verdict"] != CANNOT else "not escalated (discrepancy.escalate false)"
    final = rep
    if rep["verdict"] == CANNOT and dcfg.get("escalate", True):
        why = "the ladder ends"
        for n in ladder_above(dcfg, particles):
            d = copy.deepcopy(dcfg)
            d["candidates"] = [p["candidate"] for p in final["in_play"]]
            d["particles"] = n
            d["pair_factorial"] = []
            jobs = jobs_of(d)
            spent = time.time() - t0
            est = last_wall * (n / last_n) * (jobs / max(last_jobs, 1))
            budget = 60.0 * float(dcfg.get("budget_min", 45))
            if spent + est > budget:
                why = (f"budget: {spent / 60:.1f} min spent, the {n}-grain rung estimated at {est / 60:.1f} min, "
                       f"discrepancy.budget_min {budget / 60:g}")
                break
            t1 = time.time()
            final = run_rung(d, n)
            last_wall, last_jobs, last_n = time.time() - t1, jobs, n
            rungs.append(_rung_row(final, n, last_wall))
            if final["verdict"] != CANNOT:
                why = "decided"
                break
    out = dict(final)
    out["rungs"] = rungs
    out["escalation"] = {"enabled": bool(dcfg.get("escalate", True)), "stopped": why,
                         "ladder": [int(v) for v in dcfg.get("ladder") or []],
                         "budget_min": dcfg.get("budget_min"), "wall_s": time.time() - t0}
    return out


def _rung_row(rep: dict, particles: int, wall: float) -> dict:
    return {"particles": int(particles), "verdict": rep["verdict"], "named_effect": rep["named_effect"],
            "candidates": [c["name"] for c in rep.get("ranking", []) if "+" not in c["name"]],
            "in_play": [p["candidate"] for p in rep.get("in_play", [])],
            "gap_before": rep["gap_before"], "gap_after": rep["gap_after"], "floor": rep["noise"]["floor"],
            "best_candidate": rep["best_candidate"], "best_candidate_gap_dem": rep["best_candidate_gap_dem"],
            "wall_s": float(wall)}

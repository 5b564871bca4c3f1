"""The verdict of the missing-effect workflow: the named effect (or none), with the DEM gaps and features."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from . import features as F
from .fits import bic
from .model import curve_of
from .problem import Problem
from .ranges import consistent_ranges


def design_seed_runs(verify: pd.DataFrame, seed: int) -> pd.DataFrame:
    """The verification runs on the design seed (the curves shown; tables of old runs
    without a seed column hold only those)."""
    return verify if "seed" not in verify else verify[verify["seed"].astype(int) == int(seed)]


def _dem_draws(verify: pd.DataFrame) -> dict:
    """effect -> {seed: {sigma3: curve}} of the verification runs."""
    if "seed" not in verify:
        verify = verify.assign(seed=0)
    out: dict = {}
    for (name, seed), d in verify.groupby(["effect", "seed"], sort=False):
        out.setdefault(name, {})[int(seed)] = {float(s3): g for s3, g in d.groupby("sigma3_kPa")}
    return out


def _evaluate(prob: Problem, tests: dict, draws: dict, meas_feat: pd.DataFrame, seed: int,
              judge_seeds: list[int]) -> dict:
    """Gap, channel gaps and features of one DEM parameter set against the measured curves.

    Channels and features are those of the design seed's run (the curves shown);
    ``gap`` is the RMS over the ``judge_seeds`` runs present (``gap_by_seed``
    has each, ``gap_design_seed`` the design seed's), or the design seed's gap
    when there are none.
    """
    by_s3 = draws[seed] if seed in draws else next(iter(draws.values()))
    grids = prob.sim_grids(by_s3)
    feats = F.feature_table({n: curve_of(by_s3[tests[n]], tests[n]) for n in prob.names}, prob.top, prob.smooth)
    own = prob.grid_gap(grids)
    by_seed = {s: prob.grid_gap(prob.sim_grids(draws[s]))
               for s in judge_seeds if s in draws}
    # this parameter set's own packing noise: its fresh packings against the design seed's
    # curves, as the floor's seed gap is the baseline's noise seeds against its design seed
    spread = [prob.grid_gap(prob.sim_grids(draws[s]), grids) for s in judge_seeds
              if s in draws and seed in draws]
    return {"gap": float(np.sqrt(np.mean(np.square(list(by_seed.values()))))) if by_seed else own,
            "gap_design_seed": own, "gap_by_seed": by_seed,
            "seed_gap": float(np.sqrt(np.mean(np.square(spread)))) if spread else None,
            "channels": prob.channel_gaps(grids),
            "feature_gaps": F.feature_gaps(feats, meas_feat),
            "features": feats.reset_index().to_dict(orient="records")}


def _none_reasons(before: dict, best: dict, best_eval: dict, explained: float, fitres: dict,
                  dem_score: dict, dcfg: dict) -> list[str]:
    """Why the verdict is `none` (empty: the best candidate is named)."""
    nz = fitres["noise"]
    null = float(nz.get("null_explained_rms_by", {}).get(best["name"], nz.get("null_explained_rms", 0.0)))
    reasons = []
    if explained <= dcfg["none_factor"] * null:
        reasons.append(f"the gap {best['name']} explains by DEM, {explained:.4f}, is within "
                       f"{dcfg['none_factor']} x the {null:.4f} (RMS) that it explains on the "
                       "noise seeds' own curves, where nothing is missing")
    floor = float(nz["floor"])
    if explained <= floor:
        # as for a pair's second effect: another packing alone moves the gap by about the floor,
        # so an effect that explains less may be fitting the data's packing
        reasons.append(f"the gap {best['name']} explains by DEM, {explained:.4f}, is within the noise floor "
                       f"{floor:.4f} (the gap another packing alone makes)")
    if fitres["candidates"][0]["score"] >= fitres["baseline"]["score"] or \
            dem_score[best["name"]] >= dem_score["baseline"]:
        reasons.append(f"no candidate lowers the {fitres['criterion']} of the baseline")
    if best_eval["gap"] >= before["gap"]:
        reasons.append(f"the DEM run of the best candidate ({best['name']}) does not shrink the gap "
                       f"({best_eval['gap']:.4f} >= {before['gap']:.4f})")
    return reasons


def _pair_reasons(order: list[dict], evals: dict, dem_score: dict, fitres: dict, dcfg: dict) -> list[str]:
    """Why the best pair (when it leads by DEM) is not named (empty: it is, or a single effect leads).

    A pair is named only when its DEM run beats the best single effect's by the
    BIC (the third parameter pays ln n) and the gap its second effect explains
    beyond the single one, sqrt(gap_single^2 - gap_pair^2), is more than
    none_factor x what a second effect explains where only the single one is
    present, and more than the noise floor.
    """
    if not order or order[0].get("kind") != "pair" or order[0]["name"] not in evals:
        return []
    pair = order[0]
    single = next((c for c in order if c.get("kind", "single") == "single" and c["name"] in evals), None)
    if single is None:
        return []
    reasons = []
    if dem_score[pair["name"]] >= dem_score[single["name"]]:
        reasons.append(f"the pair {pair['name']} does not lower the DEM {fitres['criterion']} of "
                       f"{single['name']} alone")
    g1, g2 = evals[single["name"]]["gap"], evals[pair["name"]]["gap"]
    extra = math.sqrt(max(0.0, g1 ** 2 - g2 ** 2))
    ref = fitres["noise"].get("pair_null") or {}
    if ref.get("pair") == pair["name"] and ref.get("single") == single["name"]:
        null = float(ref["extra_rms"])
        where = f"on {single['name']}'s own curves at the noise seeds' packings (where it alone is present)"
    else:
        null = float(fitres["noise"].get("null_extra_rms_by", {}).get(pair["name"], 0.0))
        where = "on the noise seeds' own curves"
    if extra <= dcfg["none_factor"] * null:
        reasons.append(f"what the pair {pair['name']} explains beyond {single['name']} alone by DEM, "
                       f"{extra:.4f}, is within {dcfg['none_factor']} x the {null:.4f} (RMS) that the second "
                       f"effect explains {where}")
    floor = float(fitres["noise"]["floor"])
    if extra <= floor:
        # another packing alone moves the gap by about the floor: a second parameter that explains
        # less than that beyond the first may be fitting the data's packing, not an effect
        reasons.append(f"what the pair {pair['name']} explains beyond {single['name']} alone by DEM, "
                       f"{extra:.4f}, is within the noise floor {floor:.4f} (the gap another packing "
                       "alone makes)")
    return reasons


def _verdict_note(named: str, before: dict, after: dict, best: dict, best_eval: dict, floor: float,
                  within_noise: bool) -> str:
    small = before["gap"] - best_eval["gap"] <= floor
    if named != "none" and not small:
        return f"{named} explains the gap: {before['gap']:.4f} -> {after['gap']:.4f}"
    if named != "none":
        return (f"{named} explains the gap best, but it shrinks it by {before['gap'] - after['gap']:.4f} only, "
                f"less than the noise floor {floor:.4f} (another packing could move the gap as much): the gap "
                f"({before['gap']:.4f}, {before['gap'] / floor:.1f} x the floor) remains, and no single effect "
                "of the library closes it")
    if within_noise:
        return "nothing is missing: the baseline's gap is within the noise"
    return (f"the gap ({before['gap']:.4f}, {before['gap'] / floor:.1f} x the noise floor) is real, but no "
            f"single effect of the library explains it; the best, {best['name']}, brings it to "
            f"{best_eval['gap']:.4f} (DEM)")


def _ranking(order: list[dict], verified: dict, dem_score: dict, evals: dict) -> list[dict]:
    keys = ("name", "gap", "score", "n_params", "parameters", "cv_gap", "delta_score_vs_baseline", "at_bound")
    return [{k: c[k] for k in keys}
            | {"at_physical_bound": c.get("at_physical_bound", False),
               "gap_dem": verified.get(c["name"]),
               "gap_dem_design_seed": evals[c["name"]]["gap_design_seed"] if c["name"] in evals else None,
               "score_dem": dem_score.get(c["name"]) if c["name"] in evals else None}
            for c in order]


def verdict(measured: pd.DataFrame, tests: dict, runs: pd.DataFrame, fitres: dict,
            verify: pd.DataFrame, dcfg: dict) -> dict:
    """The named effect (or none), with the DEM gaps and features before and after."""
    prob = Problem(measured, tests, runs, dcfg)
    draws = _dem_draws(verify)
    seed, judge = int(dcfg["seed"]), [int(s) for s in dcfg.get("verify_seeds", [])]
    meas_feat = F.feature_table(prob.meas_curves, prob.top, prob.smooth)
    before = _evaluate(prob, tests, draws["baseline"], meas_feat, seed, judge)
    n = int(fitres["n_residuals"])
    # the surrogate preselects; among the candidates run by DEM the DEM BIC decides, on the
    # verify seeds' packings: the fits picked their points on the design seed's runs
    evals = {c["name"]: _evaluate(prob, tests, draws[c["name"]], meas_feat, seed, judge)
             for c in fitres["candidates"] if c["name"] in draws}
    k_of = {c["name"]: int(c["n_params"]) for c in fitres["candidates"]}
    dem_score = {name: bic(n * e["gap"] ** 2, n, k_of[name]) for name, e in evals.items()}
    dem_score["baseline"] = bic(n * before["gap"] ** 2, n, 1)
    order = sorted(fitres["candidates"], key=lambda c: (c["name"] not in evals,
                                                        dem_score.get(c["name"], c["score"])))
    pair_reasons = _pair_reasons(order, evals, dem_score, fitres, dcfg)
    if pair_reasons:
        # the pair is not named: the best single effect competes alone
        i = next(i for i, c in enumerate(order) if c.get("kind", "single") == "single")
        order = [order[i]] + order[:i] + order[i + 1:]
    best, runner = order[0], (order[1] if len(order) > 1 else None)
    best_eval = evals[best["name"]]
    floor = fitres["noise"]["floor"]
    explained = math.sqrt(max(0.0, before["gap"] ** 2 - best_eval["gap"] ** 2))
    reasons = _none_reasons(before, best, best_eval, explained, fitres, dem_score, dcfg)
    named = "none" if reasons else best["name"]
    within_noise = before["gap"] <= dcfg["none_factor"] * floor
    after = before if named == "none" else best_eval
    fixed = [f for f in F.FEATURES
             if named != "none" and after["feature_gaps"][f] < 0.5 * before["feature_gaps"][f]]
    remaining = [f for f in F.FEATURES if after["feature_gaps"][f] > dcfg["feature_tolerance"]]
    verified = {"baseline": before["gap"], **{k: e["gap"] for k, e in evals.items()}}

    def margin(a, b):
        if a["name"] in evals and b["name"] in evals:
            return dem_score[b["name"]] - dem_score[a["name"]]
        return b["score"] - a["score"]

    rep = {
        "named_effect": named,
        "parameters": {} if named == "none" else best["parameters"],
        "gap_before": before["gap"],
        "gap_after": after["gap"],
        "gap_reduction": 1.0 - after["gap"] / before["gap"] if before["gap"] > 0 else 0.0,
        "design_seed": seed,
        "verify_seeds": [s for s in judge if s in draws["baseline"]],
        "gap_before_design_seed": before["gap_design_seed"],
        "gap_after_design_seed": after["gap_design_seed"],
        "gaps_by_seed": {k: e["gap_by_seed"] for k, e in {"baseline": before, **evals}.items()},
        "none_reasons": reasons,
        "pair_reasons": pair_reasons,
        "named_effects": [] if named == "none" else list(best.get("effects", [best["name"]])),
        "verdict_note": _verdict_note(named, before, after, best, best_eval, floor, within_noise),
        "gap_within_noise": within_noise,
        "explained_gap": explained,
        "null_explained_rms": fitres["noise"].get("null_explained_rms_by", {}).get(
            best["name"], fitres["noise"].get("null_explained_rms")),
        "improvement_within_noise": bool(before["gap"] - best_eval["gap"] <= floor),
        "best_candidate": best["name"],
        "best_candidate_parameters": best["parameters"],
        "best_candidate_gap_dem": best_eval["gap"],
        "baseline_score_dem": dem_score["baseline"],
        "runner_up": None if runner is None else {
            "name": runner["name"], "score": runner["score"], "gap": runner["gap"],
            "gap_dem": verified.get(runner["name"]),
            "margin": margin(best, runner)},
        "criterion": fitres["criterion"],
        "criterion_note": fitres["criterion_note"],
        "noise": fitres["noise"],
        "design": fitres.get("design"),
        "baseline": {"parameters": fitres["baseline"]["parameters"], "gap": fitres["baseline"]["gap"],
                     "score": fitres["baseline"]["score"], "cv_gap": fitres["baseline"]["cv_gap"],
                     "at_bound": fitres["baseline"]["at_bound"]},
        "ranking": _ranking(order, verified, dem_score, evals),
        "consistent_ranges": _consistent_all(fitres, {"baseline": before, **evals}),
        "features_measured": meas_feat.reset_index().to_dict(orient="records"),
        "features_before": before["features"],
        "features_after": after["features"],
        "feature_gaps_before": before["feature_gaps"],
        "feature_gaps_after": after["feature_gaps"],
        "channel_gaps_before": before["channels"],
        "channel_gaps_after": after["channels"],
        "features_fixed": fixed,
        "features_remaining": remaining,
        "feature_tolerance": dcfg["feature_tolerance"],
        "none_factor": dcfg["none_factor"],
        "tests": tests,
        "sigma3_spread": measured.attrs.get("sigma3_spread", {}),
        "grid_top_strain": prob.top,
    }
    # the three verdicts: named, none (every candidate excluded beyond its detection limit), cannot tell
    from .escalation import decide
    from .limits import detection_limits, grains_to_halve
    from .model import particles_of

    rep["detection_limits"] = detection_limits(runs, dcfg)
    rep["particles"], rep["cell"] = particles_of(dcfg), dcfg.get("cell", "walled")
    rep["grains_to_halve_limit"] = grains_to_halve(rep["detection_limits"], rep["particles"], rep["cell"])
    rep.update(decide(rep))
    return rep


def _consistent_all(fitres: dict, evals: dict) -> dict:
    """What the data cannot exclude, per single effect and for the baseline's E*.

    The floor of each is the larger of the baseline's (its noise seeds) and, for a
    parameter set run by DEM on the fresh packings, its own: rolling resistance, for
    one, makes a specimen's curves vary more from packing to packing than the
    baseline's do.
    """
    nz = fitres["noise"]
    meas = float(nz["measurement"]["gap"])
    out = {}
    for c in [fitres["baseline"], *fitres["candidates"]]:
        if "gap_grid" not in c:
            continue
        own = (evals.get(c["name"]) or {}).get("seed_gap")
        own_floor = None if own is None else math.hypot(own, meas)
        floor = max(float(nz["floor"]), own_floor or 0.0)
        out[c["name"]] = {**consistent_ranges(c["gap_grid"], floor), "own_floor": own_floor,
                          "baseline_floor": float(nz["floor"])}
    return out

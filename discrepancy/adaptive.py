"""The adaptive design of the missing-effect workflow: more levels where a fit sits on a bound, defect
corrections, and the pair's null reference."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from .design import baseline_of, design, is_factorial, runs_table
from .fits import fit, pair_candidate, single_candidate
from .library import EFFECTS, design_levels
from .model import DemModel
from .problem import Problem
from .ranges import gap_grid
from .surrogate import PairSurrogate


def _next_level(levels: np.ndarray, side: int, log: bool) -> float:
    """One more level beyond the box's end on ``side``, one end interval away."""
    v = np.sort(np.asarray(levels, float))
    if side > 0:
        a, b = v[-2], v[-1]
    else:
        a, b = v[1], v[0]
    return float(b * b / a) if log else float(2 * b - a)


def extend_design(fitres: dict, dcfg: dict) -> dict | None:
    """The design with one more level where a leading fit sits on a non-physical bound.

    The leading fits are the baseline and the ``adaptive_top`` best candidates
    (surrogate BIC). E* has no physical bound in reach; an effect's levels are
    extended up to ``Effect.physical``. The best candidate is also run at every
    E* level (as ``design: factorial`` would), so its fit no longer assumes that
    its change of the curves is the same at every E*. Once it is, and its fit
    is inside the box, levels are added at its fitted E* and theta (a
    refinement around the fit). Returns the extended configuration, or None
    when nothing is left to add.
    """
    d = json.loads(json.dumps(dcfg))
    base = baseline_of(dcfg)
    changed = []
    singles = [c for c in fitres["candidates"] if c.get("kind", "single") == "single"]
    lead = singles[0]["name"]
    refine = is_factorial(d, lead) and singles[0]["bound_side"] == {"u": 0, "t": 0}
    if not is_factorial(d, lead):
        # the leader's interaction with E* is resolved: its levels at every E* level
        d["factorial_candidates"] = list(d.get("factorial_candidates", [])) + [lead]
        changed.append(f"{lead} at every E* level")
    pairs = [c for c in fitres["candidates"] if c.get("kind") == "pair" and not c.get("degenerate")]
    # the best singles and the best pair (pairs alone would crowd the singles out of the top)
    top = singles[: int(dcfg["adaptive_top"])] + pairs[:1]
    leaders = [fitres["baseline"]] + top
    sides_u = {c["bound_side"]["u"] for c in leaders} - {0}
    for side in sorted(sides_u):
        new = math.exp(_next_level(np.log(d["free_levels"]), side, log=False))
        d["free_levels"] = sorted(d["free_levels"] + [new])
        changed.append(f"E* x {new:.4g}")
    extended = set()
    for c in top:
        # a pair's two parameters sit on the boxes of its two effects' own designs
        for name, key in zip(c.get("effects", [c["name"]]), ("t", "t2")):
            side = c["bound_side"][key]
            if side == 0 or (name, side) in extended:
                continue
            extended.add((name, side))
            eff = EFFECTS[name]
            off = eff.theta_off(base)
            thetas = design_levels(eff, base, d["effects"][name]["levels"])
            theta = _next_level(thetas, side, log=eff.log)
            lo, hi = eff.physical
            theta = min(max(theta, lo), hi)
            if (side > 0 and theta <= thetas.max()) or (side < 0 and theta >= thetas.min()):
                continue  # the box already reaches the physical bound
            level = _config_level(eff, off, theta)
            d["effects"][name]["levels"] = list(d["effects"][name]["levels"]) + [float(level)]
            changed.append(f"{name} {eff.parameter} = {theta:.4g}")
    if pairs and pairs[0]["score"] < singles[0]["score"] and pairs[0]["name"] not in d.get("pair_factorial", []):
        # the leading pair beats every single effect through its additive surrogate: its two
        # effects' interaction is run on the cross grid of their levels (at E* x 1)
        d["pair_factorial"] = list(d.get("pair_factorial", [])) + [pairs[0]["name"]]
        changed.append(f"{pairs[0]['name']} on the cross grid of its levels")
    if refine:
        changed += _refine_at_fit(d, singles[0], base)
    if not changed:
        return None
    d["_extended"] = changed
    return d


def _far_from(levels, v, frac=0.2) -> bool:
    """Is v farther than ``frac`` of its interval from every level (worth a new level)?"""
    lv = np.sort(np.asarray(levels, float))
    i = int(np.clip(np.searchsorted(lv, v), 1, len(lv) - 1))
    width = lv[i] - lv[i - 1]
    return bool(np.min(np.abs(lv - v)) > frac * width)


def _refine_at_fit(d: dict, lead: dict, base: dict) -> list[str]:
    """Levels at the leader's fitted E* and theta, so that the quadratic through
    the three levels around the fit is short there (the box stays as it is)."""
    changed = []
    u_levels = np.log(d["free_levels"])
    if _far_from(u_levels, lead["u"]):
        d["free_levels"] = sorted(d["free_levels"] + [math.exp(lead["u"])])
        changed.append(f"E* x {math.exp(lead['u']):.4g} (at the fit)")
    eff = EFFECTS[lead["name"]]
    off = eff.theta_off(base)
    thetas = design_levels(eff, base, d["effects"][lead["name"]]["levels"])
    t_levels = np.log(thetas / off) if eff.log else thetas
    t = math.log(lead["theta"] / off) if eff.log else lead["theta"]
    if _far_from(t_levels, t):
        theta = lead["theta"]
        level = _config_level(eff, off, theta)
        d["effects"][lead["name"]]["levels"] = list(d["effects"][lead["name"]]["levels"]) + [float(level)]
        changed.append(f"{lead['name']} {eff.parameter} = {theta:.4g} (at the fit)")
    return changed


def _config_level(eff, off: float, theta: float) -> float:
    """theta as the configuration writes its levels (library.design_levels reads them back)."""
    return theta / off if eff.log else (theta - off if off != 0.0 else theta)


def _run_key(j) -> tuple:
    return (j["group"], round(float(j["u"]), 12), round(float(j["t"]), 12), int(j["seed"]), float(j["sigma3_kPa"]))


def fit_adaptive(measured: pd.DataFrame, tests: dict, runs: pd.DataFrame, dcfg: dict,
                 model: DemModel | None = None, workers: int = 1) -> tuple[dict, pd.DataFrame]:
    """:func:`fit`, then up to ``adaptive_rounds`` rounds that extend the design where
    a leading fit sits on a non-physical bound and fit again.

    Returns the last fit (with ``design``: the levels used and what each round
    added) and the table of the runs the rounds added (empty if none).
    """
    d = dcfg
    done = {_run_key(r) for r in runs.drop_duplicates(["group", "u", "t", "seed", "sigma3_kPa"])
            .to_dict(orient="records")}
    added, rounds = [], []
    res = fit(measured, tests, runs, d)
    for k in range(int(dcfg["adaptive_rounds"]) if model is not None else 0):
        nxt = extend_design(res, d)
        if nxt is None:
            break
        jobs = [j for g in design(dict(nxt, detection=None), tests.values()).values() for j in g if _run_key(j) not in done]
        if jobs:
            t = runs_table(jobs, model.run_many(jobs, workers))
            t["run"] += 100000 * (k + 1)  # (group, run) stays unique across rounds
            added.append(t)
            done |= {_run_key(j) for j in jobs}
        rounds.append({"round": k + 1, "added": nxt.pop("_extended"), "dem_runs": len(jobs)})
        d = nxt
        res = fit(measured, tests, pd.concat([runs, *added], ignore_index=True), d)
    corrections = []
    if model is not None and int(dcfg["corrections"]) > 0:
        res, corr_runs, corrections = _correct(measured, tests, pd.concat([runs, *added], ignore_index=True),
                                                    d, res, model, workers)
        added += corr_runs
    if model is not None:
        res, null_runs = _pair_null(measured, tests, pd.concat([runs, *added], ignore_index=True), d, res,
                                    model, workers)
        added += null_runs
    _add_gap_grids(res, Problem(measured, tests, pd.concat([runs, *added], ignore_index=True), d), baseline_of(d))
    res.pop("_surrogates", None)
    res.pop("_baseline_surrogate", None)
    res["design"] = {"free_levels": d["free_levels"], "factorial_candidates": d.get("factorial_candidates", []),
                     "effect_levels": {n: d["effects"][n]["levels"] for n in d["candidates"]},
                     "pair_factorial": d.get("pair_factorial", []),
                     "rounds": rounds, "corrections": corrections}
    extra = pd.concat(added, ignore_index=True) if added else runs.iloc[:0].copy()
    return res, extra


def _add_gap_grids(res: dict, prob: Problem, base: dict) -> None:
    """Every single effect's gap over its box, and E*'s alone for the baseline (``gap_grid``),
    from the last fit's surrogates: the verdict reads what the data cannot exclude from them."""
    res["baseline"]["gap_grid"] = gap_grid(res["_baseline_surrogate"], prob, base)
    for c in res["candidates"]:
        if c["kind"] == "single":
            c["gap_grid"] = gap_grid(res["_surrogates"][c["name"]], prob, base, c["name"])


def _leader(res: dict, kind: str):
    return next(iter(_leaders(res, kind, 1)), None)


def _leaders(res: dict, kind: str, k: int) -> list[dict]:
    """The k best candidates of a kind (single or pair), by the current score."""
    return [c for c in res["candidates"] if c.get("kind") == kind and not c.get("degenerate")][:k]


def _point(c: dict) -> list[float]:
    """A candidate's fit coordinates: (u, t) or (u, ta, tb)."""
    return [float(c["u"]), *np.atleast_1d(c["t"]).astype(float).tolist()]


def _correct(measured, tests, runs, dcfg, res, model, workers):
    """Defect corrections of the single effects and the pair that the verification
    runs (the best single effect, the runner-up with ``verify_runner_up``, the best
    pair): run each by DEM at its fit, add the difference from its surrogate to
    it, fit again (``corrections`` DEM runs each at most, or until the fit stops
    moving); each is then the run point with the smallest DEM gap.

    The surrogates are interpolations (and, for a pair, a sum of two effects'
    changes); the runs at the fits show how far off they are there, and the next
    fit sees it. Every contender gets the same number of runs, so none wins on a
    better-refined fit alone (a runner-up left uncorrected keeps a surrogate
    fit that its DEM run can miss by a factor of two). A 400-particle specimen's
    curves are not smooth in its parameters, so the fits need not converge: of
    the points run, the best by DEM is kept (every one of them is a DEM run; the
    best of several draws on one packing flatters it, which is why the
    verification judges it on fresh packings). The contenders go in step: a
    round's runs of all of them are one batch (more runs than workers keep both
    workers busy), and one fit after it moves them all; a candidate's fit
    depends only on its own corrections, so each moves as it would alone.
    Returns the fit, the runs (tables) and one record per correction.
    """
    seed = int(dcfg["seed"])
    base = baseline_of(dcfg)
    offsets, tables, log = {}, [], []
    s3s = sorted(set(float(v) for v in tests.values()))
    kinds = {}
    for kind, k in (("single", 2 if dcfg["verify_runner_up"] else 1), ("pair", 1)):
        for c in _leaders(res, kind, k):
            kinds[c["name"]] = kind
    mine = {name: [] for name in kinds}
    live = list(kinds)
    prob = Problem(measured, tests, runs, dcfg)
    fresh = True  # res is the fit of these runs and corrections
    for k in range(int(dcfg["corrections"])):
        cands = {}
        for name in live:
            cand = next((c for c in res["candidates"] if c["name"] == name), None)
            if cand is not None and not (kinds[name] == "pair" and cand.get("degenerate")):
                cands[name] = cand
        if not cands:
            break
        jobs = [{"group": f"correction:{name}:{k + 1}", "effect": name, "u": cand["u"], "t": 0.0,
                 "theta": cand["theta"], "seed": seed, "sigma3_kPa": s3, "params": cand["model_params"]}
                for name, cand in cands.items() for s3 in s3s]
        t = runs_table(jobs, model.run_many(jobs, workers))
        t["run"] += 900000 + 1000 * k
        prob_old = prob
        runs = pd.concat([runs, t], ignore_index=True)
        tables.append(t)
        prob = Problem(measured, tests, runs, dcfg)
        fresh = False
        if len(prob.grid) != len(prob_old.grid) or not np.allclose(prob.grid, prob_old.grid):
            break  # a shorter run changed the comparison grid: the old surrogates no longer apply
        for name, cand in cands.items():
            group = f"correction:{name}:{k + 1}"
            mine_t = t[t["group"] == group]
            sur = res["_surrogates"][name]
            z = _point(cand)
            dem = prob.vector({float(s): g for s, g in mine_t.groupby("sigma3_kPa")})
            uncorrected = sur.additive(*z) if isinstance(sur, PairSurrogate) else sur.interpolated(*z)
            offsets.setdefault(name, []).append((z, dem - uncorrected))
            rec = {"candidate": name, "pair": name if kinds[name] == "pair" else None, "correction": k + 1,
                   "group": group, "point": z, "parameters": cand["parameters"],
                   "surrogate_gap": cand["gap"], "dem_gap": prob.gap_of(dem)}
            log.append(rec)
            mine[name].append(rec)
        if k + 1 == int(dcfg["corrections"]):
            break
        new = fit(measured, tests, runs, dcfg, corrections=offsets, noise=res["noise"])
        live = []
        for name, cand in cands.items():
            moved = next((c for c in new["candidates"] if c["name"] == name), None)
            if moved is None:
                continue
            widths = [hi - lo for lo, hi in res["_surrogates"][name].bounds]
            step = max(abs(a - b) / w for a, b, w in zip(_point(moved), _point(cand), widths) if w > 0)
            mine[name][-1]["next_parameters"] = moved["parameters"]
            if step >= 0.02:
                live.append(name)
        res, fresh = new, True
    if any(mine.values()):
        if not fresh:
            res = fit(measured, tests, runs, dcfg, corrections=offsets, noise=res["noise"])
        n = int(res["n_residuals"])
        kept_all = {}
        for name, recs in mine.items():
            if not recs:
                continue
            best = min(recs, key=lambda r: r["dem_gap"])
            best["kept"] = True
            old = next(c for c in res["candidates"] if c["name"] == name)
            sur = res["_surrogates"][name]
            if kinds[name] == "pair":
                a, b = name.split("+")
                kept = pair_candidate(name, a, b, sur, prob, base, n, old["cv_gap"], at=best["point"])
            else:
                kept = single_candidate(name, sur, prob, base, n, old["cv_gap"], at=best["point"])
            kept["kept_correction"] = best["correction"]
            kept["delta_score_vs_baseline"] = kept["score"] - res["baseline"]["score"]
            kept_all[name] = kept
        res["candidates"] = sorted([kept_all.get(c["name"], c) for c in res["candidates"]],
                                   key=lambda c: c["score"])
    return res, tables, log


def _pair_null(measured, tests, runs, dcfg, res, model, workers):
    """What a second effect explains where only the first is present.

    When the best pair beats the best single effect by the surrogate BIC, the
    single effect is run at its fit at the noise seeds' packings: data in which
    that effect alone is present, with the packing noise it has there (a strong
    effect's curves scatter more between packings than the baseline's). The
    single effect and the pair (both without the data's corrections) are fitted
    to each; sqrt(gap_single^2 - gap_pair^2) is what the second effect explains
    there, and its RMS (``noise.pair_null``) is the reference that the pair's
    second effect must exceed ``none_factor`` times.
    """
    single, pair = _leader(res, "single"), _leader(res, "pair")
    if single is None or pair is None or pair["score"] >= single["score"]:
        return res, []
    group = f"null:{single['name']}"
    jobs = [{"group": group, "effect": single["name"], "u": single["u"], "t": 0.0, "theta": single["theta"],
             "seed": int(s), "sigma3_kPa": float(s3), "params": single["model_params"]}
            for s in dcfg["noise_seeds"] for s3 in sorted(set(float(v) for v in tests.values()))]
    t = runs_table(jobs, model.run_many(jobs, workers))
    t["run"] += 800000
    prob = Problem(measured, tests, runs, dcfg)
    if not np.allclose(Problem(measured, tests, pd.concat([runs, t], ignore_index=True), dcfg).grid, prob.grid):
        return res, [t]  # a shorter run changed the grid: no reference (the seeds' one applies)
    n = len(prob.target)
    sur1 = res["_surrogates"][single["name"]].uncorrected()
    sur2 = res["_surrogates"][pair["name"]].uncorrected()
    extra = []
    for seed, g in t.groupby("seed", sort=False):
        target = prob.vector({float(s3): d for s3, d in g.groupby("sigma3_kPa")})
        g1 = math.sqrt(sur1.fit(target, prob.weights)[-1] / n)
        g2 = math.sqrt(sur2.fit(target, prob.weights)[-1] / n)
        extra.append(math.sqrt(max(0.0, g1 ** 2 - g2 ** 2)))
    res["noise"] = {**res["noise"], "pair_null": {
        "single": single["name"], "pair": pair["name"], "seeds": [int(v) for v in dcfg["noise_seeds"]],
        "extra": extra, "extra_rms": float(np.sqrt(np.mean(np.square(extra))))}}
    return res, [t]

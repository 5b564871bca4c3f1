"""The fits of the missing-effect workflow: the baseline, each candidate and the pairs through their surrogates."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pandas as pd

from . import features as F
from .design import baseline_of, cross_group, is_factorial, t_of, theta_of
from .library import EFFECTS, FREE, design_levels
from .problem import Problem, point_curves
from .surrogate import GridSurrogate, PairSurrogate


def bic(rss: float, n: int, k: int) -> float:
    return float(n * math.log(max(rss, 1e-300) / n) + k * math.log(n))


def pair_name(a: str, b: str) -> str:
    """The name of two effects together (the order of the configured candidates)."""
    return f"{a}+{b}"


def single_candidate(name, sur, prob, base, n, cv, at=None) -> dict:
    """The fit of one effect through its surrogate (or the effect at the point ``at`` = (u, t))."""
    eff = EFFECTS[name]
    off = eff.theta_off(base)
    if at is None:
        u, t, rss = sur.fit(prob.target, prob.weights)
    else:
        u, t = map(float, at)
        r = (sur(u, t) - prob.target) * prob.weights
        rss = float(r @ r)
    theta = theta_of(eff, off, t)
    fitted = {**base, FREE: base[FREE] * math.exp(u)}
    return {
        "name": name, "kind": "single", "effects": [name], "n_params": 2, "u": u, "t": t, "theta": theta,
        "gap": float(math.sqrt(rss / n)), "score": bic(rss, n, 2), "cv_gap": cv,
        "parameters": {FREE: fitted[FREE], **eff.report(fitted, theta)},
        "model_params": eff.params(fitted, theta),
        "at_bound": _at_bound(u, sur.bounds[0]) or _at_bound(t, sur.bounds[1]),
        "at_physical_bound": _at_physical_bound(eff, theta),
        "bound_side": {"u": _bound_side(u, sur.bounds[0]), "t": _bound_side(t, sur.bounds[1])},
        "corrected": len(sur.corrections),
        "note": eff.note,
    }


def pair_candidate(name, a, b, psur, prob, base, n, cv, at=None) -> dict:
    """The fit of two effects together through their additive surrogate (or the pair at
    the point ``at`` = (u, ta, tb))."""
    if at is None:
        u, ta, tb, rss = psur.fit(prob.target, prob.weights)
    else:
        u, ta, tb = map(float, at)
        r = (psur(u, ta, tb) - prob.target) * prob.weights
        rss = float(r @ r)
    ea, eb = EFFECTS[a], EFFECTS[b]
    tha, thb = theta_of(ea, ea.theta_off(base), ta), theta_of(eb, eb.theta_off(base), tb)
    fitted = {**base, FREE: base[FREE] * math.exp(u)}
    (ub, ab, bb) = psur.bounds
    return {
        "name": name, "kind": "pair", "effects": [a, b], "n_params": 3, "u": u, "theta": tha,
        "thetas": {a: tha, b: thb}, "t": [ta, tb],
        "gap": float(math.sqrt(rss / n)), "score": bic(rss, n, 3), "cv_gap": cv,
        "parameters": {FREE: fitted[FREE], **ea.report(fitted, tha), **eb.report(fitted, thb)},
        "model_params": eb.params(ea.params(fitted, tha), thb),
        "at_bound": _at_bound(u, ub) or _at_bound(ta, ab) or _at_bound(tb, bb),
        "at_physical_bound": _at_physical_bound(ea, tha) or _at_physical_bound(eb, thb),
        "bound_side": {"u": _bound_side(u, ub), "t": _bound_side(ta, ab), "t2": _bound_side(tb, bb)},
        "corrected": len(psur.corrections),
        # a pair whose second effect sits at its off value is only the single effect
        "degenerate": any(abs(t - t0) <= 0.01 * (hi - lo)
                          for t, t0, (lo, hi) in ((ta, psur.ta_off, ab), (tb, psur.tb_off, bb))),
        "note": f"{a} and {b} together; their changes of the curves are added (the DEM runs "
                "at the fit correct the sum for their interaction)",
    }


def fit(measured: pd.DataFrame, tests: dict, runs: pd.DataFrame, dcfg: dict,
        corrections: dict | None = None, noise: dict | None = None) -> dict:
    """Fit the baseline, every candidate and the pairs of the best ones through their designs; rank them.

    ``corrections`` (pair name -> [(point, residual vector)]) are the defect
    corrections of :func:`discrepancy.adaptive._correct`: DEM runs of the candidate minus its surrogate.
    ``noise``: the noise block of an earlier fit of the same design and seeds (the
    corrections leave it unchanged: it is taken as it is, not fitted again).
    """
    prob = Problem(measured, tests, runs, dcfg)
    base = baseline_of(dcfg)
    seed = int(dcfg["seed"])
    pts = point_curves(runs)
    u_levels = np.round(np.log(np.asarray(dcfg["free_levels"], float)), 12)
    base_rows = np.array([prob.vector(pts[("baseline", u, 0.0, seed)]) for u in u_levels])
    n = len(prob.target)

    def cv_gap(sur, fix_t=None):
        if len(prob.names) < 2:
            return None
        sq = []
        for i in range(len(prob.names)):
            keep = prob.test_of != i
            if isinstance(sur, PairSurrogate):
                *z, _ = sur.fit(prob.target, prob.weights, mask=keep)
                pred = sur(*z)
            else:
                u, t, _ = sur.fit(prob.target, prob.weights, fix_t=fix_t, mask=keep)
                pred = sur(u, t)
            r = ((pred - prob.target) * prob.weights)[~keep]
            sq.append(r ** 2)
        return float(np.sqrt(np.mean(np.concatenate(sq))))

    # baseline: E* only
    bsur = GridSurrogate(u_levels, [0.0], base_rows[:, None, :])
    bu, _, brss = bsur.fit(prob.target, prob.weights, fix_t=0.0)
    baseline = {
        "name": "baseline", "kind": "baseline", "n_params": 1, "u": bu, "theta": None,
        "gap": float(math.sqrt(brss / n)), "score": bic(brss, n, 1),
        "cv_gap": cv_gap(bsur, fix_t=0.0),
        "parameters": {FREE: base[FREE] * math.exp(bu)},
        "model_params": {**base, FREE: base[FREE] * math.exp(bu)},
        "at_bound": _at_bound(bu, bsur.bounds[0]),
        "bound_side": {"u": _bound_side(bu, bsur.bounds[0]), "t": 0},
    }
    cands = []
    surrogates, raw = {}, {}     # raw: without the defect corrections (pairs are built from them)
    t_offs = {}
    for name in dcfg["candidates"]:
        eff = EFFECTS[name]
        off = eff.theta_off(base)
        t_levels = []
        for theta in design_levels(eff, base, dcfg["effects"][name]["levels"]):
            t_levels.append(t_of(eff, off, theta))
        t_off = t_of(eff, off, off)
        t_offs[name] = t_off
        vals = np.empty((len(u_levels), len(t_levels), n))
        i0 = list(u_levels).index(0.0)
        for i, u in enumerate(u_levels):
            for j, t in enumerate(t_levels):
                if abs(t - t_off) < 1e-12:
                    vals[i, j] = base_rows[i]
                elif is_factorial(dcfg, name):
                    vals[i, j] = prob.vector(pts[(name, u, t, seed)])
                else:
                    # additive: the effect's change of the curves, measured at E* x 1,
                    # is taken as independent of E* (the DEM verification run checks it)
                    vals[i, j] = base_rows[i] + prob.vector(pts[(name, 0.0, t, seed)]) - base_rows[i0]
        raw[name] = GridSurrogate(u_levels, t_levels, vals)
        sur = GridSurrogate(u_levels, t_levels, vals, (corrections or {}).get(name))
        surrogates[name] = sur
        cands.append(single_candidate(name, sur, prob, base, n, cv_gap(sur)))
    # pairs of the best candidates: two effects' changes added (k = 3 in the BIC)
    top = [c["name"] for c in sorted(cands, key=lambda c: c["score"])][: int(dcfg["pair_top"])]
    for a, b in itertools.combinations(top, 2):
        a, b = sorted((a, b), key=list(dcfg["candidates"]).index)
        name = pair_name(a, b)
        inter = None
        if name in dcfg.get("pair_factorial", []):
            sa, sb = raw[a], raw[b]
            i0 = list(u_levels).index(0.0)
            inter = np.zeros((len(sa.t), len(sb.t), n))
            for j, ta in enumerate(sa.t):
                for m, tb in enumerate(sb.t):
                    if abs(ta - t_offs[a]) < 1e-12 or abs(tb - t_offs[b]) < 1e-12:
                        continue
                    both = prob.vector(pts[(cross_group(name, tb), 0.0, round(float(ta), 12), seed)])
                    inter[j, m] = both - sa.values[i0, j] - sb.values[i0, m] + base_rows[i0]
        psur = PairSurrogate(raw[a], raw[b], t_offs[a], t_offs[b], (corrections or {}).get(name), inter)
        surrogates[name] = psur
        cands.append(pair_candidate(name, a, b, psur, prob, base, n, cv_gap(psur)))
    cands.sort(key=lambda c: c["score"])
    for c in cands:
        c["delta_score_vs_baseline"] = c["score"] - baseline["score"]
    # the DEM's own spread and the measurement's noise, in the gap metric
    if noise is not None:
        return _fit_result(prob, tests, baseline, cands, surrogates, noise, bsur)
    seed_gaps = []
    ref = prob.unstack(base_rows[list(u_levels).index(0.0)]) if 0.0 in list(u_levels) else None
    for s in dcfg["noise_seeds"]:
        key = ("seeds", 0.0, 0.0, int(s))
        if ref is not None and key in pts:
            seed_gaps.append(prob.grid_gap(prob.sim_grids(pts[key]), ref))
    seed_gap = float(np.sqrt(np.mean(np.square(seed_gaps)))) if seed_gaps else 0.0
    meas = F.measurement_noise(measured, prob.sq, prob.sv)
    null = _null_explained(prob, pts, dcfg, bsur, surrogates)
    return _fit_result(prob, tests, baseline, cands, surrogates,
                       {"measurement": meas, "dem_seed_gap": seed_gap, "dem_seed_gaps": seed_gaps,
                        "floor": float(math.hypot(seed_gap, meas["gap"])), **null}, bsur)


def _fit_result(prob, tests, baseline, cands, surrogates, noise, bsur) -> dict:
    n = len(prob.target)
    return {
        "_surrogates": surrogates,   # for the pair corrections; dropped before anything is written
        "_baseline_surrogate": bsur,  # for the gap grids of the last fit; dropped likewise
        "criterion": "BIC",
        "criterion_note": (f"BIC = n ln(RSS/n) + k ln n on the normalised residuals of q/sigma3 and eps_v at "
                           f"{len(prob.grid)} strain points x 2 channels x {len(prob.names)} tests (n = {n}); "
                           "k = 1 (baseline: E*), 2 (E* + the effect's parameter) or 3 (a pair of effects). cv_gap: "
                           "leave-one-pressure-out cross-validated gap of the same fits."),
        "n_residuals": n,
        "grid": prob.grid.tolist(),
        "scales": {"stress_ratio": prob.sq, "volumetric": prob.sv},
        "tests": tests,
        "baseline": baseline,
        "candidates": cands,
        "noise": noise,
    }


def _null_explained(prob: Problem, pts: dict, dcfg: dict, bsur: GridSurrogate, surrogates: dict) -> dict:
    """What the best candidate "explains" where nothing is missing: the noise seeds.

    Each noise seed's baseline curves (the same model at another packing) are
    taken as data, and the baseline and every candidate are fitted to them
    through the same surrogates. The gap the best candidate explains there,
    sqrt(gap_baseline^2 - gap_candidate^2), is what packing noise alone lets
    that candidate's parameter absorb: the verdict names an effect only when
    the gap it explains in the measured data (by DEM) is more than
    ``none_factor`` times its RMS over the seeds. Pairs are fitted there
    without their defect corrections (fitted to the data's own runs, far from
    the seeds' fits).
    """
    n = len(prob.target)
    explained, best = [], []
    surrogates = {k: (v.uncorrected() if isinstance(v, PairSurrogate) else v) for k, v in surrogates.items()}
    by = {name: [] for name in surrogates}
    extra = {name: [] for name, sur in surrogates.items() if isinstance(sur, PairSurrogate)}
    for s in dcfg["noise_seeds"]:
        key = ("seeds", 0.0, 0.0, int(s))
        if key not in pts:
            continue
        target = prob.vector(pts[key])
        g0 = math.sqrt(bsur.fit(target, prob.weights, fix_t=0.0)[2] / n)
        fits = {name: math.sqrt(sur.fit(target, prob.weights)[-1] / n) for name, sur in surrogates.items()}
        for name, g in fits.items():
            by[name].append(math.sqrt(max(0.0, g0 ** 2 - g ** 2)))
            if isinstance(surrogates[name], PairSurrogate):
                # what the second effect adds to the better of the two alone
                g1 = min(fits[e] for e in name.split("+"))
                extra[name].append(math.sqrt(max(0.0, g1 ** 2 - g ** 2)))
        name = min(fits, key=fits.get)
        explained.append(by[name][-1])
        best.append(name)

    def rms(v):
        return float(np.sqrt(np.mean(np.square(v)))) if v else 0.0

    return {"null_explained": explained, "null_best": best, "null_explained_rms": rms(explained),
            "null_explained_by": by, "null_explained_rms_by": {k: rms(v) for k, v in by.items()},
            "null_extra_by": extra, "null_extra_rms_by": {k: rms(v) for k, v in extra.items()}}


def _at_bound(v, bounds, tol=1e-6):
    return _bound_side(v, bounds, tol) != 0


def _bound_side(v, bounds, tol=1e-6) -> int:
    """-1 / +1 where v sits on the lower / upper bound of the design box, else 0."""
    lo, hi = bounds
    if not hi > lo:
        return 0
    return -1 if v <= lo + tol * (hi - lo) else (1 if v >= hi - tol * (hi - lo) else 0)


def _at_physical_bound(eff, theta, tol=1e-9) -> bool:
    lo, hi = eff.physical
    return bool(theta <= lo + tol * max(1.0, abs(lo)) or theta >= hi - tol * max(1.0, abs(hi)))

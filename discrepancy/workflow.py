"""The missing-effect workflow: gap, candidates, verdict, evidence.

Steps (each a function, called by the Snakemake rules one per job, or all at
once by :func:`run_all`):

1. :func:`design` -- a fixed design of DEM runs, independent of the measured
   curves except for their confining stresses: the baseline at a few levels of
   its free parameter E*, each candidate at a few levels of its own parameter
   (``design: additive``: at the configured E* only, the effect's change of the
   curves added to the baseline's at every E*; ``factorial``: at every E*
   level), and the baseline at a few extra seeds (the DEM's own seed-to-seed
   spread). Every run is cached on disk by its
   parameters (burrow.triaxial), so datasets at the same confining
   stresses share the runs.
2. :func:`fit` -- per candidate, a surrogate through its design
   (discrepancy.surrogate) is fitted to the measured curves over (E*, theta);
   the baseline over E* alone. Scores: BIC from the normalised residual
   (n = all grid points of both channels of every test; k = 1 for the
   baseline, 2 for a candidate); beside it the leave-one-pressure-out
   cross-validated gap.
3. :func:`verify_jobs` -- the baseline, the winner and the runner-up (and the
   best pair) at their fitted parameters are run with DEM, on the design seed
   and on the ``verify_seeds`` packings that no fit saw: ``gap_before`` and
   ``gap_after`` are the RMS of these DEM gaps over the fresh packings (the
   design seed's, where the fits picked their points, would favour the
   candidate with the most draws), never surrogate values.
4. :func:`verdict` -- the named effect is the lowest-BIC candidate (among
   those run by DEM, by the BIC of their DEM residuals), or ``none`` when the
   baseline's DEM gap is within ``none_factor`` times the noise floor
   sqrt(seed_gap^2 + measurement_gap^2), when no candidate beats the
   baseline's BIC, or when the winner's DEM run does not shrink the gap.
   ``verdict_note`` and ``improvement_within_noise`` say when the named
   effect shrinks the gap by less than the noise floor: then the gap is real
   but no single effect of the library closes it. ``consistent_ranges`` says
   what the data cannot exclude: per single effect, the values of its
   parameter and of E* that fit within the noise of its best fit
   (:func:`consistent_ranges`).
"""
from __future__ import annotations

import itertools
import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from burrow import measured as measured_io

from . import features as F
from . import state as state_mod
from .library import EFFECTS, FREE, baseline_params, design_levels
from .surrogate import GridSurrogate, PairSurrogate

CURVE_COLUMNS = ("axial_strain", "volumetric_strain", "deviator_kPa")


# ------------------------------------------------------------------ the model
class DemModel:
    """The triaxial DEM model of the calibration stage, with this stage's preset and cache."""

    def __init__(self, preset="quick", cache_root=None, simulate=None):
        if simulate is None:
            from burrow.triaxial import simulate  # the real model; imported late (engine needed)
        self.simulate = simulate
        self.preset = preset
        self.cache_root = cache_root

    @classmethod
    def from_config(cls, dcfg: dict) -> "DemModel":
        """The model of a ``discrepancy`` section: its preset in its specimen cell, its cache."""
        preset = dcfg["preset"]
        if dcfg.get("cell", "walled") != "walled":
            preset = {"base": preset, "cell": dcfg["cell"]}
        return cls(preset, dcfg["cache_root"])

    def run(self, params: dict, sigma3_kPa: float, seed: int) -> pd.DataFrame:
        kw = {"preset": self.preset, "seed": int(seed)}
        if self.cache_root is not None:
            kw["cache_root"] = self.cache_root
        df = self.simulate(dict(params), float(sigma3_kPa), **kw)
        missing = [c for c in CURVE_COLUMNS if c not in df.columns]
        if missing:
            raise RuntimeError(f"the model returned no column(s) {missing}")
        return df

    def consolidated_void_ratio(self, params: dict, sigma3_kPa: float, seed: int) -> float:
        """The specimen's void ratio after isotropic consolidation (the run's meta)."""
        kw = {"preset": self.preset, "seed": int(seed), "return_meta": True}
        if self.cache_root is not None:
            kw["cache_root"] = self.cache_root
        _, meta = self.simulate(dict(params), float(sigma3_kPa), **kw)
        return float(meta["void_ratio_consolidated"])

    @staticmethod
    def _map(fn, jobs: list[dict], workers: int) -> list:
        """fn(params, sigma3_kPa, seed) of every job on ``workers`` threads, in job order.

        Each DEM run is its own LIGGGHTS process, so threads are enough.
        """
        if workers <= 1 or len(jobs) <= 1:
            return [fn(j["params"], j["sigma3_kPa"], j["seed"]) for j in jobs]
        with ThreadPoolExecutor(max_workers=workers) as ex:
            futs = [ex.submit(fn, j["params"], j["sigma3_kPa"], j["seed"]) for j in jobs]
            return [f.result() for f in futs]

    def consolidated_void_ratios(self, jobs: list[dict], workers: int = 1) -> list[float]:
        return self._map(self.consolidated_void_ratio, jobs, workers)

    def run_many(self, jobs: list[dict], workers: int = 1) -> list[pd.DataFrame]:
        """Run jobs (dicts with params, sigma3_kPa, seed) on ``workers`` threads."""
        return self._map(self.run, jobs, workers)


# --------------------------------------------------------------- measured data
def load_measured(path, dcfg: dict) -> tuple[pd.DataFrame, dict]:
    """The measured curves, and for each test the confining stress the model runs at.

    The model runs at sigma3 rounded to ``sigma3_round_kPa`` (q is compared as
    q/sigma3, so a 0.05 kPa difference is immaterial), which lets datasets
    measured at the same nominal stresses share the cached runs.
    """
    df = measured_io.read_tidy(path, sigma3_max_spread=dcfg["sigma3_max_spread"])
    step = float(dcfg["sigma3_round_kPa"])
    tests = {}
    for name, g in df.groupby("test", sort=False):
        s3 = float(g["sigma3_kPa"].iloc[0])
        tests[name] = round(s3 / step) * step if step > 0 else s3
    if (df["axial_strain"] < 0).any():
        raise measured_io.MeasuredDataError(
            f"{path}: negative axial strain (an extension test?); the model shears in compression only")
    return df, tests


# ------------------------------------------------------------------ the design
def _base(dcfg):
    return baseline_params(dcfg["baseline"])


def _factorial(dcfg: dict, name: str) -> bool:
    """Is the candidate run at every E* level (else: at E* x 1, its change added)?"""
    return dcfg["design"] == "factorial" or name in dcfg.get("factorial_candidates", ())


def design(dcfg: dict, sigma3s) -> dict[str, list[dict]]:
    """All DEM jobs of the fixed design, by group: baseline, each candidate, seeds."""
    base = _base(dcfg)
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
            for u in (u_levels if _factorial(dcfg, name) else [0.0]):
                jobs += point(name, name, u, t, theta)
        groups[name] = jobs
    for pname in dcfg.get("pair_factorial", []):
        a, b = pname.split("+")
        jobs = []
        for ta, tha in _active_levels(EFFECTS[a], base, dcfg["effects"][a]["levels"]):
            for tb, thb in _active_levels(EFFECTS[b], base, dcfg["effects"][b]["levels"]):
                # a cross point: both effects on, at E* x 1 (group names the second effect's level)
                p = EFFECTS[b].params(EFFECTS[a].params(dict(base), tha), thb)
                jobs += [{"group": _cross_group(pname, tb), "effect": pname, "u": 0.0, "t": float(ta),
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
    return groups


def _t_of(eff, off: float, theta: float) -> float:
    """The fit coordinate of theta (ln(theta/off) for log effects), rounded as the design keys are."""
    return round(math.log(theta / off), 12) if eff.log else round(float(theta), 12)


def _active_levels(eff, base: dict, levels) -> list[tuple[float, float]]:
    """(t, theta) of an effect's design levels other than its off level."""
    off = eff.theta_off(base)
    return [(_t_of(eff, off, th), float(th)) for th in design_levels(eff, base, levels) if abs(th - off) >= 1e-12]


def _cross_group(pname: str, tb: float) -> str:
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


def _curve(df: pd.DataFrame, s3: float) -> pd.DataFrame:
    c = df[list(CURVE_COLUMNS)].copy()
    c["sigma3_kPa"] = s3
    return c


# ---------------------------------------------------------------------- fits
class Problem:
    """The measured curves on the common grid, with the normalisation."""

    def __init__(self, measured: pd.DataFrame, tests: dict, runs: pd.DataFrame, dcfg: dict):
        self.tests = tests
        self.names = list(tests)
        self.measured = measured
        self.meas_curves = {n: g for n, g in measured.groupby("test", sort=False)}
        sim_top = float(runs.groupby(["group", "run"])["axial_strain"].max().min())
        self.grid = F.common_grid(measured, sim_top, dcfg["grid_points"])
        self.top = float(self.grid[-1])
        self.smooth = float(dcfg["smoothing_strain"])
        self.meas_grid = {n: F.to_grid(self.meas_curves[n], self.grid, self.smooth) for n in self.names}
        self.sq, self.sv = F.scales(self.meas_grid)
        self.target = self.stack(self.meas_grid)
        ng = len(self.grid)
        w = []
        for _ in self.names:
            w += [np.full(ng, 1 / self.sq), np.full(ng, 1 / self.sv)]
        self.weights = np.concatenate(w)
        self.test_of = np.concatenate([np.full(2 * ng, i) for i in range(len(self.names))])
        if dcfg["weighting"] == "packing_noise":
            self.weights = self.weights * self._noise_weights(runs, dcfg)

    def _noise_weights(self, runs: pd.DataFrame, dcfg: dict) -> np.ndarray:
        """Relative weights 1/sigma of each point (weighted least squares), averaging 1 in
        the mean square over each channel of each test.

        sigma^2 = the variance of the baseline's curves at E* x 1 over the design seed and
        the noise seeds (moving average over 5 grid points: five packings give a noisy
        variance) + the measurement's own noise variance, and at least weight_floor^2 x the
        channel's mean.
        """
        pts = _point_curves(runs)
        seeds = [int(dcfg["seed"])] + [int(s) for s in dcfg["noise_seeds"]]
        keys = [("baseline" if s == int(dcfg["seed"]) else "seeds", 0.0, 0.0, s) for s in seeds]
        keys = [k for k in keys if k in pts]
        if len(keys) < 3:
            raise ValueError("discrepancy.weighting packing_noise needs the baseline at the design seed and at "
                             f"least two noise_seeds (found {len(keys)} packings)")
        var = np.var(np.array([self.vector(pts[k]) for k in keys]), axis=0, ddof=1)
        meas = F.measurement_noise(self.measured, self.sq, self.sv)
        ng, floor = len(self.grid), float(dcfg["weight_floor"])
        kernel = np.ones(5) / 5.0
        rel = np.empty_like(var)
        for i in range(0, len(var), ng):   # one channel of one test
            v = np.convolve(np.pad(var[i:i + ng], 2, mode="edge"), kernel, mode="valid")
            v = v + (meas["stress_ratio_sd"] if (i // ng) % 2 == 0 else meas["volumetric_sd"]) ** 2
            if not v.max() > 0:   # no spread at all (noise-free stand-ins): uniform
                rel[i:i + ng] = 1.0
                continue
            v = np.maximum(v, floor ** 2 * v.mean())
            w = 1.0 / np.sqrt(v)
            rel[i:i + ng] = w / np.sqrt(np.mean(w ** 2))
        return rel

    def grid_gap(self, sim: dict, ref: dict | None = None) -> float:
        """The gap between grid curves ``sim`` and ``ref`` (default: the measured), weighted."""
        return self.gap_of(self.stack(sim), None if ref is None else self.stack(ref))

    def channel_gaps(self, sim: dict) -> dict:
        r = ((self.stack(sim) - self.target) * self.weights).reshape(len(self.names), 2, -1)
        return {"stress_ratio": float(np.sqrt(np.mean(r[:, 0] ** 2))),
                "volumetric": float(np.sqrt(np.mean(r[:, 1] ** 2)))}

    def stack(self, grids: dict) -> np.ndarray:
        return np.concatenate([np.concatenate([grids[n]["ratio"], grids[n]["ev"]]) for n in self.names])

    def unstack(self, vec: np.ndarray) -> dict:
        ng = len(self.grid)
        out = {}
        for i, n in enumerate(self.names):
            seg = vec[2 * ng * i: 2 * ng * (i + 1)]
            out[n] = {"sigma3_kPa": self.tests[n], "ratio": seg[:ng], "ev": seg[ng:]}
        return out

    def sim_grids(self, runs_by_s3: dict) -> dict:
        """Grid curves of one parameter set: runs_by_s3 maps model sigma3 -> curve."""
        return {n: F.to_grid(_curve(runs_by_s3[self.tests[n]], self.tests[n]), self.grid, self.smooth)
                for n in self.names}

    def vector(self, runs_by_s3: dict) -> np.ndarray:
        return self.stack(self.sim_grids(runs_by_s3))

    def gap_of(self, vec: np.ndarray, ref: np.ndarray | None = None) -> float:
        r = (vec - (self.target if ref is None else ref)) * self.weights
        return float(np.sqrt(np.mean(r ** 2)))


def _point_curves(runs: pd.DataFrame) -> dict:
    """(group, u, t, seed) -> {sigma3: curve}."""
    out: dict = {}
    for (g, u, t, seed, s3), d in runs.groupby(["group", "u", "t", "seed", "sigma3_kPa"], sort=False):
        out.setdefault((g, round(u, 12), round(t, 12), int(seed)), {})[float(s3)] = d
    return out


def _bic(rss: float, n: int, k: int) -> float:
    return float(n * math.log(max(rss, 1e-300) / n) + k * math.log(n))


def pair_name(a: str, b: str) -> str:
    """The name of two effects together (the order of the configured candidates)."""
    return f"{a}+{b}"


def _theta(eff, off: float, t: float) -> float:
    return off * math.exp(t) if eff.log else t


def _single_candidate(name, sur, prob, base, n, cv, at=None) -> dict:
    """The fit of one effect through its surrogate (or the effect at the point ``at`` = (u, t))."""
    eff = EFFECTS[name]
    off = eff.theta_off(base)
    if at is None:
        u, t, rss = sur.fit(prob.target, prob.weights)
    else:
        u, t = map(float, at)
        r = (sur(u, t) - prob.target) * prob.weights
        rss = float(r @ r)
    theta = _theta(eff, off, t)
    fitted = {**base, FREE: base[FREE] * math.exp(u)}
    return {
        "name": name, "kind": "single", "effects": [name], "n_params": 2, "u": u, "t": t, "theta": theta,
        "gap": float(math.sqrt(rss / n)), "score": _bic(rss, n, 2), "cv_gap": cv,
        "parameters": {FREE: fitted[FREE], **eff.report(fitted, theta)},
        "model_params": eff.params(fitted, theta),
        "at_bound": _at_bound(u, sur.bounds[0]) or _at_bound(t, sur.bounds[1]),
        "at_physical_bound": _at_physical_bound(eff, theta),
        "bound_side": {"u": _bound_side(u, sur.bounds[0]), "t": _bound_side(t, sur.bounds[1])},
        "corrected": len(sur.corrections),
        "note": eff.note,
    }


def _pair_candidate(name, a, b, psur, prob, base, n, cv, at=None) -> dict:
    """The fit of two effects together through their additive surrogate (or the pair at
    the point ``at`` = (u, ta, tb))."""
    if at is None:
        u, ta, tb, rss = psur.fit(prob.target, prob.weights)
    else:
        u, ta, tb = map(float, at)
        r = (psur(u, ta, tb) - prob.target) * prob.weights
        rss = float(r @ r)
    ea, eb = EFFECTS[a], EFFECTS[b]
    tha, thb = _theta(ea, ea.theta_off(base), ta), _theta(eb, eb.theta_off(base), tb)
    fitted = {**base, FREE: base[FREE] * math.exp(u)}
    (ub, ab, bb) = psur.bounds
    return {
        "name": name, "kind": "pair", "effects": [a, b], "n_params": 3, "u": u, "theta": tha,
        "thetas": {a: tha, b: thb}, "t": [ta, tb],
        "gap": float(math.sqrt(rss / n)), "score": _bic(rss, n, 3), "cv_gap": cv,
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
    corrections of :func:`_correct`: DEM runs of the candidate minus its surrogate.
    ``noise``: the noise block of an earlier fit of the same design and seeds (the
    corrections leave it unchanged: it is taken as it is, not fitted again).
    """
    prob = Problem(measured, tests, runs, dcfg)
    base = _base(dcfg)
    seed = int(dcfg["seed"])
    pts = _point_curves(runs)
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
        "gap": float(math.sqrt(brss / n)), "score": _bic(brss, n, 1),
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
            t_levels.append(_t_of(eff, off, theta))
        t_off = _t_of(eff, off, off)
        t_offs[name] = t_off
        vals = np.empty((len(u_levels), len(t_levels), n))
        i0 = list(u_levels).index(0.0)
        for i, u in enumerate(u_levels):
            for j, t in enumerate(t_levels):
                if abs(t - t_off) < 1e-12:
                    vals[i, j] = base_rows[i]
                elif _factorial(dcfg, name):
                    vals[i, j] = prob.vector(pts[(name, u, t, seed)])
                else:
                    # additive: the effect's change of the curves, measured at E* x 1,
                    # is taken as independent of E* (the DEM verification run checks it)
                    vals[i, j] = base_rows[i] + prob.vector(pts[(name, 0.0, t, seed)]) - base_rows[i0]
        raw[name] = GridSurrogate(u_levels, t_levels, vals)
        sur = GridSurrogate(u_levels, t_levels, vals, (corrections or {}).get(name))
        surrogates[name] = sur
        cands.append(_single_candidate(name, sur, prob, base, n, cv_gap(sur)))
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
                    both = prob.vector(pts[(_cross_group(name, tb), 0.0, round(float(ta), 12), seed)])
                    inter[j, m] = both - sa.values[i0, j] - sb.values[i0, m] + base_rows[i0]
        psur = PairSurrogate(raw[a], raw[b], t_offs[a], t_offs[b], (corrections or {}).get(name), inter)
        surrogates[name] = psur
        cands.append(_pair_candidate(name, a, b, psur, prob, base, n, cv_gap(psur)))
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


#: grid points per axis of the profiles of :func:`gap_grid` (the fits' own grid search is coarser)
PROFILE_POINTS = 161


def gap_grid(sur: GridSurrogate, prob: Problem, base: dict, effect: str | None = None) -> dict:
    """The surrogate's gap on a regular grid over its design box (E* x the effect's
    parameter; E* alone for the baseline), for :func:`consistent_ranges`.

    ``gap_off``: the best gap over E* at the effect's baseline value (a design level),
    read through the design runs alone: there the candidate is the baseline, whose runs
    are exact, and a defect correction (fitted at the candidate's fit, linear over the
    box) would shift them.
    """
    fix_t = 0.0 if effect is None else None
    ug, tg, rss = sur.rss_on_grid(prob.target, prob.weights, fix_t=fix_t, points=PROFILE_POINTS)
    gap = np.sqrt(rss / len(prob.target))
    # the two profiles (the best gap over the other axis) hold every projection needed
    out = {"effect": effect, FREE: (base[FREE] * np.exp(ug)).tolist(),
           "gap_by_E": np.round(gap.min(axis=1), 6).tolist()}
    if effect is not None:
        eff = EFFECTS[effect]
        off = eff.theta_off(base)
        _, _, rss_off = sur.uncorrected().rss_on_grid(prob.target, prob.weights, fix_t=_t_of(eff, off, off),
                                                      points=PROFILE_POINTS)
        out.update(theta=[_theta(eff, off, t) for t in tg], gap_by_theta=np.round(gap.min(axis=0), 6).tolist(),
                   theta_off=float(off), gap_off=float(np.sqrt(rss_off.min() / len(prob.target))))
    return out


def consistent_ranges(grid: dict, floor: float) -> dict:
    """What the data cannot exclude: the E* and the effect's parameter whose curves fit
    the measured ones within the noise of the best fit.

    A point (E*, theta) of the surrogate's grid (:func:`gap_grid`) is consistent when
    gap^2 <= gap_min^2 + s^2, s = max(floor, gap_min): its curves are no further from
    the best fit's than another packing's are (``floor``: the seed-to-seed gap with the
    measurement's noise), or than the best fit is from the data where that misfit is
    larger (a model that does not fit cannot pin its parameters more finely than it
    fits). The ranges are the consistent points' projections. Read through the
    surrogate (the design seed's runs and the corrections); a range that reaches an
    edge of the box is open there (``open_low``/``open_high``: the design does not
    bound it), unless that edge is the effect's physical limit.
    """
    by_e = np.asarray(grid["gap_by_E"], float)
    gmin = float(by_e.min())
    scale = max(float(floor), gmin)
    limit = math.sqrt(gmin ** 2 + scale ** 2)
    out = {"gap_min": gmin, "gap_limit": float(limit), "floor": float(floor), "scale": scale,
           FREE: _range(np.asarray(grid[FREE]), by_e <= limit)}
    if grid.get("effect") is not None:
        eff = EFFECTS[grid["effect"]]
        rng = _range(np.asarray(grid["theta"], float), np.asarray(grid["gap_by_theta"]) <= limit, eff.physical)
        # inside, the data do not need the effect
        rng["includes_off"] = bool(grid["gap_off"] <= limit)
        off = float(grid["theta_off"])
        if rng["includes_off"] and not rng["low"] <= off <= rng["high"]:
            # the baseline's own runs fit where the corrected surrogate says they do not
            rng.update(low=min(rng["low"], off), high=max(rng["high"], off), contiguous=False)
        out[eff.parameter] = rng
        out["parameter"] = eff.parameter
    return out


def _range(values: np.ndarray, ok: np.ndarray, physical=None) -> dict:
    """The hull of the consistent values (``ok``), and whether it is open at the box's edges."""
    idx = np.flatnonzero(ok)
    lo, hi = float(values[idx[0]]), float(values[idx[-1]])

    def physical_edge(v, side):
        return physical is not None and math.isclose(v, physical[side], rel_tol=1e-6, abs_tol=1e-9)
    return {"low": lo, "high": hi,
            "open_low": bool(ok[0]) and not physical_edge(lo, 0),
            "open_high": bool(ok[-1]) and not physical_edge(hi, 1),
            "contiguous": bool(idx[-1] - idx[0] + 1 == len(idx))}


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


# ---------------------------------------------------------- adaptive design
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
    base = _base(dcfg)
    changed = []
    singles = [c for c in fitres["candidates"] if c.get("kind", "single") == "single"]
    lead = singles[0]["name"]
    refine = _factorial(d, lead) and singles[0]["bound_side"] == {"u": 0, "t": 0}
    if not _factorial(d, lead):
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
        jobs = [j for g in design(nxt, tests.values()).values() for j in g if _run_key(j) not in done]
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
    _add_gap_grids(res, Problem(measured, tests, pd.concat([runs, *added], ignore_index=True), d), _base(d))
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
    base = _base(dcfg)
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
                kept = _pair_candidate(name, a, b, sur, prob, base, n, old["cv_gap"], at=best["point"])
            else:
                kept = _single_candidate(name, sur, prob, base, n, old["cv_gap"], at=best["point"])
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


# -------------------------------------------------------------- verification
def verify_jobs(fitres: dict, dcfg: dict) -> list[dict]:
    """DEM runs at the fitted parameters: the baseline, the best single effect and its
    runner-up, and the best pair; each on the design seed (the curves shown) and on
    every ``verify_seeds`` packing (the gaps judged)."""
    seeds = [int(dcfg["seed"]), *(int(s) for s in dcfg.get("verify_seeds", []))]
    singles = [c for c in fitres["candidates"] if c.get("kind", "single") == "single"]
    pairs = [c for c in fitres["candidates"] if c.get("kind") == "pair" and not c.get("degenerate")]
    who = [fitres["baseline"]] + singles[: 2 if dcfg["verify_runner_up"] else 1] + pairs[:1]
    jobs = []
    for seed in seeds:
        for c in who:
            for s3 in sorted(set(fitres["tests"].values())):
                jobs.append({"group": "verify", "effect": c["name"], "u": c["u"], "t": 0.0,
                             "theta": c["theta"] if c["theta"] is not None else 0.0,
                             "seed": seed, "sigma3_kPa": float(s3), "params": c["model_params"]})
    return jobs


# ------------------------------------------------------------------- verdict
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
    feats = F.feature_table({n: _curve(by_s3[tests[n]], tests[n]) for n in prob.names}, prob.top, prob.smooth)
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
    dem_score = {name: _bic(n * e["gap"] ** 2, n, k_of[name]) for name, e in evals.items()}
    dem_score["baseline"] = _bic(n * before["gap"] ** 2, n, 1)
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

    return {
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


# ------------------------------------------------------------- all in one go
def run_all(measured_path, dcfg: dict, out_dir, model: DemModel | None = None,
            workers: int | None = None) -> dict:
    """Every step in one process (the rules do the same, one step a job)."""
    from . import report as R

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    workers = int(workers or dcfg["workers"])
    meas, tests = load_measured(measured_path, dcfg)
    model = model or DemModel.from_config(dcfg)
    spec_state = state_mod.resolve(meas, tests, dcfg, model, workers)
    dcfg = state_mod.apply(dcfg, spec_state)
    groups = design(dcfg, tests.values())
    jobs = [j for g in groups.values() for j in g]
    runs = runs_table(jobs, model.run_many(jobs, workers))
    fitres, extra = fit_adaptive(meas, tests, runs, dcfg, model, workers)
    runs = pd.concat([runs, extra], ignore_index=True)
    vjobs = verify_jobs(fitres, dcfg)
    verify = runs_table(vjobs, model.run_many(vjobs, workers))
    rep = verdict(meas, tests, runs, fitres, verify, dcfg)
    rep["measured"] = str(measured_path)
    rep["state"] = spec_state
    R.write_report(rep, meas, verify, out)
    return rep

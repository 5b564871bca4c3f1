"""What the data cannot exclude: the gap over a candidate's design box and its consistent ranges."""
from __future__ import annotations

import math

import numpy as np

from .design import t_of, theta_of
from .library import EFFECTS, FREE
from .problem import Problem
from .surrogate import GridSurrogate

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
        _, _, rss_off = sur.uncorrected().rss_on_grid(prob.target, prob.weights, fix_t=t_of(eff, off, off),
                                                      points=PROFILE_POINTS)
        out.update(theta=[theta_of(eff, off, t) for t in tg], gap_by_theta=np.round(gap.min(axis=0), 6).tolist(),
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

"""A cheap stand-in for DEM runs between design points, used only to fit.

Every candidate has a tensor design: levels of the baseline's free parameter
(u = ln(E*/E*_base)) times levels of the effect's parameter (theta, or
ln(theta) for log effects), each point a DEM run at every confining stress. The
surrogate interpolates the simulated curves *at every strain point of the
common grid* with Lagrange polynomials through the design levels (quadratic
through the three levels around the point when there are more), so it reproduces every design run exactly and stays smooth
between them. It is never extrapolated: fits are bounded by the design box, and
the fitted point is then run with DEM to give the reported gaps.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize


def lagrange_weights(levels: np.ndarray, u: float) -> np.ndarray:
    levels = np.asarray(levels, float)
    n = len(levels)
    if n == 1:
        return np.ones(1)
    w = np.ones(n)
    for j in range(n):
        for m in range(n):
            if m != j:
                w[j] *= (u - levels[m]) / (levels[j] - levels[m])
    return w


def local_weights(levels: np.ndarray, u: float, points: int = 3) -> np.ndarray:
    """Lagrange weights through at most ``points`` neighbouring levels (zero elsewhere).

    With more levels than that (an adaptive design adds levels beyond the
    first box) one polynomial through all of them would oscillate; a
    quadratic through the levels around u does not. The window moves only at
    a level, where every window interpolates the same run, so the surrogate
    stays continuous.
    """
    levels = np.asarray(levels, float)
    n = len(levels)
    if n <= points:
        return lagrange_weights(levels, u)
    order = np.argsort(levels)
    srt = levels[order]
    i = int(np.clip(np.searchsorted(srt, u, side="right") - 1, 0, n - 2))  # u in [srt[i], srt[i+1]]
    lo = int(np.clip(i - 1, 0, n - points))
    idx = order[lo:lo + points]
    w = np.zeros(n)
    w[idx] = lagrange_weights(levels[idx], u)
    return w


#: points per axis of the grid search of :meth:`GridSurrogate.fit`
GRID = 41


class GridSurrogate:
    """Curves on a tensor grid of (u, t) levels.

    ``values`` has shape (n_u, n_t, n_residual_values): for each design point,
    the concatenated grid curves of every test and channel (in the order of
    :func:`features.residual_vector`, unnormalised: use ``scale`` to normalise).
    """

    def __init__(self, u_levels, t_levels, values):
        self.u = np.asarray(u_levels, float)
        self.t = np.asarray(t_levels, float)
        self.values = np.asarray(values, float)
        assert self.values.shape[:2] == (len(self.u), len(self.t))

    @property
    def bounds(self):
        return [(self.u.min(), self.u.max()), (self.t.min(), self.t.max())]

    def __call__(self, u: float, t: float) -> np.ndarray:
        wu = local_weights(self.u, u)
        wt = local_weights(self.t, t)
        return np.einsum("i,j,ijk->k", wu, wt, self.values)

    def fit(self, target: np.ndarray, weights: np.ndarray, fix_t: float | None = None,
            mask: np.ndarray | None = None):
        """Least squares over the design box; returns (u, t, rss).

        ``weights`` multiply the residuals (1/scale per entry); ``fix_t``
        pins t (the baseline); ``mask`` keeps only some residual entries
        (cross-validation).
        """
        keep = np.ones(len(target), bool) if mask is None else mask

        def rss(u, t):
            r = (self(u, t) - target)[keep] * weights[keep]
            return float(r @ r)

        (ulo, uhi), (tlo, thi) = self.bounds
        # the whole box on a grid first (one vectorised evaluation), then one
        # bounded polish from its best point: a global search that costs one local fit
        ug = np.linspace(ulo, uhi, GRID)
        tg = np.array([fix_t], float) if fix_t is not None else np.linspace(tlo, thi, GRID)
        wu = np.array([local_weights(self.u, u) for u in ug])
        wt = np.array([local_weights(self.t, t) for t in tg])
        vals = self.values[:, :, keep]
        pred = np.einsum("ai,bj,ijk->abk", wu, wt, vals)
        grid_rss = (((pred - target[keep]) * weights[keep]) ** 2).sum(-1)
        a, b = np.unravel_index(int(np.argmin(grid_rss)), grid_rss.shape)
        u0, t0 = float(ug[a]), float(tg[b])
        if fix_t is not None:
            res = minimize(lambda z: rss(z[0], fix_t), [u0], bounds=[(ulo, uhi)], method="L-BFGS-B")
            best = (float(res.x[0]), float(fix_t), float(res.fun))
        else:
            res = minimize(lambda z: rss(z[0], z[1]), [u0, t0], bounds=[(ulo, uhi), (tlo, thi)],
                           method="L-BFGS-B")
            best = (float(res.x[0]), float(res.x[1]), float(res.fun))
        if best[2] > float(grid_rss[a, b]):  # the polish never makes it worse
            best = (u0, t0, float(grid_rss[a, b]))
        return best

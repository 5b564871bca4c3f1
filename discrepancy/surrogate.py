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

import bisect

import numpy as np
from scipy.optimize import minimize


def lagrange_weights(levels: np.ndarray, u: float) -> np.ndarray:
    # plain floats: the surrogate fits call this about a million times, and numpy
    # scalars cost ten times as much for the same IEEE arithmetic
    lv = [float(v) for v in levels]
    n = len(lv)
    if n == 1:
        return np.ones(1)
    u = float(u)
    w = [1.0] * n
    for j in range(n):
        for m in range(n):
            if m != j:
                w[j] *= (u - lv[m]) / (lv[j] - lv[m])
    return np.array(w)


def local_weights(levels: np.ndarray, u: float, points: int = 3) -> np.ndarray:
    """Lagrange weights through at most ``points`` neighbouring levels (zero elsewhere).

    With more levels than that (an adaptive design adds levels beyond the
    first box) one polynomial through all of them would oscillate; a
    quadratic through the levels around u does not. The window moves only at
    a level, where every window interpolates the same run, so the surrogate
    stays continuous.
    """
    lv = [float(v) for v in levels]
    n = len(lv)
    if n <= points:
        return lagrange_weights(lv, u)
    order = sorted(range(n), key=lv.__getitem__)
    srt = [lv[k] for k in order]
    i = min(max(bisect.bisect_right(srt, float(u)) - 1, 0), n - 2)  # u in [srt[i], srt[i+1]]
    lo = min(max(i - 1, 0), n - points)
    idx = order[lo:lo + points]
    w = np.zeros(n)
    w[idx] = lagrange_weights([lv[k] for k in idx], u)
    return w


#: points per axis of the grid search of :meth:`GridSurrogate.fit`
GRID = 41


class LinearCorrection:
    """A defect correction through DEM runs of a candidate: at points z_i (its fit
    coordinates) d_i = DEM(z_i) - surrogate(z_i); the correction c + (z - z_mean) G
    is the least-squares linear fit through the d_i with the smallest slopes (the
    pseudo-inverse): a constant from one run, a slope along the line through two."""

    def __init__(self, points):
        z = np.array([p[0] for p in points], float)
        d = np.array([p[1] for p in points], float)
        self.z0 = z.mean(0)
        self.c = d.mean(0)
        self.g = np.linalg.pinv(z - self.z0) @ (d - self.c)          # (dim, n)

    def __call__(self, *z) -> np.ndarray:
        return self.c + (np.asarray(z, float) - self.z0) @ self.g

    def on_grid(self, axes, keep) -> np.ndarray:
        """The correction on the tensor grid of ``axes`` (one array per coordinate)."""
        g = self.g[:, keep]
        out = self.c[keep] - self.z0 @ g
        for i, ax in enumerate(axes):
            shape = [1] * len(axes) + [g.shape[1]]
            shape[i] = len(ax)
            out = out + (np.asarray(ax)[:, None] * g[i]).reshape(shape)
        return out


class GridSurrogate:
    """Curves on a tensor grid of (u, t) levels.

    ``values`` has shape (n_u, n_t, n_residual_values): for each design point,
    the concatenated grid curves of every test and channel (in the order of
    :func:`features.residual_vector`, unnormalised: use ``scale`` to normalise).
    """

    def __init__(self, u_levels, t_levels, values, corrections=None):
        self.u = np.asarray(u_levels, float)
        self.t = np.asarray(t_levels, float)
        self.values = np.asarray(values, float)
        assert self.values.shape[:2] == (len(self.u), len(self.t))
        self.corrections = list(corrections or [])
        self.correction = LinearCorrection(self.corrections) if self.corrections else None

    @property
    def bounds(self):
        return [(self.u.min(), self.u.max()), (self.t.min(), self.t.max())]

    def uncorrected(self) -> "GridSurrogate":
        return GridSurrogate(self.u, self.t, self.values) if self.correction is not None else self

    def interpolated(self, u: float, t: float) -> np.ndarray:
        """Through the design runs alone (without the corrections)."""
        wu = local_weights(self.u, u)
        wt = local_weights(self.t, t)
        return np.einsum("i,j,ijk->k", wu, wt, self.values)

    def __call__(self, u: float, t: float) -> np.ndarray:
        v = self.interpolated(u, t)
        return v if self.correction is None else v + self.correction(u, t)

    def rss_on_grid(self, target: np.ndarray, weights: np.ndarray, fix_t: float | None = None,
                    mask: np.ndarray | None = None, points: int | None = None):
        """The weighted residual sum of squares on a regular grid over the design box.

        Returns (u_grid, t_grid, rss) with rss[i, j] at (u_grid[i], t_grid[j]);
        ``fix_t`` makes t_grid that one value. One vectorised evaluation.
        """
        keep = np.ones(len(target), bool) if mask is None else mask
        points = int(points or GRID)
        (ulo, uhi), (tlo, thi) = self.bounds
        ug = np.linspace(ulo, uhi, points)
        tg = np.array([fix_t], float) if fix_t is not None else np.linspace(tlo, thi, points)
        wu = np.array([local_weights(self.u, u) for u in ug])
        wt = np.array([local_weights(self.t, t) for t in tg])
        pred = np.einsum("ai,bj,ijk->abk", wu, wt, self.values[:, :, keep])
        if self.correction is not None:
            pred = pred + self.correction.on_grid([ug, tg], keep)
        return ug, tg, (((pred - target[keep]) * weights[keep]) ** 2).sum(-1)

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
        ug, tg, grid_rss = self.rss_on_grid(target, weights, fix_t=fix_t, mask=keep)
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


#: points per axis of the grid search of :meth:`PairSurrogate.fit` (three axes)
GRID_PAIR = 17


class PairSurrogate:
    """Two effects together: their changes of the curves added to the baseline's.

    S(u, ta, tb) = A(u, ta) + B(u, tb) - base(u), from the two candidates' own
    surrogates, plus their interaction I(ta, tb) where the pair was run on the
    cross grid of both designs' levels at E* x 1 (I = AB - A - B + base there),
    plus the defect correction (:class:`LinearCorrection`) through DEM runs of
    the pair at its fits.
    """

    def __init__(self, a: GridSurrogate, b: GridSurrogate, t_off_a: float, t_off_b: float, corrections=None,
                 interaction=None):
        assert np.allclose(a.u, b.u)
        self.a, self.b = a, b
        # the two effects' interaction at E* x 1 on the grid of both designs' levels (n_ta, n_tb, k),
        # zero at either effect's off level; None = taken as zero everywhere
        self.interaction = None if interaction is None else np.asarray(interaction, float)
        assert self.interaction is None or self.interaction.shape[:2] == (len(a.t), len(b.t))
        self.ta_off, self.tb_off = float(t_off_a), float(t_off_b)
        self.corrections = list(corrections or [])
        self._corr = LinearCorrection(self.corrections) if self.corrections else None

    @property
    def bounds(self):
        return [self.a.bounds[0], self.a.bounds[1], self.b.bounds[1]]

    def uncorrected(self) -> "PairSurrogate":
        """The pair without its defect corrections: those are fitted to one dataset's runs
        near its fit and extrapolate linearly; the rest is exact at every design run."""
        return PairSurrogate(self.a, self.b, self.ta_off, self.tb_off, None, self.interaction)

    def additive(self, u: float, ta: float, tb: float) -> np.ndarray:
        v = self.a(u, ta) + self.b(u, tb) - self.a(u, self.ta_off)
        if self.interaction is not None:
            v = v + np.einsum("i,j,ijk->k", local_weights(self.a.t, ta), local_weights(self.b.t, tb),
                              self.interaction)
        return v

    def correction(self, u: float, ta: float, tb: float):
        return 0.0 if self._corr is None else self._corr(u, ta, tb)

    def __call__(self, u: float, ta: float, tb: float) -> np.ndarray:
        return self.additive(u, ta, tb) + self.correction(u, ta, tb)

    def fit(self, target: np.ndarray, weights: np.ndarray, mask: np.ndarray | None = None):
        """Least squares over the box of both designs; returns (u, ta, tb, rss)."""
        keep = np.ones(len(target), bool) if mask is None else mask
        ug, ag, bg = (np.linspace(lo, hi, GRID_PAIR) for lo, hi in self.bounds)
        wu = np.array([local_weights(self.a.u, u) for u in ug])
        wa = np.array([local_weights(self.a.t, t) for t in ag])
        wb = np.array([local_weights(self.b.t, t) for t in bg])
        w0 = local_weights(self.a.t, self.ta_off)
        va = np.einsum("ai,bj,ijk->abk", wu, wa, self.a.values[:, :, keep])       # (u, ta, k)
        vb = np.einsum("ai,bj,ijk->abk", wu, wb, self.b.values[:, :, keep])       # (u, tb, k)
        v0 = np.einsum("ai,j,ijk->ak", wu, w0, self.a.values[:, :, keep])          # (u, k)
        r = va[:, :, None, :] + vb[:, None, :, :] - v0[:, None, None, :] - target[keep]
        if self.interaction is not None:
            r = r + np.einsum("bj,cl,jlk->bck", wa, wb, self.interaction[:, :, keep])[None]
        if self._corr is not None:
            r = r + self._corr.on_grid([ug, ag, bg], keep)
        grid_rss = ((r * weights[keep]) ** 2).sum(-1)
        i, j, m = np.unravel_index(int(np.argmin(grid_rss)), grid_rss.shape)
        z0 = [float(ug[i]), float(ag[j]), float(bg[m])]

        def rss(z):
            e = (self(*z) - target)[keep] * weights[keep]
            return float(e @ e)

        res = minimize(rss, z0, bounds=self.bounds, method="L-BFGS-B")
        if float(res.fun) <= float(grid_rss[i, j, m]):
            return float(res.x[0]), float(res.x[1]), float(res.x[2]), float(res.fun)
        return z0[0], z0[1], z0[2], float(grid_rss[i, j, m])

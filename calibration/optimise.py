"""A small batch Bayesian optimiser (Gaussian-process surrogate + lower confidence bound).

Why not Nelder-Mead: every objective value costs one triaxial run per confining
pressure (minutes at paper size), the values are noisy (a DEM packing), and runs
can go in parallel. So: a Latin-hypercube design first (plus any given start
points, e.g. the paper's Table 1 values), then rounds of ``batch`` proposals,
each the minimum of the surrogate's lower confidence bound mu - kappa sigma
(found by scipy's differential evolution), the batch filled by the "kriging
believer" rule (the GP pretends the proposed point returned its mean). The
answer is the best point evaluated (not a surrogate extrapolation).

The GP: zero-mean on standardised y, squared-exponential kernel on the unit box
with one length scale per dimension fitted by maximum likelihood over a small
grid, plus a noise term (DEM scatter).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc


class GaussianProcess:
    def __init__(self, length: np.ndarray, noise: float = 1e-2):
        self.length = np.asarray(length, float)
        self.noise = noise

    def _k(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = (a[:, None, :] - b[None, :, :]) / self.length
        return np.exp(-0.5 * np.sum(d * d, axis=-1))

    def fit(self, x: np.ndarray, y: np.ndarray) -> "GaussianProcess":
        self.x = np.asarray(x, float)
        y = np.asarray(y, float)
        self.ym = float(np.mean(y))
        self.ys = float(np.std(y)) or 1.0
        z = (y - self.ym) / self.ys
        k = self._k(self.x, self.x) + (self.noise + 1e-10) * np.eye(len(self.x))
        self.chol = np.linalg.cholesky(k)
        self.alpha = np.linalg.solve(self.chol.T, np.linalg.solve(self.chol, z))
        self.loglik = float(-0.5 * z @ self.alpha - np.sum(np.log(np.diag(self.chol))))
        return self

    def predict(self, xq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xq = np.atleast_2d(xq)
        ks = self._k(xq, self.x)
        mu = ks @ self.alpha
        v = np.linalg.solve(self.chol, ks.T)
        var = np.maximum(1.0 - np.sum(v * v, axis=0), 1e-12)
        return self.ym + self.ys * mu, self.ys * np.sqrt(var)


def fit_gp(x: np.ndarray, y: np.ndarray, noise: float = 1e-2) -> GaussianProcess:
    """GP with length scales chosen by maximum likelihood over a coarse grid."""
    dim = x.shape[1]
    choices = (0.15, 0.3, 0.6, 1.2)
    best = None
    grids = itertools.product(choices, repeat=dim) if dim <= 3 else ((c,) * dim for c in choices)
    for ls in grids:
        try:
            gp = GaussianProcess(np.array(ls), noise).fit(x, y)
        except np.linalg.LinAlgError:
            continue
        if best is None or gp.loglik > best.loglik:
            best = gp
    if best is None:
        best = GaussianProcess(np.full(dim, 0.3), noise * 10).fit(x, y)
    return best


@dataclass
class Result:
    x_best: np.ndarray
    y_best: float
    xs: list = field(default_factory=list)   # every evaluated point (parameter units)
    ys: list = field(default_factory=list)
    rounds: list = field(default_factory=list)  # index of the round each point came from


def minimise(objective: Callable[[list[np.ndarray]], Sequence[float]], bounds: Sequence[tuple[float, float]],
             n_evals: int, batch: int = 4, start: Sequence[Sequence[float]] = (), seed: int = 0,
             kappa: float = 1.5, noise: float = 1e-2) -> Result:
    """Minimise ``objective`` (called with a LIST of points, returns their values).

    ``bounds``: (low, high) per dimension; ``n_evals``: total budget including
    ``start`` points and the initial design (max(batch, dim + 1) points).
    """
    lo = np.array([b[0] for b in bounds], float)
    hi = np.array([b[1] for b in bounds], float)
    if np.any(hi <= lo):
        raise ValueError(f"optimiser bounds must have low < high: {list(bounds)}")
    dim = len(bounds)
    to_unit = lambda x: (np.asarray(x, float) - lo) / (hi - lo)  # noqa: E731
    from_unit = lambda u: lo + np.asarray(u, float) * (hi - lo)  # noqa: E731
    rng = np.random.default_rng(seed)
    res = Result(x_best=np.full(dim, np.nan), y_best=np.inf)

    def evaluate(points_u: list[np.ndarray], rnd: int) -> None:
        pts = [from_unit(np.clip(u, 0, 1)) for u in points_u]
        vals = objective(pts)
        for p, v in zip(pts, vals):
            res.xs.append(np.asarray(p, float))
            res.ys.append(float(v))
            res.rounds.append(rnd)
            if v < res.y_best:
                res.y_best, res.x_best = float(v), np.asarray(p, float)

    n_design = min(n_evals, max(batch, dim + 1))
    first = [to_unit(s) for s in start][:n_design]
    n_lhs = n_design - len(first)
    if n_lhs > 0:
        first += list(qmc.LatinHypercube(d=dim, seed=rng).random(n_lhs))
    evaluate(first, 0)
    rnd = 0
    while len(res.ys) < n_evals:
        rnd += 1
        k = min(batch, n_evals - len(res.ys))
        xu = [to_unit(x) for x in res.xs]
        yv = list(res.ys)
        proposals = []
        for _ in range(k):
            gp = fit_gp(np.array(xu), np.array(yv), noise)

            def lcb(u):
                m, s = gp.predict(u[None, :])
                return float(m[0] - kappa * s[0])

            opt = differential_evolution(lcb, [(0.0, 1.0)] * dim, seed=int(rng.integers(1 << 31)),
                                         maxiter=60, popsize=12, tol=1e-6, polish=True)
            u = np.clip(opt.x, 0, 1)
            # never propose (almost) the same point twice: jitter inside the box
            if min(np.max(np.abs(u - np.asarray(p))) for p in xu) < 0.02:
                u = np.clip(u + rng.normal(0, 0.08, dim), 0, 1)
            proposals.append(u)
            xu.append(u)
            yv.append(float(gp.predict(u[None, :])[0][0]))  # kriging believer
        evaluate(proposals, rnd)
    return res

"""The comparison of the missing-effect workflow: the measured curves on the common grid, the weights, the gap."""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import features as F
from .model import curve_of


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
        pts = point_curves(runs)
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
        return {n: F.to_grid(curve_of(runs_by_s3[self.tests[n]], self.tests[n]), self.grid, self.smooth)
                for n in self.names}

    def vector(self, runs_by_s3: dict) -> np.ndarray:
        return self.stack(self.sim_grids(runs_by_s3))

    def gap_of(self, vec: np.ndarray, ref: np.ndarray | None = None) -> float:
        r = (vec - (self.target if ref is None else ref)) * self.weights
        return float(np.sqrt(np.mean(r ** 2)))


def point_curves(runs: pd.DataFrame) -> dict:
    """(group, u, t, seed) -> {sigma3: curve}."""
    out: dict = {}
    for (g, u, t, seed, s3), d in runs.groupby(["group", "u", "t", "seed", "sigma3_kPa"], sort=False):
        out.setdefault((g, round(u, 12), round(t, 12), int(seed)), {})[float(s3)] = d
    return out

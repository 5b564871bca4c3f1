"""The gap between a simulated and a measured triaxial curve: one number.

misfit(sim, measured) = (w_q e_q + w_v e_v) / (w_q + w_v), with, on a common
axial-strain grid (0 .. the shorter of the two curves, step ``grid_step``):

- e_q = RMSE(q_sim/sigma3_sim - q_meas/sigma3_meas) / max(q_meas/sigma3_meas):
  the stress ratio, so the pressures weigh alike, normalised by the measured
  peak ratio (a 10 % error everywhere gives e_q = 0.1);
- e_v = RMSE(eps_v_sim - eps_v_meas) / max(range(eps_v_meas), EV_FLOOR): the
  volumetric strain normalised by its measured range (floor 0.5 % so an almost
  flat curve does not blow the weight up).

Default weights w_q = w_v = 1 (``calibration.weights``): strength and dilatancy
count the same, as in the paper's Figure 2 where both are fitted by eye.
Each curve is a DataFrame with ``axial_strain``, ``volumetric_strain``,
``deviator_kPa`` and ``sigma3_kPa`` (a column, constant for measured tests).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np
import pandas as pd

EV_FLOOR = 0.005
GRID_STEP = 0.0025


def _ratio(df: pd.DataFrame) -> np.ndarray:
    return df["deviator_kPa"].to_numpy(float) / df["sigma3_kPa"].to_numpy(float)


def common_grid(sim: pd.DataFrame, measured: pd.DataFrame, step: float = GRID_STEP) -> np.ndarray:
    end = min(float(sim["axial_strain"].max()), float(measured["axial_strain"].max()))
    start = max(float(sim["axial_strain"].min()), float(measured["axial_strain"].min()))
    if end - start < 2 * step:
        raise ValueError(f"curves overlap only on axial strain {start:.4f}..{end:.4f}: nothing to compare")
    n = int(np.floor((end - start) / step + 1e-9))
    return start + step * np.arange(n + 1)


def misfit_parts(sim: pd.DataFrame, measured: pd.DataFrame, weights: Mapping | None = None,
                 step: float = GRID_STEP) -> dict:
    """e_q, e_v and the weighted total (see the module doc)."""
    w = {"deviator": 1.0, "volumetric": 1.0, **(weights or {})}
    if w["deviator"] + w["volumetric"] <= 0:
        raise ValueError("misfit weights: deviator + volumetric must be > 0")
    g = common_grid(sim, measured, step)
    xs, xm = sim["axial_strain"].to_numpy(float), measured["axial_strain"].to_numpy(float)
    rs = np.interp(g, xs, _ratio(sim))
    rm = np.interp(g, xm, _ratio(measured))
    vs = np.interp(g, xs, sim["volumetric_strain"].to_numpy(float))
    vm = np.interp(g, xm, measured["volumetric_strain"].to_numpy(float))
    e_q = float(np.sqrt(np.mean((rs - rm) ** 2)) / max(np.max(np.abs(rm)), 1e-9))
    span = float(np.max(vm) - np.min(vm))
    e_v = float(np.sqrt(np.mean((vs - vm) ** 2)) / max(span, EV_FLOOR))
    total = (w["deviator"] * e_q + w["volumetric"] * e_v) / (w["deviator"] + w["volumetric"])
    return {"deviator": e_q, "volumetric": e_v, "total": total, "strain_max": float(g[-1])}


def misfit(sim: pd.DataFrame, measured: pd.DataFrame, weights: Mapping | None = None,
           step: float = GRID_STEP) -> float:
    """Weighted normalised RMSE on q/sigma3 and eps_v over a common strain grid."""
    return misfit_parts(sim, measured, weights, step)["total"]


def mean_curve(curves: list[pd.DataFrame]) -> pd.DataFrame:
    """Point-wise mean of curves on the same strain grid (several seeds)."""
    if len(curves) == 1:
        return curves[0]
    base = curves[0]
    for c in curves[1:]:
        if len(c) != len(base) or not np.allclose(c["axial_strain"], base["axial_strain"]):
            raise ValueError("mean_curve: curves are not on the same axial-strain grid")
    out = base.copy()
    for col in base.columns:
        if col != "axial_strain":
            out[col] = np.mean([c[col].to_numpy(float) for c in curves], axis=0)
    return out

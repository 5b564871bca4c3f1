"""The gap between simulated and measured triaxial curves: feature by feature and as one number.

Curves are compared per test (one confining stress sigma3) on a common grid of
axial strain, as stress ratio q/sigma3 and volumetric strain (contraction +).

One number, the *gap*: a normalised RMS difference over both channels,

    gap = sqrt( (mean[(dq/sigma3)^2] / S_q^2 + mean[dev^2] / S_v^2) / 2 )

with S_q = mean over tests of the measured peak q/sigma3 and S_v = the largest
measured range of volumetric strain (at least 1e-3), so 0.10 reads "10 % of the
curves' own scale". The same normalisation turns the noise levels into gaps.

Features (per test; their gap is the RMS over tests of the relative error):

- ``E50``: secant stiffness q_peak/2 / eps_a at q = q_peak/2 (the small-strain
  stiffness a triaxial test resolves; true small-strain moduli need dynamic tests);
- ``q_peak``: the peak deviator stress;  ``eps_peak``: the axial strain at the peak;
- ``dilatancy``: the largest -d(eps_v)/d(eps_a) after the peak of contraction
  (smoothed over a 2 % strain window); its error is relative to max(|measured|, 0.1);
- ``q_residual``: the mean deviator over the last 2 % of the common strain range.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from burrow.triaxial import strength

FEATURES = ("E50", "q_peak", "eps_peak", "dilatancy", "q_residual")
DILATANCY_FLOOR = 0.1
WINDOW = strength.DILATANCY_WINDOW


_clean = strength.clean
_smooth = strength.smooth


def to_grid(curve: pd.DataFrame, grid: np.ndarray, smooth: float = 0.0) -> dict:
    """A test's curve on the strain grid: q/sigma3 and eps_v.

    ``smooth`` > 0: moving average over that strain window first, applied alike
    to measured and simulated curves (a small DEM specimen's stick-slip
    fluctuations are not what the gap is about).
    """
    s3 = float(curve["sigma3_kPa"].iloc[0])
    x, q = _clean(curve["axial_strain"], curve["deviator_kPa"])
    _, v = _clean(curve["axial_strain"], curve["volumetric_strain"])
    if smooth > 0:
        xs, q = _smooth(x, q, smooth)
        _, v = _smooth(x, v, smooth)
        x = xs
    return {"sigma3_kPa": s3, "ratio": np.interp(grid, x, q) / s3, "ev": np.interp(grid, x, v)}


def common_grid(measured: pd.DataFrame, sim_max_strain: float, n: int) -> np.ndarray:
    """n points from 0 to the largest strain every measured test and the model reach."""
    top = min(float(measured.groupby("test")["axial_strain"].max().min()), float(sim_max_strain))
    if top <= 0.005:
        raise ValueError(f"the measured and simulated curves overlap only up to axial strain {top:.4f}")
    return np.linspace(0.0, top, int(n))


def curve_features(curve: pd.DataFrame, top_strain: float, smooth: float = 0.004) -> dict:
    """The features of one test's curve, read up to ``top_strain``.

    The peak is read on the curve smoothed over ``smooth`` (a noisy curve's
    raw maximum is biased up by its noise).
    """
    x, q = _clean(curve["axial_strain"], curve["deviator_kPa"])
    _, v = _clean(curve["axial_strain"], curve["volumetric_strain"])
    m = x <= top_strain + 1e-12
    x, q, v = x[m], q[m], v[m]
    fx, fq = _smooth(x, q, smooth)
    ip = int(np.argmax(fq))
    qp, ep = float(fq[ip]), float(fx[ip])
    # E50 from the raw curve, first crossing of q_peak / 2
    j = int(np.argmax(q >= qp / 2.0))
    if j == 0:
        e50 = float("nan")
    else:
        e_half = x[j - 1] + (qp / 2.0 - q[j - 1]) * (x[j] - x[j - 1]) / (q[j] - q[j - 1])
        e50 = qp / 2.0 / e_half if e_half > 0 else float("nan")
    dil = strength.max_dilatancy(x, v, WINDOW)
    tail = x >= top_strain - WINDOW
    if tail.sum() < 2:
        tail = np.arange(len(x)) >= len(x) - 2
    return {"E50": e50, "q_peak": qp, "eps_peak": ep, "dilatancy": dil,
            "q_residual": float(q[tail].mean())}


def feature_table(curves: dict, top_strain: float, smooth: float = 0.004) -> pd.DataFrame:
    """Features of several tests: ``curves`` maps test name -> curve DataFrame."""
    rows = []
    for name, c in curves.items():
        f = curve_features(c, top_strain, max(smooth, 0.004))
        f["test"] = name
        f["sigma3_kPa"] = float(c["sigma3_kPa"].iloc[0])
        rows.append(f)
    return pd.DataFrame(rows).set_index("test")


def feature_gaps(sim: pd.DataFrame, meas: pd.DataFrame) -> dict:
    """Per feature, the RMS over tests of the relative error (sim - meas) / scale."""
    out = {}
    for f in FEATURES:
        scale = meas[f].abs()
        if f == "dilatancy":
            scale = scale.clip(lower=DILATANCY_FLOOR)
        rel = (sim[f] - meas[f]) / scale
        out[f] = float(np.sqrt(np.nanmean(rel.to_numpy(float) ** 2)))
    return out


def scales(meas_grid: dict) -> tuple[float, float]:
    """The normalising scales S_q (stress ratio) and S_v (volumetric strain)."""
    sq = float(np.mean([g["ratio"].max() for g in meas_grid.values()]))
    sv = float(max(max(g["ev"].max() - g["ev"].min() for g in meas_grid.values()), 1e-3))
    return max(sq, 1e-6), sv


def residual_vector(sim_grid: dict, meas_grid: dict, sq: float, sv: float) -> np.ndarray:
    """Normalised residuals, both channels of every test, for the fits and the BIC."""
    r = []
    for name, m in meas_grid.items():
        s = sim_grid[name]
        r.append((s["ratio"] - m["ratio"]) / sq)
        r.append((s["ev"] - m["ev"]) / sv)
    return np.concatenate(r)


def gap(sim_grid: dict, meas_grid: dict, sq: float, sv: float) -> float:
    r = residual_vector(sim_grid, meas_grid, sq, sv)
    return float(np.sqrt(np.mean(r ** 2)))


def noise_sd(x, y) -> float:
    """Scatter of a measured curve about a smooth one (difference-based, robust).

    Each point is compared with the straight line through its two neighbours;
    for white noise of s.d. s the difference has s.d. s sqrt(1 + w^2 + (1-w)^2).
    The median absolute difference keeps the curve's own bends (peak, onset
    of dilation) from counting as noise.
    """
    x, y = _clean(x, y)
    if len(x) < 5:
        return 0.0
    x0, x1, x2 = x[:-2], x[1:-1], x[2:]
    w = (x2 - x1) / (x2 - x0)
    d = y[1:-1] - (w * y[:-2] + (1 - w) * y[2:])
    k = np.sqrt(1 + w ** 2 + (1 - w) ** 2)
    return float(1.4826 * np.median(np.abs(d / k)))


def measurement_noise(measured: pd.DataFrame, sq: float, sv: float) -> dict:
    """The measurement's own noise, per channel and as a gap in the metric above."""
    nq, nv = [], []
    for _, c in measured.groupby("test", sort=False):
        s3 = float(c["sigma3_kPa"].iloc[0])
        nq.append(noise_sd(c["axial_strain"], c["deviator_kPa"]) / s3)
        nv.append(noise_sd(c["axial_strain"], c["volumetric_strain"]))
    nq, nv = float(np.sqrt(np.mean(np.square(nq)))), float(np.sqrt(np.mean(np.square(nv))))
    return {"stress_ratio_sd": nq, "volumetric_sd": nv,
            "gap": float(np.sqrt(((nq / sq) ** 2 + (nv / sv) ** 2) / 2))}

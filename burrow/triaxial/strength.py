"""What a triaxial curve says about strength and dilatancy, read one way for measured and simulated curves.

- peak friction angle: sin(phi_peak) = q / (2 sigma3 + q) at the peak of q (drained
  compression, sigma1 = sigma3 + q, no cohesion), the peak read on the curve
  smoothed over ``smooth`` of axial strain (a noisy curve's raw maximum is biased up);
- maximum dilatancy: the largest -d(eps_v)/d(eps_a) after the peak of contraction,
  eps_v smoothed over ``window`` (volumetric strain + = contraction).

The missing-effect workflow's ``dilatancy`` feature and the calibration report use
these functions.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: strain window of the dilatancy slope
DILATANCY_WINDOW = 0.02


def clean(x, y):
    """Sorted by x, repeated x dropped."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    keep = np.concatenate([[True], np.diff(x) > 0])
    return x[keep], y[keep]


def smooth(x, y, width):
    """Moving average over a strain window, on a uniform 0.001 grid.

    The window shrinks towards the ends (symmetric, never padded), so the
    first points keep their slope and the last ones their level.
    """
    fine = np.arange(x[0], x[-1] + 1e-12, 0.001)
    yf = np.interp(fine, x, y)
    h = int(round(width / 0.001)) // 2
    if h >= 1 and len(fine) > 2:
        c = np.concatenate([[0.0], np.cumsum(yf)])
        i = np.arange(len(fine))
        hw = np.minimum(h, np.minimum(i, len(fine) - 1 - i))
        yf = (c[i + hw + 1] - c[i - hw]) / (2 * hw + 1)
    return fine, yf


def max_dilatancy(axial_strain, volumetric_strain, window: float = DILATANCY_WINDOW) -> float:
    x, v = clean(axial_strain, volumetric_strain)
    vx, vv = smooth(x, v, window)
    ic = int(np.argmax(vv))
    if ic >= len(vv) - 2:
        return 0.0
    return float((-np.gradient(vv[ic:], vx[ic:])).max())


def peak(axial_strain, deviator_kPa, width: float = 0.004) -> tuple[float, float]:
    """(q_peak, axial strain at the peak) on the smoothed curve."""
    x, q = clean(axial_strain, deviator_kPa)
    fx, fq = smooth(x, q, width)
    i = int(np.argmax(fq))
    return float(fq[i]), float(fx[i])


def peak_friction_angle_deg(q_peak_kPa: float, sigma3_kPa: float) -> float:
    return math.degrees(math.asin(q_peak_kPa / (2.0 * sigma3_kPa + q_peak_kPa)))


def summary(curve: pd.DataFrame, sigma3_kPa: float, top_strain: float | None = None) -> dict:
    """Peak q, its strain, the peak friction angle and the maximum dilatancy of one curve."""
    c = curve if top_strain is None else curve[curve["axial_strain"] <= top_strain + 1e-12]
    qp, ep = peak(c["axial_strain"], c["deviator_kPa"])
    return {"q_peak_kPa": qp, "eps_peak": ep, "phi_peak_deg": peak_friction_angle_deg(qp, sigma3_kPa),
            "max_dilatancy": max_dilatancy(c["axial_strain"], c["volumetric_strain"])}

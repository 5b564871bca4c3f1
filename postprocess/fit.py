"""Least-squares polynomial fit with its coefficient of determination R^2."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as P


@dataclass(frozen=True)
class PolyFit:
    """y ~ sum_k coeffs[k] x^k (coefficients in ascending order)."""

    coeffs: np.ndarray
    r2: float
    n: int

    @property
    def order(self) -> int:
        return len(self.coeffs) - 1

    def __call__(self, x) -> np.ndarray:
        return P.polyval(np.asarray(x, dtype=float), self.coeffs)

    def label(self, x_name: str = "z", fmt: str = ".3g") -> str:
        terms = []
        for k, c in enumerate(self.coeffs):
            terms.append(f"{c:{fmt}}" + ("" if k == 0 else f" {x_name}" + ("" if k == 1 else f"$^{k}$")))
        return " + ".join(terms).replace("+ -", "- ")


def r_squared(y, y_fit) -> float:
    """1 - SS_res / SS_tot; NaN when y is constant (R^2 undefined)."""
    y = np.asarray(y, dtype=float)
    y_fit = np.asarray(y_fit, dtype=float)
    ss_res = float(np.sum((y - y_fit) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    if ss_tot == 0.0:
        return float("nan")
    return 1.0 - ss_res / ss_tot


def polyfit_r2(x, y, order: int = 2) -> PolyFit:
    """Fit a polynomial of ``order`` to (x, y) by least squares; needs order + 1 distinct x."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of the same length (got {x.shape} and {y.shape})")
    if order < 0:
        raise ValueError(f"polynomial order must be >= 0 (got {order})")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if np.unique(x).size < order + 1:
        raise ValueError(f"a polynomial of order {order} needs at least {order + 1} distinct x values "
                         f"(got {np.unique(x).size})")
    coeffs = P.polyfit(x, y, order)
    return PolyFit(coeffs=np.asarray(coeffs), r2=r_squared(y, P.polyval(x, coeffs)), n=int(x.size))

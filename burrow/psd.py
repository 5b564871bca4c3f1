"""The particle size distribution (PSD) of Ottawa F65 sand, as data.

The grading is a 9-point cumulative mass curve (``data/ottawa_f65_grading``).
:func:`load_grading` cleans it; a :class:`Psd` is a cumulative *mass* distribution
F(d) interpolated log-linearly between its points (mass fraction linear in ln d,
the way grading curves are drawn), so every operation here is exact for that
piecewise curve:

* ``Psd.scaled(scale_factor, truncate_below_mm)``: sizes multiplied by the factor,
  fines removed and the rest renormalised. ``truncate_below_mm`` is an
  **unscaled** (real sand) diameter, so the truncated fraction of the curve is the
  same whatever the scale factor (the paper scaled by 25 and truncated the fines
  without saying where; see ``DEFAULT_TRUNCATE_BELOW_MM``).
* :func:`sample_diameters`: n diameters whose *mass* distribution is F (the
  number density is the mass density divided by d^3; drawn by inverse transform).
* :func:`discrete_bins`: a few sizes and mass fractions, for LIGGGHTS
  ``fix particletemplate/sphere`` + ``fix particledistribution/discrete``
  (LIGGGHTS reads those weights as mass fractions).
* :func:`d50`, :func:`cu` (D60/D10) and :func:`ks_distance` (Kolmogorov-Smirnov
  distance between a sample's cumulative mass (or number) curve and F).

Sizes: the ``Psd`` keeps diameters in mm; :func:`sample_diameters` and
:func:`discrete_bins` return metres (LIGGGHTS SI units).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import DATA

GRADING_DIR_CANDIDATES = (DATA / "ottawa_f65_grading",)
GRADING_FILE = "cumulative_mass.csv"

#: Above this size the digitised curve is not monotone; the data README says to
#: treat everything above it as 100 % finer.
CAP_ABOVE_MM = 0.5

#: Default truncation (unscaled diameter, mm): the finest 12 % of the mass (below
#: 0.15 mm, about D12 of the real sand) is removed. Why: the smallest particle
#: sets the timestep (dt ~ r_min) and the fines dominate the particle count; at
#: 0.15 mm the smallest-to-D50 ratio is about 0.67, so the scaled bed keeps the
#: sand's uniformity (Cu 1.68 of the cleaned curve -> 1.50; D50 0.213 -> 0.225 mm)
#: while the timestep stays within a factor 1.5 of the D50 particle's. Published
#: D50 (0.20 mm) and Cu (1.62) are for the full curve. At the paper's 343,125
#: particles and porosity 0.412 this gives a bed of about 0.044 m^3 (a 0.38 m
#: diameter for height = diameter).
DEFAULT_TRUNCATE_BELOW_MM = 0.15

PUBLISHED_D50_MM = 0.20
PUBLISHED_CU = 1.62


def _grading_path(path: str | Path | None) -> Path:
    if path is not None:
        p = Path(path)
        return p / GRADING_FILE if p.is_dir() else p
    for d in GRADING_DIR_CANDIDATES:
        if (d / GRADING_FILE).exists():
            return d / GRADING_FILE
    raise FileNotFoundError(
        "Ottawa F65 grading not found; looked in " + ", ".join(str(d) for d in GRADING_DIR_CANDIDATES)
    )


def load_grading(path: str | Path | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read and clean the grading: ``(diam_mm, frac_finer)`` with frac in [0, 1].

    Cleaning: sort by size; every point above ``CAP_ABOVE_MM`` is replaced by one
    point (0.5 mm, 100 %), as the data README prescribes (the digitised tail is
    not monotone); the curve is made non-decreasing (running maximum).
    """
    rows = []
    with open(_grading_path(path), newline="") as f:
        for row in csv.DictReader(f):
            rows.append((float(row["diameter_mm"]), float(row["percent_finer_by_mass"]) / 100.0))
    rows.sort()
    d = np.array([r[0] for r in rows])
    F = np.array([r[1] for r in rows])
    keep = d < CAP_ABOVE_MM
    d = np.append(d[keep], CAP_ABOVE_MM)
    F = np.append(np.clip(F[keep], 0.0, 1.0), 1.0)
    F = np.maximum.accumulate(F)
    return d, F


@dataclass(frozen=True)
class Psd:
    """A cumulative mass distribution: F(diam_mm[i]) = frac[i], log-linear between.

    ``frac[0]`` may be > 0 (mass finer than the smallest listed size, of unknown
    shape): :meth:`scaled` always truncates at or above ``diam_mm[0]``, which makes
    ``frac[0] == 0`` for every PSD used in a simulation.
    """

    diam_mm: np.ndarray
    frac: np.ndarray
    scale_factor: float = 1.0
    truncate_below_mm: float | None = None  # unscaled

    @classmethod
    def ottawa_f65(cls, path: str | Path | None = None) -> "Psd":
        d, F = load_grading(path)
        return cls(d, F)

    # -- the curve -------------------------------------------------------
    def cdf(self, d_mm) -> np.ndarray:
        """Mass fraction finer than ``d_mm`` (log-linear interpolation, 0/1 outside)."""
        x = np.log(np.asarray(d_mm, dtype=float))
        F = np.interp(x, np.log(self.diam_mm), self.frac, left=0.0, right=1.0)
        return np.where(np.asarray(d_mm) < self.diam_mm[0], 0.0, F)

    def quantile(self, p) -> np.ndarray:
        """Diameter (mm) with mass fraction ``p`` finer (inverse of :meth:`cdf`)."""
        p = np.asarray(p, dtype=float)
        F, i = np.unique(self.frac, return_index=True)  # strictly increasing part
        x = np.log(self.diam_mm)[i]
        return np.exp(np.interp(p, F, x))

    @property
    def d_min_mm(self) -> float:
        return float(self.diam_mm[0])

    @property
    def d_max_mm(self) -> float:
        return float(self.diam_mm[np.argmax(self.frac >= 1.0)])

    # -- scaling and truncation -----------------------------------------
    def scaled(self, scale_factor: float, truncate_below_mm: float | None = DEFAULT_TRUNCATE_BELOW_MM) -> "Psd":
        """Sizes x ``scale_factor``; mass below ``truncate_below_mm`` (UNSCALED mm) removed.

        The remaining curve is renormalised to 0..1. ``None`` or a value at or below
        the smallest listed size truncates at that size (the fines below the first
        point have no known shape).
        """
        if not scale_factor > 0:
            raise ValueError(f"invalid setting psd_scale_factor: {scale_factor} (allowed: > 0)")
        if self.scale_factor != 1.0 or self.truncate_below_mm is not None:
            raise ValueError("scaled() applies to the unscaled grading only")
        d, F = self.diam_mm, self.frac
        dt = d[0] if truncate_below_mm is None else max(float(truncate_below_mm), d[0])
        if dt >= self.d_max_mm:
            raise ValueError(
                f"invalid setting truncate_below_mm: {truncate_below_mm} (allowed: below the largest size {self.d_max_mm} mm)"
            )
        Ft = float(self.cdf(dt))
        keep = d > dt
        dn = np.concatenate([[dt], d[keep]])
        Fn = (np.concatenate([[Ft], F[keep]]) - Ft) / (1.0 - Ft)
        Fn = np.clip(Fn, 0.0, 1.0)
        # drop repeated 100 % points beyond the first
        last = int(np.argmax(Fn >= 1.0))
        dn, Fn = dn[: last + 1], Fn[: last + 1]
        Fn[-1] = 1.0
        return Psd(dn * scale_factor, Fn, float(scale_factor), float(dt))

    # -- size indices ----------------------------------------------------
    def d_at(self, percent: float) -> float:
        return float(self.quantile(percent / 100.0))

    def to_dict(self) -> dict:
        return {
            "diam_mm": [float(x) for x in self.diam_mm],
            "frac_finer": [float(x) for x in self.frac],
            "scale_factor": self.scale_factor,
            "truncate_below_mm_unscaled": self.truncate_below_mm,
            "d50_mm": d50(self),
            "cu": cu(self),
        }


def scaled(scale_factor: float, truncate_below_mm: float | None = DEFAULT_TRUNCATE_BELOW_MM,
           path: str | Path | None = None) -> Psd:
    """The Ottawa F65 PSD scaled by ``scale_factor``, truncated below ``truncate_below_mm`` (unscaled)."""
    return Psd.ottawa_f65(path).scaled(scale_factor, truncate_below_mm)


def d50(psd: Psd) -> float:
    """Median diameter by mass (mm)."""
    return psd.d_at(50)


def cu(psd: Psd) -> float:
    """Coefficient of uniformity D60/D10 (by mass)."""
    return psd.d_at(60) / psd.d_at(10)


# -- sampling ----------------------------------------------------------------
def _segments(psd: Psd):
    """Per log-linear segment: ln-size bounds, mass weight, relative number weight."""
    x = np.log(psd.diam_mm)
    a, b = x[:-1], x[1:]
    w = np.diff(psd.frac)
    ok = (w > 0) & (b > a)
    a, b, w = a[ok], b[ok], w[ok]
    # mass density uniform in ln d within a segment; number density ∝ mass / d^3
    num = w / (b - a) * (np.exp(-3 * a) - np.exp(-3 * b)) / 3.0
    return a, b, w, num


def sample_diameters(psd: Psd, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` diameters (metres) whose cumulative MASS distribution is ``psd``.

    Exact inverse-transform sampling of the number density implied by the
    piecewise log-linear mass curve (number density ∝ dF/dln d · d^-3). The
    result is sorted by nothing: the order is the draw order, so a seed gives one
    sequence.
    """
    a, b, _, num = _segments(psd)
    p = num / num.sum()
    seg = rng.choice(len(p), size=n, p=p)
    u = rng.random(n)
    ea, eb = np.exp(-3 * a[seg]), np.exp(-3 * b[seg])
    x = -np.log(ea - u * (ea - eb)) / 3.0  # inverse CDF of density ∝ e^{-3x} on [a, b]
    return np.exp(x) * 1e-3


def mean_volume_m3(psd: Psd) -> float:
    """Mean particle volume (m^3) of the number distribution implied by ``psd``."""
    a, b, w, num = _segments(psd)
    # mass per segment w (per unit total mass); number per segment ∝ num with the
    # same normalisation: V_mean = total volume / total number = (pi/6 * 1) / sum(num)
    # where num carries d in mm: number ∝ w/(b-a) ∫ e^{-3x} dx  (per pi/6 mm^3)
    return float(np.pi / 6.0 / num.sum()) * 1e-9


def discrete_bins(psd: Psd, nbins: int) -> tuple[np.ndarray, np.ndarray]:
    """``nbins`` sizes (metres) and their mass fractions (sum 1).

    The curve is cut into ``nbins`` equal-mass slices; each slice is represented by
    the diameter that keeps its number-weighted d^3 (so the slice's mass and count
    are both right). Use as ``fix particletemplate/sphere ... radius constant r_i``
    + ``fix particledistribution/discrete seed nbins t_i w_i``.
    """
    if nbins < 1:
        raise ValueError("nbins must be >= 1")
    edges = np.linspace(0.0, 1.0, nbins + 1)
    diam, frac = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        # integrate mass (∝ dF) and number (∝ dF / d^3) over the slice
        ps = np.linspace(lo, hi, 401)
        ds = psd.quantile(ps)
        dp = np.diff(ps)
        dmid = np.sqrt(ds[:-1] * ds[1:])
        mass = dp.sum()
        number = (dp / dmid**3).sum()
        diam.append((mass / number) ** (1.0 / 3.0))
        frac.append(hi - lo)
    return np.array(diam) * 1e-3, np.array(frac)


def ks_distance(psd: Psd, diameters, by: str = "mass") -> float:
    """Kolmogorov-Smirnov distance between a sample and ``psd``.

    ``diameters`` in metres. ``by='mass'``: the sample's cumulative mass fraction
    (weights d^3) against F, the way a sieve grading is compared; ``by='number'``:
    the sample's empirical number CDF against the number CDF implied by F.
    The supremum is taken at the sample sizes (both sides of each jump).
    """
    d = np.sort(np.asarray(diameters, dtype=float)) * 1e3
    if d.size == 0:
        raise ValueError("no diameters")
    if by == "mass":
        w = d**3
    elif by == "number":
        w = np.ones_like(d)
    else:
        raise ValueError("by must be 'mass' or 'number'")
    c = np.cumsum(w) / w.sum()
    c_before = np.concatenate([[0.0], c[:-1]])
    target = psd.cdf(d) if by == "mass" else number_cdf(psd, d)
    return float(max(np.max(np.abs(c - target)), np.max(np.abs(c_before - target))))


def number_cdf(psd: Psd, d_mm) -> np.ndarray:
    """Number fraction finer than ``d_mm`` implied by the mass curve."""
    a, b, w, num = _segments(psd)
    x = np.log(np.asarray(d_mm, dtype=float))[..., None]
    xc = np.clip(x, a, b)
    part = w / (b - a) * (np.exp(-3 * a) - np.exp(-3 * xc)) / 3.0
    return part.sum(axis=-1) / num.sum()

"""The penetrator's shape: a shell profile plus a 60-degree-style conical foot.

A case is one entry of ``cases:`` in the configuration (lengths in mm, as in
the paper). This module checks it and turns it into the exact, analytic
surface of revolution in metres, in the chamber frame: axis x = y = 0, z up,
the foot's tip at ``tip_z_m``, the foot from the tip to ``tip_z_m + lc`` and
the shell from there to ``tip_z_m + lc + ls``.

Shapes of the shell:

* ``cylinder``  -- diameter ``w1_mm`` (``w2_mm``, ``w3_mm`` may be given, equal to it);
* ``spheroid``  -- a prolate spheroid truncated at both ends: equator diameter
  ``w2_mm`` at mid-length, end diameters ``w1_mm`` (top) = ``w3_mm`` (bottom);
  radial semi-axis a = w2/2, axial semi-axis c from (w1/2)^2 = a^2 (1 - (ls/2)^2/c^2);
* ``waisted``   -- the spheroid's arc mirrored about the end radius, a concave shell:
  waist diameter ``w2_mm`` < ``w1_mm`` = ``w3_mm`` at mid-length,
  r(z) = w1 - r_sph(z) (w1 a diameter, r radii), r_sph the spheroid above with
  equator 2 w1 - w2 (same ends, same length): a spheroid's bulge and the waist of
  the waisted shell with the same |w2 - w1| are mirror images, so spheroid /
  cylinder / waisted is one rule in w2 (the shell-curvature sweep, sweep/shapes.py);
* ``profile``   -- ``profile_mm: [[z, diameter], ...]``, z upward from the shell
  bottom (first z = 0, strictly increasing), joined by ``interpolation``
  (``pchip``: smooth, monotone between points, no overshoot; ``linear``: cones).

The foot is a cone of length ``lc_mm`` whose top diameter is the shell's bottom
diameter. Bad input raises :class:`burrow.config.ConfigError` naming the
setting (``cases.<name>.<key>``) and the allowed range.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from burrow.config import ConfigError

MM = 1.0e-3
SHAPES = ("cylinder", "spheroid", "profile", "waisted")
INTERPOLATIONS = ("pchip", "linear")
_KEYS = {"shape", "label", "w1_mm", "w2_mm", "w3_mm", "ls_mm", "lc_mm", "profile_mm", "interpolation"}
# relative tolerance for "equal" lengths given twice (w1 = w3, ls = last profile z)
_EQ_TOL = 1e-9


def _err(where: str, msg: str) -> ConfigError:
    return ConfigError(f"{where}: {msg}")


def _positive(case: dict, where: str, key: str, required: bool = True) -> float | None:
    if key not in case or case[key] is None:
        if required:
            raise _err(f"{where}.{key}", "missing (allowed: a number > 0, in mm)")
        return None
    v = case[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _err(f"{where}.{key}", f"must be a number > 0, in mm (got {v!r})")
    if v <= 0:
        raise _err(f"{where}.{key}", f"must be > 0 (got {v:g})")
    return float(v)


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= _EQ_TOL * max(abs(a), abs(b))


@dataclass(frozen=True)
class Penetrator:
    """The analytic shape of one case (all lengths in metres)."""

    name: str
    shape: str
    label: str
    ls: float                 # shell length
    lc: float                 # foot (cone) length
    r_bottom: float           # shell bottom radius = foot top radius
    r_top: float              # shell top radius
    r_max: float              # largest shell radius
    tip_z: float = 0.0        # height of the foot's tip
    # spheroid (waisted: its mirrored spheroid's): radial and axial semi-axes;
    # profile: the points and interpolant
    a: float = 0.0
    c: float = 0.0
    z_points: tuple = ()      # profile z (m, from the shell bottom)
    r_points: tuple = ()      # profile radii (m)
    interpolation: str = "linear"
    source: dict = field(default_factory=dict, compare=False, repr=False)

    # ---- frame ---------------------------------------------------------
    @property
    def z_joint(self) -> float:
        """Height of the foot-shell joint (the foot's top = the shell's bottom)."""
        return self.tip_z + self.lc

    @property
    def z_top(self) -> float:
        return self.tip_z + self.lc + self.ls

    @property
    def cone_half_angle_deg(self) -> float:
        return math.degrees(math.atan2(self.r_bottom, self.lc))

    def at_tip(self, tip_z_m: float) -> "Penetrator":
        """The same shape with the tip at another height."""
        return dataclasses.replace(self, tip_z=float(tip_z_m))

    # ---- the lateral surfaces, r(z) -------------------------------------
    def shell_radius(self, z_local):
        """Shell radius (m) at height ``z_local`` (m) above the shell bottom."""
        z = np.asarray(z_local, dtype=float)
        if self.shape == "cylinder":
            r = np.full_like(z, self.r_bottom)
        elif self.shape in ("spheroid", "waisted"):
            u = (z - 0.5 * self.ls) / self.c
            r = self.a * np.sqrt(np.clip(1.0 - u * u, 0.0, None))
            if self.shape == "waisted":
                r = 2.0 * self.r_bottom - r
        elif self.interpolation == "linear":
            r = np.interp(z, self.z_points, self.r_points)
        else:
            r = self._pchip(z)
        return r

    def shell_slope(self, z_local):
        """dr/dz of the shell at ``z_local`` (analytic where possible)."""
        z = np.asarray(z_local, dtype=float)
        if self.shape == "cylinder":
            return np.zeros_like(z)
        if self.shape in ("spheroid", "waisted"):
            u = (z - 0.5 * self.ls) / self.c
            r = self.a * np.sqrt(np.clip(1.0 - u * u, 1e-300, None))
            s = -self.a * self.a * (z - 0.5 * self.ls) / (self.c * self.c * r)
            return -s if self.shape == "waisted" else s
        if self.interpolation == "linear":
            zp, rp = np.asarray(self.z_points), np.asarray(self.r_points)
            k = np.clip(np.searchsorted(zp, z, side="right") - 1, 0, len(zp) - 2)
            return (rp[k + 1] - rp[k]) / (zp[k + 1] - zp[k])
        return self._pchip.derivative()(z)

    def shell_second_derivative(self, z_local):
        """d2r/dz2 of the shell at ``z_local`` (1/m): < 0 convex (fusiform), > 0 waisted."""
        z = np.asarray(z_local, dtype=float)
        if self.shape == "cylinder":
            return np.zeros_like(z)
        if self.shape in ("spheroid", "waisted"):
            u = (z - 0.5 * self.ls) / self.c
            d2 = -self.a / (self.c * self.c * np.clip(1.0 - u * u, 1e-300, None) ** 1.5)
            return -d2 if self.shape == "waisted" else d2
        if self.interpolation == "linear":
            return np.zeros_like(z)
        return self._pchip.derivative(2)(z)

    @property
    def r_mid(self) -> float:
        """Shell radius at mid-length (w2 / 2 of the paper's shapes)."""
        return float(self.shell_radius(0.5 * self.ls))

    def foot_radius(self, z_above_tip):
        """Foot radius (m) at height ``z_above_tip`` (m) above the tip."""
        z = np.asarray(z_above_tip, dtype=float)
        return self.r_bottom * z / self.lc

    def radius(self, z):
        """Penetrator radius (m) at chamber height ``z`` (m); 0 above and below it."""
        z = np.asarray(z, dtype=float)
        zf = z - self.tip_z
        zs = z - self.z_joint
        r = np.where((zf >= 0) & (zf < self.lc), self.foot_radius(np.clip(zf, 0, self.lc)), 0.0)
        r = np.where((zs >= 0) & (zs <= self.ls), self.shell_radius(np.clip(zs, 0, self.ls)), r)
        return r

    @property
    def _pchip(self):
        # cached by hand: the dataclass is frozen
        f = self.__dict__.get("_pchip_cache")
        if f is None:
            from scipy.interpolate import PchipInterpolator  # late: the config checks load this module

            f = PchipInterpolator(np.asarray(self.z_points), np.asarray(self.r_points))
            object.__setattr__(self, "_pchip_cache", f)
        return f

    def shell_samples(self, spacing: float) -> np.ndarray:
        """Local z of the shell, about ``spacing`` apart, every kink exactly once."""
        b = self.shell_breaks()
        pieces = [np.linspace(z0, z1, max(2, int(math.ceil((z1 - z0) / spacing)) + 1))[:-1]
                  for z0, z1 in zip(b[:-1], b[1:])]
        return np.concatenate(pieces + [np.array([b[-1]])])

    def shell_breaks(self) -> list[float]:
        """Local z where the shell profile may have a kink (kept as mesh edges)."""
        if self.shape == "profile" and self.interpolation == "linear":
            return list(self.z_points)
        return [0.0, self.ls]

    # ---- exact integrals (for the report; the tests use the STL) ---------
    def shell_volume(self) -> float:
        if self.shape == "cylinder":
            return math.pi * self.r_bottom ** 2 * self.ls
        if self.shape == "spheroid":
            h = 0.5 * self.ls
            return math.pi * self.a ** 2 * (2 * h - 2 * h ** 3 / (3 * self.c ** 2))
        if self.shape == "waisted":
            # pi int (2 R - s)^2 dz, s the mirrored spheroid's radius: int s dz is an ellipse segment
            h, R, u0 = 0.5 * self.ls, self.r_bottom, 0.5 * self.ls / self.c
            int_s = self.a * self.c * (u0 * math.sqrt(1 - u0 * u0) + math.asin(u0))
            int_s2 = self.a ** 2 * (2 * h - 2 * h ** 3 / (3 * self.c ** 2))
            return math.pi * (4 * R * R * 2 * h - 4 * R * int_s + int_s2)
        z, w = _gauss(self)
        return float(np.sum(w * math.pi * self.shell_radius(z) ** 2))

    def shell_area(self) -> float:
        """Lateral area plus the two closing discs."""
        return self.shell_lateral_area() + math.pi * (self.r_bottom ** 2 + self.r_top ** 2)

    def shell_lateral_area(self) -> float:
        """Area of the shell's surface of revolution (the part that opens)."""
        z, w = _gauss(self)
        return float(np.sum(w * 2 * math.pi * self.shell_radius(z)
                            * np.sqrt(1 + self.shell_slope(z) ** 2)))

    def foot_volume(self) -> float:
        return math.pi * self.r_bottom ** 2 * self.lc / 3.0

    def foot_area(self) -> float:
        slant = math.hypot(self.r_bottom, self.lc)
        return math.pi * self.r_bottom * slant + math.pi * self.r_bottom ** 2

    def dims_mm(self) -> dict:
        """The paper's dimensions (mm), for tables and figures."""
        return {
            "w1_mm": 2e3 * self.r_top,
            "w2_mm": 2e3 * (self.r_mid if self.shape == "waisted" else self.r_max),
            "w3_mm": 2e3 * self.r_bottom,
            "ls_mm": 1e3 * self.ls,
            "lc_mm": 1e3 * self.lc,
            "cone_angle_deg": 2 * self.cone_half_angle_deg,
        }


def _gauss(p: Penetrator, n: int = 64):
    """Gauss-Legendre nodes and weights over the shell length, per smooth piece."""
    x, w = np.polynomial.legendre.leggauss(n)
    breaks = sorted(set(p.shell_breaks()) | (set(p.z_points) if p.z_points else set()))
    zs, ws = [], []
    for z0, z1 in zip(breaks[:-1], breaks[1:]):
        zs.append(0.5 * (z1 - z0) * x + 0.5 * (z1 + z0))
        ws.append(0.5 * (z1 - z0) * w)
    return np.concatenate(zs), np.concatenate(ws)


def penetrator(case: dict, name: str = "case", tip_z_m: float = 0.0,
               where: str | None = None) -> Penetrator:
    """Check one case entry and build its shape. Raises ConfigError on bad input."""
    where = where or f"cases.{name}"
    if not isinstance(case, dict):
        raise _err(where, f"must be a mapping of settings (got {case!r})")
    unknown = sorted(set(case) - _KEYS)
    if unknown:
        raise _err(f"{where}.{unknown[0]}", f"unknown setting (allowed keys: {', '.join(sorted(_KEYS))})")
    shape = case.get("shape")
    if shape not in SHAPES:
        raise _err(f"{where}.shape", f"must be one of {', '.join(SHAPES)} (got {shape!r})")
    if isinstance(tip_z_m, bool) or not isinstance(tip_z_m, (int, float)) or not math.isfinite(tip_z_m):
        raise _err("meshes.tip_z_m", f"must be a finite number, in m (got {tip_z_m!r})")
    lc = _positive(case, where, "lc_mm") * MM
    label = str(case.get("label") or name)
    common = dict(name=name, shape=shape, label=label, lc=lc, tip_z=float(tip_z_m), source=dict(case))

    if shape == "cylinder":
        w1 = _positive(case, where, "w1_mm")
        ls = _positive(case, where, "ls_mm")
        for key in ("w2_mm", "w3_mm"):
            w = _positive(case, where, key, required=False)
            if w is not None and not _same(w, w1):
                raise _err(f"{where}.{key}", f"a cylinder needs {key} = w1_mm = {w1:g} (got {w:g})")
        r = 0.5 * w1 * MM
        return Penetrator(ls=ls * MM, r_bottom=r, r_top=r, r_max=r, **common)

    if shape == "spheroid":
        w1 = _positive(case, where, "w1_mm")
        w2 = _positive(case, where, "w2_mm")
        w3 = _positive(case, where, "w3_mm")
        ls = _positive(case, where, "ls_mm")
        if not _same(w1, w3):
            raise _err(f"{where}.w3_mm", f"a spheroid truncated symmetrically needs w3_mm = w1_mm = {w1:g} (got {w3:g})")
        if not w2 > w1:
            raise _err(f"{where}.w2_mm", f"a spheroid needs w2_mm > w1_mm = {w1:g} (got {w2:g}); use shape cylinder for w2 = w1")
        a = 0.5 * w2 * MM
        c = 0.5 * ls * MM / math.sqrt(1.0 - (w1 / w2) ** 2)
        r = 0.5 * w1 * MM
        return Penetrator(ls=ls * MM, r_bottom=r, r_top=r, r_max=a, a=a, c=c, **common)

    if shape == "waisted":
        w1 = _positive(case, where, "w1_mm")
        w2 = _positive(case, where, "w2_mm")
        w3 = _positive(case, where, "w3_mm")
        ls = _positive(case, where, "ls_mm")
        if not _same(w1, w3):
            raise _err(f"{where}.w3_mm", f"a waisted shell (symmetric) needs w3_mm = w1_mm = {w1:g} (got {w3:g})")
        if not w2 < w1:
            raise _err(f"{where}.w2_mm", f"a waisted shell needs 0 < w2_mm < w1_mm = {w1:g} (got {w2:g}); "
                                         f"use shape cylinder for w2 = w1, spheroid for w2 > w1")
        # the mirrored spheroid: equator 2 w1 - w2, the same ends and length
        a = 0.5 * (2 * w1 - w2) * MM
        c = 0.5 * ls * MM / math.sqrt(1.0 - (w1 / (2 * w1 - w2)) ** 2)
        r = 0.5 * w1 * MM
        return Penetrator(ls=ls * MM, r_bottom=r, r_top=r, r_max=r, a=a, c=c, **common)

    # shape == "profile"
    key = f"{where}.profile_mm"
    pts = case.get("profile_mm")
    if not isinstance(pts, (list, tuple)) or len(pts) < 2:
        raise _err(key, f"needs at least two [z, diameter] points, in mm (got {pts!r})")
    zs, ds = [], []
    for i, pt in enumerate(pts):
        if (not isinstance(pt, (list, tuple)) or len(pt) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in pt)):
            raise _err(f"{key}[{i}]", f"must be a pair [z, diameter] of numbers, in mm (got {pt!r})")
        zs.append(float(pt[0]))
        ds.append(float(pt[1]))
    if zs[0] != 0.0:
        raise _err(f"{key}[0]", f"z must start at 0 (the shell bottom) (got {zs[0]:g})")
    for i in range(1, len(zs)):
        if not zs[i] > zs[i - 1]:
            raise _err(f"{key}[{i}]", f"z must be strictly increasing (got {zs[i]:g} after {zs[i - 1]:g})")
    for i, d in enumerate(ds):
        if d <= 0:
            raise _err(f"{key}[{i}]", f"diameter must be > 0 (got {d:g})")
    interp = case.get("interpolation", "pchip")
    if interp not in INTERPOLATIONS:
        raise _err(f"{where}.interpolation", f"must be one of {', '.join(INTERPOLATIONS)} (got {interp!r})")
    ls_given = _positive(case, where, "ls_mm", required=False)
    if ls_given is not None and not _same(ls_given, zs[-1]):
        raise _err(f"{where}.ls_mm", f"must equal the last profile z = {zs[-1]:g} (got {ls_given:g}); or leave it out")
    for k in ("w1_mm", "w2_mm", "w3_mm"):
        if k in case:
            raise _err(f"{where}.{k}", "not used by shape profile (the diameters come from profile_mm)")
    zm = tuple(z * MM for z in zs)
    rm = tuple(0.5 * d * MM for d in ds)
    # pchip never overshoots the points, so the largest radius is a point's
    return Penetrator(ls=zm[-1], r_bottom=rm[0], r_top=rm[-1], r_max=max(rm),
                      z_points=zm, r_points=rm, interpolation=interp, **common)


def shell_radius(case: dict, z, name: str = "case"):
    """Shell radius (m) of a case entry at height z (m) above the shell bottom."""
    return penetrator(case, name).shell_radius(z)


def foot_radius(case: dict, z, name: str = "case"):
    """Foot radius (m) of a case entry at height z (m) above the tip."""
    return penetrator(case, name).foot_radius(z)


def radius(case: dict, z, tip_z_m: float = 0.0, name: str = "case"):
    """Penetrator radius (m) at chamber height z (m), tip at ``tip_z_m``."""
    return penetrator(case, name, tip_z_m).radius(z)


def penetrators(cfg: dict) -> dict[str, Penetrator]:
    """All cases of a (resolved) configuration, checked, tip at ``meshes.tip_z_m``."""
    cases = cfg.get("cases")
    if not isinstance(cases, dict) or not cases:
        raise _err("cases", f"needs at least one case entry (got {cases!r})")
    tip = cfg.get("meshes", {}).get("tip_z_m", 0.0)
    return {name: penetrator(case, name, tip) for name, case in cases.items()}

"""The study's mirror symmetry (issue 30): the whole chamber, a half or a quarter.

The penetrator and its opening are axisymmetric, so the chamber has mirror
symmetry about every vertical plane through the axis. ``study.symmetry`` picks
the part that is simulated:

* ``full``: the whole chamber (the default; nothing is cut);
* ``half``: y >= 0, one mirror plane y = 0;
* ``quarter``: x >= 0 and y >= 0, mirror planes x = 0 and y = 0.

The mirror planes are frictionless walls without rolling resistance (the decks'
``mirror_x`` / ``mirror_y`` primitive planes). The chamber's radius and the bed's
depth stay the scale's; only the angle changes, so the wedge holds 1 / factor
of the grains and of the triangles, and a force summed on the part-penetrator
times the factor is the whole penetrator's (vertical forces, F_exp); lateral
forces and moments cancel by symmetry.

This module is the one place for the rule: the modes, their factor, the planes,
the wedge's test and the deck variables.
"""
from __future__ import annotations

import math

import numpy as np

from burrow.config import ConfigError

#: mode -> (factor, mirror plane x = 0, mirror plane y = 0)
MODES = {"full": (1, False, False), "half": (2, False, True), "quarter": (4, True, True)}
DEFAULT = "full"


def mode_of(cfg: dict | None) -> str:
    """``study.symmetry`` of a configuration (``full`` when absent), checked."""
    m = ((cfg or {}).get("study") or {}).get("symmetry", DEFAULT)
    if m is None:
        m = DEFAULT
    if m not in MODES:
        raise ConfigError(f"invalid setting study.symmetry: {m!r} (allowed: {', '.join(MODES)})")
    return m


def factor(mode: str) -> int:
    """How many copies of the part make the whole (1, 2 or 4)."""
    return MODES[mode][0]


def angle(mode: str) -> float:
    """The wedge's opening angle about the axis (rad): 2 pi / factor."""
    return 2.0 * math.pi / factor(mode)


def planes(mode: str) -> tuple[bool, bool]:
    """(mirror plane x = 0, mirror plane y = 0)."""
    return MODES[mode][1], MODES[mode][2]


def in_wedge(x, y, mode: str, margin: float | np.ndarray = 0.0) -> np.ndarray:
    """True where a point (or a sphere of radius ``margin``) lies in the wedge."""
    mx, my = planes(mode)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.ones(np.broadcast(x, y).shape, dtype=bool)
    if mx:
        ok &= x >= margin
    if my:
        ok &= y >= margin
    return ok


def deck_variables(mode: str) -> dict:
    """The decks' -var values for the mirror planes; none for ``full``, so a whole
    chamber's decks run with exactly the variables they had before."""
    if mode == DEFAULT:
        return {}
    mx, my = planes(mode)
    return {"mirror_x": int(mx), "mirror_y": int(my)}


def record(mode: str) -> dict:
    """The keys a report records for a cut domain (empty for ``full``)."""
    if mode == DEFAULT:
        return {}
    return {"symmetry": mode, "symmetry_factor": factor(mode)}


def mode_of_report(report: dict) -> str:
    """The symmetry a bed was prepared in (its sample_report.json; ``full`` when absent)."""
    return str(report.get("symmetry", DEFAULT))


def mode_of_points(xyz: np.ndarray, tol: float = 1e-9) -> str:
    """The symmetry a body's points (a mesh's nodes) were cut to: from which sides
    of the planes x = 0 and y = 0 they reach."""
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    cut_x, cut_y = bool(xyz[:, 0].min() >= -tol), bool(xyz[:, 1].min() >= -tol)
    for m, (_, mx, my) in MODES.items():
        if (mx, my) == (cut_x, cut_y):
            return m
    return "cut on x = 0 only (no such mode)"


def check_bed(cfg: dict, report: dict) -> str:
    """The study's symmetry, which must be the bed's."""
    m, b = mode_of(cfg), mode_of_report(report)
    if m != b:
        raise ConfigError(f"invalid setting study.symmetry: {m!r}, but the bed was prepared in {b!r} "
                          f"(prepare the bed again with study.symmetry={m})")
    return m

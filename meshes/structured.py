"""A structured (transfinite) triangulation of the shell's lateral surface, with gmsh.

The shell is a surface of revolution, so its lateral surface can be meshed on a
grid of meridians and parallels: every triangle then spans one step of angle and
one step along the profile, and the two steps can be chosen apart. Around the
axis the step is set by the chord deviation of the largest radius (a polygon of
``n`` sides on a circle of radius R deviates by R (1 - cos(pi / n)) from it);
along the profile by the profile's own curvature (h^2 / (8 rho)), which is zero
on a cylinder, so there only the longest edge (one smallest grain diameter,
the diagonal included) bounds it. The frontal mesher makes near-equilateral
triangles of the smaller of the two sizes instead, 2.2-2.8 times as many on
the paper's shells for the same deviation limit: every one of them costs a
mesh wall's contact detection each step (docs/engine/profile.md).

gmsh meshes a surface transfinitely only if it has four (or three) corners, so
the section is revolved in pieces of at most a quarter turn; each piece's
lateral faces get their parallels and meridians as transfinite curves. The
closing discs stay frontal (their rims take the parallels' nodes).
"""
from __future__ import annotations

import math

import numpy as np

#: the angle of one revolved piece: a transfinite face needs four corners
MAX_PIECE = math.pi / 2


def pieces(sweep: float) -> int:
    """Revolved pieces of a sweep (each at most a quarter turn)."""
    return max(1, math.ceil(sweep / MAX_PIECE - 1e-9))


def revolve(occ, face: int, sweep: float) -> None:
    """Revolve the section ``face`` about z by ``sweep`` in :func:`pieces` pieces.

    The pieces are fragmented, not fused: they share their cut faces (inside the
    solid, so not on its combined boundary) and keep their lateral faces apart
    (a fuse would unify those into one face without corners)."""
    n = pieces(sweep)
    step = sweep / n
    vols = []
    for k in range(n):
        # each piece from the section rotated to its start angle
        copy = occ.copy([(2, face)])
        occ.rotate(copy, 0, 0, 0, 0, 0, 1, k * step)
        out = occ.revolve(copy, 0, 0, 0, 0, 0, 1, step)
        vols += [d for d in out if d[0] == 3]
    occ.remove([(2, face)])
    if len(vols) > 1:
        occ.fragment(vols[:1], vols[1:])


def counts(part, m: dict, dev: float, share: float, sweep: float) -> tuple[int, list[int]]:
    """Arcs per piece around the axis, and steps along each profile segment.

    ``share`` of the deviation limit goes to each direction (the chords around
    the axis and along the profile add up on a diagonal); the longest edge, the
    diagonal included, is at most ``max_element_size_mm``."""
    hmax = m["max_element_size_mm"] * 1e-3
    zz = np.linspace(part.z0, part.z1, 2001)
    r_big = float(np.max(part.radius(zz)))
    dev_c = share * dev
    dtheta = 2.0 * math.acos(max(-1.0, 1.0 - dev_c / r_big))
    n_piece = pieces(sweep)
    per_piece = max(1, math.ceil((sweep / n_piece) / dtheta))
    h_c = r_big * (sweep / n_piece) / per_piece
    if h_c >= hmax:  # the arc step alone is longer than the longest edge allowed
        per_piece = max(per_piece, math.ceil(r_big * (sweep / n_piece) / (0.7 * hmax)))
        h_c = r_big * (sweep / n_piece) / per_piece
    h_diag = math.sqrt(max(hmax * hmax - h_c * h_c, (0.3 * hmax) ** 2))
    steps = []
    for za, zb in zip(part.breaks[:-1], part.breaks[1:]):
        seg = np.linspace(za, zb, 401)
        rho = float(np.min(part._meridional_radius(seg))) if not part.straight else math.inf
        h_m = math.sqrt(8.0 * share * dev * rho) if math.isfinite(rho) else math.inf
        h = min(h_diag, h_m)
        # along the profile the step is measured on the curve (slope included)
        length = float(np.sum(np.hypot(np.diff(seg), np.diff(part.radius(seg)))))
        steps.append(max(1, math.ceil(length / h)))
    return per_piece, steps


def set_transfinite(gmsh, lateral: list[int], part, per_piece: int, steps: list[int]) -> None:
    """Parallels (arcs, ``per_piece`` steps) and meridians (``steps`` of their segment) of the lateral faces."""
    z_breaks = list(part.breaks)
    tol = 1e-6 * max(1.0, part.z1 - part.z0)
    done = set()
    for t in lateral:
        for _, c in gmsh.model.getBoundary([(2, t)], oriented=False):
            c = abs(c)
            if c in done:
                continue
            done.add(c)
            bb = gmsh.model.getBoundingBox(1, c)
            if abs(bb[5] - bb[2]) < tol:  # a parallel: an arc at one height
                gmsh.model.mesh.setTransfiniteCurve(c, per_piece + 1)
            else:  # a meridian: a piece of the profile between two breaks
                zc = 0.5 * (bb[2] + bb[5])
                k = next(i for i in range(len(z_breaks) - 1) if z_breaks[i] - tol <= zc <= z_breaks[i + 1] + tol)
                gmsh.model.mesh.setTransfiniteCurve(c, steps[k] + 1)
        gmsh.model.mesh.setTransfiniteSurface(t)

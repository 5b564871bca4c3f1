"""Measurements of a bed from LIGGGHTS dumps (no LIGGGHTS needed).

Definitions (written into the report as well):

* ``surface_z_m``: the cross-section inside r < R - d_max is cut into square
  columns of side 2 x D50; in each column the highest particle top (z + r) is
  taken; the surface is the mean of those column maxima (the mean height of the
  top layer's tops). In a refined bed R is the fine zone's radius and d_max its
  largest grain: the surface the penetrator meets, the study's depth reference.
  The fine zone stands above the coarse annulus (measured at the paper's grains,
  0.15 m chamber, 4 cm zone: the tip's first contact 6-15 mm above the chamber's
  mean surface, against 0-3.3 mm in uniform beds), so a chamber-wide mean would
  put every depth of the study that far too shallow. ``surface_chamber_z_m``:
  the same over the whole chamber (inside its R - d_max), the height of the bulk
  porosity.
* measuring region (``core``): r < R - m, m < z < surface_z - m, with m =
  ``core_margin_d50`` x D50; ``porosity_core`` = 1 - (solid volume inside the
  region) / (region volume). The solid volume inside is computed exactly for
  the two planes (spherical caps) and by a 2-D quadrature across the cylinder
  wall for the few spheres that the region's side cuts.
* ``porosity_bulk``: 1 - (total solid volume) / (pi R_chamber^2 surface_chamber_z).
* in a cut domain (``study.symmetry``, burrow/symmetry.py) the bed lies in the
  wedge between the mirror planes, which no grain crosses. The bulk porosity is
  the wedge's (the cylinder's volume / factor). The core keeps a margin
  (``core_plane_margin_d50`` x D50) from each mirror plane too: grains pack in
  looser layers against a flat wall (measured: the first 3 mm of a half bed at
  the paper's grains, 0.59 by centre count, against 0.40 in the whole bed), so a
  core up to the plane would read a wedge looser than its inside is, and a
  tuning to it would pack the inside denser than the whole chamber's. The solid
  volume of the spheres the margin plane cuts is integrated numerically
  (:func:`_partial_general`).
* coordination number: 2 N_c / N over particle-particle contacts (``dump local``
  of ``compute pair/gran/local``), for the whole bed and for the particles whose
  centres are in the core; ``coordination_number`` is the core value.
* unbalanced-force ratio (PFC style): mean over particles of |resultant force| /
  mean over contacts of |contact force| (normal + tangential), measured in the
  final state (no damping fix, so the dumped force is the true resultant).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from burrow import symmetry as sym


def read_dump(path: str | Path) -> tuple[dict, dict]:
    """Read the LAST snapshot of a LAMMPS/LIGGGHTS text dump (custom or local).

    Returns ``(columns, meta)``: columns maps the dump header names to arrays.
    """
    lines = Path(path).read_text().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ValueError(f"{path}: not a dump file")
    block = lines[starts[-1]:]
    meta = {"timestep": int(block[1])}
    i = 2
    cols = None
    data_start = None
    while i < len(block):
        l = block[i]
        if l.startswith("ITEM: NUMBER OF"):
            meta["n"] = int(block[i + 1])
            i += 2
            continue
        if l.startswith("ITEM: BOX BOUNDS"):
            meta["box"] = [tuple(map(float, block[i + k].split()[:2])) for k in (1, 2, 3)]
            i += 4
            continue
        if l.startswith("ITEM: ATOMS") or l.startswith("ITEM: ENTRIES"):
            cols = l.split()[2:]
            data_start = i + 1
            break
        i += 1
    if cols is None:
        raise ValueError(f"{path}: no ATOMS/ENTRIES section")
    n = meta.get("n", 0)
    rows = block[data_start:data_start + n]
    arr = np.loadtxt(rows, ndmin=2) if n else np.zeros((0, len(cols)))
    return {c: arr[:, k] for k, c in enumerate(cols)}, meta


def _cap(r, h):
    """Volume of a spherical cap of height h (0 <= h <= 2r) of a sphere of radius r."""
    h = np.clip(h, 0.0, 2 * r)
    return np.pi * h * h * (3 * r - h) / 3.0


def slab_volume(z, r, z0, z1):
    """Volume of each sphere between the planes z0 < z1 (exact)."""
    full = 4.0 / 3.0 * np.pi * r**3
    below = _cap(r, z0 - (z - r))  # part under z0
    above = _cap(r, (z + r) - z1)  # part over z1
    return np.maximum(full - below - above, 0.0)


def _partial_cyl(x, y, z, r, rc, z0, z1, n=24):
    """Volume of one sphere inside r_xy < rc and z0 < z < z1, by Gauss quadrature in z
    of the area of the circle-circle intersection (exact in-plane)."""
    zlo, zhi = max(z - r, z0), min(z + r, z1)
    if zhi <= zlo:
        return 0.0
    t, w = np.polynomial.legendre.leggauss(n)
    zz = 0.5 * (zhi - zlo) * t + 0.5 * (zhi + zlo)
    a = np.sqrt(np.maximum(r * r - (zz - z) ** 2, 0.0))  # section radius
    d = math.hypot(x, y)
    area = _lens(d, a, rc)
    return float(0.5 * (zhi - zlo) * np.sum(w * area))


def _lens(d, a, R):
    """Area of the intersection of a circle radius a at distance d from the centre of a circle radius R."""
    a = np.asarray(a, dtype=float)
    out = np.zeros_like(a)
    inside = d + a <= R
    out[inside] = np.pi * a[inside] ** 2
    part = (~inside) & (d < R + a) & (a > 0)
    if np.any(part):
        ap = a[part]
        c1 = np.clip((d * d + ap * ap - R * R) / (2 * d * ap), -1, 1)
        c2 = np.clip((d * d + R * R - ap * ap) / (2 * d * R), -1, 1)
        k = (-d + ap + R) * (d + ap - R) * (d - ap + R) * (d + ap + R)
        out[part] = ap * ap * np.arccos(c1) + R * R * np.arccos(c2) - 0.5 * np.sqrt(np.maximum(k, 0.0))
        # a circle larger than R containing it entirely
        big = part.copy()
        big[part] = d + R <= ap
        out[big] = np.pi * R * R
    return out


def solid_in_region(x, y, z, r, rc, z0, z1) -> float:
    """Solid volume inside the cylinder r_xy < rc, z0 < z < z1."""
    rho = np.hypot(x, y)
    vol = slab_volume(z, r, z0, z1)
    inside = rho + r <= rc
    total = float(vol[inside].sum())
    cut = (~inside) & (rho - r < rc)
    for i in np.nonzero(cut)[0]:
        total += _partial_cyl(x[i], y[i], z[i], r[i], rc, z0, z1)
    return total



#: nodes and weights of the unit ball's quadrature (:func:`_partial_general`): the
#: centres of a 24^3 grid's cells inside the ball, the weights rescaled so that
#: they sum to the ball's volume exactly
_N_BALL = 24


def _ball_nodes():
    g = (np.arange(_N_BALL) + 0.5) / _N_BALL * 2.0 - 1.0
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    inside = X * X + Y * Y + Z * Z <= 1.0
    pts = np.column_stack([X[inside], Y[inside], Z[inside]])
    return pts, 4.0 / 3.0 * np.pi / pts.shape[0]


_BALL = _ball_nodes()


def _partial_general(x, y, z, r, inside) -> float:
    """Volume of one sphere inside a region given as ``inside(px, py, pz) -> bool array``
    (quadrature on the ball's grid: about 1 % of a cut sphere's volume)."""
    pts, w = _BALL
    ok = inside(x + r * pts[:, 0], y + r * pts[:, 1], z + r * pts[:, 2])
    return float(np.count_nonzero(ok) * w * r**3)


def segment_area(rc: float, m: float, mode: str) -> float:
    """Area of the core's cross-section: the disk r < rc within the wedge of ``mode``
    (burrow/symmetry.py), less the strip of width m along each mirror plane."""
    mx, my = sym.planes(mode)
    if not (mx or my):
        return math.pi * rc * rc
    if m >= rc:
        return 0.0

    def F(t):  # integral of sqrt(rc^2 - t^2) dt
        return 0.5 * (t * math.sqrt(max(rc * rc - t * t, 0.0)) + rc * rc * math.asin(min(t / rc, 1.0)))

    if mx and my:   # x > m, y > m, x^2 + y^2 < rc^2: empty unless the corner (m, m) is inside
        if 2.0 * m * m >= rc * rc:
            return 0.0
        ym = math.sqrt(rc * rc - m * m)
        return max(F(ym) - F(m) - m * (ym - m), 0.0)
    # one plane (y = 0): y > m
    return 2.0 * (F(rc) - F(m))


def solid_in_core(x, y, z, r, rc, z0, z1, mode: str, m: float) -> float:
    """Solid volume inside the core: the cylinder r_xy < rc, z0 < z < z1, and, in a cut
    domain, at least m from each mirror plane."""
    mx, my = sym.planes(mode)
    if not (mx or my):
        return solid_in_region(x, y, z, r, rc, z0, z1)
    away = sym.in_wedge(x, y, mode, m + r)          # clear of the margin planes
    total = solid_in_region(x[away], y[away], z[away], r[away], rc, z0, z1)
    cut = (~away) & sym.in_wedge(x, y, mode, m - r)   # the margin plane cuts it
    cut &= (np.hypot(x, y) - r < rc) & (z + r > z0) & (z - r < z1)

    def inside(px, py, pz):
        return (np.hypot(px, py) < rc) & (pz > z0) & (pz < z1) & sym.in_wedge(px, py, mode, m)

    for i in np.nonzero(cut)[0]:
        total += _partial_general(x[i], y[i], z[i], r[i], inside)
    return total


def in_core(x, y, z, core: dict, mode: str = "full"):
    """True for centres inside the core region (``porosities()["core_region"]``)."""
    x, y, z = np.asarray(x), np.asarray(y), np.asarray(z)
    ok = (np.hypot(x, y) < core["radius_m"]) & (z > core["z_min_m"]) & (z < core["z_max_m"])
    return ok & sym.in_wedge(x, y, mode, core.get("plane_margin_m", 0.0))


def surface_height(x, y, z, r, R, d50, d_max) -> float:
    """Mean of the column maxima of z + r (columns 2 D50 wide, inside R - d_max)."""
    w = 2.0 * d50
    inner = np.hypot(x, y) < R - d_max
    if not np.any(inner):
        inner = np.ones_like(x, dtype=bool)
    ix = np.floor(x[inner] / w).astype(int)
    iy = np.floor(y[inner] / w).astype(int)
    top = z[inner] + r[inner]
    keys = ix * 100003 + iy
    order = np.argsort(keys, kind="stable")
    k, t = keys[order], top[order]
    _, first = np.unique(k, return_index=True)
    maxima = np.maximum.reduceat(t, first)
    return float(maxima.mean())


def porosities(atoms: dict, R: float, d50: float, margin_d50: float, chamber_radius: float | None = None,
               symmetry: str = "full", plane_margin_d50: float | None = None) -> dict:
    """Core porosity inside radius R (less the margin), bulk porosity of the whole
    chamber (``chamber_radius``, default R: a refined bed measures its core in the
    fine zone but its bulk over the chamber); ``symmetry``: the bed of a wedge,
    1 / factor of the cylinder (burrow/symmetry.py), whose core keeps
    ``plane_margin_d50`` x D50 (default: the wall's margin) from the mirror planes too."""
    x, y, z, r = atoms["x"], atoms["y"], atoms["z"], atoms["radius"]
    Rc = R if chamber_radius is None else chamber_radius
    k = sym.factor(symmetry)
    d_max = 2 * float(r.max())
    zs_chamber = surface_height(x, y, z, r, Rc, d50, d_max)
    zs = zs_chamber
    if R < Rc:   # a refined bed: the surface the penetrator meets is the fine zone's own
        zone = np.hypot(x, y) < R
        d_zone = 2 * float(r[zone].max()) if np.any(zone) else d_max
        zs = surface_height(x, y, z, r, R, d50, d_zone)
    m = margin_d50 * d50
    mp = m if plane_margin_d50 is None else plane_margin_d50 * d50
    rc, z0, z1 = R - m, m, zs - m
    area = segment_area(rc, mp, symmetry) if rc > 0 else 0.0
    if rc <= 0 or z1 <= z0 or area <= 0:
        raise ValueError(f"measuring region empty: R - margin = {rc:.4g} m, z from {z0:.4g} to {z1:.4g} m"
                         + ("" if k == 1 else f", margin {mp:.4g} m from the mirror planes"))
    v_region = area * (z1 - z0)
    vs_core = solid_in_core(x, y, z, r, rc, z0, z1, symmetry, mp)
    vs_all = float(np.sum(4.0 / 3.0 * np.pi * r**3))
    core = {"radius_m": rc, "z_min_m": z0, "z_max_m": z1, "margin_m": m}
    if k > 1:
        core["plane_margin_m"] = mp
    return {
        "surface_z_m": zs,
        "porosity_core": 1.0 - vs_core / v_region,
        "porosity_bulk": 1.0 - vs_all / (math.pi * Rc * Rc * zs_chamber / k),
        "surface_chamber_z_m": zs_chamber,
        "core_region": core,
        "particles_in_core": int(np.sum(in_core(x, y, z, core, symmetry))),
    }


def contacts(local: dict, atoms: dict, core_mask: np.ndarray | None = None) -> dict:
    """Coordination numbers and mean contact force from a pair/gran/local dump."""
    ids = atoms["id"].astype(np.int64)
    n = ids.size
    keys = [k for k in local if k.startswith("c_")]
    # columns: id1 id2 periodic fx fy fz ...
    a = np.column_stack([local[k] for k in keys]) if keys else np.zeros((0, 6))
    if a.shape[0]:
        i1, i2 = a[:, 0].astype(np.int64), a[:, 1].astype(np.int64)
        f = a[:, 3:6]
        fmag = np.linalg.norm(f, axis=1)
        touching = fmag > 0  # pair/gran/local lists neighbours; only loaded pairs touch
        i1, i2, fmag = i1[touching], i2[touching], fmag[touching]
    else:
        i1 = i2 = np.zeros(0, dtype=np.int64)
        fmag = np.zeros(0)
    # contacts per particle (ids need not be contiguous)
    order = np.argsort(ids)
    cnt = np.zeros(n)
    for col in (i1, i2):
        k = np.searchsorted(ids, col, sorter=order)
        ok = (k < n)
        k = np.minimum(k, n - 1)
        ok &= ids[order[k]] == col
        np.add.at(cnt, order[k[ok]], 1.0)
    out = {
        "contacts": int(fmag.size),
        "coordination_number_bulk": float(2.0 * fmag.size / n) if n else 0.0,
        "mean_contact_force_N": float(fmag.mean()) if fmag.size else 0.0,
        "rattler_fraction": float(np.mean(cnt < 2)) if n else 0.0,
    }
    if core_mask is not None and np.any(core_mask):
        out["coordination_number_core"] = float(cnt[core_mask].mean())
    return out, cnt


def unbalanced_force_ratio(atoms: dict, mean_contact_force: float) -> float:
    f = np.sqrt(atoms["fx"] ** 2 + atoms["fy"] ** 2 + atoms["fz"] ** 2)
    return float(f.mean() / mean_contact_force) if mean_contact_force > 0 else float("inf")


def kinetic_energy(atoms: dict, density: float) -> float:
    m = density * 4.0 / 3.0 * np.pi * atoms["radius"] ** 3
    v2 = atoms["vx"] ** 2 + atoms["vy"] ** 2 + atoms["vz"] ** 2
    return float(0.5 * np.sum(m * v2))

"""The vertical section through the chamber axis: displacement field and force chains.

The section is the slab |y| < t/2 around the x-z plane (the axis is x = y = 0),
t = ``slice_thickness_m`` or, when that is null, one mean particle diameter of the
dumped particles. Everything here is array work on whole frames (no Python loops
over particles or contacts).

In a cut domain (``study.symmetry`` half or quarter, burrow/symmetry.py; read
from the frame itself: no grain on the far side of a mirror plane) the section is
taken ON THE MIRROR PLANE y = 0: the slab 0 <= y < t of the wedge's grains (the
same thickness t as the whole chamber's slab); in a quarter, whose grains lie at
x >= 0 only, the section is mirrored about the axis to x < 0 as well
(:func:`caption` says which).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burrow import symmetry as sym
from burrow.dump import Frame

# the pair/gran/local columns "pos id force": x1 y1 z1 x2 y2 z2 id1 id2 periodic fx fy fz
PAIR_COLUMNS = ("x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz")


def slice_thickness(particles: Frame, setting: float | None) -> float:
    if setting is not None:
        return float(setting)
    if len(particles) == 0:
        raise ValueError("no particles in the frame: cannot derive the slice thickness from their diameter")
    return 2.0 * float(np.mean(particles["radius"]))


@dataclass
class DisplacementSection:
    x: np.ndarray        # horizontal coordinate in the section plane (m)
    z: np.ndarray
    radius: np.ndarray
    up: np.ndarray       # bool: vertical displacement > 0
    thickness: float


def domain(particles: Frame) -> str:
    """The symmetry of the domain a particle frame comes from (burrow/symmetry.py)."""
    if len(particles) == 0:
        return sym.DEFAULT
    m = sym.mode_of_points(np.column_stack([particles["x"], particles["y"], particles["z"]]), tol=0.0)
    return m if m in sym.MODES else sym.DEFAULT


def in_section(y: np.ndarray, thickness: float, mode: str = sym.DEFAULT) -> np.ndarray:
    """The slab of the section: |y| < t/2 in the whole chamber, 0 <= y < t on a mirror plane."""
    if mode == sym.DEFAULT:
        return np.abs(y) < 0.5 * thickness
    return (y >= 0.0) & (y < thickness)


def mirrored(mode: str) -> bool:
    """A quarter's section (x >= 0 only) is drawn mirrored about the axis as well."""
    return sym.planes(mode)[0]


def caption(thickness: float, mode: str = sym.DEFAULT) -> str:
    """Which section a figure shows."""
    if mode == sym.DEFAULT:
        return f"slice |y| < {0.5 * thickness * 1e3:.3g} mm"
    return (f"{mode} domain: slice 0 <= y < {thickness * 1e3:.3g} mm on the mirror plane y = 0"
            + (", mirrored to x < 0" if mirrored(mode) else ""))


def displacement_section(particles: Frame, thickness: float, mode: str | None = None) -> DisplacementSection:
    mode = domain(particles) if mode is None else mode
    y = particles["y"]
    sel = in_section(y, thickness, mode)
    x, z, r, up = (particles["x"][sel], particles["z"][sel], particles["radius"][sel],
                   particles["c_disp[3]"][sel] > 0.0)
    if mirrored(mode):
        x, z, r, up = np.concatenate([x, -x]), np.tile(z, 2), np.tile(r, 2), np.tile(up, 2)
    return DisplacementSection(x=x, z=z, radius=r, up=up, thickness=thickness)


def pair_contacts(frame: Frame) -> dict[str, np.ndarray]:
    """Named columns of a pair/gran/local dump (c_pc[1..12] or already named)."""
    if all(c in frame for c in PAIR_COLUMNS):
        return {c: frame[c] for c in PAIR_COLUMNS}
    if len(frame.columns) != len(PAIR_COLUMNS):
        raise ValueError(
            f"contact dump has {len(frame.columns)} columns ({' '.join(frame.columns)}); expected the "
            f"{len(PAIR_COLUMNS)} of 'compute pair/gran/local pos id force': {' '.join(PAIR_COLUMNS)}"
        )
    return {c: frame.data[:, j] for j, c in enumerate(PAIR_COLUMNS)}


@dataclass
class ForceChains:
    segments: np.ndarray  # (n, 2, 2): [[x1, z1], [x2, z2]] of the drawn contacts
    force: np.ndarray     # |F| of the drawn contacts (N)
    strong: np.ndarray    # bool: |F| > mean + k std
    mean: float
    std: float
    threshold_strong: float
    n_section: int        # contacts with both centres in the section


def force_chains(contacts: Frame, thickness: float, *, sigma: float = 5.0, statistics: str = "all",
                 mode: str = sym.DEFAULT) -> ForceChains:
    """Contacts whose both centres lie in the section, with |F| above the mean.

    ``statistics``: the mean and standard deviation of |F| are taken over ``all``
    contacts of the sample or over those in the ``section``. ``mode``: the
    domain's symmetry (the section on the mirror plane in a cut domain, mirrored
    in a quarter: :func:`in_section`, :func:`mirrored`).
    """
    c = pair_contacts(contacts)
    f = np.sqrt(c["fx"] ** 2 + c["fy"] ** 2 + c["fz"] ** 2)
    insec = in_section(c["y1"], thickness, mode) & in_section(c["y2"], thickness, mode)
    pool = f if statistics == "all" else f[insec]
    mean = float(pool.mean()) if pool.size else 0.0
    std = float(pool.std()) if pool.size else 0.0
    draw = insec & (f > mean)
    seg = np.stack([np.column_stack([c["x1"][draw], c["z1"][draw]]),
                    np.column_stack([c["x2"][draw], c["z2"][draw]])], axis=1)
    thr = mean + sigma * std
    force = f[draw]
    if mirrored(mode):
        seg = np.concatenate([seg, seg * np.array([-1.0, 1.0])])
        force = np.tile(force, 2)
    return ForceChains(segments=seg, force=force, strong=force > thr, mean=mean, std=std,
                       threshold_strong=thr, n_section=int(insec.sum()))


def mesh_section(points: np.ndarray, triangles: np.ndarray, y0: float = 0.0) -> np.ndarray:
    """Cut a triangle mesh with the plane y = y0: (n, 2, 2) segments in (x, z)."""
    tri = points[triangles]                     # (m, 3, 3)
    d = tri[:, :, 1] - y0                       # signed distances of the corners
    # a corner on the plane counts as the + side, so a triangle always has 0 or 2
    # crossing edges, also when the mesh has nodes exactly at y = y0 (structured meshes do)
    side = d >= 0
    segs = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        da, db = d[:, a], d[:, b]
        cross = side[:, a] != side[:, b]
        t = np.where(cross, da / np.where(cross, da - db, 1.0), 0.0)
        p = tri[:, a] + t[:, None] * (tri[:, b] - tri[:, a])
        segs.append((cross, p[:, [0, 2]]))
    ok = sum(s[0].astype(int) for s in segs) == 2
    pts = []
    for cross, p in segs:
        pts.append(np.where((cross & ok)[:, None], p, np.nan))
    # each cut triangle has exactly two crossing edges: gather them in order
    stacked = np.stack(pts, axis=1)[ok]         # (k, 3, 2) with one NaN row each
    keep = ~np.isnan(stacked[:, :, 0])
    out = stacked[keep].reshape(-1, 2, 2)
    return out


def read_stl(path) -> tuple[np.ndarray, np.ndarray]:
    """Points (n, 3) and triangles (m, 3) of an STL file (ASCII as `dump mesh/stl` writes, or binary)."""
    from pathlib import Path

    raw = Path(path).read_bytes()
    if raw.lstrip()[:5].lower() == b"solid" and b"facet" in raw[:1024]:
        verts = [ln.split()[1:4] for ln in raw.decode("ascii", errors="replace").splitlines()
                 if ln.lstrip().startswith("vertex")]
        pts = np.array(verts, dtype=float)
        if pts.size == 0 or len(pts) % 3:
            raise ValueError(f"{path}: ASCII STL with {len(pts)} vertices (not a multiple of 3)")
    else:
        n = int(np.frombuffer(raw, dtype="<u4", count=1, offset=80)[0])
        if len(raw) != 84 + 50 * n:
            raise ValueError(f"{path}: neither ASCII STL nor a binary STL of {n} triangles")
        rec = np.frombuffer(raw, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]),
                            count=n, offset=84)
        pts = rec["v"].reshape(-1, 3).astype(float)
    return pts, np.arange(len(pts)).reshape(-1, 3)

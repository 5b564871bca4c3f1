"""Penetrator geometry for the study runs: STL reading/writing, outward normals,
the moved meshes at the end of a stage, and the particle-overlap test of the
burial (Set 2 placement), written as LIGGGHTS atom-style variables.

Coordinates are those of the gmsh meshes: metres, axis x = y = 0, z up, cone tip
at z = 0 (before the deck moves the penetrator to its start position).
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np


def read_stl(path: str | Path) -> np.ndarray:
    """Triangles of an ASCII STL file as an array (n, 3, 3).

    Degenerate facets (zero area) are dropped, as LIGGGHTS drops them, so the
    row index is the triangle id that `compute wall/gran/local` reports.
    """
    text = Path(path).read_text()
    if not text.lstrip().startswith("solid"):
        raise ValueError(f"{path}: not an ASCII STL file (the meshes stage writes ASCII)")
    verts = [line.split()[1:4] for line in text.splitlines() if line.strip().startswith("vertex")]
    tri = np.asarray(verts, dtype=float).reshape(-1, 3, 3)
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return tri[area2 > 0]


def write_stl(path: str | Path, tri: np.ndarray, name: str) -> None:
    """Write triangles as an ASCII STL file (atomically)."""
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    lines = [f"solid {name}"]
    for t, nn in zip(tri, n):
        lines.append(f"  facet normal {nn[0]:.9e} {nn[1]:.9e} {nn[2]:.9e}")
        lines.append("    outer loop")
        for p in t:
            lines.append(f"      vertex {p[0]:.9e} {p[1]:.9e} {p[2]:.9e}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


def outward_normals(tri: np.ndarray) -> np.ndarray:
    """Unit normals of a closed body of revolution about the z axis, pointing out.

    Outward = away from the point of the axis at the body's mid-height; this
    holds for the lateral faces (radial, tilted by the profile slope) and for
    the end caps (+z at the top, -z at the bottom).
    """
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    c = tri.mean(axis=1)
    zmid = 0.5 * (tri[..., 2].min() + tri[..., 2].max())
    ref = c - np.array([0.0, 0.0, zmid])
    flip = np.einsum("ij,ij->i", n, ref) < 0
    n[flip] *= -1
    return n


def translated(tri: np.ndarray, dz: float) -> np.ndarray:
    out = tri.copy()
    out[..., 2] += dz
    return out


def opened(tri: np.ndarray, dr: float) -> np.ndarray:
    """Every node moved radially (away from the z axis) by dr: the radial mover."""
    out = tri.copy()
    rho = np.hypot(out[..., 0], out[..., 1])
    scale = np.where(rho > 1e-12, (rho + dr) / np.where(rho > 1e-12, rho, 1.0), 1.0)
    out[..., 0] *= scale
    out[..., 1] *= scale
    return out


# --------------------------------------------------------------------------- profile


def read_profile(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(z_m, radius_m) of the whole penetrator (foot then shell), sorted by z."""
    z, r = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            z.append(float(row["z_m"]))
            r.append(float(row["radius_m"]))
    z = np.asarray(z)
    r = np.asarray(r)
    order = np.argsort(z, kind="stable")
    return z[order], r[order]


def knots(profile_csv: str | Path, segments: int = 24) -> tuple[np.ndarray, np.ndarray, float]:
    """A coarse piecewise-linear outline of the fine profile and its largest
    inward error (m): the outline, widened by that error, contains the body.

    The foot/shell joint is a knot, the foot (a straight cone) gets 4 segments
    and the shell `segments`, so the cone and the cylinder are exact.
    """
    rows = list(csv.DictReader(open(profile_csv, newline="")))
    z = np.array([float(x["z_m"]) for x in rows])
    r = np.array([float(x["radius_m"]) for x in rows])
    part = np.array([x["part"] for x in rows])
    zk: list[float] = []
    for name, n in (("foot", 4), ("shell", segments)):
        zp = z[part == name]
        if zp.size:
            zk += list(np.linspace(zp.min(), zp.max(), n + 1))
    order = np.argsort(z, kind="stable")
    z, r = z[order], r[order]
    zk_arr = np.unique(np.round(zk, 12))
    rk = np.array([r[np.abs(z - zz) <= 1e-12].max() if np.any(np.abs(z - zz) <= 1e-12) else np.interp(zz, z, r)
                   for zz in zk_arr])
    err = float(np.max(r - np.interp(z, zk_arr, rk)))
    return zk_arr, rk, max(err, 0.0)


def _f(v) -> str:
    return repr(float(v))


def overlap_variables(profile_csv: str | Path, z_tip: float, clearance: float = 0.0,
                      segments: int = 24) -> str:
    """LIGGGHTS commands that define the group `overlap`: the particles whose
    sphere reaches into the penetrator placed with its tip at z_tip.

    A particle (centre at distance rho from the axis, height z, radius a) meets
    the surface of revolution r(z) of local slope s when rho < r(z) + a sqrt(1+s^2)
    (its perpendicular distance to the surface is below a); below the tip and
    above the top cap the end radius is kept for one particle radius.
    The outline is piecewise linear with the chord error added, so the test
    errs on the side of removing.
    """
    zk, rk, err = knots(profile_csv, segments)
    pad = err + clearance
    lines = [
        "# particles that overlap the penetrator (written by study.geometry)",
        f"variable zrel atom z-({_f(z_tip)})",
    ]
    terms = []
    for i in range(len(zk) - 1):
        a, b = zk[i], zk[i + 1]
        s = (rk[i + 1] - rk[i]) / (b - a)
        sec = math.sqrt(1.0 + s * s)
        name = f"reach{i}"
        lines.append(
            f"variable {name} atom (v_zrel>={_f(a)})*(v_zrel<{_f(b)})*({_f(rk[i])}+(v_zrel-{_f(a)})*({_f(s)})+r*{_f(sec)}+{_f(pad)})"
        )
        terms.append(f"v_{name}")
    s0 = (rk[1] - rk[0]) / (zk[1] - zk[0])
    sec0 = math.sqrt(1.0 + s0 * s0)
    lines.append(f"variable reachlo atom (v_zrel<{_f(zk[0])})*(v_zrel>={_f(zk[0])}-r)*({_f(rk[0])}+r*{_f(sec0)}+{_f(pad)})")
    lines.append(f"variable reachhi atom (v_zrel>={_f(zk[-1])})*(v_zrel<{_f(zk[-1])}+r)*({_f(rk[-1])}+r+{_f(pad)})")
    terms += ["v_reachlo", "v_reachhi"]
    lines.append("variable reach atom " + "+".join(terms))
    lines.append("variable inside atom sqrt(x*x+y*y)<v_reach")
    lines.append("group overlap variable inside")
    return "\n".join(lines) + "\n"


def penetrator_length(profile_csv: str | Path) -> float:
    z, _ = read_profile(profile_csv)
    return float(z.max() - z.min())


def bottom_diameter(profile_csv: str | Path) -> float:
    """w3: the shell's bottom diameter = the cone's base diameter (radius at the
    top of the foot)."""
    rows = list(csv.DictReader(open(profile_csv, newline="")))
    foot = [(float(x["z_m"]), float(x["radius_m"])) for x in rows if x["part"] == "foot"]
    if not foot:
        raise ValueError(f"{profile_csv}: no 'foot' rows")
    return 2.0 * max(foot)[1]


def cone_length(profile_csv: str | Path) -> float:
    """lc: height of the foot (cone) from its tip to its base."""
    rows = list(csv.DictReader(open(profile_csv, newline="")))
    z = [float(x["z_m"]) for x in rows if x["part"] == "foot"]
    if not z:
        raise ValueError(f"{profile_csv}: no 'foot' rows")
    return max(z) - min(z)


#: grain radii kept between a penetrator surface and the chamber's floor or wall
CLEARANCE_RADII = 4


def axis_r_max(report: dict) -> float:
    """The largest grain radius near the axis, where the penetrator works: the fine
    zone's in a refined bed (its grading is the coarse zone's / coarse_factor), else
    the bed's."""
    r_max = float(report["r_max_m"])
    if report.get("refinement_radius_m"):
        return r_max / float(report["coarse_factor"])
    return r_max


def wall_reach(report: dict, chamber_radius: float) -> float:
    """How far from the axis a penetrator surface may reach and keep CLEARANCE_RADII
    largest grain radii between it and the chamber wall. In a refined bed each zone's
    width counts in its own largest radius: the coarse ring from the refinement
    radius to the wall first, then fine grains (negative: nothing may open)."""
    r_max = float(report["r_max_m"])
    r_f = float(report.get("refinement_radius_m") or chamber_radius)
    coarse_radii = max(0.0, chamber_radius - r_f) / r_max
    if not r_f < chamber_radius or coarse_radii >= CLEARANCE_RADII:
        return chamber_radius - CLEARANCE_RADII * r_max
    return r_f - (CLEARANCE_RADII - coarse_radii) * axis_r_max(report)

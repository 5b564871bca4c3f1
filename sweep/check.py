"""Every sweep shape checked on the STL files its runs will use, before any run.

Two measures per part (shell, foot), against the exact surface of
meshes/profile.py: the enclosed volume, and the largest distance of the mesh
from the exact profile (points on a barycentric grid of every lateral
triangle, |r - R(z)| / sqrt(1 + R'(z)^2); the end discs against their planes).
A shape outside the limits is refused with a message naming it, the measure,
the limit and the setting.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from burrow import symmetry as sym
from burrow.liggghts import atomic_write_text
from meshes import generate
from meshes.profile import MM, Penetrator
from study.geometry import read_stl

from . import shapes

PARTS = ("shell", "foot")
COLUMNS = ["shape", "part", "volume_cm3", "exact_volume_cm3", "volume_error_pct", "volume_error_limit_pct",
           "max_deviation_mm", "deviation_limit_mm", "triangles"]


class ShapeCheckError(ValueError):
    """A sweep shape whose mesh is not the shape it claims to be."""


def _z_range(p: Penetrator, part: str) -> tuple[float, float]:
    return (p.z_joint, p.z_top) if part == "shell" else (p.tip_z, p.z_joint)


def _radius_slope(p: Penetrator, part: str, z: np.ndarray):
    z0, z1 = _z_range(p, part)
    if part == "shell":
        zl = np.clip(z - z0, 0.0, p.ls)
        return p.shell_radius(zl), p.shell_slope(zl)
    zl = np.clip(z - z0, 0.0, p.lc)
    return p.foot_radius(zl), np.full_like(zl, p.r_bottom / p.lc)


def triangles_volume(tri: np.ndarray) -> float:
    """Enclosed volume of a closed triangle soup (n, 3, 3) by the divergence theorem."""
    return abs(float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum()) / 6.0)


def deviation(p: Penetrator, part: str, tri: np.ndarray, subdivisions: int = 4) -> float:
    """Largest distance (m) of the triangles from the part's exact surface."""
    z0, z1 = _z_range(p, part)
    tol = 1e-9 * max(1.0, z1 - z0)
    zt = tri[..., 2]
    cap = np.all(np.abs(zt - z0) < tol, axis=1) | np.all(np.abs(zt - z1) < tol, axis=1)
    k = subdivisions
    bary = np.array([(i / k, j / k, 1 - (i + j) / k) for i in range(k + 1) for j in range(k + 1 - i)])
    pts = np.einsum("pk,tkd->tpd", bary, tri[~cap]).reshape(-1, 3)
    z = pts[:, 2]
    R, s = _radius_slope(p, part, z)
    lateral = np.abs(np.hypot(pts[:, 0], pts[:, 1]) - R) / np.sqrt(1.0 + s * s)
    # a point above or below the part is off by at least its distance to the end plane
    outside = np.maximum(z0 - z, 0.0) + np.maximum(z - z1, 0.0)
    dev = float(np.max(lateral + outside)) if len(pts) else 0.0
    if cap.any():
        zc = tri[cap][..., 2]
        dev = max(dev, float(np.min([np.abs(zc - z0), np.abs(zc - z1)], axis=0).max()))
    return dev


def volume_error_limit_pct(p: Penetrator, deviation_limit_m: float, given_pct: float | None) -> float:
    """sweep.max_volume_error_pct, or (null) the chord bound 2 d / r of the smallest shell radius."""
    if given_pct is not None:
        return float(given_pct)
    r_small = min(p.r_bottom, p.r_top, p.r_mid)
    return 100.0 * 2.0 * deviation_limit_m / r_small


def check_shape(p: Penetrator, stl: dict, deviation_limit_m: float, max_volume_error_pct: float | None = None
                ) -> list[dict]:
    """Rows of the check (one per part) of shape ``p`` meshed in ``stl[part]``; raises ShapeCheckError."""
    rows = []
    vlim = volume_error_limit_pct(p, deviation_limit_m, max_volume_error_pct)
    for part in PARTS:
        tri = read_stl(stl[part])
        exact = p.shell_volume() if part == "shell" else p.foot_volume()
        # a cut domain's part (burrow/symmetry.py): its volume x the factor is the whole's
        vol = triangles_volume(tri) * sym.factor(sym.mode_of_points(tri))
        err = 100.0 * (vol - exact) / exact
        dev = deviation(p, part, tri)
        if not math.isfinite(err) or abs(err) > vlim:
            raise ShapeCheckError(
                f"sweep shape {p.name} ({p.label}): the {part} mesh {stl[part]} encloses {vol * 1e6:.4f} cm3, "
                f"{err:+.3f} % from the exact {exact * 1e6:.4f} cm3 (allowed: |error| <= {vlim:.3g} %, "
                f"sweep.max_volume_error_pct)")
        if dev > deviation_limit_m * (1 + 1e-6):
            raise ShapeCheckError(
                f"sweep shape {p.name} ({p.label}): the {part} mesh {stl[part]} deviates {dev / MM:.4f} mm from the "
                f"exact profile (allowed: <= {deviation_limit_m / MM:.4f} mm, meshes.max_deviation_fraction x "
                f"meshes.smallest_particle_radius_mm)")
        rows.append({"shape": p.name, "part": part, "volume_cm3": vol * 1e6, "exact_volume_cm3": exact * 1e6,
                     "volume_error_pct": err, "volume_error_limit_pct": vlim, "max_deviation_mm": dev / MM,
                     "deviation_limit_mm": deviation_limit_m / MM, "triangles": len(tri)})
    return rows


def check_all(sweep_cfg: dict, meshes_cfg: dict, sample_cfg: dict, mesh_dir: str | Path, log=None) -> list[dict]:
    """Check every shape of the sweep on its STL files in ``mesh_dir`` (the sweep's meshes)."""
    m = generate.settings(meshes_cfg, sample_cfg)
    rows = []
    for name, p in shapes.shapes(sweep_cfg, m["tip_z_m"]).items():
        stl = {part: Path(mesh_dir) / f"{name}_{part}.stl" for part in PARTS}
        rows += check_shape(p, stl, generate.deviation_limit(m), sweep_cfg.get("max_volume_error_pct"))
        if log:
            log(f"{name}: " + "; ".join(f"{r['part']} volume {r['volume_error_pct']:+.3f} %, deviation "
                                        f"{r['max_deviation_mm']:.4f} mm" for r in rows[-2:]))
    return rows


def write_rows(rows: list[dict], out: str | Path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    atomic_write_text(out, buf.getvalue())

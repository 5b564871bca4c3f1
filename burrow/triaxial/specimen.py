"""The triaxial specimen: a seeded packing at a reduced size, its LIGGGHTS data
file and the six plates."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from burrow import psd as burrow_psd

from .settings import TriaxialError


def sample_specimen(preset: Mapping, void_ratio: float, seed: int) -> dict:
    """Diameters (m), positions at the reduced size, and the plate box.

    The box (square cross-section, height = aspect_ratio x width) holds the
    particles' final solid volume at ``void_ratio``. Particles are placed at
    ``initial_size_ratio`` of their diameter by random sequential addition,
    largest first, without overlap with each other or the plates.
    """
    rng = np.random.default_rng(seed)
    psd = burrow_psd.scaled(1.0, preset["truncate_below_mm"])
    n = int(preset["particles"])
    d = np.sort(burrow_psd.sample_diameters(psd, n, rng))[::-1]
    vs = float(np.sum(np.pi / 6.0 * d**3))
    vbox = vs * (1.0 + void_ratio)
    a = float(preset["aspect_ratio"])
    w = (vbox / a) ** (1.0 / 3.0)
    h = a * w
    s0 = float(preset["initial_size_ratio"])
    r0 = 0.5 * s0 * d
    half = np.array([w / 2, w / 2, h / 2])
    cell = 2.0 * r0.max()
    ncell = np.maximum(1, np.floor(2 * half / cell).astype(int))
    cell_size = 2 * half / ncell
    grid: dict[tuple, list[int]] = {}
    pos = np.zeros((n, 3))
    for i in range(n):
        ri = r0[i]
        lo = -half + ri * 1.02
        hi = half - ri * 1.02
        for _attempt in range(20000):
            p = lo + rng.random(3) * (hi - lo)
            c = tuple(np.minimum(((p + half) / cell_size).astype(int), ncell - 1))
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        for j in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ()):
                            if np.sum((pos[j] - p) ** 2) < (1.01 * (ri + r0[j])) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                pos[i] = p
                grid.setdefault(c, []).append(i)
                break
        else:
            raise TriaxialError(
                f"could not place particle {i} of {n} without overlap: lower "
                f"calibration.presets.*.initial_size_ratio (now {s0})"
            )
    dm = d[np.argsort(-d)]
    cm = np.cumsum(dm[::-1] ** 3)
    d50 = float(dm[::-1][np.searchsorted(cm, 0.5 * cm[-1])])
    return {"d": d, "pos": pos, "w": w, "h": h, "vs": vs, "d50": d50, "s0": s0}


def write_data_file(path: Path, spec: dict, rho: float, pad: float, oversize: float) -> None:
    n = len(spec["d"])
    w, h = spec["w"], spec["h"]
    ex = 0.5 * w * (1 + oversize) + pad
    ez = 0.5 * h * (1 + oversize) + pad
    lines = [
        "LIGGGHTS data file: triaxial specimen at the reduced size (burrow/triaxial/specimen.py)",
        "",
        f"{n} atoms",
        "2 atom types",
        "",
        f"{-ex:.10e} {ex:.10e} xlo xhi",
        f"{-ex:.10e} {ex:.10e} ylo yhi",
        f"{-ez:.10e} {ez:.10e} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    s0 = spec["s0"]
    for i in range(n):
        x, y, z = spec["pos"][i]
        lines.append(f"{i + 1} 1 {s0 * spec['d'][i]:.10e} {rho:.6g} {x:.10e} {y:.10e} {z:.10e}")
    path.write_text("\n".join(lines) + "\n")


def _quad_stl(name: str, corners: list[tuple[float, float, float]]) -> str:
    a, b, c, d = corners
    out = [f"solid {name}"]
    for tri in ((a, b, c), (a, c, d)):
        out.append("  facet normal 0 0 0")
        out.append("    outer loop")
        for v in tri:
            out.append(f"      vertex {v[0]:.10e} {v[1]:.10e} {v[2]:.10e}")
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def write_plates(rundir: Path, w: float, h: float, oversize: float) -> None:
    """Six square plates (two triangles each), each (1 + oversize) x its face."""
    hw = 0.5 * w
    hh = 0.5 * h
    ew = hw * (1 + oversize)
    eh = hh * (1 + oversize)
    plates = {
        "xlo": [(-hw, -ew, -eh), (-hw, ew, -eh), (-hw, ew, eh), (-hw, -ew, eh)],
        "xhi": [(hw, -ew, -eh), (hw, ew, -eh), (hw, ew, eh), (hw, -ew, eh)],
        "ylo": [(-ew, -hw, -eh), (ew, -hw, -eh), (ew, -hw, eh), (-ew, -hw, eh)],
        "yhi": [(-ew, hw, -eh), (ew, hw, -eh), (ew, hw, eh), (-ew, hw, eh)],
        "zlo": [(-ew, -ew, -hh), (ew, -ew, -hh), (ew, ew, -hh), (-ew, ew, -hh)],
        "zhi": [(-ew, -ew, hh), (ew, -ew, hh), (ew, ew, hh), (-ew, ew, hh)],
    }
    for name, corners in plates.items():
        (rundir / f"plate_{name}.stl").write_text(_quad_stl(name, corners))

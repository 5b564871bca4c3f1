"""VTK files for ParaView: particles, contacts and meshes of one study stage.

- every saved particle frame (``frames/particles.<step>.dump``, then
  ``particles_end.dump``) as ``particles_<k>.vtu``: vertex cells, point data radius,
  velocity, displacement, force, id, type (ParaView: Glyph filter, sphere, scale by
  ``radius``);
- the pair contacts at the end (``contacts_end.dump``) as ``contacts_<k>.vtu``: a line
  between the two centres, cell data force vector and magnitude;
- the penetrator contacts at the end (``wall_contacts_end.dump``) as
  ``wall_contacts_<k>.vtu``: a vertex at the contact point, force on the particle, its
  normal part, mesh index (0 shell, 1 foot);
- each placed mesh (``*_end.stl``) as ``<name>.vtu`` of triangles.

``stage.pvd`` collects the frames by timestep (one part per kind), so ParaView
opens the stage as one time series. Frames are streamed one at a time.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Sequence
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from burrow.dump import DumpFile, Frame

from .section import pair_contacts, read_stl

_VECTORS = {
    "velocity": ("vx", "vy", "vz"),
    "force": ("fx", "fy", "fz"),
    "displacement": ("c_disp[1]", "c_disp[2]", "c_disp[3]"),
}


def particles_mesh(frame: Frame) -> meshio.Mesh:
    pts = frame.stack("x", "y", "z")
    n = len(pts)
    point_data = {}
    for name, cols in _VECTORS.items():
        if all(c in frame for c in cols):
            point_data[name] = frame.stack(*cols)
    for name in ("radius", "id", "type"):
        if name in frame:
            point_data[name] = frame[name].copy()
    # every other scalar column too, under a name ParaView accepts
    used = {c for cols in _VECTORS.values() for c in cols} | {"x", "y", "z", "radius", "id", "type"}
    for c in frame.columns:
        if c not in used:
            point_data[c.replace("[", "_").replace("]", "")] = frame[c].copy()
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))] if n else []
    return meshio.Mesh(pts, cells, point_data=point_data)


def contacts_mesh(frame: Frame) -> meshio.Mesh:
    c = pair_contacts(frame)
    n = len(frame)
    pts = np.empty((2 * n, 3))
    pts[0::2] = np.column_stack([c["x1"], c["y1"], c["z1"]])
    pts[1::2] = np.column_stack([c["x2"], c["y2"], c["z2"]])
    f = np.column_stack([c["fx"], c["fy"], c["fz"]])
    cells = [("line", np.arange(2 * n, dtype=np.int64).reshape(-1, 2))] if n else []
    cell_data = {"force": [f], "force_magnitude": [np.linalg.norm(f, axis=1)]} if n else {}
    return meshio.Mesh(pts, cells, cell_data=cell_data)


# wall/gran/local "pos id force force_normal" (the study decks' wall_contacts_end.dump)
WALL_COLUMNS = ("cx", "cy", "cz", "px", "py", "pz", "mesh", "triangle", "id", "fx", "fy", "fz", "fnx", "fny", "fnz")


def wall_contacts_mesh(frame: Frame) -> meshio.Mesh:
    if len(frame.columns) != len(WALL_COLUMNS):
        raise ValueError(f"wall contact dump has {len(frame.columns)} columns; expected the {len(WALL_COLUMNS)} "
                         f"of 'compute wall/gran/local pos id force force_normal': {' '.join(WALL_COLUMNS)}")
    d = frame.data
    n = len(d)
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))] if n else []
    return meshio.Mesh(d[:, 0:3], cells, point_data={
        "force_on_particle": d[:, 9:12], "normal_force_on_particle": d[:, 12:15],
        "force_magnitude": np.linalg.norm(d[:, 9:12], axis=1), "mesh": d[:, 6].copy(), "particle_id": d[:, 8].copy(),
    })


def write_pvd(path: Path, entries: Sequence[tuple[float, int, str]]) -> None:
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
    for t, part, f in entries:
        lines.append(f'    <DataSet timestep="{t:g}" group="" part="{part}" file={quoteattr(f)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines))


def _series(dumps: Sequence[str | Path]):
    """Frames of several dumps in order, each timestep once (a resumed run may repeat one)."""
    seen: set[int] = set()
    for f in dumps:
        dump = DumpFile(f)
        for i, info in enumerate(dump.frames):
            if info.timestep not in seen:
                seen.add(info.timestep)
                yield dump.read_frame(i)


def export_stage(out_dir: str | Path, particles: str | Path | Sequence[str | Path],
                 contacts: str | Path | None = None, wall_contacts: str | Path | None = None,
                 meshes: Sequence[str | Path] = ()) -> list[Path]:
    """Write one stage's VTK files into ``out_dir`` (replaced as a whole, never left half-written).

    ``particles``: one dump or several (intermediate frames first, the end dump last).
    """
    out_dir = Path(out_dir)
    tmp = out_dir.with_name(out_dir.name + ".part")
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    particles = [particles] if isinstance(particles, (str, Path)) else list(particles)
    entries: list[tuple[float, int, str]] = []
    kinds = [("particles", particles, particles_mesh),
             ("contacts", [contacts] if contacts else [], contacts_mesh),
             ("wall_contacts", [wall_contacts] if wall_contacts else [], wall_contacts_mesh)]
    for part, (kind, dumps, to_mesh) in enumerate(kinds):
        for k, fr in enumerate(_series(dumps)):
            name = f"{kind}_{k:04d}.vtu"
            meshio.write(tmp / name, to_mesh(fr), binary=True)
            entries.append((fr.timestep, part, name))
    written = [e[2] for e in entries]
    for m in meshes:
        pts, tri = read_stl(m)
        name = Path(m).stem + ".vtu"
        meshio.write(tmp / name, meshio.Mesh(pts, [("triangle", tri)]), binary=True)
        written.append(name)
    write_pvd(tmp / "stage.pvd", entries)
    written.append("stage.pvd")
    if out_dir.exists():
        shutil.rmtree(out_dir)
    os.replace(tmp, out_dir)
    return [out_dir / w for w in written]

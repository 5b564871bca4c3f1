"""The tiny-deck harness of the engine's physics tests (tests/test_engine*.py): a deck header with the
PFC linear contact law and its constants, a run of the built engine, and the dump reader."""
from __future__ import annotations

import math
import os
import subprocess
from pathlib import Path

import numpy as np

from burrow import REPO

ENGINE = REPO / "results" / "engine" / "liggghts"

E_STAR = 2.0e8
KRATIO = 5.0  # kn/ks
MU = 0.5
MU_R = 0.7
RHO = 2650.0

HEADER = """\
atom_style      granular
atom_modify     map array sort 0 0
boundary        f f f
newton          off
communicate     single vel yes
units           si
processors      {procs}
region          box block -0.05 0.05 -0.05 0.05 -0.05 0.05 units box
create_box      2 box
neighbor        0.001 bin
neigh_modify    delay 0
fix m1 all property/global effectiveModulus peratomtypepair 2 {emod} {emod} {emod} {emod}
fix m2 all property/global stiffnessRatio peratomtypepair 2 {kratio} {kratio} {kratio} {kratio}
fix m3 all property/global coefficientFriction peratomtypepair 2 {mu} {mu} {mu} {mu}
fix m4 all property/global coefficientRollingFriction peratomtypepair 2 {mur} {mur} {mur} {mur}
{extra_props}
pair_style      gran model pfc/linear tangential history rolling_friction {rolling} {model_opts}
pair_coeff      * *
timestep        {dt}
"""


def run_deck(tmp_path: Path, body: str, *, procs: str = "1 1 1", ranks: int = 1, dt: float = 1e-7,
             extra_props: str = "", model_opts: str = "", rolling: str = "rrlinear", expect_fail: bool = False,
             **fmt) -> str:
    deck = HEADER.format(procs=procs, emod=E_STAR, kratio=KRATIO, mu=MU, mur=MU_R, dt=dt, rolling=rolling,
                         extra_props=extra_props, model_opts=model_opts) + body.format(**fmt)
    (tmp_path / "in.test").write_text(deck)
    cmd = [str(ENGINE), "-in", "in.test", "-log", "log.test"]
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + (
            ["--allow-run-as-root"] if os.geteuid() == 0 else []) + cmd
    p = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, errors="replace", timeout=300)
    out = p.stdout + p.stderr
    if expect_fail:
        assert p.returncode != 0 or "ERROR" in out, out[-2000:]
    else:
        assert p.returncode == 0 and "ERROR" not in out, out[-3000:]
    return out


def read_local(path: Path) -> np.ndarray:
    """Last frame of a dump local / dump custom file as a 2-D array."""
    lines = path.read_text().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: ENTRIES") or l.startswith("ITEM: ATOMS")]
    assert starts, f"no frame in {path}"
    rows = [l.split() for l in lines[starts[-1] + 1:] if l.strip() and not l.startswith("ITEM")]
    return np.array(rows, dtype=float)


def kn_pair(r1, r2):
    rbar = min(r1, r2)
    return math.pi * rbar ** 2 * E_STAR / (r1 + r2)


def kn_wall(r1):
    return math.pi * r1 * E_STAR


def cylinder_stl(path: Path, radius: float, z0: float, z1: float, nseg: int = 48, nz: int = 6) -> None:
    """An open cylinder surface, structured triangles."""
    th = np.linspace(0, 2 * np.pi, nseg, endpoint=False)
    zs = np.linspace(z0, z1, nz + 1)
    with open(path, "w") as f:
        f.write("solid cyl\n")
        for k in range(nz):
            for i in range(nseg):
                j = (i + 1) % nseg
                p = [(radius * np.cos(th[a]), radius * np.sin(th[a]), zs[b])
                     for a, b in ((i, k), (j, k), (j, k + 1), (i, k + 1))]
                for tri in ((p[0], p[1], p[2]), (p[0], p[2], p[3])):
                    f.write("facet normal 0 0 0\nouter loop\n")
                    for v in tri:
                        f.write("vertex %.15g %.15g %.15g\n" % v)
                    f.write("endloop\nendfacet\n")
        f.write("endsolid cyl\n")


def read_stl_nodes(path: Path) -> np.ndarray:
    return np.array([l.split()[1:4] for l in path.read_text().splitlines() if l.strip().startswith("vertex")],
                    dtype=float)

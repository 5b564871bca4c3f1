"""Lever: penetrator meshes sized to the grains. Speed-up and change in q_c.

Runs the start of Set 1 (direct penetration, case 1 by default) from the same
bed with the penetrator meshed three ways, and prints one table:

* ``fixed 1.25 mm``: the old meshes, the same for every scale (deviation 2 %
  of a 1.25 mm radius, triangles at most 2.5 mm), i.e. the reference;
* ``grain-sized``: the defaults (deviation 2 % of the scale's smallest radius,
  triangles at most one smallest diameter);
* any extra variant given with ``--fraction`` (deviation as that fraction of
  the smallest radius), e.g. the quick preset's.

For each: triangles, the engine's loop time, the speed-up over the reference
(both measured in this one run, on this machine), and the RMS difference of
the smoothed q_c curve from the reference's, as a share of the reference's RMS
q_c (the issue's 10 % criterion). Needs the scale's bed
(``snakemake --cores 2 sample``).

    python benchmarks/bench_mesh.py [--scale quick] [--case case1] [--duration 0.3]
"""
from __future__ import annotations

import argparse
import csv
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from burrow import REPO
from burrow import config as burrow_config
from meshes import build as mesh_build
from meshes import generate
from study import stages

LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on", re.M)


def smoothed(x: np.ndarray, y: np.ndarray, window_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Moving average of y over a window of displacement (the curves' common grid)."""
    grid = np.arange(x.min() + window_m / 2, x.max() - window_m / 2, window_m / 4)
    return grid, np.array([y[np.abs(x - g) <= window_m / 2].mean() for g in grid])


def run_variant(cfg: dict, name: str, meshes_cfg: dict, case: str, duration: float, work: Path) -> dict:
    mesh_dir = work / name / "meshes"
    cfg_v = dict(cfg, meshes=meshes_cfg)
    mesh_build.build({"cases": {case: cfg["cases"][case]}, "meshes": meshes_cfg, "sample": cfg["sample"]},
                     mesh_dir, log=lambda m: None)
    with open(mesh_dir / "mesh_report.csv") as f:
        triangles = sum(int(r["triangles"]) for r in csv.DictReader(f))
    rundir = work / name / "penetration"
    t0 = time.time()
    out = stages.run(cfg_v, "penetration", case, mesh_dir=mesh_dir, rundir=rundir, duration_s=duration,
                     log=work / name / "penetration.log")
    wall = time.time() - t0
    loops = [float(x) for x in LOOP.findall((rundir / "log.liggghts").read_text())]
    data = np.genfromtxt(out, delimiter=",", names=True)
    return {"name": name, "triangles": triangles, "loop_s": sum(loops), "wall_s": wall,
            "depth": data["displacement_m"], "qc": data["tip_resistance_kPa"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--case", default="case1")
    ap.add_argument("--duration", type=float, default=0.3, help="penetration time (s)")
    ap.add_argument("--fraction", type=float, action="append", default=[],
                    help="extra variant: deviation as this fraction of the smallest radius")
    ap.add_argument("--window", type=float, default=0.005, help="q_c smoothing window (m of depth)")
    args = ap.parse_args(argv)
    cfg = burrow_config.load(overrides={"scale": args.scale})
    if not (REPO / "results" / args.scale / "sample" / "sample_report.json").exists():
        sys.exit(f"no bed at results/{args.scale}/sample: run 'snakemake --cores 2 sample --config scale={args.scale}'")
    fixed = {"smallest_particle_radius_mm": 1.25, "max_deviation_fraction": 0.02, "max_element_size_mm": 2.5}
    variants = [("fixed 1.25 mm", fixed), ("grain-sized", {})]
    variants += [(f"grain-sized, deviation {f:g} r_min", {"max_deviation_fraction": f}) for f in args.fraction]
    with tempfile.TemporaryDirectory(prefix="bench_mesh_") as tmp:
        rows = [run_variant(cfg, f"v{i}", m, args.case, args.duration, Path(tmp)) | {"label": lab}
                for i, (lab, m) in enumerate(variants)]
    ref = rows[0]
    gx, gq = smoothed(ref["depth"], ref["qc"], args.window)
    ref_rms = float(np.sqrt(np.mean(gq ** 2)))
    r_min = generate.settings({}, cfg["sample"])["smallest_particle_radius_mm"]
    print(f"# Penetrator mesh sized to the grains: scale {args.scale}, {args.case}, "
          f"{args.duration:g} s of Set 1 (smallest radius {r_min:g} mm)\n")
    print("| mesh | triangles (shell + foot) | loop time (s) | speed-up | RMS change of smoothed q_c |")
    print("|---|---|---|---|---|")
    for r in rows:
        _, q = smoothed(r["depth"], r["qc"], args.window)
        n = min(len(q), len(gq))
        change = float(np.sqrt(np.mean((q[:n] - gq[:n]) ** 2))) / ref_rms if ref_rms > 0 else float("nan")
        print(f"| {r['label']} | {r['triangles']} | {r['loop_s']:.1f} | {ref['loop_s'] / r['loop_s']:.2f} "
              f"| {100 * change:.1f} % |")
    print(f"\nq_c smoothed over {1000 * args.window:g} mm of depth; reference RMS q_c {ref_rms:.1f} kPa. "
          "Speed-ups are ratios of loop times measured in this one run.")
    return 0


if __name__ == "__main__":
    sys.exit(main())

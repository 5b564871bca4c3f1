"""Lever: how to spend two cores on the study's two cases (issue 11, lever 6). Speed-up and change in q_c.

Runs the start of Set 1 (direct penetration) of both cases from one prepared bed
in two ways, on the same machine, one after the other:

* ``side by side``: case 1 and case 2 at the same time, one rank each (what
  ``snakemake --cores 2`` does with ``engine.mpi_ranks: 1``);
* ``2 ranks``: case 1, then case 2, each on 2 MPI ranks (``engine.mpi_ranks: 2``
  with one job at a time).

and prints one table: the wall time of each way (both cases), the speed-up of
side by side over 2 ranks (a ratio measured in this one run), and the RMS
difference of case 1's smoothed q_c between its 1-rank and 2-rank runs, as a
share of its RMS q_c. The physics is the same; what differs is the order of the
floating-point sums, so that difference is the run's own chaos, the floor
against which every other lever's change in q_c is read.

The bed is one that ``bench_refinement.py`` prepared (``--work`` and ``--bed``
name it); the same ``--scale``, ``--set``, ``--radius`` and ``--coarse`` must be
given, so that the stages see the bed's own configuration.

    python benchmarks/bench_parallel.py --work /work/bref --bed refined --scale paper \
        --set sample.particles=13800 --set sample.chamber_diameter_m=0.15 \
        --set sample.deposition_friction_deg=7 --radius 0.04 --coarse 3 --duration 0.05 --window 0.002
"""
from __future__ import annotations

import argparse
import shutil
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_refinement as bref  # noqa: E402  (the same config and smoothing)

from meshes import build as mesh_build  # noqa: E402
from study import stages  # noqa: E402


def _penetration(cfg: dict, case: str, out: Path, bed: Path, meshes: Path, ranks: int) -> tuple[float, Path]:
    """(wall seconds, forces.csv) of one fresh penetration run."""
    rundir = out / case
    shutil.rmtree(rundir, ignore_errors=True)
    t0 = time.time()
    res = stages.run(cfg, "penetration", case, rundir=rundir, ranks=ranks, log=out / f"{case}.log",
                     results=out, sample_dir=bed, mesh_dir=meshes)
    return time.time() - t0, res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    bref.add_bed_arguments(ap)
    ap.add_argument("--duration", type=float, default=0.05, help="penetration time (s)")
    ap.add_argument("--window", type=float, default=0.002, help="q_c smoothing window (m of depth)")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)
    cfg, variant = bref.bed_config(args, args.duration)
    bed = variant / "sample"
    out = Path(args.work) / "parallel"
    meshes = out / "meshes"
    cases = ["case1", "case2"]
    mesh_build.build({"cases": {c: cfg["cases"][c] for c in cases}, "meshes": cfg["meshes"], "sample": cfg["sample"]},
                     meshes, log=lambda m: None)

    # side by side: two processes, one rank each
    results: dict = {}

    def one(case: str) -> None:
        results[(case, 1)] = _penetration(cfg, case, out / "side_by_side", bed, meshes, 1)[1]

    t0 = time.time()
    threads = [threading.Thread(target=one, args=(c,)) for c in cases]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    side = time.time() - t0
    if len(results) != 2:
        sys.exit("a side-by-side run failed; see its log under " + str(out / "side_by_side"))
    # one at a time, two ranks each
    seq = 0.0
    for c in cases:
        w, results[(c, 2)] = _penetration(cfg, c, out / "two_ranks", bed, meshes, 2)
        seq += w

    def curve(path: Path):
        d = np.genfromtxt(path, delimiter=",", names=True)
        return d["displacement_m"], d["tip_resistance_kPa"]

    x1, q1 = curve(results[("case1", 1)])
    x2, q2 = curve(results[("case1", 2)])
    span = float(min(x1.max(), x2.max()))
    q_rms, dq = bref.rms_change(x1, q1, x2, q2, args.window, span)
    steps = sum(r[2] for r in bref.timing.stage_runs(out / "side_by_side" / "case1"))
    rows = [{"way": "side by side, 1 rank each", "wall_s": round(side, 1), "speedup": 1.0},
            {"way": "one after the other, 2 ranks each", "wall_s": round(seq, 1), "speedup": round(side / seq, 3)}]
    print(f"# Two cores, two cases: {args.bed} bed of {args.work}, {args.duration:g} s of Set 1 "
          f"({steps} steps, {1000 * span:.1f} mm)\n")
    print("| way | wall time, both cases (s) | speed-up over side by side |")
    print("|---|---|---|")
    for r in rows:
        print(f"| {r['way']} | {r['wall_s']:.1f} | {r['speedup']:.2f} |")
    pct = 100 * dq / q_rms if q_rms > 0 else float("nan")
    print(f"\ncase 1, 1 rank against 2 ranks: RMS change of smoothed q_c {pct:.1f} % "
          f"(RMS q_c {q_rms:.1f} kPa, window {1000 * args.window:g} mm): the run's own chaos.")
    if args.csv:
        bref.write_rows(args.csv, [r | {"qc_rms_change_pct_case1_1_vs_2_ranks": round(pct, 1)} for r in rows])
    return 0


if __name__ == "__main__":
    sys.exit(main())

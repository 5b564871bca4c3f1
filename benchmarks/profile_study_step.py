"""Where a study step's time goes (issue 29): a sampling profile, grouped by part of the step.

Runs ``perf record`` (Debian's ``linux-perf``; ``bash setup.sh --bench`` installs it)
on one LIGGGHTS run and prints the share of every hot function and of each part
of the step: the pair loop, the neighbour build, the mesh walls' neighbour lists,
the mesh contact, the mesh motion (the radial mover's surface refresh included),
the primitive walls, local damping, integration, output and the rest.

Two ways to pick the run:

* ``--bench``: the settled paper-grain bed of ``bench_study_step.py`` (one mesh
  set's folder of its work folder, e.g. ``WORK/frontal``) for ``--steps`` steps, with the meshes in Set 1
  or opening (``--stage``), by ``--engine``;
* ``--pid PID``: attach to a running LIGGGHTS process (a study stage started by
  Snakemake) for ``--seconds``.

    python benchmarks/profile_study_step.py --bench WORK/frontal [--stage set1|opening|bed] [--engine BIN]
        [--steps 1000] [--psd-scale 25]
    python benchmarks/profile_study_step.py --pid PID [--seconds 60]
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from burrow import REPO

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_study_step  # noqa: E402

# part of the step -> symbol patterns (first match wins; order matters)
PARTS = [
    ("mesh neighbour lists", r"FixNeighlistMesh|resolveTriSphereNeighbuild|getBinBoundaries"),
    ("mesh contact", r"FixWallGran::post_force_mesh|resolveTriSphereContact|resolveEdgeContact|resolveCornerContact"
                     r"|resolveFaceContact|checkNodeRecursive|FixContactHistoryMesh|TrackingMesh<3>::map"
                     r"|MeshModuleStress|calc_total_force|sphereBeyondBound|calcBaryTriCoords"),
    ("mesh motion", r"MeshMover|MultiNodeMesh<3>::(move|decideRebuild|extendToElem|updateCenterRbound)"
                    r"|SurfaceMesh<3, 5>::(recalc|calc)|refreshSurfaceProperties|calcEdge|calcSurfaceNorm|calcObtuse"
                    r"|calcArea|FixMoveMesh|GeneralContainer|storeNodePos"),
    ("primitive walls", r"post_force_primitive|PrimitiveWall|FixContactHistory::|FixWallGran::post_force\b"),
    ("neighbour build", r"Neighbor::|NPair|granular_bin|bin_atoms|FixContactHistory::pre_exchange|coord2bin"),
    ("pair loop", r"PairStyles::Granular|ContactModels|PairGran|compute_force|surfacesIntersect|calcRollTorque"),
    ("local damping", r"FixDampingLocal"),
    ("integration", r"FixNVESphere|FixGravity|Verlet|initial_integrate|final_integrate"),
    ("output", r"Dump|FixAveTime|Compute|Output|Thermo|fprintf|vfprintf|_IO_|Variable"),
    ("memory", r"memset|memcpy|memmove|malloc|free|operator new|operator delete"),
    ("math library", r"__sincos|__ieee754|sqrt|__pow|__exp"),
]


def record(cmd: list[str], cwd: Path, out: Path, pid: int | None = None, seconds: float | None = None) -> None:
    perf = shutil.which("perf")
    if perf is None:
        sys.exit("perf not found: apt-get install linux-perf (or bash setup.sh --bench)")
    base = [perf, "record", "-e", "cpu-clock", "-F", "499", "-o", str(out)]
    if pid is not None:
        r = subprocess.run(base + ["-p", str(pid), "--", "sleep", str(seconds)], capture_output=True, text=True)
    else:
        r = subprocess.run(base + ["--"] + cmd, cwd=cwd, capture_output=True, text=True, errors="replace")
    if r.returncode != 0:
        sys.exit(f"perf record failed:\n{r.stderr[-2000:]}")


def shares(data: Path) -> list[tuple[float, str]]:
    """(percent, symbol) of the profile's own-time samples, largest first."""
    r = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort", "symbol", "-g", "none",
                        "--stdio", "--percent-limit", "0.05"], capture_output=True, text=True, errors="replace")
    rows = []
    for line in r.stdout.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*\S)", line)
        if m:
            rows.append((float(m.group(1)), re.split(r"\s{2,}", m.group(2).strip())[0]))
    return rows


def part_of(symbol: str) -> str:
    for name, pat in PARTS:
        if re.search(pat, symbol):
            return name
    return "other"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--bench", type=Path, help="bench_study_step.py's work folder (bed made)")
    g.add_argument("--pid", type=int, help="a running LIGGGHTS process")
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--engine", type=Path, default=REPO / "results" / "engine" / "liggghts")
    ap.add_argument("--stage", choices=("set1", "opening", "bed"), default="set1")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--skin", type=float, default=None, help="neighbour skin (m); default the study's")
    ap.add_argument("--psd-scale", type=float, default=25.0, help="the bench bed's grains: F65 x this (paper 25)")
    ap.add_argument("--top", type=int, default=25)
    args = ap.parse_args(argv)

    args.engine = args.engine.resolve()  # the run goes in the bench folder
    data = Path(tempfile.mkdtemp(prefix="perf-study-")) / "perf.data"
    if args.bench:
        gr = bench_study_step.study_grains(args.psd_scale)
        var = {"steps": args.steps, "dt": f"{gr['dt']:.6g}", "kratio": gr["kratio"],
               "skin": args.skin if args.skin is not None else gr["skin"],
               "meshes": int(args.stage != "bed"), "opening": int(args.stage == "opening"),
               "nout": round(0.005 / gr["dt"]), "z_tip": bench_study_step.Z_TIP}
        cmd = [str(args.engine), "-in", "in.bench_study_step.liggghts", "-log", "none", "-echo", "none"]
        for k, v in var.items():
            cmd += ["-var", k, str(v)]
        record(cmd, args.bench, data)
        what = f"bench bed ({args.bench}), stage {args.stage}, {args.steps} steps, {args.engine}"
    else:
        record([], Path.cwd(), data, pid=args.pid, seconds=args.seconds)
        what = f"process {args.pid}, {args.seconds:g} s"

    rows = shares(data)
    total = sum(p for p, _ in rows) or 1.0
    by_part: dict[str, float] = {}
    for p, s in rows:
        by_part[part_of(s)] = by_part.get(part_of(s), 0.0) + p
    print(f"profile of {what} (perf record -e cpu-clock -F 499; own time per symbol)")
    print()
    print("| part of the step | share |")
    print("|---|---|")
    for name, p in sorted(by_part.items(), key=lambda kv: -kv[1]):
        print(f"| {name} | {100 * p / total:.1f} % |")
    print()
    print("| function | part | share |")
    print("|---|---|---|")
    for p, s in rows[:args.top]:
        short = re.sub(r"LIGGGHTS::ContactModels::ContactModel<.*>", "ContactModel<...>", s)
        print(f"| `{short[:110]}` | {part_of(s)} | {100 * p / total:.1f} % |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

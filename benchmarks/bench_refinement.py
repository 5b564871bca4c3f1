"""Lever: local particle refinement of the bed (issue 11, lever 3). Speed-up and change in q_c.

Prepares two beds from the same settings, seed and chamber:

* ``uniform``: every grain at the scale's grading (the reference, the model without
  the approximation);
* ``refined``: the same grains within ``--radius`` of the axis, grains
  ``--coarse`` times larger beyond it (``sample.refinement_radius_m``,
  ``sample.coarse_factor``);

runs the start of Set 1 (direct penetration) on each, and prints one table: the
particles, the bed's cost, the penetration's loop time, the speed-up of each
over the uniform bed (ratios measured in this one run, on this machine), and the
RMS difference of the smoothed q_c curve from the uniform bed's, as a share of
the uniform bed's RMS q_c (the issue's 10 % criterion). ``--opening`` also buries
the penetrator, opens the shell and compares the foot force over the opening's
first ``--opening-mm``. The table is also written as CSV with ``--csv``.

    python benchmarks/bench_refinement.py [--scale quick] [--set sample.particles=8000 ...]
        [--radius 0.05] [--coarse 2] [--duration 0.3] [--opening] [--work DIR] [--csv FILE]

The work folder keeps the beds and runs: a rerun resumes them.
"""
from __future__ import annotations

import argparse
import csv
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import yaml

from burrow import REPO
from burrow import config as burrow_config
from meshes import build as mesh_build
from postprocess import timing
from sample import plan as sample_plan
from sample.prepare import prepare
from study import stages

def smoothed(x: np.ndarray, y: np.ndarray, grid: np.ndarray, window_m: float) -> np.ndarray:
    """Moving average of y over a window of x, on a given grid."""
    return np.array([y[np.abs(x - g) <= window_m / 2].mean() if np.any(np.abs(x - g) <= window_m / 2) else np.nan
                     for g in grid])


def loop_cost(rundir: Path) -> tuple[float, float]:
    """(loop seconds, particle-steps) of a stage folder, every attempt."""
    runs = timing.stage_runs(rundir)
    return sum(r[0] for r in runs), float(sum(r[2] * r[3] for r in runs))


def config_for(scale: str, sets: dict, refinement: dict | None, duration: float) -> dict:
    """The scale with the --set values, the variant's refinement and Set 1 shortened
    to ``duration`` (so the bed-depth check is the shortened run's)."""
    sample = dict(sets.get("sample", {}))
    sample |= refinement or {"refinement_radius_m": None}
    pen = dict(sets.get("penetration", {})) | {"duration_s": duration}
    over = {"scale": scale, "scales": {scale: sets | {"sample": sample, "penetration": pen}}}
    return burrow_config.load(overrides=over)


def parse_sets(items: list[str]) -> dict:
    """``--set KEY.PATH=VALUE`` items as a nested dict (values read as YAML)."""
    sets: dict = {}
    for item in items:
        key, _, val = item.partition("=")
        d = sets
        *head, last = key.split(".")
        for k in head:
            d = d.setdefault(k, {})
        d[last] = yaml.safe_load(val)
    return sets


def write_rows(path: str | Path, rows: list[dict]) -> None:
    """A benchmark's table as CSV, the columns of its first row."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def add_bed_arguments(ap: argparse.ArgumentParser) -> None:
    """The arguments that name a bed this benchmark prepared (the other lever benchmarks reuse it)."""
    ap.add_argument("--work", required=True, help="bench_refinement's work folder")
    ap.add_argument("--bed", default="refined", choices=("uniform", "refined"))
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--set", action="append", default=[], help="KEY.PATH=VALUE, as given to bench_refinement")
    ap.add_argument("--radius", type=float, default=0.05, help="refinement_radius_m, as given to bench_refinement")
    ap.add_argument("--coarse", type=float, default=2.0, help="coarse_factor, as given to bench_refinement")


def bed_config(args: argparse.Namespace, duration: float) -> tuple[dict, Path]:
    """(the configuration the bed was prepared with, Set 1 shortened to ``duration``;
    the variant's results folder), for a bed named by :func:`add_bed_arguments`."""
    refinement = {"refinement_radius_m": args.radius, "coarse_factor": args.coarse} if args.bed == "refined" else None
    results = Path(args.work) / args.bed
    if not (results / "sample" / "sample_report.json").exists():
        sys.exit(f"{results / 'sample'} holds no prepared bed: run benchmarks/bench_refinement.py with the same "
                 "settings first")
    return config_for(args.scale, parse_sets(args.set), refinement, duration), results


def _stage(cfg: dict, stage: str, case: str, rundir: Path, ranks: int, results: Path, kw: dict) -> Path:
    """A stage's forces.csv: kept when this work folder already has it (stages.run
    writes it last, whole), else run (an interrupted run resumes)."""
    done = rundir / "forces.csv"
    if done.exists():
        return done
    return stages.run(cfg, stage, case, rundir=rundir, ranks=ranks, log=results / f"{stage}.log", **kw)


def run_variant(cfg: dict, name: str, case: str, work: Path, opening: bool, ranks: int) -> dict:
    results = work / name
    sample_dir, mesh_dir = results / "sample", results / "meshes"
    t0 = time.time()
    done = sample_dir / "sample_report.json"  # written last, whole: this work folder's bed
    if done.exists():
        report = json.loads(done.read_text())
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sample_plan.ChamberWarning)
            report = prepare(cfg, sample_dir, ranks=ranks, log_path=results / "sample.log")
    bed_wall = float(report.get("wall_time_s", time.time() - t0))
    mesh_build.build({"cases": {case: cfg["cases"][case]}, "meshes": cfg["meshes"], "sample": cfg["sample"]},
                     mesh_dir, log=lambda m: None)
    kw = dict(results=results, sample_dir=sample_dir, mesh_dir=mesh_dir)
    pen_dir = results / case / "penetration"
    out = _stage(cfg, "penetration", case, pen_dir, ranks, results, kw)
    pen_s, pen_ps = loop_cost(pen_dir)
    data = np.genfromtxt(out, delimiter=",", names=True)
    row = {"name": name, "particles": int(report["particles"]), "bed_loop_s": report["liggghts_loop_time_s"],
           "bed_wall_s": bed_wall, "bed_particle_steps": report["particle_steps"],
           "porosity_core": report["porosity_core"], "pen_loop_s": pen_s, "pen_particle_steps": pen_ps,
           "depth": data["displacement_m"], "qc": data["tip_resistance_kPa"], "open_s": None}
    if opening:
        for stage in ("burial", "opening"):
            sdir = results / case / stage
            res = _stage(cfg, stage, case, sdir, ranks, results, kw)
            if stage == "opening":
                op = np.genfromtxt(res, delimiter=",", names=True)
                row |= {"open_s": loop_cost(sdir)[0], "open_dr": op["displacement_m"], "foot": op["foot_force_N"]}
    return row


def rms_change(ref_x, ref_y, x, y, window: float, span: float) -> tuple[float, float]:
    """(RMS of the smoothed reference, RMS of the smoothed difference) over [0, span]."""
    grid = np.arange(window / 2, span - window / 2 + 1e-12, window / 4)
    a, b = smoothed(ref_x, ref_y, grid, window), smoothed(x, y, grid, window)
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean(a[ok] ** 2))), float(np.sqrt(np.mean((b[ok] - a[ok]) ** 2)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--set", action="append", default=[], help="KEY.PATH=VALUE for both beds, e.g. sample.particles=8000")
    ap.add_argument("--radius", type=float, default=0.05, help="refinement_radius_m (m)")
    ap.add_argument("--coarse", type=float, default=2.0, help="coarse_factor")
    ap.add_argument("--case", default="case1")
    ap.add_argument("--duration", type=float, default=0.3, help="penetration time (s)")
    ap.add_argument("--window", type=float, default=0.005, help="q_c smoothing window (m of depth)")
    ap.add_argument("--opening", action="store_true", help="also bury, open and compare the foot force")
    ap.add_argument("--opening-mm", type=float, default=5.0, help="span of the opening compared (mm of radius)")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--work", default=str(REPO / "results" / "bench" / "refinement"))
    ap.add_argument("--csv", default=None)
    ap.add_argument("--only", choices=("uniform", "refined"), default=None,
                    help="run one variant and stop (two processes can fill one work folder side by side)")
    args = ap.parse_args(argv)
    sets = parse_sets(args.set)
    work = Path(args.work)
    variants = [("uniform", None),
                ("refined", {"refinement_radius_m": args.radius, "coarse_factor": args.coarse})]
    if args.only:
        variants = [v for v in variants if v[0] == args.only]
    rows = [run_variant(config_for(args.scale, sets, ref, args.duration), name, args.case, work,
                        args.opening, args.ranks) for name, ref in variants]
    if args.only:
        return 0
    ref = rows[0]
    span = float(min(ref["depth"].max(), rows[1]["depth"].max()))
    print(f"# Local particle refinement: scale {args.scale} {sets or ''}, {args.case}, {args.duration:g} s of Set 1 "
          f"({1000 * span:.0f} mm); refined: radius {args.radius:g} m, coarse x{args.coarse:g}\n")
    print("| bed | particles | core porosity | bed loop (s) | penetration loop (s) | speed-up (penetration) "
          "| RMS change of smoothed q_c | RMS change of the foot force (opening) |")
    print("|---|---|---|---|---|---|---|---|")
    out_rows = []
    q_rms, _ = rms_change(ref["depth"], ref["qc"], ref["depth"], ref["qc"], args.window, span)
    for r in rows:
        _, dq = rms_change(ref["depth"], ref["qc"], r["depth"], r["qc"], args.window, span)
        foot = ""
        if args.opening:
            f_rms, df = rms_change(ref["open_dr"], ref["foot"], r["open_dr"], r["foot"], 0.0005,
                                   args.opening_mm * 1e-3)
            foot = f"{100 * df / f_rms:.1f} %" if f_rms > 0 else "n/a"
        row = {"bed": r["name"], "particles": r["particles"], "porosity_core": round(r["porosity_core"], 4),
               "bed_loop_s": round(r["bed_loop_s"], 1), "penetration_loop_s": round(r["pen_loop_s"], 1),
               "speedup_penetration": round(ref["pen_loop_s"] / r["pen_loop_s"], 2),
               "speedup_bed": round(ref["bed_loop_s"] / r["bed_loop_s"], 2),
               "qc_rms_change_pct": round(100 * dq / q_rms, 1) if q_rms > 0 else None,
               "foot_force_rms_change_pct": foot}
        out_rows.append(row)
        print(f"| {r['name']} | {r['particles']} | {r['porosity_core']:.4f} | {r['bed_loop_s']:.0f} "
              f"| {r['pen_loop_s']:.0f} | {row['speedup_penetration']:.2f} | {row['qc_rms_change_pct']} % | {foot} |")
    print(f"\nq_c smoothed over {1000 * args.window:g} mm of depth; uniform RMS q_c {q_rms:.1f} kPa. "
          "Speed-ups are ratios of loop times measured in this one run.")
    if args.csv:
        write_rows(args.csv, out_rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

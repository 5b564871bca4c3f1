"""Lever: a larger timestep fraction (issue 11, lever 1). Speed-up and change in q_c.

``bench_timestep_drift.py`` says what a timestep costs in energy; this says what
it costs in the study's own number, q_c. From one prepared bed (one that
``bench_refinement.py`` made: ``--work``, ``--bed`` and the same ``--scale``,
``--set``, ``--radius``, ``--coarse``), case 1's Set 1 is run for ``--duration``
three times:

* ``reference``: the configured fraction (the bench_refinement run of that bed,
  reused when it is there, else run);
* ``chaos``: the configured fraction x (1 + 1e-4). Nothing physical changes, but
  the trajectories part as a DEM's do: the RMS change of its q_c is the floor
  against which the larger timestep's change is read;
* ``larger``: ``--fraction``.

``chaos`` and ``larger`` run side by side (one rank each), so their loop times
are measured under the same load: the speed-up is the ratio of their loop
times per simulated second, measured in this one run. The table gives, for
each, the steps, the loop time and the RMS change of the smoothed q_c from the
reference (and from chaos), as a share of the reference's RMS q_c (the issue's
10 % criterion). The reference may be an older run of the same bed; chaos and
larger always run with the code at hand.

    python benchmarks/bench_timestep_qc.py --work /work/bref --bed refined --scale paper \
        --set sample.particles=13800 --set sample.chamber_diameter_m=0.15 \
        --set sample.deposition_friction_deg=7 --radius 0.04 --coarse 3 --duration 0.3 --fraction 0.4
"""
from __future__ import annotations

import argparse
import copy
import sys
import threading
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_refinement as bref  # noqa: E402  (the same config, stage runner and smoothing)


def _with_fraction(cfg: dict, fraction: float) -> dict:
    out = copy.deepcopy(cfg)
    out["contact"]["timestep_fraction"] = float(fraction)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    bref.add_bed_arguments(ap)
    ap.add_argument("--case", default="case1")
    ap.add_argument("--duration", type=float, default=0.3, help="penetration time (s)")
    ap.add_argument("--fraction", type=float, default=0.4, help="the larger timestep fraction")
    ap.add_argument("--window", type=float, default=0.005, help="q_c smoothing window (m of depth)")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)
    cfg, results = bref.bed_config(args, args.duration)
    frac0 = float(cfg["contact"]["timestep_fraction"])
    bed, meshes = results / "sample", results / "meshes"
    kw = dict(results=results, sample_dir=bed, mesh_dir=meshes)
    variants = {"reference": (cfg, results / args.case / "penetration"),
                "chaos": (_with_fraction(cfg, frac0 * (1 + 1e-4)), results / "timestep" / "chaos"),
                "larger": (_with_fraction(cfg, args.fraction), results / "timestep" / f"fraction_{args.fraction:g}")}
    out: dict = {}

    def one(name: str) -> None:
        c, rundir = variants[name]
        out[name] = bref._stage(c, "penetration", args.case, rundir, 1, results, kw)

    one("reference")
    threads = [threading.Thread(target=one, args=(n,)) for n in ("chaos", "larger")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if len(out) != 3:
        sys.exit(f"a run failed; see the logs under {results}")
    curves = {n: np.genfromtxt(p, delimiter=",", names=True) for n, p in out.items()}
    span = float(min(c["displacement_m"].max() for c in curves.values()))
    ref = curves["reference"]
    rows = []
    for name, (c, rundir) in variants.items():
        loop_s, psteps = bref.loop_cost(rundir)
        q_rms, dq = bref.rms_change(ref["displacement_m"], ref["tip_resistance_kPa"],
                                    curves[name]["displacement_m"], curves[name]["tip_resistance_kPa"],
                                    args.window, span)
        q2_rms, dq2 = bref.rms_change(curves["chaos"]["displacement_m"], curves["chaos"]["tip_resistance_kPa"],
                                      curves[name]["displacement_m"], curves[name]["tip_resistance_kPa"],
                                      args.window, span)
        steps = sum(r[2] for r in bref.timing.stage_runs(rundir))
        rows.append({"run": name, "timestep_fraction": c["contact"]["timestep_fraction"], "steps": int(steps),
                     "loop_s": round(loop_s, 1), "loop_s_per_simulated_s": round(loop_s / args.duration, 1),
                     "qc_rms_change_pct": round(100 * dq / q_rms, 1) if q_rms > 0 else None,
                     "qc_rms_change_from_chaos_pct": round(100 * dq2 / q2_rms, 1) if q2_rms > 0 else None})
    by_run = {r["run"]: r for r in rows}
    speedup = by_run["chaos"]["loop_s"] / by_run["larger"]["loop_s"] if by_run["larger"]["loop_s"] > 0 else float("nan")
    print(f"# Timestep fraction {frac0:g} against {args.fraction:g}: {args.bed} bed of {args.work}, {args.case}, "
          f"{args.duration:g} s of Set 1 ({1000 * span:.0f} mm)\n")
    print("| run | timestep fraction | steps | loop (s) | RMS change of smoothed q_c from reference | from chaos |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['run']} | {r['timestep_fraction']:.5g} | {r['steps']} | {r['loop_s']:.0f} "
              f"| {r['qc_rms_change_pct']} % | {r['qc_rms_change_from_chaos_pct']} % |")
    print(f"\nspeed-up of fraction {args.fraction:g} (larger over chaos, run side by side): {speedup:.2f}; "
          f"q_c smoothed over {1000 * args.window:g} mm of depth")
    if args.csv:
        bref.write_rows(args.csv, [r | {"speedup_larger_over_chaos": round(speedup, 3)} for r in rows])
    return 0


if __name__ == "__main__":
    sys.exit(main())

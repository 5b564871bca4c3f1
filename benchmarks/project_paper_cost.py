"""What the paper-scale study would cost on this machine: a projection from measured rates.

Nothing here is a measured time of the paper-scale study. The inputs are measured:

* the two beds and Set 1 runs of ``benchmarks/bench_refinement.py`` (its work
  folder): the same grains (the paper's PSD x 25), the same penetrator meshes, two
  particle counts (uniform and refined bed). Their penetration loop times give a
  per-step cost model t_step = a N + c (a per particle, c the mesh and fixed
  cost of that mesh), and their beds a cost per particle-step of the preparation;
* the quick study's timing (``results/quick/timing.csv``, or its stage reports):
  the per-step cost of burial, opening and uplift relative to penetration, used
  as an upper bound for those stages (at the quick scale the mesh dominates, so
  the ratio overstates them at a larger particle count; the lower bound takes
  them at the penetration's per-step cost).

The projection then takes the paper scale's own plan (its particle count,
timestep and stage durations, ``--set`` overrides included) and prints, per
stage, the timesteps, the projected serial time and the total, serial, and
with the two cases side by side on two cores.

    python benchmarks/project_paper_cost.py [--work results/bench/refinement] [--set KEY=VALUE ...]

Or from per-step costs measured elsewhere (``benchmarks/bench_study_step.py`` and a
real refined-bed run, docs/engine/profile.md) instead of the work folder's fit:

    python benchmarks/project_paper_cost.py --per-grain-us A --mesh-ms LOW HIGH --opening-mesh-ms C
        --bed-rate PARTICLE_STEPS_PER_S --bed-steps N [--set KEY=VALUE ...]

(Set 1, burial and uplift at a N + c with c from LOW, the penetrator at the surface,
to HIGH, buried; the opening at a N + C.)
"""
from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from burrow import REPO
from burrow import config as burrow_config
from postprocess import timing
from sample import plan as sample_plan
from study.smk import STAGES as STUDY


def penetration_cost(work: Path, variant: str) -> tuple[int, float, int]:
    """(particles, loop seconds, timesteps) of a bench variant's Set 1 run."""
    runs = [r for d in sorted((work / variant).glob("case*/penetration")) for r in timing.stage_runs(d)]
    if not runs:
        sys.exit(f"no Set 1 run of the {variant} bed in {work}: run benchmarks/bench_refinement.py first")
    return max(r[3] for r in runs), sum(r[0] for r in runs), sum(r[2] for r in runs)


def bed_cost(work: Path, variant: str) -> dict:
    return json.loads((work / variant / "sample" / "sample_report.json").read_text())


def stage_ratios(results: Path, case: str = "case1") -> dict:
    """Per-step cost of each study stage over the penetration's, from a run's stage folders."""
    per_step = {}
    for stage in STUDY:
        runs = timing.stage_runs(results / case / stage)
        if runs:
            per_step[stage] = sum(r[0] for r in runs) / sum(r[2] for r in runs)
    if "penetration" not in per_step:
        return {}
    return {s: v / per_step["penetration"] for s, v in per_step.items()}


def stage_durations(cfg: dict) -> dict:
    return {"penetration": float(cfg["penetration"]["duration_s"]),
            "burial": float(cfg["burial"]["settle_s"]) + float(cfg["burial"]["relax_s"]),
            "opening": float(cfg["opening"]["duration_s"]),
            "uplift": float(cfg["uplift"]["duration_s"])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default=str(REPO / "results" / "bench" / "refinement"))
    ap.add_argument("--quick", default=str(REPO / "results" / "quick"), help="a quick study's results folder")
    ap.add_argument("--set", default="", help='paper-scale overrides, e.g. "sample.refinement_radius_m=null"')
    ap.add_argument("--per-grain-us", type=float, default=None, help="measured a (us per grain-step)")
    ap.add_argument("--mesh-ms", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"),
                    help="measured mesh cost per step (ms): penetrator at the surface, buried")
    ap.add_argument("--opening-mesh-ms", type=float, default=None, help="measured mesh cost per opening step (ms)")
    ap.add_argument("--bed-rate", type=float, default=None, help="measured bed preparation particle-steps/s")
    ap.add_argument("--bed-steps", type=int, default=None, help="the bed preparation's timesteps")
    args = ap.parse_args(argv)
    measured = args.per_grain_us is not None
    if measured:
        if None in (args.mesh_ms, args.opening_mesh_ms, args.bed_rate, args.bed_steps):
            sys.exit("--per-grain-us needs --mesh-ms LOW HIGH, --opening-mesh-ms, --bed-rate and --bed-steps")
        a = args.per_grain_us * 1e-6
        c, c_hi = args.mesh_ms[0] * 1e-3, args.mesh_ms[1] * 1e-3
        c_open = args.opening_mesh_ms * 1e-3
        bed_rate, bed_steps = args.bed_rate, args.bed_steps
        ratios = {}
    else:
        work = Path(args.work)
        n_u, t_u, s_u = penetration_cost(work, "uniform")
        n_r, t_r, s_r = penetration_cost(work, "refined")
        step_u, step_r = t_u / s_u, t_r / s_r
        a = (step_u - step_r) / (n_u - n_r)     # per particle per step
        c = step_r - a * n_r                    # the mesh's (and fixed) cost per step
        beds = [bed_cost(work, v) for v in ("uniform", "refined")]
        bed_rate = sum(b["particle_steps"] for b in beds) / sum(b["liggghts_loop_time_s"] for b in beds)
        bed_steps = max(b["timesteps_total"] for b in beds)
        ratios = stage_ratios(Path(args.quick))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sample_plan.ChamberWarning)
        cfg = burrow_config.load(overrides={"scale": "paper", **({"set": args.set} if args.set else {})})
        p = sample_plan.make_plan(cfg)
    dt = p.timestep_s * (float(cfg["study"]["mass_scaling"]) ** 0.5)
    n = p.n
    print(f"# Paper-scale study: a PROJECTION from measured rates (not a measured time)\n")
    if measured:
        print(f"Measured per-step costs given: a = {1e6 * a:.4g} us per grain-step, meshes {1e3 * c:.3g}-"
              f"{1e3 * c_hi:.3g} ms per step (Set 1, burial, uplift), {1e3 * c_open:.3g} ms (opening); bed "
              f"preparation {bed_rate:.3g} particle-steps/s over {bed_steps} timesteps\n")
    else:
        print(f"Measured (bench work folder {work}): Set 1 per step {1e3 * step_u:.2f} ms with {n_u} grains, "
          f"{1e3 * step_r:.2f} ms with {n_r} grains, same meshes: a = {1e6 * a:.3f} us per grain-step, "
          f"mesh and fixed cost c = {1e3 * c:.2f} ms per step. Bed preparation {bed_rate:.3g} particle-steps/s "
          f"over {bed_steps} timesteps. Quick stage / penetration per-step ratios: "
          + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()) + "\n")
    if not measured:
        c_hi, c_open = None, None
    print(f"Paper scale {args.set or '(defaults)'}: {n} grains, timestep {dt:.4g} s\n")
    print("| stage | timesteps | projected time, low (h) | projected time, high (h) |")
    print("|---|---|---|---|")
    # the bed: the bench beds' timesteps (same grains, timestep and physical times), the paper's count
    bed_h = bed_steps * n / bed_rate / 3600
    print(f"| bed (serial) | {bed_steps} | {bed_h:.2f} | {bed_h:.2f} |")
    lo = hi = 0.0
    for stage, dur in stage_durations(cfg).items():
        steps = round(dur / dt)
        if measured:
            t_lo = steps * (a * n + (c_open if stage == "opening" else c)) / 3600
            t_hi = steps * (a * n + (c_open if stage == "opening" else c_hi)) / 3600
        else:
            t_lo = steps * (a * n + c) / 3600
            t_hi = t_lo * max(1.0, ratios.get(stage, 1.0))
        lo, hi = lo + t_lo, hi + t_hi
        print(f"| {stage} (one case) | {steps} | {t_lo:.2f} | {t_hi:.2f} |")
    print(f"| whole study, serial (bed + 2 cases) | | {bed_h + 2 * lo:.2f} | {bed_h + 2 * hi:.2f} |")
    print(f"| whole study, 2 cores (bed serial, then the two cases side by side) | | "
          f"{bed_h + lo:.2f} | {bed_h + hi:.2f} |")
    if measured:
        print("\nlow: the meshes at their cost with the penetrator at the surface; high: buried (the opening at "
              "its own). The bed: one deposition (a tuned deposition friction adds trials); taken serial.")
    else:
        print("\nlow: burial, opening and uplift at Set 1's per-step cost; high: at the quick scale's ratio to it. "
              "The bed is taken serial (the speed-up of 2 ranks was not measured here).")
    return 0


if __name__ == "__main__":
    sys.exit(main())

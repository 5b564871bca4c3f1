"""The study step's cost per grain-step (issue 29): engines, builds and meshes side by side.

One settled bed (Ottawa F65 x ``--psd-scale``, 25 = the paper's grains, the study's
five bins; ``--particles`` grains in a 0.12 m chamber, made once per work folder by
``in.bench_study_bed.liggghts``) is run for ``--steps`` steps at the study's
timestep and skin with the study's law (pfc/linear + rrlinear, Table 1) and the
chamber's walls, by every variant below, interleaved round by round (the machine
is noisy: the ratios of one round are what counts):

* with the scale's case-1 penetrator meshes (``--meshes``; ``snakemake meshes
  --config scale=paper``), buried with the tip 6 cm above the floor (about 12 cm
  deep) and the bed settled against it, moving down at 0.1 m/s (Set 1) or opening
  (``--stage opening``), writing the study's force and wall-contact output every 5 ms;
* without them (the bed alone).

Variants: ``today`` is ``--baseline`` (the build before the tuning, e.g. the last
landed stop's binary; default ``--engine``), ``tuned`` is ``--engine`` (default the
project's engine); ``structured`` is the tuned build with ``--structured-meshes``
(the same scale's meshes with ``meshes.shell_mesh=structured``), buried in the same
bed; ``stock`` is Debian's liggghts and ``lammps`` Debian's LAMMPS (``pair_style
granular``: hooke, linear_history, rolling sds; no meshes), both with the nearest
law they have (the stock build has no pfc/linear: hooke/stiffness + epsd2, which
``hooke_tuned`` runs on our build for the like-for-like ratio).

It prints one table: microseconds per grain-step (median over rounds), the meshes'
fixed cost per step (the run with meshes less the bed alone at the same grains'
per-grain cost), and each variant's speed-up over ``today`` per grain-step (median
of the per-round ratios). ``--csv`` writes it.

    python benchmarks/bench_study_step.py [--baseline OLD_BINARY] [--engine results/engine/liggghts]
        [--meshes results/paper/meshes] [--structured-meshes DIR] [--psd-scale 25]
        [--particles 12000] [--steps 1500] [--rounds 3] [--stage set1|opening] [--work DIR] [--csv FILE]
"""
from __future__ import annotations

import argparse
import csv
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

import burrow  # noqa: F401  (sets the isolated MPI singleton)
from burrow import REPO, contact, psd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_engine import STOCK, run  # noqa: E402  (one way to run a deck and read its loop time)

HERE = Path(__file__).resolve().parent
LAMMPS = Path("/usr/bin/lmp")
Z_TIP = 0.06  # m: the cone tip in the bench bed (its surface is about 0.18 m high)
DECKS = ("in.bench_study_bed.liggghts", "in.bench_study_step.liggghts", "in.bench_study_step.lmp")


def study_grains(psd_scale: float = 25.0) -> dict:
    """The bins of the PSD at ``psd_scale`` (the paper's: 25) and the study's timestep and skin for them."""
    p = psd.scaled(psd_scale)
    d, _ = psd.discrete_bins(p, 5)
    r_min, r_max = float(d[0]) / 2, float(d[-1]) / 2
    kr = contact.kratio(0.2, "ks_over_kn")
    dt = contact.timestep(0.2, r_min, 2650.0, 2.0e8, kr)
    # the study's neighbour skin: sample.skin_d50 (0.25) x D50 (sample.plan)
    skin = 0.25 * psd.d50(p) * 1e-3
    return {"d": [float(x) for x in d], "r_min": r_min, "r_max": r_max, "dt": dt, "kratio": kr, "skin": skin}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", type=Path, default=None,
                    help="today's build (e.g. the last landed stop's binary); default --engine")
    ap.add_argument("--engine", type=Path, default=REPO / "results" / "engine" / "liggghts", help="the tuned build")
    ap.add_argument("--particles", type=int, default=12000)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--skin", type=float, default=None,
                    help="the tuned runs' neighbour skin (m); default the study's (sample.skin_d50 x D50)")
    ap.add_argument("--stage", choices=("set1", "opening"), default="set1")
    ap.add_argument("--meshes", type=Path, default=REPO / "results" / "paper" / "meshes",
                    help="the scale's meshes (case1_shell.stl, case1_foot.stl), frontal")
    ap.add_argument("--structured-meshes", type=Path, default=None,
                    help="the same scale's meshes made with meshes.shell_mesh=structured (a variant more)")
    ap.add_argument("--psd-scale", type=float, default=25.0, help="the grains: Ottawa F65 x this (paper 25)")
    ap.add_argument("--only", nargs="*", default=None, help="run only these variants (by key)")
    ap.add_argument("--work", type=Path, default=None)
    ap.add_argument("--csv", type=Path, default=None)
    args = ap.parse_args(argv)

    # the runs go in the work folders: every path absolute
    args.engine = args.engine.resolve()
    args.baseline = args.baseline.resolve() if args.baseline else None
    args.meshes = args.meshes.resolve()
    args.structured_meshes = args.structured_meshes.resolve() if args.structured_meshes else None
    g = study_grains(args.psd_scale)
    study_skin = g["skin"]
    tuned_skin = args.skin if args.skin is not None else study_skin
    baseline = args.baseline or args.engine
    mesh_sets = {"frontal": args.meshes}
    if args.structured_meshes:
        mesh_sets["structured"] = args.structured_meshes
    for d in mesh_sets.values():
        for f in (d / "case1_shell.stl", d / "case1_foot.stl"):
            if not f.exists():
                sys.exit(f"missing {f}: make the scale's meshes with 'snakemake --cores 2 meshes --config scale=paper'"
                         " (and set=\"meshes.shell_mesh=structured\" results_root=... for --structured-meshes)")
    for b in (baseline, args.engine):
        if not b.exists():
            sys.exit(f"missing engine {b}")

    work = args.work or Path(tempfile.mkdtemp(prefix="bench-study-step-"))
    common = {"dt": f"{g['dt']:.6g}", "kratio": g["kratio"]}
    bins = {f"d{i + 1}": f"{d:.8g}" for i, d in enumerate(g["d"])}
    # one settled bed, the penetrator buried in it once per mesh set (a folder each)
    folders = {}
    for name, d in mesh_sets.items():
        f = work / name
        f.mkdir(parents=True, exist_ok=True)
        for deck in DECKS:
            shutil.copy(HERE / deck, f / deck)
        shutil.copy(d / "case1_shell.stl", f / "shell.stl")
        shutil.copy(d / "case1_foot.stl", f / "foot.stl")
        folders[name] = f
    first = folders["frontal"]
    if not all((first / f).exists() for f in ("bench_study_bed.data", "bench_study_buried.data")):
        print(f"preparing the settled bed of {args.particles} grains (F65 x {args.psd_scale:g}) in {first} ...",
              flush=True)
        run(args.engine, DECKS[0], first, n_particles=args.particles, z_tip=Z_TIP, **bins, **common)
    for name, f in folders.items():
        if name != "frontal" and not (f / "bench_study_buried.data").exists():
            print(f"burying the {name} meshes in the same bed ...", flush=True)
            for data in ("bench_study_bed.data", "bench_study_bed_scaled.data"):
                shutil.copy(first / data, f / data)
            run(args.engine, DECKS[0], f, bury_only=1, z_tip=Z_TIP, **bins, **common)

    t_out = 0.005
    mesh = {"meshes": 1, "opening": int(args.stage == "opening"), "nout": round(t_out / g["dt"]), "z_tip": Z_TIP}
    bed = {"meshes": 0}
    ours_law = {"model": "pfc/linear", "rolling": "rrlinear"}
    stock_law = {"model": "hooke/stiffness", "rolling": "epsd2"}
    fr = folders["frontal"]
    variants = {
        "today": ("today's build, meshes", baseline, fr, DECKS[1], {**ours_law, **mesh, "skin": study_skin}),
        "today_bed": ("today's build, bed alone", baseline, fr, DECKS[1], {**ours_law, **bed, "skin": study_skin}),
        "tuned": (f"tuned build, meshes", args.engine, fr, DECKS[1], {**ours_law, **mesh, "skin": tuned_skin}),
        "tuned_bed": (f"tuned build, bed alone", args.engine, fr, DECKS[1], {**ours_law, **bed, "skin": tuned_skin}),
        "hooke_tuned": ("tuned build, hooke/stiffness+epsd2, bed alone", args.engine, fr, DECKS[1],
                        {**stock_law, **bed, "skin": tuned_skin}),
        "stock": ("stock Debian LIGGGHTS, hooke/stiffness+epsd2, bed alone", STOCK, fr, DECKS[1],
                  {**stock_law, **bed, "skin": tuned_skin}),
        "lammps": ("Debian LAMMPS, granular hooke+linear_history+sds, bed alone", LAMMPS, fr, DECKS[2],
                   {"skin": tuned_skin}),
    }
    if "structured" in folders:
        variants["structured"] = ("tuned build, structured shell mesh", args.engine, folders["structured"], DECKS[1],
                                  {**ours_law, **mesh, "skin": tuned_skin})
        variants["structured_bed"] = ("tuned build, bed alone (structured's bed)", args.engine, folders["structured"],
                                      DECKS[1], {**ours_law, **bed, "skin": tuned_skin})
    if args.stage == "opening":  # the stock build has no radial mover; the bed-alone variants are the same
        variants = {k: v for k, v in variants.items()
                    if k in ("today", "tuned", "structured", "today_bed", "tuned_bed", "structured_bed")}
    for key, exe in (("stock", STOCK), ("lammps", LAMMPS)):
        if key in variants and not exe.exists():
            print(f"({exe} not installed: variant {key} skipped; apt-get install {'lammps' if key == 'lammps' else 'liggghts'})")
            del variants[key]
    if args.only:
        variants = {k: v for k, v in variants.items() if k in args.only or k == "today"}

    per_gs: dict[str, list[float]] = {k: [] for k in variants}
    per_step: dict[str, list[float]] = {k: [] for k in variants}
    atoms: dict[str, int] = {}
    for r in range(args.rounds):
        for key, (_, exe, folder, deck, var) in variants.items():
            t, steps, n = run(exe, deck, folder, steps=args.steps, **common, **var)
            per_gs[key].append(t / (steps * n) * 1e6)
            per_step[key].append(t / steps * 1e3)
            atoms[key] = n
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{k} {v[-1]:.3f}" for k, v in per_gs.items()), flush=True)

    def mesh_cost(with_mesh: str, alone: str) -> float | None:
        if with_mesh not in variants or alone not in variants:
            return None
        costs = [s - a * 1e-3 * atoms[with_mesh] for s, a in zip(per_step[with_mesh], per_gs[alone])]
        return statistics.median(costs)

    mesh_of = {"today": "today_bed", "tuned": "tuned_bed", "structured": "structured_bed"}
    rows = []
    for key, (label, exe, _, _, var) in variants.items():
        speedup = statistics.median(a / b for a, b in zip(per_gs["today"], per_gs[key]))
        mc = mesh_cost(key, mesh_of[key]) if key in mesh_of else None
        rows.append({"variant": key, "what": label, "grains": atoms[key],
                     "us_per_grain_step": statistics.median(per_gs[key]),
                     "ms_per_step": statistics.median(per_step[key]),
                     "mesh_ms_per_step": mc, "speedup_vs_today": speedup})
    print()
    print(f"grains F65 x {args.psd_scale:g} (r {g['r_min'] * 1e3:.2f}-{g['r_max'] * 1e3:.2f} mm), dt {g['dt']:.4g} s, "
          f"skin {study_skin * 1e3:.3g} mm (study) / {tuned_skin * 1e3:.3g} mm (tuned), {args.steps} steps per run, "
          f"{args.rounds} interleaved rounds, serial, stage {args.stage}; today = {baseline}, tuned = {args.engine}")
    print("| variant | what | grains | us per grain-step | ms per step | meshes' ms per step | speed-up vs today (per grain-step) |")
    print("|---|---|---|---|---|---|---|")
    for x in rows:
        mc = "" if x["mesh_ms_per_step"] is None else f"{x['mesh_ms_per_step']:.3f}"
        print(f"| {x['variant']} | {x['what']} | {x['grains']} | {x['us_per_grain_step']:.4f} | {x['ms_per_step']:.3f} | {mc} | {x['speedup_vs_today']:.2f} |")
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

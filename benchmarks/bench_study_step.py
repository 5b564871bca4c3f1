"""The study step's cost per grain-step (issue 29): engines, builds and settings side by side.

One settled bed of the paper's grains (Ottawa F65 PSD x 25, the study's five bins;
``--particles`` grains in a 0.12 m chamber, made once per work folder by
``in.bench_study_bed.liggghts``) is run for ``--steps`` steps at the study's
timestep with the study's law (pfc/linear + rrlinear, Table 1) and the chamber's
walls, by every variant below, interleaved round by round (the machine is noisy:
the ratios of one round are what counts):

* with the paper scale's penetrator meshes (case 1's shell and foot, from
  ``snakemake meshes --config scale=paper``), buried with the tip about 12 cm deep
  and the bed settled against it,
  moving down at 0.1 m/s (Set 1), or opening (``--stage opening``), writing the
  study's force and wall-contact output every 5 ms;
* without them (the bed alone).

Variants: ``today`` is the build of the last landed stop (-O2, skin r_max) given by
``--baseline`` with the study's skin (sample.skin_d50 0.25 x D50); ``tuned`` is ``--engine``
(default: the project's engine) with the tuned skin ``--skin``; ``tuned, study skin`` isolates the build; ``stock`` is
Debian's liggghts, and ``lammps`` Debian's LAMMPS (``pair_style granular``: hooke,
linear_history, rolling sds; no meshes), both with the nearest law they have
(the stock build has no pfc/linear: hooke/stiffness + epsd2, run by ours too for
the like-for-like ratio).

It prints one table: microseconds per grain-step (median over rounds), the meshes'
fixed cost per step (the run with meshes less the bed alone at the same grains'
per-grain cost), and each variant's speed-up over ``today`` (median of the per-round
ratios). ``--csv`` writes it.

    python benchmarks/bench_study_step.py --baseline /path/to/old/liggghts [--engine results/engine/liggghts]
        [--particles 12000] [--steps 1500] [--rounds 3] [--skin 0.0005] [--work DIR] [--csv FILE]
"""
from __future__ import annotations

import argparse
import csv
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import burrow  # noqa: F401  (sets the isolated MPI singleton)
from burrow import REPO, contact, psd

HERE = Path(__file__).resolve().parent
STOCK = Path("/usr/bin/liggghts")
LAMMPS = Path("/usr/bin/lmp")
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
Z_TIP = 0.06  # m: the cone tip in the bench bed (its surface is about 0.18 m high)
DECKS = ("in.bench_study_bed.liggghts", "in.bench_study_step.liggghts", "in.bench_study_step.lmp")


def run(binary: Path, deck: str, cwd: Path, **var) -> tuple[float, int, int]:
    """Loop time, steps and atoms of the deck's last run."""
    cmd = [str(binary), "-in", deck, "-log", "none", "-echo", "none"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace")
    if out.returncode != 0 or "ERROR" in out.stdout:
        sys.exit(f"benchmark run failed ({binary} {deck} {var}):\n{out.stdout[-2500:]}{out.stderr[-1500:]}")
    t, _, steps, atoms = LOOP.findall(out.stdout)[-1]
    return float(t), int(steps), int(atoms)


def study_grains() -> dict:
    """The paper scale's bins and the study's timestep and default skin for them."""
    p = psd.scaled(25)
    d, _ = psd.discrete_bins(p, 5)
    r_min, r_max = float(d[0]) / 2, float(d[-1]) / 2
    kr = contact.kratio(0.2, "ks_over_kn")
    dt = contact.timestep(0.2, r_min, 2650.0, 2.0e8, kr)
    # the study's neighbour skin: sample.skin_d50 (0.25) x D50 (sample_prep.plan)
    skin = 0.25 * psd.d50(p) * 1e-3
    return {"d": [float(x) for x in d], "r_min": r_min, "r_max": r_max, "dt": dt, "kratio": kr, "skin": skin}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", type=Path, required=True, help="today's build (the last landed stop's binary)")
    ap.add_argument("--engine", type=Path, default=REPO / "results" / "engine" / "liggghts", help="the tuned build")
    ap.add_argument("--particles", type=int, default=12000)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--skin", type=float, default=None,
                    help="tuned neighbour skin (m); default study.neighbour_skin_fraction x r_min")
    ap.add_argument("--skin-fraction", type=float, default=0.5)
    ap.add_argument("--stage", choices=("set1", "opening"), default="set1")
    ap.add_argument("--meshes", type=Path, default=REPO / "results" / "paper" / "meshes")
    ap.add_argument("--only", nargs="*", default=None, help="run only these variants (by key)")
    ap.add_argument("--work", type=Path, default=None)
    ap.add_argument("--csv", type=Path, default=None)
    args = ap.parse_args(argv)

    g = study_grains()
    study_skin = g["skin"]
    tuned_skin = args.skin if args.skin is not None else args.skin_fraction * g["r_min"]
    shell, foot = args.meshes / "case1_shell.stl", args.meshes / "case1_foot.stl"
    for f in (shell, foot):
        if not f.exists():
            sys.exit(f"missing {f}: make the paper scale's meshes with 'snakemake --cores 2 meshes --config scale=paper'")
    for b in (args.baseline, args.engine):
        if not b.exists():
            sys.exit(f"missing engine {b}")

    work = args.work or Path(tempfile.mkdtemp(prefix="bench-study-step-"))
    work.mkdir(parents=True, exist_ok=True)
    for deck in DECKS:
        shutil.copy(HERE / deck, work / deck)
    shutil.copy(shell, work / "shell.stl")
    shutil.copy(foot, work / "foot.stl")
    common = {"dt": f"{g['dt']:.6g}", "kratio": g["kratio"]}
    if not all((work / f).exists() for f in ("bench_study_bed.data", "bench_study_buried.data")):
        print(f"preparing the settled bed of {args.particles} paper grains in {work} ...", flush=True)
        bins = {f"d{i + 1}": f"{d:.8g}" for i, d in enumerate(g["d"])}
        run(args.engine, DECKS[0], work, n_particles=args.particles, z_tip=Z_TIP, **bins, **common)

    t_out = 0.005
    mesh = {"meshes": 1, "opening": int(args.stage == "opening"), "nout": round(t_out / g["dt"]), "z_tip": Z_TIP}
    bed = {"meshes": 0}
    ours_law = {"model": "pfc/linear", "rolling": "rrlinear"}
    stock_law = {"model": "hooke/stiffness", "rolling": "epsd2"}
    variants = {
        "today": ("today's build, study skin, meshes", args.baseline, DECKS[1], {**ours_law, **mesh, "skin": study_skin}),
        "today_bed": ("today's build, study skin, bed alone", args.baseline, DECKS[1], {**ours_law, **bed, "skin": study_skin}),
        "build": ("tuned build, study skin, meshes", args.engine, DECKS[1], {**ours_law, **mesh, "skin": study_skin}),
        "build_bed": ("tuned build, study skin, bed alone", args.engine, DECKS[1], {**ours_law, **bed, "skin": study_skin}),
        "tuned": (f"tuned build, skin {tuned_skin * 1e3:.2f} mm, meshes", args.engine, DECKS[1], {**ours_law, **mesh, "skin": tuned_skin}),
        "tuned_bed": (f"tuned build, skin {tuned_skin * 1e3:.2f} mm, bed alone", args.engine, DECKS[1], {**ours_law, **bed, "skin": tuned_skin}),
        "hooke_today": ("today's build, hooke/stiffness+epsd2, bed alone", args.baseline, DECKS[1], {**stock_law, **bed, "skin": study_skin}),
        "hooke_tuned": (f"tuned build, hooke/stiffness+epsd2, skin {tuned_skin * 1e3:.2f} mm, bed alone", args.engine, DECKS[1], {**stock_law, **bed, "skin": tuned_skin}),
        "stock": ("stock Debian LIGGGHTS, hooke/stiffness+epsd2, study skin, bed alone", STOCK, DECKS[1], {**stock_law, **bed, "skin": study_skin}),
        "stock_tuned_skin": (f"stock Debian LIGGGHTS, hooke/stiffness+epsd2, skin {tuned_skin * 1e3:.2f} mm, bed alone", STOCK, DECKS[1], {**stock_law, **bed, "skin": tuned_skin}),
        "lammps": (f"Debian LAMMPS, granular hooke+linear_history+sds, skin {tuned_skin * 1e3:.2f} mm, bed alone", LAMMPS, DECKS[2], {"skin": tuned_skin}),
    }
    if args.stage == "opening":  # the stock build has no radial mover; the bed-alone variants are the same
        variants = {k: v for k, v in variants.items() if k in ("today", "build", "tuned", "today_bed", "tuned_bed")}
    for key, exe in (("stock", STOCK), ("stock_tuned_skin", STOCK), ("lammps", LAMMPS)):
        if key in variants and not exe.exists():
            print(f"({exe} not installed: variant {key} skipped; apt-get install {'lammps' if key == 'lammps' else 'liggghts'})")
            del variants[key]
    if args.only:
        variants = {k: v for k, v in variants.items() if k in args.only or k == "today"}

    per_gs: dict[str, list[float]] = {k: [] for k in variants}
    per_step: dict[str, list[float]] = {k: [] for k in variants}
    atoms: dict[str, int] = {}
    for r in range(args.rounds):
        for key, (_, exe, deck, var) in variants.items():
            t, steps, n = run(exe, deck, work, steps=args.steps, **common, **var)
            per_gs[key].append(t / (steps * n) * 1e6)
            per_step[key].append(t / steps * 1e3)
            atoms[key] = n
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{k} {v[-1]:.3f}" for k, v in per_gs.items()), flush=True)

    def mesh_cost(with_mesh: str, alone: str) -> float | None:
        if with_mesh not in variants or alone not in variants:
            return None
        costs = [s - a * 1e-3 * atoms[with_mesh] for s, a in zip(per_step[with_mesh], per_gs[alone])]
        return statistics.median(costs)

    mesh_of = {"today": "today_bed", "build": "build_bed", "tuned": "tuned_bed"}
    rows = []
    for key, (label, exe, _, var) in variants.items():
        speedup = statistics.median(a / b for a, b in zip(per_gs["today"], per_gs[key]))
        mc = mesh_cost(key, mesh_of[key]) if key in mesh_of else None
        rows.append({"variant": key, "what": label, "grains": atoms[key],
                     "us_per_grain_step": statistics.median(per_gs[key]),
                     "ms_per_step": statistics.median(per_step[key]),
                     "mesh_ms_per_step": mc, "speedup_vs_today": speedup})
    print()
    print(f"paper grains (PSD x 25, r {g['r_min'] * 1e3:.2f}-{g['r_max'] * 1e3:.2f} mm), dt {g['dt']:.4g} s, "
          f"{args.steps} steps per run, {args.rounds} interleaved rounds, serial, stage {args.stage}")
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

"""Engine benchmark (issue 2): particle-steps per second on one settled bed.

Runs the same settled, packed bed of about 20,000 spheres for the same number of
steps with
  (a) our build, pfc/linear + epsd2,
  (b) our build, hooke/stiffness + epsd2,
  (c) the stock Debian liggghts, hooke/stiffness + epsd2,
  (d) our build, pfc/linear + rrlinear (the law the study uses),
alternating a, b, c, d in each round (the machine is shared and noisy, so the
ratios a/c and b/c from interleaved runs are what counts), and prints the
median particle-steps/s of each and the ratios. Goal: both ratios >= 0.95.

    python benchmarks/bench_engine.py [--rounds 5] [--steps 2000] [--particles 20000]
"""
from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import burrow  # noqa: F401  (sets the isolated MPI singleton)
from burrow import REPO

HERE = Path(__file__).resolve().parent
OURS = REPO / "results" / "engine" / "liggghts"
STOCK = Path("/usr/bin/liggghts")
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def run(binary: Path, deck: str, cwd: Path, **var) -> tuple[float, int, int]:
    cmd = [str(binary), "-in", deck, "-log", "none", "-echo", "none"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, errors="replace")
    if out.returncode != 0 or "ERROR" in out.stdout:
        sys.exit(f"benchmark run failed ({binary} {var}):\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    t, _, steps, atoms = LOOP.findall(out.stdout)[-1]
    return float(t), int(steps), int(atoms)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--particles", type=int, default=20000)
    ap.add_argument("--workdir", type=Path, default=None)
    ap.add_argument("--engine", type=Path, default=OURS, help="our build (engine.binary)")
    args = ap.parse_args(argv)
    ours = args.engine if args.engine.is_absolute() else REPO / args.engine
    for b in (ours, STOCK):
        if not b.exists():
            sys.exit(f"missing engine {b}: build ours with 'snakemake --cores 2 engine'; the stock one comes with apt-get install liggghts")

    work = args.workdir or Path(tempfile.mkdtemp(prefix="bench-engine-"))
    work.mkdir(parents=True, exist_ok=True)
    for deck in ("in.bench_bed.liggghts", "in.bench_run.liggghts"):
        (work / deck).write_text((HERE / deck).read_text())
    if not (work / "bench_bed.data").exists():
        print(f"preparing the settled bed of {args.particles} particles in {work} (stock engine) ...", flush=True)
        run(STOCK, "in.bench_bed.liggghts", work, n_particles=args.particles)

    variants = {
        "a: ours, pfc/linear + epsd2": (ours, "pfc/linear", "epsd2"),
        "b: ours, hooke/stiffness + epsd2": (ours, "hooke/stiffness", "epsd2"),
        "c: stock, hooke/stiffness + epsd2": (STOCK, "hooke/stiffness", "epsd2"),
        "d: ours, pfc/linear + rrlinear (the study's law)": (ours, "pfc/linear", "rrlinear"),
    }
    rates: dict[str, list[float]] = {k: [] for k in variants}
    atoms = 0
    for r in range(args.rounds):
        for name, (binary, model, rolling) in variants.items():
            t, steps, atoms = run(binary, "in.bench_run.liggghts", work, model=model, rolling=rolling,
                                  steps=args.steps)
            rates[name].append(steps * atoms / t)
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{k[:1]} {v[-1]:.3g}" for k, v in rates.items()),
              flush=True)

    med = {k: statistics.median(v) for k, v in rates.items()}
    c = med["c: stock, hooke/stiffness + epsd2"]
    # ratio of medians and median of per-round ratios (the latter cancels slow drifts of the machine)
    per_round = {k: statistics.median(a / b for a, b in zip(v, rates["c: stock, hooke/stiffness + epsd2"]))
                 for k, v in rates.items()}
    print()
    print(f"{atoms} particles, {args.steps} steps per run, {args.rounds} interleaved rounds, serial")
    print(f"| variant | particle-steps/s (median) | ratio to c (of medians) | ratio to c (median of rounds) |")
    print(f"|---|---|---|---|")
    for k in variants:
        print(f"| {k} | {med[k]:.4g} | {med[k] / c:.3f} | {per_round[k]:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Measure the quick study's seed-to-seed spread; write the regression tolerances.

Run once, outside CI, whenever the model changes what the quick study produces:

    .venv/bin/python tests/reference/measure_spread.py [--seeds 20261214 11 12 13 14 15] [--reuse]

For each packing seed (``sample.seed``) the quick study (``snakemake all``) runs
in a fresh copy of the repository (its own ``results/``, the engine linked), and
its ``summary.csv`` is kept as ``tests/reference/spread/summary_seed<S>.csv``.
A seed written ``S-LABEL`` (e.g. ``20261214-x86v3``) is the same packing seed
run on another machine, kept as ``summary_seed<S>-<LABEL>.csv``: the quick study
is chaotic, so a CPU whose maths library rounds one last bit otherwise (numpy's
and glibc's SIMD paths are chosen at run time) makes another realization of
the same seed, and it counts in the spread as one more sample. Three seeds were
too few: a fourth realization gave 15x their mean (case 2's F_exp at 12 %: 2,795 N against 190 N).
Then, per (case, quantity):

* mean, sample standard deviation, min, max over the seeds;
* ``tolerance`` = max(3 x standard deviation, floor), the floor being 1 % of
  the largest |value| plus the quantity's unit floor (``UNIT_FLOOR``), so that a
  quantity that did not move between seeds is still allowed round-off from
  another CPU;
* ``sign``: +1 / -1 when every seed has that sign and |mean| exceeds the
  tolerance (the sign is then asserted), else 0;
* ``checked``: whether the regression test compares it (a quantity whose
  spread exceeds its own |mean| cannot be checked honestly and is left out).

and, per quantity, the ordering of the cases (case1 < case2 or >) where it
holds on every seed by more than either case's own seed-to-seed standard
deviation (``quick_orderings.csv``). The reference itself
(``quick_summary.csv``) is the first seed's summary (the configured default).

When a change of the model makes another realization of the configured seed without
changing its physics, that realization can lead and the earlier ones stay as samples
(the bed's equilibrium stop with its kinetic-energy condition, 24 Dec 2026)::

    .venv/bin/python tests/reference/measure_spread.py --reuse \
        --seeds 20261214-kestop 20261214 11 12 20261214-x86v3 13 14 15
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SPREAD_DIR = HERE / "spread"
# smallest tolerance per unit: what another CPU's rounding may move
UNIT_FLOOR = {"mm": 0.05, "%": 1e-3, "N": 0.5, "kPa": 5.0, "-": 1e-3}


def repo_copy(dest: Path) -> None:
    """The tracked files of the repository (the working tree's versions), engine linked."""
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                           check=True, capture_output=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = REPO / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)
    (dest / "results" / "engine").mkdir(parents=True)
    os.symlink(os.path.realpath(REPO / "results" / "engine" / "liggghts"), dest / "results" / "engine" / "liggghts")


def seed_run(text: str) -> str:
    """``S`` (a packing seed) or ``S-LABEL`` (seed S's run on another machine, LABEL naming it)."""
    if not re.fullmatch(r"\d+(-[A-Za-z0-9_]+)?", text):
        raise argparse.ArgumentTypeError(f"--seeds: {text!r} is not S or S-LABEL (S an integer, LABEL letters, "
                                         "digits and _)")
    return text


def run_seed(run: str, cores: int) -> pd.DataFrame:
    """The quick study of packing seed ``run`` (``S`` or ``S-LABEL``); its summary kept in spread/."""
    seed = int(run.split("-", 1)[0])
    snake = Path(sys.executable).with_name("snakemake")
    with tempfile.TemporaryDirectory(prefix=f"spread_{run}_") as tmp:
        work = Path(tmp)
        repo_copy(work)
        env = dict(os.environ, PYTHONPATH=str(work))
        log = SPREAD_DIR / f"seed{run}.log"
        with open(log, "w") as fh:
            subprocess.run([str(snake), "--cores", str(cores), "--config", "scale=quick", f"sample={{seed: {seed}}}",
                            "--", "all"], cwd=work, env=env, check=True, stdout=fh, stderr=subprocess.STDOUT)
        out = SPREAD_DIR / f"summary_seed{run}.csv"
        shutil.copyfile(work / "results" / "quick" / "summary.csv", out)
    return pd.read_csv(out)


def spread_table(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    seeds = list(tables)
    key = ["case", "quantity"]
    base = tables[seeds[0]][key + ["unit"]].copy()
    for s in seeds:
        base[f"seed_{s}"] = base[key].merge(tables[s], on=key, how="left")["value"].to_numpy()
    vals = base[[f"seed_{s}" for s in seeds]].to_numpy(dtype=float)
    base["n"] = np.isfinite(vals).sum(axis=1)
    base["mean"] = np.nanmean(vals, axis=1)
    base["std"] = np.nanstd(vals, axis=1, ddof=1)
    base["min"], base["max"] = np.nanmin(vals, axis=1), np.nanmax(vals, axis=1)
    floor = 0.01 * np.nanmax(np.abs(vals), axis=1) + base["unit"].map(UNIT_FLOOR).fillna(0.0).to_numpy()
    base["tolerance"] = np.maximum(3 * base["std"].to_numpy(), floor)
    all_finite = base["n"].to_numpy() == len(seeds)
    sign = np.where(np.all(vals > 0, axis=1), 1, np.where(np.all(vals < 0, axis=1), -1, 0))
    base["sign"] = np.where(all_finite & (np.abs(base["mean"]) > base["tolerance"]), sign, 0)
    base["checked"] = all_finite & (base["std"] <= np.abs(base["mean"]))
    return base


def orderings(tables: dict[str, pd.DataFrame], cases=("case1", "case2")) -> pd.DataFrame:
    rows = []
    a, b = cases
    quantities = tables[next(iter(tables))]["quantity"].unique()
    for q in quantities:
        diffs = []
        for t in tables.values():
            va = t[(t["case"] == a) & (t["quantity"] == q)]["value"]
            vb = t[(t["case"] == b) & (t["quantity"] == q)]["value"]
            diffs.append(float(va.iloc[0]) - float(vb.iloc[0]) if len(va) and len(vb) else np.nan)
        d = np.array(diffs)
        # each case's own seed-to-seed sd: an ordering closer than that is luck, not a finding
        sd = max(float(np.std([float(t[(t["case"] == c) & (t["quantity"] == q)]["value"].iloc[0])
                               for t in tables.values()], ddof=1)) for c in cases) if np.all(np.isfinite(d)) else 0
        if np.all(np.isfinite(d)) and (np.all(d < 0) or np.all(d > 0)) and np.min(np.abs(d)) > sd:
            rows.append({"quantity": q, "smaller": a if d[0] < 0 else b, "larger": b if d[0] < 0 else a,
                         "min_gap": float(np.min(np.abs(d)))})
    return pd.DataFrame(rows, columns=["quantity", "smaller", "larger", "min_gap"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=seed_run, nargs="+", default=["20261214", "11", "12", "13", "14", "15"],
                    help="packing seeds S, or S-LABEL for seed S's run on another machine; the first is the reference")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--reuse", action="store_true", help="use the summaries already in spread/")
    args = ap.parse_args(argv)
    SPREAD_DIR.mkdir(exist_ok=True)
    tables = {}
    for s in args.seeds:
        kept = SPREAD_DIR / f"summary_seed{s}.csv"
        tables[s] = pd.read_csv(kept) if args.reuse and kept.exists() else run_seed(s, args.cores)
        print(f"seed {s}: done", flush=True)
    table = spread_table(tables)
    table.to_csv(HERE / "quick_spread.csv", index=False, float_format="%.6g")
    orderings(tables).to_csv(HERE / "quick_orderings.csv", index=False, float_format="%.6g")
    shutil.copyfile(SPREAD_DIR / f"summary_seed{args.seeds[0]}.csv", HERE / "quick_summary.csv")
    print(table.to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())

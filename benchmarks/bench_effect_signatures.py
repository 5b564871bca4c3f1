"""Benchmark: how far each effect moves the triaxial curves, against one packing's noise.

    python benchmarks/bench_effect_signatures.py --cache DIR [--min-seeds 8] [--csv OUT.csv]

Reads a DEM run cache (burrow.triaxial's, e.g. a held-out run's) and runs nothing.
Every parameter set that the cache holds at ``--min-seeds`` packings or more, at
the same confining stresses, is put on the workflow's strain grid (discrepancy
settings: grid points, smoothing). Printed:

- per parameter set, the packing noise: the s.d. over its packings of q/sigma3 and
  of eps_v, RMS over the grid and the stresses;
- per pair of sets that differ in one effect's parameter besides E*, the effect's
  signature: the RMS difference of their mean curves (over all packings), in the same
  units, and its ratio to the pooled noise of one packing.

A signature below one packing's noise cannot be told from another packing by a
single specimen's curves, however many runs the model side averages: the measured
curve is one packing too.
"""
from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from burrow import config  # noqa: E402
from discrepancy import features as F  # noqa: E402
from discrepancy.library import FREE  # noqa: E402


def load_sets(cache: Path, min_seeds: int) -> dict:
    """params (sorted tuple) -> {(seed, sigma3): curve path}, sets with enough packings at every stress."""
    sets: dict = defaultdict(dict)
    for meta in cache.glob("*/meta.json"):
        m = json.loads(meta.read_text())
        if not (meta.parent / "curve.csv").exists():
            continue
        # the specimen is part of the set: its cell and size change the noise and the signatures
        key = (m.get("cell", "walled"), int(m["particles"]),
               tuple(sorted((k, round(float(v), 9)) for k, v in m["params"].items())))
        sets[key][(int(m["seed"]), float(m["sigma3_kPa"]))] = meta.parent / "curve.csv"
    out = {}
    for key, runs in sets.items():
        stresses = sorted({s3 for _, s3 in runs})
        seeds = sorted({s for s, _ in runs})
        full = [s for s in seeds if all((s, s3) in runs for s3 in stresses)]
        if len(full) >= min_seeds:
            out[key] = {"stresses": stresses, "seeds": full, "runs": runs}
    return out


def channels(entry: dict, grid: np.ndarray, smooth: float) -> dict:
    """{'ratio': (packings, points), 'ev': ...}: each packing's curves at every stress, end to end."""
    out = {"ratio": [], "ev": []}
    for s in entry["seeds"]:
        g = [F.to_grid(pd.read_csv(entry["runs"][(s, s3)]), grid, smooth) for s3 in entry["stresses"]]
        for ch in out:
            out[ch].append(np.concatenate([x[ch] for x in g]))
    return {ch: np.array(v) for ch, v in out.items()}


def describe(key: tuple) -> str:
    cell, particles, params = key
    p = dict(params)
    return (f"{cell} {particles}: E* {p[FREE]:.3g}, phi {p['friction_deg']:.1f}, kratio {p['kratio']:.2f}, "
            f"mu_r {p['rolling_friction']:.3f}, e {p['void_ratio']:.3f}"
            + (f", k/E* {p['cohesion_energy_density_J_m3'] / p[FREE]:.4f}" if p["cohesion_energy_density_J_m3"] else "")
            + (f", damping {p['normal_damping_ratio']:.2f}" if p["normal_damping_ratio"] else ""))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cache", required=True, type=Path)
    ap.add_argument("--min-seeds", type=int, default=8)
    ap.add_argument("--csv", type=Path, default=None, help="write the signature table here too")
    a = ap.parse_args(argv)
    d = config.load()["discrepancy"]
    sets = load_sets(a.cache, a.min_seeds)
    if not sets:
        raise SystemExit(f"no parameter set in {a.cache} has {a.min_seeds} packings at every stress")
    grid = np.linspace(0.0, 0.2, int(d["grid_points"]))
    curves = {k: channels(v, grid, float(d["smoothing_strain"])) for k, v in sets.items()}
    noise = {k: {ch: float(np.sqrt(np.mean(c[ch].var(axis=0, ddof=1)))) for ch in c} for k, c in curves.items()}
    print(f"{len(sets)} parameter sets with >= {a.min_seeds} packings\n")
    print(f"{'parameter set':86s} {'packings':>8s} {'sd q/s3':>8s} {'sd eps_v':>9s}")
    for k in sorted(sets, key=describe):
        print(f"{describe(k):86s} {len(sets[k]['seeds']):8d} {noise[k]['ratio']:8.3f} {noise[k]['ev']:9.4f}")
    rows = []
    for ka, kb in itertools.combinations(sorted(sets, key=describe), 2):
        pa, pb = dict(ka[2]), dict(kb[2])
        if ka[:2] != kb[:2] or sets[ka]["stresses"] != sets[kb]["stresses"]:
            continue
        differ = [k for k in pa if k != FREE and not np.isclose(pa[k], pb[k], rtol=1e-6, atol=1e-9)]
        if len(differ) != 1:
            continue
        row = {"cell": ka[0], "particles": ka[1], "effect_parameter": differ[0], "a": describe(ka),
               "b": describe(kb)}
        for ch in ("ratio", "ev"):
            sig = float(np.sqrt(np.mean((curves[ka][ch].mean(0) - curves[kb][ch].mean(0)) ** 2)))
            pooled = float(np.sqrt((noise[ka][ch] ** 2 + noise[kb][ch] ** 2) / 2))
            row[f"signature_{ch}"], row[f"noise_{ch}"], row[f"snr_{ch}"] = sig, pooled, sig / pooled
        rows.append(row)
    print("\nsignatures (RMS difference of the mean curves) against one packing's noise:")
    for r in rows:
        print(f"- {r['effect_parameter']}: {r['a']}  vs  {r['b']}\n    q/sigma3 {r['signature_ratio']:.3f} "
              f"(noise {r['noise_ratio']:.3f}, ratio {r['snr_ratio']:.2f}); eps_v {r['signature_ev']:.4f} "
              f"(noise {r['noise_ev']:.4f}, ratio {r['snr_ev']:.2f})")
    if a.csv:
        pd.DataFrame(rows).to_csv(a.csv, index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Benchmark: the triaxial specimen's packing noise and its cost against its particle count.

    python benchmarks/bench_triaxial_noise.py [--particles 400 1200] [--cells walled periodic]
                                              [--seeds 1 2 3] [--sigma3 100 300] [--set friction_deg=35 ...]
                                              --cache EMPTY_DIR

The baseline of the missing-effect workflow (spheres with friction only, the
configured discrepancy.baseline, or that with ``--set`` changes: an effect's
runs, for benchmarks/bench_effect_signatures.py on the same cache) at each particle count (the quick preset with
`particles` and `cell` overridden), at several packing seeds and confining stresses.
Printed per cell and particle count: the RMS seed-to-seed gap against the first seed (the
workflow's gap metric, with each seed-1 curve as the "measured" one), the spread
of the peak friction angle, and the wall time per run (measured in this one run,
so the ratios are comparable; absolute times depend on the machine's load).
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from burrow import config  # noqa: E402
from burrow import triaxial  # noqa: E402
from burrow.triaxial import strength  # noqa: E402
from discrepancy import features as F  # noqa: E402
from discrepancy.library import baseline_params  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, nargs="+", default=[400, 1200])
    ap.add_argument("--cells", nargs="+", default=["walled"], choices=sorted(triaxial.settings.CELL_DECKS),
                    help="specimen cells (calibration.presets.*.cell)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--sigma3", type=float, nargs="+", default=[100.0, 300.0])
    ap.add_argument("--set", nargs="+", default=[], metavar="PARAM=VALUE",
                    help="change the baseline's parameters (burrow.triaxial PARAM_KEYS), e.g. friction_deg=35")
    ap.add_argument("--cache", required=True,
                    help="an empty folder: runs already cached would report the wall time of another day")
    a = ap.parse_args(argv)
    d = config.load()["discrepancy"]
    params = baseline_params(d["baseline"])
    for item in a.set:
        key, _, value = item.partition("=")
        if key not in triaxial.PARAM_KEYS or not value:
            ap.error(f"--set {item}: expected PARAM=VALUE with PARAM one of {', '.join(triaxial.PARAM_KEYS)}")
        params[key] = float(value)
    rows = []
    for cell, n in [(c, n) for c in a.cells for n in a.particles]:
        preset = {"base": d["preset"], "particles": n, "cell": cell}
        curves, walls = {}, []
        for s in a.seeds:
            for s3 in a.sigma3:
                t0 = time.time()
                c, meta = triaxial.simulate(params, s3, preset=preset, seed=s, cache_root=a.cache, return_meta=True)
                walls.append(meta["wall_time_s"])
                c = c.assign(sigma3_kPa=s3)
                curves[(s, s3)] = c
                print(f"  {cell}, {n} particles, seed {s}, {s3:g} kPa: {meta['wall_time_s']:.0f} s "
                      f"(asked {time.time() - t0:.0f} s)", flush=True)
        top = min(float(c["axial_strain"].max()) for c in curves.values())
        grid = np.linspace(0, top, d["grid_points"])
        ref = {s3: F.to_grid(curves[(a.seeds[0], s3)], grid, d["smoothing_strain"]) for s3 in a.sigma3}
        sq, sv = F.scales(ref)
        gaps = [F.gap({s3: F.to_grid(curves[(s, s3)], grid, d["smoothing_strain"]) for s3 in a.sigma3}, ref, sq, sv)
                for s in a.seeds[1:]]
        phis = [[strength.summary(curves[(s, s3)], s3)["phi_peak_deg"] for s in a.seeds] for s3 in a.sigma3]
        rows.append({"cell": cell, "particles": n, "seed_gap_rms": math.sqrt(np.mean(np.square(gaps))),
                     "phi_peak_sd_deg": float(np.mean([np.std(p, ddof=1) for p in phis])),
                     "phi_peak_mean_deg": float(np.mean(phis)),
                     "wall_s_per_run": float(np.mean(walls))})
    base = rows[0]
    print("\n| cell | particles | seed gap (RMS vs seed %d) | peak phi, mean (deg) | sd of peak phi (deg) | wall s / run | cost ratio | noise ratio |"
          % a.seeds[0])
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['cell']} | {r['particles']} | {r['seed_gap_rms']:.4f} | {r['phi_peak_mean_deg']:.1f} | {r['phi_peak_sd_deg']:.2f} | {r['wall_s_per_run']:.0f} | "
              f"{r['wall_s_per_run'] / base['wall_s_per_run']:.2f} | {r['seed_gap_rms'] / base['seed_gap_rms']:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

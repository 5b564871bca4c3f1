"""Synthetic "measured" data with a hidden effect, for testing the workflow.

Each case is made by the DEM model itself (burrow.triaxial.simulate, the
same preset and cache as the workflow) with one effect switched on, or none
(the null case), at a few confining stresses; then white measurement noise is
added (deterministic generator seeds) and the result is written as a tidy CSV,
with a sidecar ``<case>.truth.json`` that the workflow never reads::

    python -m discrepancy.make_synthetic --out DIR [--cases rolling_resistance friction null]

The hidden values sit inside the workflow's design box but off its levels and
E* is off its configured value. The rolling-resistance and null cases use a
packing (seed 11) that is not the design's (seed 1), so the data differ from
every design run by the DEM's own packing noise too, as real data would. The
friction case is an identical twin (the design's packing): at 400 particles a
10-degree change of friction moves the curves by about twice the packing
noise only, and the test's 70 % gap reduction cannot be reached through it.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from burrow.liggghts import atomic_write_text

from .library import EFFECTS, FREE, baseline_params

SIGMA3_KPA = (100.0, 300.0)
#: case -> hidden effect, its parameter, the E* multiplier of the truth
CASES = {
    "rolling_resistance": {"effect": "rolling_resistance", "theta": 0.35, "E_mult": 1.3, "packing_seed": 11},
    # friction's signature at 400 particles is the size of the packing noise: this case is an
    # identical-twin test (the design's packing); see the README for the other-packing result
    "friction": {"effect": "friction", "theta": 9.0, "E_mult": 0.8, "packing_seed": 1},
    "null": {"effect": None, "theta": None, "E_mult": 0.8, "packing_seed": 11},
}
NOISE = {"deviator_over_sigma3": 0.01, "volumetric_strain": 1e-4}


def truth_params(case: dict, dcfg: dict) -> dict:
    p = baseline_params(dcfg["baseline"])
    p[FREE] = p[FREE] * case["E_mult"]
    for name, theta in _effects_of(case).items():
        p = EFFECTS[name].params(p, theta)
    return p


def _effects_of(case: dict) -> dict:
    """{effect: theta} of a case; a pair is written "a+b" with one theta per effect."""
    if case["effect"] is None:
        return {}
    names = case["effect"].split("+")
    thetas = case["theta"] if isinstance(case["theta"], (list, tuple)) else [case["theta"]]
    if len(names) != len(thetas):
        raise ValueError(f"case effect {case['effect']!r} needs one theta per effect, got {case['theta']!r}")
    return dict(zip(names, map(float, thetas)))


def make_case(name: str, dcfg: dict, out_dir, model=None, sigma3s=SIGMA3_KPA, packing_seed=None,
              workers: int = 2) -> Path:
    """Write ``out_dir/synthetic_<name>.csv`` (+ .truth.json) of a case of CASES; return the CSV path."""
    return write_case(name, CASES[name], dcfg, out_dir, model=model, sigma3s=sigma3s,
                      packing_seed=packing_seed, workers=workers, noise_key=list(CASES).index(name) + 1)


def write_case(name: str, case: dict, dcfg: dict, out_dir, model=None, sigma3s=SIGMA3_KPA,
               packing_seed=None, workers: int = 2, noise_key: int = 1) -> Path:
    """Write ``out_dir/synthetic_<name>.csv`` (+ .truth.json) of any case.

    ``case``: {"effect": name or None, "theta": value or None, "E_mult": float,
    "packing_seed": int}; ``noise_key`` picks the noise generators (same key,
    same noise).
    """
    from .model import DemModel

    packing_seed = case["packing_seed"] if packing_seed is None else packing_seed
    model = model or DemModel.from_config(dcfg)
    p = truth_params(case, dcfg)
    jobs = [{"params": p, "sigma3_kPa": float(s3), "seed": int(packing_seed)} for s3 in sigma3s]
    curves = model.run_many(jobs, workers)
    # one noise generator per case and stress: same input, same file
    parts = []
    for k, (s3, c) in enumerate(zip(sigma3s, curves)):
        rng = np.random.default_rng(1000 * int(noise_key) + k)
        n = len(c)
        q = c["deviator_kPa"].to_numpy(float) + rng.normal(0, NOISE["deviator_over_sigma3"] * s3, n)
        ev = c["volumetric_strain"].to_numpy(float) + rng.normal(0, NOISE["volumetric_strain"], n)
        q[0], ev[0] = 0.0, 0.0  # every test starts from the isotropic state
        parts.append(pd.DataFrame({"test": f"synthetic_{name}_s{s3:.0f}", "sigma3_kPa": float(s3),
                                   "axial_strain": c["axial_strain"].to_numpy(float),
                                   "volumetric_strain": ev, "deviator_kPa": q}))
    df = pd.concat(parts, ignore_index=True)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / f"synthetic_{name}.csv"
    text = (f"# synthetic triaxial data made by discrepancy.make_synthetic (hidden effect: see "
            f"{csv.stem}.truth.json)\n" + df.to_csv(index=False, float_format="%.8g"))
    atomic_write_text(csv, text)
    eff = case["effect"]
    truth = {
        "case": name, "hidden_effect": eff or "none",
        "theta": case["theta"],
        "parameter": EFFECTS[eff].parameter if eff and "+" not in eff else None,
        "parameters": {EFFECTS[n].parameter: t for n, t in _effects_of(case).items()},
        "effective_modulus_Pa": p[FREE], "model_params": p, "packing_seed": int(packing_seed),
        "sigma3_kPa": list(map(float, sigma3s)), "noise": NOISE, "preset": dcfg["preset"], "cell": dcfg.get("cell", "walled"),
    }
    atomic_write_text(out / f"{csv.stem}.truth.json", json.dumps(truth, indent=1) + "\n")
    return csv


def main(argv=None) -> int:
    from burrow import config

    ap = argparse.ArgumentParser(prog="python -m discrepancy.make_synthetic")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--packing-seed", type=int, default=None, help="override every case's packing seed")
    a = ap.parse_args(argv)
    dcfg = config.load()["discrepancy"]
    for name in a.cases:
        print(make_case(name, dcfg, a.out, workers=a.workers, packing_seed=a.packing_seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

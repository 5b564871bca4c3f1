"""The specimen's packing state: the void ratio as set, or the measured sand's
relative density on the model material's own e_min and e_max.

A sand's void ratio says how dense it is only against its own index void ratios:
loose Ottawa F65 at e0 = 0.724 (D_r = 0.06) is a dense packing for spheres, so a
sphere specimen at the sand's void ratio is in another state. With
``discrepancy.state.match: relative_density`` the baseline's specimen is set at
the sand's D_r = (e_max - e0) / (e_max - e_min) measured on the model:

* e_min of the model: the consolidated void ratio of a frictionless packing grown
  in a box at ``dense_void_ratio`` (over-compressed; the servo lets it expand to
  sigma3);
* the baseline's packing ladder: the baseline grown in boxes at
  ``packing_void_ratios``, consolidated to sigma3; the loosest consolidated void
  ratio is the model's e_max (a box looser than jamming relaxes to it);
* the box void ratio of the matched state, e_model = e_max - D_r (e_max - e_min),
  interpolated on the ladder (box -> consolidated is monotone).

The runs are ordinary triaxial runs of the preset's specimen at the tests' median
sigma3 and the design seed (cached like every other run). The index void ratios are
those of a 400-particle walled specimen: boundary layers make both looser than a
large packing's, which is why they are measured on the same specimen.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from burrow import measured as measured_io

MATCHES = ("void_ratio", "relative_density")


def sand_e0(measured: pd.DataFrame, scfg: dict) -> float:
    """The measured sand's void ratio: ``state.sand_e0``, else the file's ``e0`` column
    (one value for all tests, within ``e0_max_spread``)."""
    if scfg.get("sand_e0") is not None:
        return float(scfg["sand_e0"])
    if "e0" not in measured.columns:
        raise measured_io.MeasuredDataError(
            "discrepancy.state.match = relative_density needs the sand's void ratio: an `e0` column in the "
            "measured CSV or the setting discrepancy.state.sand_e0 (allowed: 0.2 to 2)")
    per_test = measured.groupby("test", sort=False)["e0"].median()
    if per_test.isna().any():
        raise measured_io.MeasuredDataError(f"measured CSV: column e0 is empty for test(s) "
                                            f"{', '.join(map(str, per_test.index[per_test.isna()]))}")
    spread = float(per_test.max() - per_test.min())
    if spread > float(scfg["e0_max_spread"]):
        raise measured_io.MeasuredDataError(
            f"measured CSV: the tests' e0 differ by {spread:.3g} ({per_test.idxmin()} {per_test.min():.3f}, "
            f"{per_test.idxmax()} {per_test.max():.3f}), more than discrepancy.state.e0_max_spread = "
            f"{scfg['e0_max_spread']:g}; one specimen state serves them all (allowed: one e0 group per run)")
    return float(per_test.median())


def relative_density(e0: float, e_min: float, e_max: float) -> float:
    return (e_max - e0) / (e_max - e_min)


def packing_jobs(dcfg: dict, sigma3_kPa: float) -> list[dict]:
    """The packing runs: the frictionless densest one, then the baseline's ladder."""
    from .library import baseline_params

    s = dcfg["state"]
    base = baseline_params(dcfg["baseline"])
    seed = int(dcfg["seed"])
    dense = dict(base, friction_deg=0.0, void_ratio=float(s["dense_void_ratio"]))
    jobs = [{"role": "dense", "box_void_ratio": float(s["dense_void_ratio"]), "params": dense,
             "sigma3_kPa": float(sigma3_kPa), "seed": seed}]
    for e in sorted(float(x) for x in s["packing_void_ratios"]):
        jobs.append({"role": "ladder", "box_void_ratio": e, "params": dict(base, void_ratio=e),
                     "sigma3_kPa": float(sigma3_kPa), "seed": seed})
    return jobs


def match(e0: float, scfg: dict, packing: list[dict]) -> dict:
    """The matched state from the packing runs' consolidated void ratios (``e_c`` per job)."""
    dense = [p for p in packing if p["role"] == "dense"]
    ladder = sorted((p for p in packing if p["role"] == "ladder"), key=lambda p: p["box_void_ratio"])
    box = np.array([p["box_void_ratio"] for p in ladder])
    ec = np.maximum.accumulate(np.array([p["e_c"] for p in ladder]))   # monotone by construction
    e_min = min(float(dense[0]["e_c"]), float(ec[0]))
    e_max = float(ec[-1])
    dr = relative_density(e0, float(scfg["sand_e_min"]), float(scfg["sand_e_max"]))
    target = e_max - dr * (e_max - e_min)
    clipped = None
    if target <= ec[0]:
        box_e, clipped = float(box[0]), "dense"
    elif target >= ec[-1]:
        box_e, clipped = float(box[-1]), "loose"
    else:
        # the ladder's consolidated values may repeat at the loose end (all at e_max)
        k = int(np.searchsorted(ec, target))
        box_e = float(np.interp(target, ec[k - 1:k + 1], box[k - 1:k + 1]))
    return {"match": "relative_density", "sand_e0": e0, "sand_e_min": float(scfg["sand_e_min"]),
            "sand_e_max": float(scfg["sand_e_max"]), "sand_relative_density": dr,
            "model_e_min": e_min, "model_e_max": e_max, "model_void_ratio_target": target,
            "void_ratio": box_e, "clipped": clipped,
            "packing": [{k: v for k, v in p.items() if k != "params"} for p in packing]}


def resolve(measured: pd.DataFrame, tests: dict, dcfg: dict, model, workers: int = 1) -> dict:
    """The specimen state of this dataset: what ``apply`` writes into the baseline."""
    s = dcfg["state"]
    if s["match"] == "void_ratio":
        return {"match": "void_ratio", "void_ratio": float(dcfg["baseline"]["void_ratio"])}
    e0 = sand_e0(measured, s)
    s3 = float(np.median(sorted(set(tests.values()))))
    jobs = packing_jobs(dcfg, s3)
    for j, e_c in zip(jobs, model.consolidated_void_ratios(jobs, workers)):
        j["e_c"] = float(e_c)
    return match(e0, s, jobs)


def apply(dcfg: dict, state: dict) -> dict:
    """``dcfg`` with the baseline's void ratio set to the state's (every run then uses it)."""
    out = dict(dcfg)
    out["baseline"] = dict(dcfg["baseline"], void_ratio=float(state["void_ratio"]))
    return out


def describe(state: dict) -> str:
    """One line for the report."""
    if state.get("match") != "relative_density":
        return f"specimen at void ratio {state['void_ratio']:.3f} (discrepancy.baseline.void_ratio)"
    line = (f"specimen at the sand's relative density: e0 {state['sand_e0']:.3f} on the sand's "
            f"e_min/e_max {state['sand_e_min']:.4f}/{state['sand_e_max']:.4f} is D_r {state['sand_relative_density']:.3f}; "
            f"on the model's e_min/e_max {state['model_e_min']:.3f}/{state['model_e_max']:.3f} (packing runs) "
            f"that is e {state['model_void_ratio_target']:.3f}, grown in a box at {state['void_ratio']:.3f}")
    if state.get("clipped"):
        line += f" (clipped at the {state['clipped']} end of the packing ladder)"
    return line


__all__ = ["MATCHES", "apply", "describe", "match", "packing_jobs", "relative_density",
           "resolve", "sand_e0"]

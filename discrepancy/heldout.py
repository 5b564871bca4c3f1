"""Held-out cases of the missing-effect workflow: values, packings and stresses the tests never use.

    python -m discrepancy.heldout --out results/discrepancy/heldout [--cases NAME ...] [--workers 2] [--cache DIR]
                                  [--real-state relative_density] [--cell periodic]

Synthetic cases are made by the triaxial model itself (make_synthetic.write_case:
the effect at a value off the design levels, E* off its configured value, a
packing that is not the design's, white measurement noise) at confining
stresses the tests do not use; real cases are LEAP-2015 groups. The workflow
runs on each (discrepancy.workflow.run_all, the configured `discrepancy`
section), and one row per case goes to ``table.csv`` and ``table.md``:
named effect against the truth, the recovered parameter and E* against the
truth (relative errors), and the DEM gap before and after.

The truth is read back only here, after the workflow has run: the workflow
sees the CSV alone.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import pandas as pd

from burrow.liggghts import atomic_write_text
from burrow.triaxial.settings import CELL_DECKS
from burrow.triaxial.strength import peak_friction_angle_deg

from . import make_synthetic as MS
from .library import EFFECTS
from .report import format_range

#: synthetic cases: effect, its theta (the model's own value), E* multiplier, packing seed, stresses
SYNTHETIC = {
    "rolling_0.50": {"effect": "rolling_resistance", "theta": 0.50, "E_mult": 0.6, "packing_seed": 21},
    "rolling_0.15": {"effect": "rolling_resistance", "theta": 0.15, "E_mult": 1.4, "packing_seed": 22},
    "friction_35": {"effect": "friction", "theta": 35.0, "E_mult": 1.4, "packing_seed": 23},
    "friction_15": {"effect": "friction", "theta": 15.0, "E_mult": 0.7, "packing_seed": 24},
    "stiffness_8": {"effect": "stiffness", "theta": 8.0, "E_mult": 0.9, "packing_seed": 25},
    "packing_0.88": {"effect": "packing", "theta": 0.88, "E_mult": 1.15, "packing_seed": 29},
    "rolling_0.30+packing_0.85": {"effect": "rolling_resistance+packing", "theta": [0.30, 0.85], "E_mult": 0.8,
                                  "packing_seed": 30},
    "null_1.25": {"effect": None, "theta": None, "E_mult": 1.25, "packing_seed": 27},
    "null_0.6": {"effect": None, "theta": None, "E_mult": 0.6, "packing_seed": 28},
    # the candidates the cases above leave out, and the weak ends of two that they cover
    "cohesion_0.08": {"effect": "cohesion", "theta": 0.08, "E_mult": 1.1, "packing_seed": 31},
    "damping_0.5": {"effect": "damping", "theta": 0.5, "E_mult": 0.8, "packing_seed": 32},
    "rolling_0.05": {"effect": "rolling_resistance", "theta": 0.05, "E_mult": 1.2, "packing_seed": 33},
    "packing_0.78": {"effect": "packing", "theta": 0.78, "E_mult": 0.9, "packing_seed": 34},
    # the strong ends of the weak candidates: where their signatures clear the packing noise
    "friction_8": {"effect": "friction", "theta": 8.0, "E_mult": 1.3, "packing_seed": 35},
    "stiffness_20": {"effect": "stiffness", "theta": 20.0, "E_mult": 1.1, "packing_seed": 36},
    "cohesion_0.30": {"effect": "cohesion", "theta": 0.30, "E_mult": 0.9, "packing_seed": 37},
}
SYNTHETIC_SIGMA3 = (150.0, 250.0)
#: real cases: LEAP-2015 TC groups by e0, at 100/200/300 kPa
REAL = {"leap_dense_e584": 0.584, "leap_medium_e604": 0.604, "leap_loose_e724": 0.724}
REAL_SIGMA3 = (100.0, 200.0, 300.0)


def _row(name: str, rep: dict, truth: dict | None, seconds: float) -> dict:
    row = {"case": name, "truth": "real" if truth is None else truth["hidden_effect"],
           "named": rep["named_effect"], "gap_before": rep["gap_before"], "gap_after": rep["gap_after"],
           "gap_reduction": rep["gap_reduction"], "noise_floor": rep["noise"]["floor"],
           "explained_gap": rep["explained_gap"], "null_explained_rms": rep.get("null_explained_rms"),
           "best_candidate": rep["best_candidate"], "wall_s": round(seconds),
           # the gaps on the design seed, where the fits were made (the verdict reads the verify seeds')
           "gap_before_design_seed": rep.get("gap_before_design_seed", rep["gap_before"]),
           "gap_after_design_seed": rep.get("gap_after_design_seed", rep["gap_after"])}
    params = rep["parameters"] or rep["best_candidate_parameters"]
    row["parameters"] = json.dumps({k: float(f"{v:.4g}") for k, v in params.items()})
    row["at_bound"] = bool(rep["ranking"][0]["at_bound"])
    if truth is not None:
        row["named_right"] = rep["named_effect"] == truth["hidden_effect"]
        row["E_truth"] = truth["effective_modulus_Pa"]
        if rep["named_effect"] != "none":
            row["E_rel_error"] = params["effective_modulus_Pa"] / truth["effective_modulus_Pa"] - 1
        found = {k: params[k] for k in truth.get("parameters", {}) if k in params}
        if found:
            k = next(iter(found))  # the first effect's parameter in the columns, every one in theta_errors
            row["theta_truth"] = truth["parameters"][k]
            row["theta_found"] = found[k]
            row["theta_rel_error"] = found[k] / truth["parameters"][k] - 1
            row["theta_errors"] = json.dumps({p: round(v / truth["parameters"][p] - 1, 4) for p, v in found.items()})
        row.update(_truth_in_range(rep, truth))
    return row


def _truth_in_range(rep: dict, truth: dict) -> dict:
    """Whether the truth lies in what the data cannot exclude (ranges.consistent_ranges):
    the hidden effect's parameter and E* in that effect's ranges, or E* in the baseline's
    for a null case. Pairs: not given (the ranges are per single effect)."""
    ranges = rep.get("consistent_ranges") or {}
    effect = truth["hidden_effect"]
    key = "baseline" if effect == "none" else effect
    if key not in ranges:
        return {}
    cr = ranges[key]
    e = cr["effective_modulus_Pa"]
    out = {"E_range": format_range(e), "E_truth_in_range": _inside_range(e, truth["effective_modulus_Pa"])}
    if effect != "none":
        par = cr["parameter"]
        r, v = cr[par], truth["parameters"][par]
        out.update(theta_range=format_range(r), theta_truth_in_range=_inside_range(r, v),
                   theta_range_has_off=bool(r["includes_off"]))
    return out


def _inside_range(r: dict, v: float) -> bool:
    """v within the range; beyond an open end counts as inside (the design does not bound it)."""
    return bool((r["open_low"] or r["low"] <= v) and (r["open_high"] or v <= r["high"]))


def per_test(name: str, rep: dict) -> list[dict]:
    """Peak friction angle and maximum dilatancy per test, measured against the named fit."""
    rows = []
    for m, a in zip(rep["features_measured"], rep["features_after"]):
        phi_m = peak_friction_angle_deg(m["q_peak"], m["sigma3_kPa"])
        phi_a = peak_friction_angle_deg(a["q_peak"], a["sigma3_kPa"])
        rows.append({"case": name, "test": m["test"], "sigma3_kPa": m["sigma3_kPa"],
                     "phi_peak_measured_deg": phi_m, "phi_peak_model_deg": phi_a, "phi_error_deg": phi_a - phi_m,
                     "dilatancy_measured": m["dilatancy"], "dilatancy_model": a["dilatancy"],
                     "dilatancy_rel_error": a["dilatancy"] / m["dilatancy"] - 1 if m["dilatancy"] else float("nan")})
    return rows


def run_case(name: str, dcfg: dict, out: Path, model, workers: int) -> dict:
    from burrow import measured
    from . import workflow as W

    t0 = time.time()
    data = out / "data"
    if name in SYNTHETIC:
        csv = MS.write_case(name, SYNTHETIC[name], dcfg, data, model=model, sigma3s=SYNTHETIC_SIGMA3,
                            workers=workers, noise_key=100 + list(SYNTHETIC).index(name))
        truth = json.loads(csv.with_name(csv.stem + ".truth.json").read_text())
    else:
        csv = data / f"{name}.csv"
        measured.leap_to_tidy(None, csv, modes=("TC",), e0=REAL[name], sigma3_kPa=list(REAL_SIGMA3))
        truth = None
    rep = W.run_all(csv, dcfg, out / name, model=model, workers=workers)
    row = _row(name, rep, truth, time.time() - t0)
    atomic_write_text(out / name / "per_test.csv", pd.DataFrame(per_test(name, rep)).to_csv(index=False))
    row["state"] = rep["state"]["match"]
    row["void_ratio"] = round(rep["state"]["void_ratio"], 4)
    return row


def markdown(table: pd.DataFrame) -> str:
    L = ["| case | truth | specimen | named | parameter found (truth) | E* error | gap before -> after | floor | at bound "
         "| truth's range: parameter (truth inside) | E* (truth inside) |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        th = ""
        errs = json.loads(r["theta_errors"]) if isinstance(r.get("theta_errors"), str) else {}
        if len(errs) > 1:
            th = "; ".join(f"{k} {v:+.0%}" for k, v in errs.items()) + f" ({r['parameters']})"
        elif pd.notna(r.get("theta_found")):
            th = f"{r['theta_found']:.3g} ({r['theta_truth']:.3g}; {100 * r['theta_rel_error']:+.0f} %)"
        elif r["named"] != "none":
            th = r["parameters"]
        e = f"{100 * r['E_rel_error']:+.0f} %" if pd.notna(r.get("E_rel_error")) else ""
        spec = (f"e {r['void_ratio']:.3f}" + (" (D_r matched)" if r.get("state") == "relative_density" else "")
                if pd.notna(r.get("void_ratio")) else "")
        L.append(f"| {r['case']} | {r['truth']} | {spec} | {r['named']} | {th} | {e} | "
                 f"{r['gap_before']:.3f} -> {r['gap_after']:.3f} ({100 * r['gap_reduction']:.0f} %) | "
                 f"{r['noise_floor']:.3f} | {'yes' if r['at_bound'] else ''} | {_inside(r, 'theta')} | "
                 f"{_inside(r, 'E')} |")
    return "\n".join(L) + "\n"


def _inside(r, what: str) -> str:
    rng, inside = r.get(f"{what}_range"), r.get(f"{what}_truth_in_range")
    if not isinstance(rng, str):
        return ""
    return f"{rng} ({'yes' if inside in (True, 'True') else 'no'})"


def main(argv=None) -> int:
    from burrow import config
    from . import workflow as W

    ap = argparse.ArgumentParser(prog="python -m discrepancy.heldout")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cases", nargs="+", default=[*SYNTHETIC, *REAL], choices=[*SYNTHETIC, *REAL])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cache", default=None, help="DEM run cache (default: discrepancy.cache_root, or OUT/../cache)")
    ap.add_argument("--real-state", choices=["void_ratio", "relative_density"], default=None,
                    help="discrepancy.state.match of the real (LEAP) cases; the synthetic ones are the model's "
                         "own specimens at baseline.void_ratio (default: as configured)")
    ap.add_argument("--cell", choices=sorted(CELL_DECKS), default=None,
                    help="specimen cell of every run, the synthetic truths' too (default: discrepancy.cell)")
    a = ap.parse_args(argv)
    dcfg = config.load()["discrepancy"]
    dcfg["cell"] = a.cell or dcfg["cell"]
    out = Path(a.out)
    dcfg["cache_root"] = a.cache or dcfg["cache_root"] or str(out.parent / "cache")
    model = W.DemModel.from_config(dcfg)

    def one(name):
        d = dcfg
        if name in REAL and a.real_state:
            d = dict(dcfg, state=dict(dcfg["state"], match=a.real_state))
        return run_case(name, d, out, model, a.workers)

    run_table(out, a.cases, one, markdown)
    return 0


def run_table(out: Path, cases, run_one, to_markdown) -> None:
    """Run the cases one by one into OUT/table.csv and table.md, both rewritten after each case.
    Resume: the rows of cases in an existing table.csv that are not asked for again are kept."""
    rows = []
    table_csv = out / "table.csv"
    if table_csv.exists():
        rows = [r for r in pd.read_csv(table_csv).to_dict(orient="records") if r["case"] not in cases]
    for name in cases:
        rows.append(run_one(name))
        print(json.dumps(rows[-1], default=str), flush=True)
        table = pd.DataFrame(rows)
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(table_csv, table.to_csv(index=False))
        atomic_write_text(out / "table.md", to_markdown(table))


if __name__ == "__main__":
    raise SystemExit(main())

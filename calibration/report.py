"""calibration.json and the Figure-2-style plot from the per-reading fits.

calibration.json: the preset, the measured tests, for each stiffness-ratio
reading its fitted values and misfit (total and per confining pressure), the
reading kept (lower misfit), and the paper's Table 1 values with their own
misfit beside them, and per test (``per_test``) the peak friction angle and the
maximum dilatancy, measured against fitted. calibration.png: (a) q vs axial strain, (b) volumetric
strain vs axial strain; measured (markers), fitted (solid), Table 1 (dotted),
one colour per confining pressure.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from burrow import triaxial  # noqa: E402
from burrow.triaxial import strength  # noqa: E402
from burrow.liggghts import atomic_write_text  # noqa: E402

from . import fit as cfit  # noqa: E402
from . import misfit as mf  # noqa: E402


def _curves(params: Mapping, targets, preset, seeds, cache_root):
    out = {}
    for s3 in targets:
        cs = [triaxial.simulate(params, s3, preset=preset, seed=s, cache_root=cache_root) for s in seeds]
        out[s3] = mf.mean_curve(cs)
    return out


def build(fits: Sequence[Mapping], cfg: dict, cache_root=triaxial.CACHE_ROOT) -> tuple[dict, dict]:
    fits = sorted(fits, key=lambda f: f["best"]["misfit"])
    best = fits[0]
    pre = best["preset"]
    t1 = cfit.table1(cfg)
    targets = cfit.load_targets(cfg)
    cal = cfg["calibration"]
    readings = {}
    for f in fits:
        b, t = f["best"], f["table1_evaluation"]
        readings[f["reading"]] = {
            "kratio_kn_over_ks": f["kratio"],
            "fitted": {
                "effective_modulus_Pa": b["params"]["effective_modulus_Pa"],
                "friction_deg": b["params"]["friction_deg"],
                "rolling_friction": b["params"]["rolling_friction"],
            },
            "misfit": b["misfit"],
            "misfit_per_sigma3": b["per_sigma3"],
            "table1_misfit": t["misfit"],
            "table1_misfit_per_sigma3": t["per_sigma3"],
            "evaluations": len(f["evaluations"]),
            "rounds": f["rounds"],
            "bounds": f["bounds"],
            "wall_time_s": f["wall_time_s"],
        }
    b = best["best"]
    first = next(iter(targets.values()))
    doc = {
        "preset": pre["name"],
        "particles": pre["particles"],
        "inertial_number": sorted(set(round(i, 6) for i in b["inertial_number"])),
        "void_ratio_target": cal["void_ratio"],
        "void_ratio_consolidated": b["void_ratio_consolidated"],
        "measured": {
            "tests": {f"{k:g}": v["test"].iloc[0] for k, v in targets.items()},
            "e0": float(first["e0"].iloc[0]) if "e0" in first else None,
            "why": "TC tests of the void-ratio group closest to the bed (porosity 0.412 -> e = 0.70): "
                   "e0 = 0.724 ('loose'); effective stresses = total - pore pressure",
        },
        "misfit_definition": "mean over confining pressures of (w_q e_q + w_v e_v)/(w_q + w_v); e_q = RMSE of "
                             "q/sigma3 / measured peak q/sigma3, e_v = RMSE of eps_v / measured range of eps_v "
                             "(floor 0.005), on a 0.25 % axial-strain grid",
        "weights": cal["weights"],
        "kept_reading": best["reading"],
        "fitted": {
            "effective_modulus_Pa": b["params"]["effective_modulus_Pa"],
            "stiffness_ratio_reading": best["reading"],
            "kratio_kn_over_ks": best["kratio"],
            "friction_deg": b["params"]["friction_deg"],
            "rolling_friction": b["params"]["rolling_friction"],
        },
        "misfit": b["misfit"],
        "misfit_per_sigma3": b["per_sigma3"],
        "table1": t1,
        "table1_misfit": best["table1_evaluation"]["misfit"],
        "table1_misfit_per_sigma3": best["table1_evaluation"]["per_sigma3"],
        "readings": readings,
    }
    curves = {
        "fitted": _curves(b["params"], targets, pre, pre["seeds"], cache_root),
        "table1": _curves(best["table1_evaluation"]["params"], targets, pre, pre["seeds"], cache_root),
        "measured": targets,
    }
    doc["per_test"] = per_test(curves)
    return doc, curves


def per_test(curves: Mapping) -> dict:
    """Peak friction angle and maximum dilatancy, measured against fitted, per confining stress.

    Read alike on both curves up to the shorter one's last strain
    (burrow.triaxial.strength); the aims: phi_peak within 1 deg, dilatancy within 20 %.
    """
    out = {}
    for s3, meas in curves["measured"].items():
        sim = curves["fitted"][s3]
        top = min(float(meas["axial_strain"].max()), float(sim["axial_strain"].max()))
        m = strength.summary(meas, float(s3), top)
        f = strength.summary(sim, float(s3), top)
        out[f"{float(s3):g}"] = {
            "test": str(meas["test"].iloc[0]) if "test" in meas else None,
            "measured": m, "fitted": f,
            "phi_peak_error_deg": f["phi_peak_deg"] - m["phi_peak_deg"],
            "dilatancy_rel_error": (f["max_dilatancy"] - m["max_dilatancy"]) / max(abs(m["max_dilatancy"]), 1e-9),
        }
    return out


def plot(doc: Mapping, curves: Mapping, path: Path, dpi: int = 150) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (s3, meas) in enumerate(curves["measured"].items()):
        c = colours[i % len(colours)]
        fitc, t1c = curves["fitted"][s3], curves["table1"][s3]
        lab = f"{s3:g} kPa"
        ax1.plot(100 * meas["axial_strain"], meas["deviator_kPa"], "o", ms=2.5, color=c, alpha=0.6,
                 label=f"measured {lab}")
        ax1.plot(100 * fitc["axial_strain"], fitc["deviator_kPa"], "-", color=c, label=f"DEM fitted {lab}")
        ax1.plot(100 * t1c["axial_strain"], t1c["deviator_kPa"], ":", color=c, label=f"DEM Table 1 {lab}")
        ax2.plot(100 * meas["axial_strain"], 100 * meas["volumetric_strain"], "o", ms=2.5, color=c, alpha=0.6)
        ax2.plot(100 * fitc["axial_strain"], 100 * fitc["volumetric_strain"], "-", color=c)
        ax2.plot(100 * t1c["axial_strain"], 100 * t1c["volumetric_strain"], ":", color=c)
    ax1.set_xlabel("axial strain (%)")
    ax1.set_ylabel("deviator stress q (kPa)")
    ax1.set_title("(a) deviator stress")
    ax2.set_xlabel("axial strain (%)")
    ax2.set_ylabel("volumetric strain (%)  (+ contraction)")
    ax2.set_title("(b) volumetric strain")
    ax2.invert_yaxis()  # dilation up, as in the paper's Figure 2b
    f = doc["fitted"]
    ax1.legend(fontsize=6.5, ncol=1, loc="lower right")
    fig.suptitle(
        f"Drained triaxial calibration ({doc['preset']}): fitted E* = {f['effective_modulus_Pa']:.3g} Pa, "
        f"kn/ks = {f['kratio_kn_over_ks']:g}, phi = {f['friction_deg']:.1f} deg, mu_r = {f['rolling_friction']:.2f}; "
        f"misfit {doc['misfit']:.3f} (Table 1: {doc['table1_misfit']:.3f})", fontsize=8.5)
    fig.tight_layout()
    path = Path(path)
    tmp = path.with_name(path.stem + ".part" + path.suffix)
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    tmp.replace(path)


def write(fit_files: Sequence[Path], cfg: dict, out_json: Path, out_png: Path,
          cache_root=triaxial.CACHE_ROOT) -> dict:
    fits = [json.loads(Path(f).read_text()) for f in fit_files]
    doc, curves = build(fits, cfg, cache_root)
    Path(out_json).parent.mkdir(parents=True, exist_ok=True)
    plot(doc, curves, out_png)
    atomic_write_text(out_json, json.dumps(doc, indent=1, default=float))
    return doc

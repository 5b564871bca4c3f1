"""calibration.json and the three figures from the per-reading posteriors.

calibration.json keeps what it had (the preset, the measured tests, ``fitted``: now
the most probable values of the most probable reading, their misfit beside Table
1's, ``readings``, ``per_test``: peak friction angle and maximum dilatancy, measured
against the DEM at the most probable point) and adds ``posterior``: each reading's
posterior probability (from the evidence), the most probable values, the 90 %
credible intervals and their widths, the correlation matrix, whether each Table 1
value lies inside its interval, and the measured packing noise it rests on.

Figures: calibration.png (Figure-2 style: measured, DEM at the most probable point,
DEM at Table 1), corner.png (marginals and pairs of the posterior samples, both
readings), predictive.png (the measured curves inside the 90 % posterior-predictive
band, per confining stress).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from burrow import triaxial  # noqa: E402
from burrow.triaxial import strength  # noqa: E402
from burrow.liggghts import atomic_write_text  # noqa: E402

from . import fit as cfit  # noqa: E402
from . import misfit as mf  # noqa: E402

LABELS = {"log10_effective_modulus_Pa": "log10 E* (Pa)", "friction_deg": "friction (deg)",
          "rolling_friction": "rolling resistance"}


def _curves(params: Mapping, targets, preset, seeds, cache_root):
    out = {}
    for s3 in targets:
        cs = [triaxial.simulate(params, s3, preset=preset, seed=s, cache_root=cache_root) for s in seeds]
        out[s3] = mf.mean_curve(cs)
    return out


def reading_probabilities(fits: Sequence[Mapping]) -> dict:
    """Posterior probability of each reading (equal prior odds) from its log evidence."""
    lz = np.array([f["posterior"]["log_evidence"] for f in fits])
    p = np.exp(lz - lz.max())
    p /= p.sum()
    return {f["reading"]: float(v) for f, v in zip(fits, p)}


def table1_inside(post: Mapping, t1: Mapping) -> dict:
    out = {}
    for n, (lo, hi) in post["credible_90"].items():
        v = float(t1[n])
        out[n] = {"value": v, "inside_90": bool(lo <= v <= hi)}
    return out


def build(fits: Sequence[Mapping], cfg: dict, cache_root=triaxial.CACHE_ROOT) -> tuple[dict, dict]:
    probs = reading_probabilities(fits)
    fits = sorted(fits, key=lambda f: -probs[f["reading"]])
    best = fits[0]
    pre = best["preset"]
    t1 = cfit.table1(cfg)
    t1p = cfit.table1_point(cfg)
    targets = cfit.load_targets(cfg)
    cal = cfg["calibration"]
    seeds = pre.get("seeds", [1])
    readings, mp_params = {}, {}
    for f in fits:
        p = f["posterior"]
        mp = cfit.to_params(f["free"], [p["most_probable"][n] for n in f["free"]], f["fixed"])
        mp_params[f["reading"]] = mp
        t = f["table1_evaluation"]
        readings[f["reading"]] = {
            "kratio_kn_over_ks": f["kratio"],
            "probability": probs[f["reading"]],
            "fitted": {k: mp[k] for k in ("effective_modulus_Pa", "friction_deg", "rolling_friction")},
            "posterior": p,
            "table1_inside_90": table1_inside(p, t1p),
            "fit_mahalanobis": f["fit_mahalanobis"],
            "table1_misfit": t["misfit"],
            "table1_misfit_per_sigma3": t["per_sigma3"],
            "design_points": sum(e["role"] == "design" for e in f["evaluations"]),
            "noise_seeds": f["noise_seeds"],
            "bounds": f["bounds"],
            "dem_wall_time_s": f["dem_wall_time_s"],
            "posterior_wall_time_s": f["posterior_wall_time_s"],
            "wall_time_s": f["wall_time_s"],
        }
    mp = mp_params[best["reading"]]
    fitted_curves = _curves(mp, targets, pre, seeds, cache_root)
    per = {f"{s3:g}": mf.misfit_parts(fitted_curves[s3], targets[s3], cal["weights"]) for s3 in targets}
    misfit = float(np.mean([v["total"] for v in per.values()]))
    readings[best["reading"]]["misfit"] = misfit
    te = best["table1_evaluation"]
    metas = [triaxial.simulate(mp, s3, preset=pre, seed=seeds[0], cache_root=cache_root, return_meta=True)[1]
             for s3 in targets]
    first = next(iter(targets.values()))
    bp = best["posterior"]
    doc = {
        "preset": pre["name"],
        "particles": pre["particles"],
        "inertial_number": sorted(set(round(m["inertial_number"], 6) for m in metas)),
        "void_ratio_target": cal["void_ratio"],
        "void_ratio_consolidated": [m["void_ratio_consolidated"] for m in metas],
        "measured": {
            "tests": {f"{k:g}": v["test"].iloc[0] for k, v in targets.items()},
            "e0": float(first["e0"].iloc[0]) if "e0" in first else None,
            "why": "TC tests of the void-ratio group closest to the bed (porosity 0.412 -> e = 0.70): "
                   "e0 = 0.724 ('loose'); effective stresses = total - pore pressure",
        },
        "method": "posterior of (log10 E*, friction, rolling resistance) per kratio reading: scikit-learn GP "
                  "surrogate of windowed q/sigma3 and eps_v features (whitened by the packing noise, PCA), "
                  "noise measured from repeated packings at Table 1, multivariate Student-t likelihood, "
                  "uniform prior in calibration.bounds, emcee sampler; readings weighed by their evidence "
                  "(calibration/posterior.py)",
        "misfit_definition": "mean over confining pressures of (w_q e_q + w_v e_v)/(w_q + w_v); e_q = RMSE of "
                             "q/sigma3 / measured peak q/sigma3, e_v = RMSE of eps_v / measured range of eps_v "
                             "(floor 0.005), on a 0.25 % axial-strain grid",
        "weights": cal["weights"],
        "kept_reading": best["reading"],
        "fitted": {
            "effective_modulus_Pa": mp["effective_modulus_Pa"],
            "stiffness_ratio_reading": best["reading"],
            "kratio_kn_over_ks": best["kratio"],
            "friction_deg": mp["friction_deg"],
            "rolling_friction": mp["rolling_friction"],
        },
        "posterior": {
            "kept_reading": best["reading"],
            "reading_probability": probs,
            "most_probable": bp["most_probable"],
            "credible_90": bp["credible_90"],
            "width_90": bp["width_90"],
            "correlation": bp["correlation"],
            "table1_inside_90": table1_inside(bp, t1p),
            "noise_packings": bp["noise_packings"],
            "fit_mahalanobis": best["fit_mahalanobis"],
            "fit_components": bp["components"],
        },
        "misfit": misfit,
        "misfit_per_sigma3": per,
        "table1": t1,
        "table1_misfit": te["misfit"],
        "table1_misfit_per_sigma3": te["per_sigma3"],
        "readings": readings,
    }
    curves = {
        "fitted": fitted_curves,
        "table1": _curves(te["params"], targets, pre, [te["seed"]], cache_root),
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


def _save(fig, path: Path, dpi: int = 150) -> None:
    path = Path(path)
    tmp = path.with_name(path.stem + ".part" + path.suffix)
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    tmp.replace(path)


def plot(doc: Mapping, curves: Mapping, path: Path, dpi: int = 150) -> None:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (s3, meas) in enumerate(curves["measured"].items()):
        c = colours[i % len(colours)]
        fitc, t1c = curves["fitted"][s3], curves["table1"][s3]
        lab = f"{s3:g} kPa"
        ax1.plot(100 * meas["axial_strain"], meas["deviator_kPa"], "o", ms=2.5, color=c, alpha=0.6,
                 label=f"measured {lab}")
        ax1.plot(100 * fitc["axial_strain"], fitc["deviator_kPa"], "-", color=c, label=f"DEM most probable {lab}")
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
        f"Drained triaxial calibration ({doc['preset']}): most probable E* = {f['effective_modulus_Pa']:.3g} Pa, "
        f"kn/ks = {f['kratio_kn_over_ks']:g}, phi = {f['friction_deg']:.1f} deg, mu_r = {f['rolling_friction']:.2f}; "
        f"misfit {doc['misfit']:.3f} (Table 1: {doc['table1_misfit']:.3f})", fontsize=8.5)
    fig.tight_layout()
    _save(fig, path, dpi)


def corner(fits: Sequence[Mapping], probs: Mapping, t1p: Mapping, path: Path, dpi: int = 130) -> None:
    """Marginals (diagonal) and pairs (below) of each reading's posterior samples, drawn with
    matplotlib; 90 % intervals dashed, Table 1 in red."""
    names = fits[0]["free"]
    d = len(names)
    fig, axes = plt.subplots(d, d, figsize=(2.6 * d, 2.6 * d), squeeze=False)
    colours = ["tab:blue", "tab:orange", "tab:green"]
    for k, f in enumerate(fits):
        s = np.asarray(f["samples"])
        col = colours[k % len(colours)]
        ci = f["posterior"]["credible_90"]
        b = f["bounds"]
        for i in range(d):
            for j in range(d):
                ax = axes[i, j]
                if j > i:
                    ax.axis("off")
                    continue
                if i == j:
                    ax.hist(s[:, i], bins=30, range=b[names[i]], density=True, histtype="step", color=col,
                            label=f"{f['reading']} (p = {probs[f['reading']]:.2f})")
                    for v in ci[names[i]]:
                        ax.axvline(v, color=col, ls="--", lw=0.8)
                    ax.axvline(t1p[names[i]], color="red", lw=1.0)
                    ax.set_yticks([])
                else:
                    ax.plot(s[:, j], s[:, i], ".", ms=1.0, alpha=0.25, color=col)
                    ax.plot(t1p[names[j]], t1p[names[i]], "r*", ms=8)
                    ax.set_xlim(b[names[j]])
                    ax.set_ylim(b[names[i]])
                if i == d - 1:
                    ax.set_xlabel(LABELS.get(names[j], names[j]))
                if j == 0 and i > 0:
                    ax.set_ylabel(LABELS.get(names[i], names[i]))
    axes[0, 0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.05, 1.0))
    fig.suptitle("Posterior of the contact parameters (90 % intervals dashed; Table 1 red)", fontsize=9)
    fig.tight_layout()
    _save(fig, path, dpi)


def predictive(fit: Mapping, targets: Mapping, path: Path, dpi: int = 130) -> dict:
    """The measured curves inside the 90 % posterior-predictive band of the windowed
    features, per confining stress (q and eps_v); returns the share of measured
    windows inside the band per stress."""
    edges = np.asarray(fit["feature_edges"])
    nw = len(edges) - 1
    mid = 0.5 * (edges[:-1] + edges[1:])
    pred = np.asarray(fit["predictive_features"])
    obs = np.asarray(fit["features_measured"])
    lo, hi = np.percentile(pred, [5, 95], axis=0)
    sig = fit["sigma3_kPa"]
    fig, axes = plt.subplots(2, len(sig), figsize=(4.2 * len(sig), 6.5), squeeze=False)
    inside = {}
    for c, s3 in enumerate(sig):
        meas = targets[float(s3)]
        base = c * 2 * nw
        inn = []
        for r, (scale, col, lab) in enumerate(((s3, "deviator_kPa", "q (kPa)"),
                                               (100.0, "volumetric_strain", "eps_v (%)  (+ contraction)"))):
            sl = slice(base + r * nw, base + (r + 1) * nw)
            ax = axes[r, c]
            ax.fill_between(100 * mid, scale * lo[sl], scale * hi[sl], step=None, alpha=0.3, color="tab:blue",
                            label="90 % posterior predictive")
            ax.plot(100 * meas["axial_strain"], (1 if r == 0 else 100) * meas[col], "-", color="k", lw=0.8,
                    label="measured")
            ax.plot(100 * mid, scale * obs[sl], "ko", ms=3, label="measured, window means")
            inn += list((obs[sl] >= lo[sl]) & (obs[sl] <= hi[sl]))
            ax.set_xlabel("axial strain (%)")
            ax.set_ylabel(lab)
            if r == 1:
                ax.invert_yaxis()
        inside[f"{float(s3):g}"] = float(np.mean(inn))
        axes[0, c].set_title(f"sigma3 = {s3:g} kPa: {100 * inside[f'{float(s3):g}']:.0f} % of windows in band",
                             fontsize=8.5)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Posterior predictive ({fit['reading']}): DEM packing noise + surrogate uncertainty", fontsize=9)
    fig.tight_layout()
    _save(fig, path, dpi)
    return inside


def write(fit_files: Sequence[Path], cfg: dict, out_json: Path, out_png: Path, out_corner: Path | None = None,
          out_predictive: Path | None = None, cache_root=triaxial.CACHE_ROOT) -> dict:
    fits = [json.loads(Path(f).read_text()) for f in fit_files]
    doc, curves = build(fits, cfg, cache_root)
    Path(out_json).parent.mkdir(parents=True, exist_ok=True)
    plot(doc, curves, out_png)
    probs = doc["posterior"]["reading_probability"]
    if out_corner:
        corner(sorted(fits, key=lambda f: -probs[f["reading"]]), probs, cfit.table1_point(cfg), out_corner)
    if out_predictive:
        kept = next(f for f in fits if f["reading"] == doc["kept_reading"])
        doc["posterior"]["predictive_windows_inside_90"] = predictive(kept, curves["measured"], out_predictive)
    atomic_write_text(out_json, json.dumps(doc, indent=1, default=float))
    return doc

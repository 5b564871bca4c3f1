"""The evidence: report.json, report.md, curves.png and features.png."""
from __future__ import annotations

import json
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from burrow.liggghts import atomic_write_text  # noqa: E402

from . import features as F  # noqa: E402


def _jsonable(o):
    if isinstance(o, dict):
        return {str(k): _jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_jsonable(v) for v in o]
    if isinstance(o, (np.floating, float)):
        return None if not np.isfinite(o) else float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    return o


def _savefig(fig, path: Path):
    part = path.with_name(path.stem + ".part" + path.suffix)
    fig.savefig(part, dpi=110, bbox_inches="tight")
    plt.close(fig)
    os.replace(part, path)


def curves_figure(rep: dict, measured: pd.DataFrame, verify: pd.DataFrame, path: Path):
    named = rep["named_effect"]
    after = named if named != "none" else rep["best_candidate"]
    top = rep["grid_top_strain"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for col, (who, title) in enumerate([("baseline", "before: baseline (spheres + friction)"),
                                        (after, f"after: + {after}" + (" (not named)" if named == "none" else ""))]):
        ax_q, ax_v = axes[0, col], axes[1, col]
        sim = verify[verify["effect"] == who]
        if "seed" in sim and rep.get("design_seed") is not None:
            sim = sim[sim["seed"].astype(int) == int(rep["design_seed"])]   # the curves the fits saw
        for k, (name, m) in enumerate(measured.groupby("test", sort=False)):
            c = colors[k % len(colors)]
            s3 = rep["tests"][name]
            m = m[m["axial_strain"] <= top + 1e-9]
            ax_q.plot(100 * m["axial_strain"], m["deviator_kPa"], ".", ms=2.5, color=c,
                      label=f"measured {name} ({m['sigma3_kPa'].iloc[0]:.0f} kPa)")
            ax_v.plot(100 * m["axial_strain"], 100 * m["volumetric_strain"], ".", ms=2.5, color=c)
            s = sim[np.isclose(sim["sigma3_kPa"], s3)]
            s = s[s["axial_strain"] <= top + 1e-9]
            ax_q.plot(100 * s["axial_strain"], s["deviator_kPa"], "-", lw=1.8, color=c, label=f"DEM {s3:.0f} kPa")
            ax_v.plot(100 * s["axial_strain"], 100 * s["volumetric_strain"], "-", lw=1.8, color=c)
        ax_q.set_title(title, fontsize=10)
        ax_q.set_ylabel("deviator q (kPa)")
        ax_v.set_ylabel("volumetric strain (%), contraction +")
        ax_v.set_xlabel("axial strain (%)")
        ax_v.invert_yaxis()
        for a in (ax_q, ax_v):
            a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="lower right")
    judged = (f" (RMS on the packings {', '.join(map(str, rep['verify_seeds']))}; the seed {rep['design_seed']} "
              f"shown: {rep['gap_before_design_seed']:.3f} -> {rep['gap_after_design_seed']:.3f})"
              if rep.get("verify_seeds") else "")
    fig.suptitle(f"measured (dots) beside DEM (lines); gap {rep['gap_before']:.3f} -> {rep['gap_after']:.3f}"
                 + judged, fontsize=10)
    _savefig(fig, path)


def features_figure(rep: dict, path: Path):
    names = list(F.FEATURES) + ["curves (gap)"]
    before = [rep["feature_gaps_before"][f] for f in F.FEATURES] + [rep["gap_before"]]
    after = [rep["feature_gaps_after"][f] for f in F.FEATURES] + [rep["gap_after"]]
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(8.5, 4))
    ax.bar(x - 0.2, before, 0.4, label="before (baseline)", color="0.6")
    label = "after (+ " + rep["named_effect"] + ")" if rep["named_effect"] != "none" else "after (none named)"
    ax.bar(x + 0.2, after, 0.4, label=label, color="tab:blue")
    ax.axhline(rep["noise"]["floor"], color="tab:red", ls="--", lw=1, label="noise floor (curve gap)")
    ax.set_xticks(x, names, rotation=20)
    ax.set_ylabel("relative error (RMS over tests)")
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    _savefig(fig, path)


def markdown(rep: dict) -> str:
    L = []
    named = rep["named_effect"]
    L.append(f"# Missing-effect report: {Path(rep.get('measured', '')).name}\n")
    if rep.get("verdict_line"):
        L.append(f"**{rep['verdict_line']}**" + (f" (at {rep['particles']} grains, {rep.get('cell', 'walled')} cell)"
                                                 if rep.get("particles") else "") + "\n")
    L.append(f"**Named effect: `{named}`**" + (f" with {_fmt_params(rep['parameters'])}" if named != "none" else ""))
    L.append("")
    L.append(f"- gap before (baseline, DEM at its fitted E*): **{rep['gap_before']:.4f}**; "
             f"after: **{rep['gap_after']:.4f}** ({100 * rep['gap_reduction']:.0f} % smaller)"
             + (f"; RMS over the fresh packings (seeds {', '.join(map(str, rep['verify_seeds']))}) that no fit "
                f"saw; on the design seed {rep['design_seed']} (the curves shown) "
                f"{rep['gap_before_design_seed']:.4f} -> {rep['gap_after_design_seed']:.4f}"
                if rep.get("verify_seeds") else ""))
    nz = rep["noise"]
    L.append(f"- noise floor {nz['floor']:.4f} = sqrt(DEM seed-to-seed gap {nz['dem_seed_gap']:.4f}^2 + "
             f"measurement noise {nz['measurement']['gap']:.4f}^2)"
             + ("; the baseline's gap is within " + f"{rep['none_factor']} x the floor" if rep["gap_within_noise"] else ""))
    if nz.get("null_explained") is not None:
        by = nz.get("null_explained_by", {}).get(rep["best_candidate"], nz["null_explained"])
        L.append(f"- explained gap sqrt(before^2 - after^2) by DEM ({rep['best_candidate']}): "
                 f"{rep['explained_gap']:.4f}; on the noise seeds' own curves (nothing missing) it explains "
                 f"{', '.join(format(v, '.4f') for v in by)} (RMS {rep['null_explained_rms']:.4f}); `none` unless "
                 f"the data's exceeds {rep['none_factor']} x that RMS")
    if rep.get("state"):
        from .state import describe
        L.append(f"- packing state: {describe(rep['state'])}")
    design = rep.get("design") or {}
    for r in design.get("rounds", []):
        L.append(f"- adaptive design, round {r['round']}: added {', '.join(r['added'])} ({r['dem_runs']} DEM runs)")
    for c in design.get("corrections", []):
        L.append(f"- correction {c['correction']} of `{c['candidate']}`: DEM gap {c['dem_gap']:.4f} at "
                 f"{_fmt_params(c['parameters'])} (surrogate {c['surrogate_gap']:.4f})"
                 + ("; kept" if c.get("kept") else "")
                 + (f"; refitted to {_fmt_params(c['next_parameters'])}" if c.get("next_parameters") else ""))
    L.append(f"- verdict: {rep['verdict_note']}")
    L += _ranges_summary(rep)
    pn = nz.get("pair_null")
    if pn:
        L.append(f"- second effect where only `{pn['single']}` is present (its fit at the noise seeds' packings): "
                 f"`{pn['pair']}` explains {', '.join(format(v, '.4f') for v in pn['extra'])} beyond it "
                 f"(RMS {pn['extra_rms']:.4f}); a pair is named only beyond {rep['none_factor']} x that")
    if rep.get("pair_reasons"):
        L.append("- why no pair: " + "; ".join(rep["pair_reasons"]))
    if rep["none_reasons"]:
        L.append("- why `none`: " + "; ".join(rep["none_reasons"]))
    ru = rep.get("runner_up")
    if ru:
        L.append(f"- runner-up: `{ru['name']}`, {rep['criterion']} margin {ru['margin']:.1f}"
                 + (f", DEM gap {ru['gap_dem']:.4f}" if ru.get("gap_dem") is not None else ""))
    L.append(f"- criterion: {rep['criterion_note']}")
    L.append(f"- features fixed: {', '.join(rep['features_fixed']) or '-'}; remaining above "
             f"{rep['feature_tolerance']:.0%}: {', '.join(rep['features_remaining']) or '-'}")
    L.append("")
    L.append("## Ranking\n")
    L.append("Ranked by the BIC of the DEM runs where a candidate was run by DEM, then by the surrogate BIC.\n")
    L.append("| rank | candidate | params | gap (surrogate) | gap (DEM) | cv gap | BIC (surrogate) | ΔBIC vs baseline | BIC (DEM) | at design bound |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    b = rep["baseline"]
    for i, c in enumerate(rep["ranking"], 1):
        L.append(f"| {i} | `{c['name']}` | {_fmt_params(c['parameters'])} | {c['gap']:.4f} | "
                 f"{'' if c['gap_dem'] is None else format(c['gap_dem'], '.4f')} | "
                 f"{'' if c['cv_gap'] is None else format(c['cv_gap'], '.4f')} | {c['score']:.1f} | "
                 f"{c['delta_score_vs_baseline']:.1f} | "
                 f"{'' if c.get('score_dem') is None else format(c['score_dem'], '.1f')} | "
                 f"{('physical' if c.get('at_physical_bound') else 'yes') if c['at_bound'] else ''} |")
    L.append(f"| - | baseline | {_fmt_params(b['parameters'])} | {b['gap']:.4f} | {rep['gap_before']:.4f} | "
             f"{'' if b['cv_gap'] is None else format(b['cv_gap'], '.4f')} | {b['score']:.1f} | 0 | "
             f"{rep['baseline_score_dem']:.1f} | {'yes' if b['at_bound'] else ''} |")
    L.append("")
    L += consistent_section(rep)
    L += limits_section(rep)
    L += rungs_section(rep)
    by_seed = rep.get("gaps_by_seed") or {}
    if rep.get("verify_seeds") and by_seed:
        seeds = rep["verify_seeds"]
        L.append("## DEM gaps per packing\n")
        L.append(f"Every verified parameter set run again on packings that no fit saw; the verdict reads the "
                 f"RMS over them (the design seed {rep['design_seed']}'s gap, where the fits were made, beside it).\n")
        L.append("| parameter set | " + " | ".join(f"seed {s}" for s in seeds) + " | RMS | design seed |")
        L.append("|---|" + "---|" * (len(seeds) + 2))
        dseed = {"baseline": rep["gap_before_design_seed"], **{c["name"]: c.get("gap_dem_design_seed")
                                                               for c in rep["ranking"]}}
        for name, g in by_seed.items():
            vals = [g.get(s, g.get(str(s))) for s in seeds]
            rms = float(np.sqrt(np.mean(np.square([v for v in vals if v is not None])))) if any(
                v is not None for v in vals) else float("nan")
            d = dseed.get(name)
            L.append(f"| `{name}` | " + " | ".join("" if v is None else f"{v:.4f}" for v in vals)
                     + f" | {rms:.4f} | {'' if d is None else format(d, '.4f')} |")
        L.append("")
    L.append("## Features (relative error, RMS over tests)\n")
    L.append("| feature | before | after |")
    L.append("|---|---|---|")
    for f in F.FEATURES:
        L.append(f"| {f} | {rep['feature_gaps_before'][f]:.3f} | {rep['feature_gaps_after'][f]:.3f} |")
    L.append(f"| curves (gap) | {rep['gap_before']:.4f} | {rep['gap_after']:.4f} |")
    L.append("")
    L.append("![curves](curves.png)\n")
    L.append("![features](features.png)\n")
    spread = rep.get("sigma3_spread") or {}
    if spread:
        L.append("## Confining stress per test\n")
        L.append("The model runs each test at its median sigma3 (rounded as the report's `tests` give); the "
                 "measured spread is (max - min) / median.\n")
        L.append("| test | median (kPa) | min (kPa) | max (kPa) | spread | model (kPa) |")
        L.append("|---|---|---|---|---|---|")
        for name, s3 in spread.items():
            L.append(f"| {name} | {s3['median_kPa']:.2f} | {s3['min_kPa']:.2f} | {s3['max_kPa']:.2f} | "
                     f"{100 * s3['spread']:.2f} % | {rep['tests'].get(name, float('nan')):g} |")
        L.append("")
    L.append("## Feature values per test\n")
    L.append("| test | source | E50 (kPa) | q_peak (kPa) | eps_peak | dilatancy | q_residual (kPa) |")
    L.append("|---|---|---|---|---|---|---|")
    for src, key in (("measured", "features_measured"), ("before", "features_before"), ("after", "features_after")):
        for r in rep[key]:
            L.append(f"| {r['test']} | {src} | {r['E50']:.0f} | {r['q_peak']:.1f} | {r['eps_peak']:.4f} | "
                     f"{r['dilatancy']:.3f} | {r['q_residual']:.1f} |")
    return "\n".join(L) + "\n"


def format_range(r: dict) -> str:
    """A range of ranges.consistent_ranges as text: "<=" and "or more" where it reaches
    the design box's edge (open there)."""
    lo = ("<= " if r["open_low"] else "") + f"{r['low']:.4g}"
    hi = f"{r['high']:.4g}" + (" or more" if r["open_high"] else "")
    return f"{lo} to {hi}" + ("" if r["contiguous"] else " (not one interval)")


def _ranges_summary(rep: dict) -> list[str]:
    """One line: the named effect's allowed range, or, for `none`, what the data leave open."""
    cr = rep.get("consistent_ranges") or {}
    named = rep["named_effect"]
    if named in cr:
        c = cr[named]
        return [f"- the data allow (within the noise; surrogate): {c['parameter']} {format_range(c[c['parameter']])}, "
                f"E* {format_range(c['effective_modulus_Pa'])} Pa"]
    if named == "none":
        open_ = [f"{c['parameter']} {format_range(c[c['parameter']])}"
                 + ("" if c[c["parameter"]]["includes_off"] else " (not the baseline's value)")
                 for k, c in cr.items() if k != "baseline"]
        if open_:
            return ["- `none` leaves open (each effect alone, within the noise; surrogate): " + "; ".join(open_)]
    return []


def consistent_section(rep: dict) -> list[str]:
    """The table of what the data cannot exclude (ranges.consistent_ranges)."""
    cr = {k: v for k, v in (rep.get("consistent_ranges") or {}).items() if v}
    if not cr:
        return []
    L = ["## What the data cannot exclude\n",
         "Per single effect, the values of its parameter and of E* whose curves fit the data within the noise "
         "of that effect's best fit: gap^2 <= gap_min^2 + s^2, s = max(floor, gap_min) (a misfit larger than the "
         "noise widens the range). The floor is the baseline's, or the effect's own packing noise (its DEM runs on "
         "the fresh packings against the design seed's) where that is larger. Read through the surrogate over the "
         "design box: \"or more\" or \"<=\": the range reaches the box's edge, so the design does not bound it "
         "there. \"baseline value inside\": the data do not need the effect.\n",
         "| effect | parameter range | baseline value inside | E* range (Pa) | best gap (surrogate) | floor | limit |",
         "|---|---|---|---|---|---|---|"]
    for name, c in cr.items():
        par = c.get("parameter")
        own = "" if c.get("own_floor") is None else f" (own {c['own_floor']:.4f})"
        L.append(f"| `{name}` | {'' if par is None else par + ' ' + format_range(c[par])} | "
                 f"{'' if par is None else ('yes' if c[par]['includes_off'] else 'no')} | "
                 f"{format_range(c['effective_modulus_Pa'])} | {c['gap_min']:.4f} | {c['floor']:.4f}{own} | "
                 f"{c['gap_limit']:.4f} |")
    L.append("")
    return L


def limits_section(rep: dict) -> list[str]:
    """The detection limits (discrepancy.limits) and the candidates still in play."""
    lim = (rep.get("detection_limits") or {}).get("candidates") or {}
    if not lim:
        return []
    halve = rep.get("grains_to_halve_limit") or {}
    dl = rep["detection_limits"]
    L = ["## Detection limits\n",
         f"At {rep.get('particles')} grains ({rep.get('cell', 'walled')} cell), sigma3 "
         f"{', '.join(format(s, 'g') for s in dl['stresses'])} kPa: the smallest change of each candidate's "
         f"parameter whose signature (RMS difference of its mean curves from the baseline's, the channel that shows "
         f"it best) is {dl['snr_target']:g} x one packing's noise (baseline over {dl['baseline_packings']} packings). "
         "\"beyond\": the design's levels never reach it (the largest ratio reached in brackets). Grains to halve "
         "it: noise ~ N^-a, a measured in this cell (discrepancy/noise_vs_particles.csv).\n",
         "| candidate | baseline value | limit below | limit above | packings per level | exponent a | grains to halve |",
         "|---|---|---|---|---|---|---|"]

    def side(c, k):
        v = c.get(k)
        if v is None:
            return "-"
        if v["theta"] is None:
            return f"beyond {v['largest_level']:.4g} ({v['max_snr']:.2f} x)"
        return f"{v['theta']:.4g} ({v['change']:+.3g})"
    for name, c in lim.items():
        h = halve.get(name, {})
        a = h.get("exponent")
        L.append(f"| `{name}` | {c['parameter']} {c['theta_off']:.4g} | {side(c, 'below')} | {side(c, 'above')} | "
                 f"{', '.join(map(str, c['packings_per_level']))} | {'' if a is None else format(a, '.2f') + ' (' + h['channel'] + ')'} | "
                 f"{'' if h.get('particles') is None else h['particles']} |")
    L.append("")
    if rep.get("in_play"):
        L.append("Still in play (consistent beyond the limit): " + "; ".join(
            f"`{p['candidate']}` {p['parameter']} {p['range_text']}" for p in rep["in_play"]) + "\n")
    return L


def rungs_section(rep: dict) -> list[str]:
    """The escalation's rungs: each one's verdict and gaps."""
    rungs = rep.get("rungs") or []
    if not rungs:
        return []
    esc = rep.get("escalation") or {}
    L = ["## Escalation\n", f"Stopped: {esc.get('stopped', '')}; ladder {esc.get('ladder')}, budget "
         f"{esc.get('budget_min')} min, {esc.get('wall_s', 0.0) / 60:.1f} min in all.\n",
         "| particles | candidates | verdict | in play | gap before | best candidate: gap (DEM) | floor | wall (s) |",
         "|---|---|---|---|---|---|---|---|"]
    for r in rungs:
        L.append(f"| {r['particles']} | {', '.join(r['candidates'])} | {r['verdict']} | {', '.join(r['in_play']) or '-'} | "
                 f"{r['gap_before']:.4f} | {r['best_candidate']}: {r['best_candidate_gap_dem']:.4f} | {r['floor']:.4f} | "
                 f"{r['wall_s']:.0f} |")
    L.append("")
    return L


def _fmt_params(p: dict) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in p.items())


def write_report(rep: dict, measured: pd.DataFrame, verify: pd.DataFrame, out_dir) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    curves_figure(rep, measured, verify, out / "curves.png")
    features_figure(rep, out / "features.png")
    atomic_write_text(out / "report.md", markdown(rep))
    # report.json last: it is the rule's declared output
    atomic_write_text(out / "report.json", json.dumps(_jsonable(rep), indent=1) + "\n")

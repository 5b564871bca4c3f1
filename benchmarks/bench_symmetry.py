"""Validation of the cut domains (issue 30): full, half and quarter over several packings.

For every variant (``study.symmetry``) and packing (``sample.seed``) it prepares
the bed, meshes the penetrator and runs Set 1 (direct penetration) and Set 2
(burial by push, opening, uplift) with the study's own drivers, then compares the
ensemble means with the whole chamber's packing-to-packing spread:

* q_c averaged in 1-cm tip-depth windows, and the quadratic fit's coefficients;
* the foot force before and after the opening;
* F_exp at 12 % and 20 % diameter increment;
* F_s's stable uplift value;
* the cost per step (wall time per timestep of each stage).

One table is printed (and written as CSV, ``--out``), with each variant's speed-up
(the full domain's summed stage wall time / the variant's; the bed's is reported
apart, as it is 0 for a bed reused from an earlier run). A variant PASSES
where every ensemble mean lies within the full domain's spread (one standard
deviation of the mean over packings) or within 10 % of the full mean, whichever is
wider. The costs are reported, not tested.

``--static``: the static check instead (a bed at rest around a buried, unmoving
penetrator, burial.method remove): the lateral earth force on the shell (the sum of
the normal contact forces on it, F_exp at rest, x the factor) at the end of the
burial's settling, per variant and packing (tests/test_symmetry.py runs it on the
quick scale).

Run (the issue's validation, hours; pick a bed with ``--scale``/``--set``):

    python benchmarks/bench_symmetry.py --scale coarse --seeds 1 2 3 --out docs/paper/validation_symmetry.csv

The static check as measured on 2026-12-24 (quick scale, physical density):

    python benchmarks/bench_symmetry.py --static --modes full quarter --set "study.mass_scaling=1"

A tiny end-to-end check (minutes; not a validation):

    python benchmarks/bench_symmetry.py --seeds 1 2 --allow-short --root /tmp/bsym \\
        --set "sample.particles=800 penetration.duration_s=0.3 opening.duration_s=0.05 uplift.duration_s=0.05 study.max_inertial_number=10"
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

MODES = ("full", "half", "quarter")
CASE = "case1"
TOLERANCE = 0.10          # the pass rule's relative floor (10 %)
MIN_DEPTH_M = 0.05        # Set 1 over at least 5 cm


def load_cfg(scale: str, mode: str, seed: int, root: Path, extra: str = "") -> dict:
    import stage_checks  # noqa: F401  (every stage's checks)
    from burrow import config

    items = f"study.symmetry={mode} sample.seed={seed} " + extra
    return config.load(overrides={"scale": scale, "results_root": str(root), "set": items.strip()})


def _prepare(cfg: dict, d: Path, engine: str) -> tuple[Path, Path, float]:
    """Bed and meshes of one variant and packing in ``d``; the bed's wall time."""
    from meshes.build import build
    from sample.prepare import prepare

    t = time.time()
    sample = d / "sample"
    if not (sample / "sample_report.json").exists():
        prepare(cfg, sample, binary=engine, ranks=1, log_path=sample / "prepare.log")
    t_bed = time.time() - t
    meshes = d / "meshes"
    if not (meshes / "mesh_report.csv").exists():
        build(cfg, meshes, log=lambda m: None)
    return sample, meshes, t_bed


def _stage(cfg, stage, d, sample, meshes, engine) -> dict:
    """One stage's forces and cost: read when its folder holds them (forces.csv is written
    last, whole), else run (an interrupted run resumes from its restarts)."""
    from burrow.forces import read_forces
    from study import stages

    path = d / CASE / stage / "forces.csv"
    if not (path.exists() and (path.parent / "stage_report.json").exists()):
        cfg = dict(cfg, engine=dict(cfg["engine"], binary=engine))
        path = stages.run(cfg, stage, CASE, results=d, sample_dir=sample, mesh_dir=meshes)
    rep = json.loads((path.parent / "stage_report.json").read_text())
    steps = int(rep["steps"])
    return {"forces": read_forces(path), "wall_s": float(rep["wall_s_total"]), "steps": steps,
            "s_per_step": float(rep["wall_s_total"]) / max(steps, 1)}


def qc_windows(pen, width: float = 0.01) -> dict:
    """q_c averaged in tip-depth windows [k w, (k+1) w), k = 0, 1, ... (tip in the soil); the
    last window counts when the run covers 99 % of it (a 3-cm run whose tip stops 0.1 mm short of
    3 cm has three windows, as every packing of it should)."""
    d = pen["tip_depth_m"].to_numpy()
    q = pen["tip_resistance_kPa"].to_numpy()
    out = {}
    for k in range(int(math.floor(max(d.max(), 0.0) / width + 0.01))):
        sel = (d >= k * width) & (d < (k + 1) * width)
        if sel.any():
            out[f"qc_{k:02d}-{k + 1:02d}cm_kPa"] = float(q[sel].mean())
    return out


def study_metrics(cfg: dict, d: Path, engine: str, allow_short: bool) -> dict:
    """Every compared quantity of one variant and packing (Set 1 and Set 2)."""
    from postprocess import summary

    sample, meshes, t_bed = _prepare(cfg, d, engine)
    runs = {s: _stage(cfg, s, d, sample, meshes, engine) for s in ("penetration", "burial", "opening", "uplift")}
    pen = runs["penetration"]["forces"]
    depth = float(pen["tip_depth_m"].max())
    if depth < MIN_DEPTH_M and not allow_short:
        raise SystemExit(f"Set 1 reaches {depth:.3f} m, under the {MIN_DEPTH_M} m the validation needs "
                         f"(raise penetration.duration_s, or --allow-short for a smoke run)")
    pp = dict(cfg["postprocess"], expansion_marks_pct=[12, 20])
    q = {name: v for name, v, _ in summary.case_quantities(pen, runs["opening"]["forces"],
                                                          runs["uplift"]["forces"], pp)}
    m = qc_windows(pen)
    m.update({f"qc_fit_c{k}": q[f"qc_fit_c{k}"] for k in range(3)})
    for name in ("foot_force_before_opening", "foot_force_after_opening", "expansion_force_at_12pct",
                 "expansion_force_at_20pct", "shell_force_uplift_stable"):
        m[name] = q[name]
    for s, r in runs.items():
        m[f"cost_{s}_ms_per_step"] = 1e3 * r["s_per_step"]
    m["wall_stages_s"] = sum(r["wall_s"] for r in runs.values())
    m["wall_bed_s"] = t_bed
    m["particles"] = int(json.loads((sample / "sample_report.json").read_text())["particles"])
    return m


def static_metrics(cfg: dict, d: Path, engine: str, tip_depth_m: float) -> dict:
    """The lateral earth force on the shell of a buried, unmoving penetrator at rest."""
    cfg = dict(cfg, burial=dict(cfg["burial"], method="remove", tip_depth_m=tip_depth_m))
    sample, meshes, t_bed = _prepare(cfg, d, engine)
    r = _stage(cfg, "burial", d, sample, meshes, engine)
    f = r["forces"]
    n = max(1, len(f) // 10)  # the last tenth of the settling (at rest)
    return {"lateral_force_N": float(np.mean(f["expansion_force_N"].to_numpy()[-n:])),
            "shell_force_N": float(np.mean(f["shell_force_N"].to_numpy()[-n:])),
            "wall_burial_s": r["wall_s"], "cost_burial_ms_per_step": 1e3 * r["s_per_step"],
            "wall_bed_s": t_bed,
            "particles": int(json.loads((sample / "sample_report.json").read_text())["particles"])}


def ensemble(rows: list[dict]) -> dict[str, tuple[float, float, float, int]]:
    """{metric: (mean, sd over packings, sd of the mean, packings)} over the rows of one variant."""
    out = {}
    for k in rows[0]:
        v = np.array([r[k] for r in rows if k in r and np.isfinite(r[k])], dtype=float)
        if v.size:
            sd = float(v.std(ddof=1)) if v.size > 1 else float("nan")
            out[k] = (float(v.mean()), sd, sd / math.sqrt(v.size) if v.size > 1 else float("nan"), int(v.size))
    return out


def compare(results: dict[str, list[dict]], tested=lambda k: not (k.startswith("cost_") or k.startswith("wall_")
                                                                   or k == "particles"),
            reference: str = "full") -> list[dict]:
    """The table: one row per metric and variant, with the reference's (the full domain's)
    yardstick and the verdict."""
    ens = {m: ensemble(rows) for m, rows in results.items() if rows}
    full = ens[reference]
    table = []
    for mode, e in ens.items():
        for k, (mean, sd, sem, n) in e.items():
            f_mean, _, f_sem, _ = full.get(k, (float("nan"),) * 4)
            allowed = max(f_sem if np.isfinite(f_sem) else 0.0, TOLERANCE * abs(f_mean))
            if not tested(k) or mode == reference:
                ok = ""
            elif not np.isfinite(f_mean):
                ok = "n/a"   # the whole domain has no value to compare with (e.g. a deeper window)
            else:
                ok = "yes" if abs(mean - f_mean) <= allowed else "NO"
            table.append({"variant": mode, "metric": k, "mean": mean, "sd": sd, "sd_of_mean": sem, "packings": n,
                          "full_mean": f_mean, "allowed_difference": allowed if tested(k) else float("nan"),
                          "within": ok})
    for mode, e in ens.items():
        # the stages' wall time (a bed reused from an earlier run costs nothing here)
        wall = [k for k in e if k == "wall_stages_s" or k == "wall_burial_s"]
        total, total_full = sum(e[k][0] for k in wall), sum(full[k][0] for k in wall if k in full)
        table.append({"variant": mode, "metric": "speed_up", "mean": total_full / total if total > 0 else float("nan"),
                      "sd": float("nan"), "sd_of_mean": float("nan"), "packings": e[wall[0]][3] if wall else 0,
                      "full_mean": 1.0, "allowed_difference": float("nan"), "within": ""})
        if mode != reference:
            verdict = all(r["within"] != "NO" for r in table if r["variant"] == mode)
            table.append({"variant": mode, "metric": "PASS", "mean": float(verdict), "sd": float("nan"),
                          "sd_of_mean": float("nan"), "packings": e[wall[0]][3] if wall else 0,
                          "full_mean": float("nan"), "allowed_difference": float("nan"),
                          "within": "yes" if verdict else "NO"})
    return table


def print_table(table: list[dict]) -> None:
    print(f"{'variant':8s} {'metric':34s} {'mean':>12s} {'sd':>10s} {'sd_mean':>10s} {'n':>3s} "
          f"{'full mean':>12s} {'allowed':>10s} within")
    for r in table:
        print(f"{r['variant']:8s} {r['metric']:34s} {r['mean']:12.5g} {r['sd']:10.3g} {r['sd_of_mean']:10.3g} "
              f"{r['packings']:3d} {r['full_mean']:12.5g} {r['allowed_difference']:10.3g} {r['within']}")


def write_table(table: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(table[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(table)


def run(modes, seeds, scale, root: Path, extra: str, engine: str, static: bool, tip_depth_m: float,
        allow_short: bool, log=print) -> dict[str, list[dict]]:
    results: dict[str, list[dict]] = {m: [] for m in modes}
    for seed in seeds:
        for mode in modes:
            cfg = load_cfg(scale, mode, seed, root, extra)
            d = root / ("static" if static else "study") / mode / f"seed{seed}"
            t = time.time()
            m = (static_metrics(cfg, d, engine, tip_depth_m) if static
                 else study_metrics(cfg, d, engine, allow_short))
            results[mode].append(m)
            (d / "metrics.json").write_text(json.dumps(m, indent=1) + "\n")
            log(f"[bench_symmetry] {mode} seed {seed}: {m['particles']} grains, {time.time() - t:.0f} s")
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--set", default="", help="extra KEY.PATH=VALUE settings, space-separated (as set=)")
    ap.add_argument("--root", default="/tmp/bench_symmetry", help="results root of the runs (kept: a rerun reuses them)")
    ap.add_argument("--engine", default=str(REPO / "results" / "engine" / "liggghts"))
    ap.add_argument("--static", action="store_true", help="the static check instead of Sets 1 and 2")
    ap.add_argument("--tip-depth", type=float, default=0.08, help="--static: the buried tip's depth (m)")
    ap.add_argument("--allow-short", action="store_true", help="accept a Set 1 under 5 cm (smoke runs)")
    ap.add_argument("--out", default=None, help="the table as CSV")
    a = ap.parse_args(argv)
    if "full" not in a.modes:
        ap.error("--modes must include full (the yardstick)")
    if len(a.seeds) < 3:
        print(f"[bench_symmetry] WARNING: {len(a.seeds)} packings; the validation needs at least 3", file=sys.stderr)
    results = run(a.modes, a.seeds, a.scale, Path(a.root), a.set, a.engine, a.static, a.tip_depth, a.allow_short)
    table = compare(results)
    print_table(table)
    if a.out:
        write_table(table, Path(a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

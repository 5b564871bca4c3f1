"""Validation of a speed approximation against the model without it, over several packings.

Any approximation that is a setting (local refinement of the bed, the structured shell
mesh, a timestep fraction, density scaling, ...) is checked the same way: a
*reference* (the model without it) and one or more *variants*, each a set of
``KEY.PATH=VALUE`` settings over common ones, each run on the same packings
(``sample.seed``). Every run is the study's own pipeline code (the bed, the meshes,
Set 1 and, with ``--stages`` naming them, Set 2). Variants whose bed settings are the
same share the bed of each packing (a mesh variant reruns only the stages).

Compared, as in ``bench_symmetry.py`` (issue 30's rule): q_c averaged in 1-cm depth
windows, the quadratic fit's coefficients, and with Set 2 the foot force before and
after the opening, F_exp at 12 % and 20 % and F_s's stable uplift value. A variant
PASSES where every ensemble mean lies within the reference's packing-to-packing spread
(one standard deviation of the mean over packings) or within 10 % of the reference's
mean, whichever is wider. Costs (ms per step of each stage, the bed's loop) are
reported, not tested; the speed-up is the ratio of the summed stage wall times of
this one run.

Local refinement at the paper's grains (issue 31; about 2 h on one core):

    python benchmarks/bench_approximation.py --scale paper --root /work/val_refinement \\
        --common "sample.particles=13800 sample.chamber_diameter_m=0.15 sample.deposition_friction_deg=7 penetration.duration_s=0.3" \\
        --reference "uniform=sample.refinement_radius_m=null" \\
        --variant "refined=sample.refinement_radius_m=0.04 sample.coarse_factor=3" \\
        --variant "refined_structured=sample.refinement_radius_m=0.04 sample.coarse_factor=3 meshes.shell_mesh=structured" \\
        --seeds 1 2 3 --out docs/paper/validation_refinement_packings.csv

The root keeps every run: a rerun (after an interruption, or with another variant)
reuses what is done and resumes what is not.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "benchmarks"))

import bench_symmetry as bs  # noqa: E402  (the metrics and the pass rule of issue 30)

STAGES = ("penetration", "burial", "opening", "uplift")


def parse_variant(text: str) -> tuple[str, str]:
    """``NAME=KEY=VALUE KEY=VALUE ...`` -> (name, settings)."""
    name, sep, settings = text.partition("=")
    if not sep or not name.isidentifier():
        raise argparse.ArgumentTypeError(f"a variant is NAME=SETTINGS (NAME a word), got {text!r}")
    return name, settings.strip()


def load_cfg(scale: str, root: Path, seed: int, settings: str) -> dict:
    import stage_checks  # noqa: F401  (every stage's checks)
    from burrow import config

    return config.load(overrides={"scale": scale, "results_root": str(root),
                                  "set": f"sample.seed={seed} {settings}".strip()})


def bed_key(cfg: dict) -> str:
    """What a bed depends on (the rule prepare_sample's params), hashed: variants that
    agree on it share the bed of each packing."""
    keep = {k: cfg[k] for k in ("scale", "contact", "sample") if k in cfg}
    keep["symmetry"] = cfg.get("study", {}).get("symmetry", "full")
    if keep["symmetry"] == "full" or keep["sample"].get("deposition_friction_deg") is not None:
        # the mirror planes' measuring margin (added 24 Dec) shapes a bed only through the tuning:
        # a whole bed, or one at a fixed friction, keeps its earlier key
        keep["sample"] = {k: v for k, v in keep["sample"].items() if k != "core_plane_margin_d50"}
    return hashlib.sha1(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:12]


def metrics(cfg: dict, root: Path, name: str, seed: int, engine: str, stages: tuple[str, ...],
            depth_from: str = "surface") -> dict:
    """Every compared quantity and cost of one variant on one packing. ``depth_from``:
    ``surface``, q_c against the tip's depth below the bed's surface (the study's
    tip_depth_m, the surface by today's definition: :func:`surface_now`); ``contact``,
    against its travel from where it first touched a grain (displacement_m), the local
    surface at the axis."""
    from meshes.build import build
    from postprocess import summary
    from sample.prepare import prepare

    bed = root / "beds" / bed_key(cfg) / f"seed{seed}"
    report_path = bed / "sample_report.json"
    if not report_path.exists():
        prepare(cfg, bed, binary=engine, ranks=1, log_path=bed / "prepare.log")
    report = json.loads(report_path.read_text())
    d = root / name / f"seed{seed}"
    meshes = d / "meshes"
    if not (meshes / "mesh_report.csv").exists():
        build(cfg, meshes, log=lambda m: None)
    runs = {s: bs._stage(cfg, s, d, bed, meshes, engine) for s in stages}
    pen = runs["penetration"]["forces"]
    shift = surface_now(bed, report) - float(report["surface_z_m"])
    if depth_from == "contact":
        pen = pen.assign(tip_depth_m=pen["displacement_m"])
    elif shift:
        pen = pen.assign(tip_depth_m=pen["tip_depth_m"] + shift)
    pp = dict(cfg["postprocess"], expansion_marks_pct=[12, 20])
    q = {k: v for k, v, _ in summary.case_quantities(pen, runs.get("opening", {}).get("forces"),
                                                      runs.get("uplift", {}).get("forces"), pp)}
    m = bs.qc_windows(pen)
    m.update({f"qc_fit_c{k}": q[f"qc_fit_c{k}"] for k in range(3)})
    for k in ("foot_force_before_opening", "foot_force_after_opening", "expansion_force_at_12pct",
              "expansion_force_at_20pct", "shell_force_uplift_stable"):
        if k in q:
            m[k] = q[k]
    m["porosity_core"] = float(report["porosity_core"])
    m["surface_shift_mm"] = 1e3 * shift
    # the bed's state when Set 1 starts: a ringing bed is another bed (shown, not tested)
    m["bed_unbalanced_ratio"] = float(report["unbalanced_force_ratio"])
    m["bed_kinetic_energy_J"] = float(report["kinetic_energy_J"])
    m["bed_equilibrium_reached"] = int(bool(report["equilibrium_reached"]))
    m["bed_equilibrium_time_s"] = float(report["equilibrium_time_s"])
    for s, r in runs.items():
        m[f"cost_{s}_ms_per_step"] = 1e3 * r["s_per_step"]
    m["wall_stages_s"] = sum(r["wall_s"] for r in runs.values())
    m["cost_bed_loop_s"] = float(report["liggghts_loop_time_s"])
    m["particles"] = int(report["particles"])
    return m


def surface_now(bed: Path, report: dict) -> float:
    """The bed's surface by the current definition (sample.measure), re-measured from
    its bed.dump: a bed prepared before a change of the definition (24 Dec: a refined bed's
    surface became its fine zone's) is compared at today's depths. The runs are not redone:
    the tip's height is the same, only the depth's origin moves (tip_depth_m + the shift)."""
    from sample import measure

    if "surface_chamber_z_m" in report:   # measured by today's definition already
        return float(report["surface_z_m"])
    atoms, _ = measure.read_dump(bed / "bed.dump")
    m = float(report["core_margin_m"])
    d50 = float(report["d50_m"])
    por = measure.porosities(atoms, float(report["core_radius_m"]) + m, d50, m / d50,
                             float(report["chamber_radius_m"]), report.get("symmetry", "full"),
                             float(report.get("core_plane_margin_m", 0.5 * d50)) / d50)
    return float(por["surface_z_m"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--common", default="", help="settings of every variant, space-separated KEY.PATH=VALUE")
    ap.add_argument("--reference", type=parse_variant, required=True, help="NAME=SETTINGS: the model without it")
    ap.add_argument("--variant", type=parse_variant, action="append", required=True, help="NAME=SETTINGS")
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--stages", nargs="+", default=["penetration"], choices=STAGES,
                    help="penetration (Set 1) and, for Set 2, burial opening uplift")
    ap.add_argument("--root", required=True, help="results root of the runs (kept: a rerun reuses them)")
    ap.add_argument("--engine", default=str(REPO / "results" / "engine" / "liggghts"))
    ap.add_argument("--out", default=None, help="the table as CSV")
    ap.add_argument("--depth-from", choices=("surface", "contact"), default="surface",
                    help="q_c's depth: below the bed's mean surface, or from the tip's first contact")
    a = ap.parse_args(argv)
    if "penetration" not in a.stages:
        ap.error("--stages must include penetration (Set 1 hands on the bed)")
    stages = tuple(s for s in STAGES if s in a.stages)
    if len(a.seeds) < 3:
        print(f"[bench_approximation] WARNING: {len(a.seeds)} packings; a validation needs at least 3",
              file=sys.stderr)
    root = Path(a.root)
    ref_name = a.reference[0]
    variants = [a.reference] + a.variant
    results: dict[str, list[dict]] = {n: [] for n, _ in variants}
    for seed in a.seeds:
        for name, settings in variants:
            cfg = load_cfg(a.scale, root, seed, f"{a.common} {settings}")
            t = time.time()
            m = metrics(cfg, root, name, seed, a.engine, stages, a.depth_from)
            results[name].append(m)
            (root / name / f"seed{seed}" / "metrics.json").write_text(json.dumps(m, indent=1) + "\n")
            print(f"[bench_approximation] {name} seed {seed}: {m['particles']} grains, {time.time() - t:.0f} s",
                  flush=True)
    table = bs.compare(results, reference=ref_name,
                       tested=lambda k: not (k.startswith("cost_") or k.startswith("wall_")
                                             or k.startswith("bed_")
                                             or k in ("particles", "porosity_core", "surface_shift_mm")))
    bs.print_table(table)
    if a.out:
        bs.write_table(table, Path(a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

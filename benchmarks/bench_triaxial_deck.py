"""The triaxial deck against an earlier version of itself: speed, and what changes in the curves.

A rewrite of ``liggghts_inputs/in.triaxial.liggghts`` that keeps its physics
(the same servo, the same outputs) still parts the trajectories as any change
of the last digit does: a DEM is chaotic. So every case runs three ways from
the same specimen (``burrow.triaxial.run.run_into``, no cache):

* ``reference``: the deck at ``--reference`` (a git revision);
* ``chaos``: the same deck with the servo gain x (1 + 1e-12): nothing physical
  changes, the curves part: the floor against which the rewrite is read;
* ``current``: the deck in the working tree.

The table gives each run's wall time, the speed-up of ``current`` over
``reference`` (their ratio in this one run; the runs go ``--workers`` at a time in
the order reference, chaos, current of each case, so the two of a ratio need not
run side by side and a single case's ratio is noisy) and the RMS change of
q/sigma3 and of eps_v over the strain grid from the reference, for chaos and
for current. The rewrite keeps the physics when its change is of the chaos
floor's size.

    python benchmarks/bench_triaxial_deck.py --reference b09f272 --csv docs/discrepancy/bench_triaxial_deck.csv
"""
from __future__ import annotations

import argparse
import copy
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from burrow import REPO, liggghts
from burrow.triaxial import settings
from burrow.triaxial.run import run_into

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_refinement import write_rows  # noqa: E402

DECK = Path("liggghts_inputs/in.triaxial.liggghts")
#: the cases: (label, parameter changes from the calibration's, sigma3 kPa, seed)
CASES = [
    ("friction only", {"rolling_friction": 0.0}, 100.0, 1),
    ("friction only", {"rolling_friction": 0.0}, 300.0, 2),
    ("rolling 0.5", {"rolling_friction": 0.5}, 200.0, 1),
    ("rolling 0.5", {"rolling_friction": 0.5}, 200.0, 3),
]


def _git_show(rev: str, path: Path) -> str:
    return subprocess.run(["git", "show", f"{rev}:{path.as_posix()}"], cwd=REPO, check=True,
                          capture_output=True, text=True).stdout


def _reference_deck(rev: str, folder: Path) -> Path:
    """The deck at ``rev`` in ``folder``, with the shared blocks it includes at that revision."""
    path = folder / DECK.name
    path.write_text(_git_show(rev, DECK))
    for name in liggghts.INCLUDE_RE.findall(path.read_text()):
        (folder / name).write_text(_git_show(rev, DECK.parent / name))
    return path


def _curve_change(a, b) -> tuple[float, float]:
    """RMS change of q/sigma3 and of eps_v between two curves on the same strain grid."""
    qa = (a["deviator_kPa"] / a["sigma3_kPa"]).to_numpy()
    qb = (b["deviator_kPa"] / b["sigma3_kPa"]).to_numpy()
    dv = a["volumetric_strain"].to_numpy() - b["volumetric_strain"].to_numpy()
    return float(np.sqrt(np.mean((qa - qb) ** 2))), float(np.sqrt(np.mean(dv ** 2)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reference", required=True, help="git revision of the reference deck")
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--csv", default=None)
    args = ap.parse_args(argv)
    cfg = settings.load_cfg()
    preset = settings.resolve_preset(args.preset, cfg)
    chaos_preset = copy.deepcopy(preset)
    chaos_preset["servo_gain"] = float(preset["servo_gain"]) * (1 + 1e-12)
    exe = liggghts.engine_path(cfg["engine"]["binary"])
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_deck_") as tmp:
        tmp = Path(tmp)
        ref_deck = _reference_deck(args.reference, tmp)
        ways = {"reference": (ref_deck, preset), "chaos": (ref_deck, chaos_preset),
                "current": (REPO / DECK, preset)}
        jobs = []
        for n, (label, change, s3, seed) in enumerate(CASES):
            params = settings.normalise_params(change, cfg)  # the calibration's defaults otherwise
            for way, (deck, pre) in ways.items():
                jobs.append((n, way, params, s3, seed, deck, pre))

        def run(job):
            n, way, params, s3, seed, deck, pre = job
            (tmp / f"{n}_{way}").mkdir()
            meta = run_into(tmp / f"{n}_{way}", params, s3, pre, seed, exe, cfg, deck=deck)
            return n, way, meta["wall_time_s"], pd.read_csv(tmp / f"{n}_{way}" / "curve.csv")

        with ThreadPoolExecutor(max_workers=args.workers) as ex:
            out = list(ex.map(run, jobs))
    by = {(n, way): (wall, curve) for n, way, wall, curve in out}
    print(f"{'case':<16}{'sigma3':>7}{'seed':>5}{'ref s':>8}{'cur s':>8}{'speed-up':>9}"
          f"{'chaos dq':>10}{'cur dq':>8}{'chaos dev':>11}{'cur dev':>9}")
    for n, (label, change, s3, seed) in enumerate(CASES):
        ref_wall, ref = by[(n, "reference")]
        cur_wall, cur = by[(n, "current")]
        ch_wall, ch = by[(n, "chaos")]
        dq_ch, dv_ch = _curve_change(ref, ch)
        dq_cur, dv_cur = _curve_change(ref, cur)
        rows.append({"case": label, "sigma3_kPa": s3, "seed": seed, "reference_wall_s": round(ref_wall, 2),
                     "chaos_wall_s": round(ch_wall, 2), "current_wall_s": round(cur_wall, 2),
                     "speed_up": round(ref_wall / cur_wall, 3),
                     "chaos_rms_dq": round(dq_ch, 4), "current_rms_dq": round(dq_cur, 4),
                     "chaos_rms_dev": round(dv_ch, 5), "current_rms_dev": round(dv_cur, 5),
                     "reference_peak_q_over_sigma3": round(float((ref.deviator_kPa / ref.sigma3_kPa).max()), 3)})
        r = rows[-1]
        print(f"{label:<16}{s3:>7.0f}{seed:>5}{ref_wall:>8.1f}{cur_wall:>8.1f}{r['speed_up']:>9.2f}"
              f"{dq_ch:>10.4f}{dq_cur:>8.4f}{dv_ch:>11.5f}{dv_cur:>9.5f}")
    rms = lambda key: float(np.sqrt(np.mean([r[key] ** 2 for r in rows])))  # noqa: E731
    speed = sum(r["reference_wall_s"] for r in rows) / sum(r["current_wall_s"] for r in rows)
    print(f"all cases: speed-up {speed:.2f} (total wall time); RMS over cases: d(q/sigma3) chaos "
          f"{rms('chaos_rms_dq'):.4f}, current {rms('current_rms_dq'):.4f}; d(eps_v) chaos "
          f"{rms('chaos_rms_dev'):.5f}, current {rms('current_rms_dev'):.5f}")
    if args.csv:
        write_rows(args.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""timing.csv: what each stage of the study cost (issue 11), the bed included.

One row per (case, stage) and one for the bed: the wall time of the stage's
jobs (every attempt, resumed ones included), the LIGGGHTS loop time, timesteps,
particles, particle-steps, particle-steps per second of loop time and MPI ranks,
the loop time per grain and step (``us_per_grain_step``, µs, the meshes' cost
included) and each attempt's wall time (``attempt_wall_s``, ``;``-separated),
read from the stage's own LIGGGHTS logs and reports; then a ``total`` row. The
total wall time is the SUM over stages, i.e. the serial cost: stages that ran
side by side (two cases on two cores) took less elapsed time than that.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

from burrow import liggghts
from study.resume import attempt_wall_s

COLUMNS = ("case", "stage", "particles", "timesteps", "particle_steps", "loop_s", "wall_s", "attempts",
           "mpi_ranks", "particle_steps_per_s", "us_per_grain_step", "attempt_wall_s")


def _per_s(psteps: float, secs: float) -> float | None:
    return psteps / secs if secs > 0 else None


def _us_per_grain_step(row: dict) -> dict:
    """The row with its loop time per grain and step (µs): the engine's cost, meshes included."""
    rate = row["particle_steps_per_s"]
    return dict(row, us_per_grain_step=1e6 / rate if rate else None)


def stage_runs(rundir: str | Path) -> list[tuple[float, int, int, int]]:
    """(seconds, ranks, timesteps, atoms) of every run of a stage folder, over its
    attempts' logs (log.<part>.liggghts: stages.run keeps one per attempt, and
    log.liggghts is the last of them again); "run 0" set-ups are left out."""
    return [r for lg in sorted(Path(rundir).glob("log.*.liggghts")) for r in liggghts.loop_runs(lg) if r[2] > 0]


def stage_row(report_path: str | Path) -> dict:
    """The cost of one study stage from its stage_report.json and the logs beside it."""
    path = Path(report_path)
    rep = json.loads(path.read_text())
    runs = stage_runs(path.parent)
    secs = sum(r[0] for r in runs)
    steps = sum(r[2] for r in runs)
    psteps = float(sum(r[2] * r[3] for r in runs))
    attempts = rep.get("attempts", [])
    return _us_per_grain_step({
        "case": rep["case"], "stage": rep["stage"], "particles": max((r[3] for r in runs), default=0),
        "timesteps": steps, "particle_steps": psteps, "loop_s": secs, "wall_s": float(rep["wall_s_total"]),
        "attempts": len(attempts), "mpi_ranks": max((r[1] for r in runs), default=1),
        "particle_steps_per_s": _per_s(psteps, secs),
        # the wall time of each attempt (an interrupted run resumed), in order
        "attempt_wall_s": ";".join(f"{w:.1f}" for w in map(attempt_wall_s, attempts) if w is not None)})


def bed_row(sample_report_path: str | Path) -> dict:
    """The cost of the bed from sample_report.json."""
    rep = json.loads(Path(sample_report_path).read_text())
    return _us_per_grain_step({
        "case": "all", "stage": "sample", "particles": int(rep["particles"]),
        "timesteps": int(rep["timesteps_total"]), "particle_steps": float(rep["particle_steps"]),
        "loop_s": float(rep["liggghts_loop_time_s"]), "wall_s": float(rep["wall_time_s"]),
        "attempts": len(rep.get("deposition_trials", [])), "mpi_ranks": int(rep.get("mpi_ranks", 1)),
        "particle_steps_per_s": _per_s(float(rep["particle_steps"]), float(rep["liggghts_loop_time_s"])),
        "attempt_wall_s": ""})   # the bed's deposition trials are its attempts (one wall time for all)


def build(sample_report: str | Path, stage_reports: list[str | Path]) -> list[dict]:
    rows = [bed_row(sample_report)] + [stage_row(p) for p in stage_reports]
    total = {"case": "all", "stage": "total", "particles": "",
             "timesteps": sum(r["timesteps"] for r in rows),
             "particle_steps": sum(r["particle_steps"] for r in rows),
             "loop_s": sum(r["loop_s"] for r in rows), "wall_s": sum(r["wall_s"] for r in rows),
             "attempts": sum(r["attempts"] for r in rows), "mpi_ranks": "", "particle_steps_per_s": None,
             "attempt_wall_s": ""}
    total["particle_steps_per_s"] = _per_s(total["particle_steps"], total["loop_s"])
    return rows + [_us_per_grain_step(total)]


def write(rows: list[dict], path: str | Path) -> None:
    """timing.csv, written whole (.part, then renamed)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    tmp.replace(path)

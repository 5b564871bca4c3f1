"""The burrowing cycle's summary (cycle_summary.csv) and figure (issue 15).

cycle_summary.csv, one row per cycle:
- shell_advance_m, foot_advance_m: how far each body went down over the cycle
  (from the engine's logged positions, + down);
- shell_slip_mean_m / foot_slip_mean_m: slip of each anchor while it holds: the
  mean vertical displacement, relative to the held anchor, of the grains that
  touched it when the hold began (shell: while the foot probes; foot: while the
  shell is pulled down); + = the grains moved up past the anchor; NaN when no
  grain touched it (<body>_slip_grains = how many did);
- <phase>_peak_shell_N, <phase>_mean_shell_N, <phase>_peak_foot_N,
  <phase>_mean_foot_N: the vertical soil force on each body during each phase
  (peak = largest magnitude, with its sign);
- <phase>_work_J: work of that phase's actuators, the trapezoidal integral of
  the logged actuator power F.v over the phase's rows;
- work_J: the cycle's work (sum over its phases);
- direct_work_J: the work of direct penetration (Set 1, same bed) over the same
  advance: the mean total (foot + shell) resistance over the last `advance` of
  Set 1's depth (where the cycle starts: Set 1 ends at the burial depth) times
  the advance; cost_of_transport = work_J / direct_work_J;
- inertial numbers of the phases come from stage_report.json
  (inertial_<phase>).
"""
from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cycle.driver import PHASES  # noqa: E402
from cycle.forces import read_forces  # noqa: E402
from study.forces import read_csv as read_stage_forces  # noqa: E402

PHASE_COLOURS = {"shell_opens": "#d9ead3", "foot_probes": "#cfe2f3", "foot_dilates": "#fff2cc",
                 "shell_closes": "#f4cccc", "shell_pulled": "#d9d2e9", "foot_contracts": "#fce5cd"}


def trapezoid(y: np.ndarray, x: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x))) if len(x) > 1 else 0.0


def phase_work(f: dict, mask: np.ndarray) -> float:
    """Work of the actuators over one phase's rows: the integral of their power."""
    t = f["time_s"][mask]
    return trapezoid(f["shell_power_W"][mask] + f["foot_power_W"][mask], t)


def _peak(x: np.ndarray) -> float:
    return float(x[np.argmax(np.abs(x))]) if x.size else float("nan")


def direct_work(penetration_csv: str | Path | None, advance_m: float) -> float:
    """Work of direct penetration over `advance_m` at the end of Set 1 (NaN when
    there is no Set 1 or no advance)."""
    if penetration_csv is None or not Path(penetration_csv).exists() or advance_m <= 0:
        return float("nan")
    p = read_stage_forces(penetration_csv)
    z = p["displacement_m"]
    total = p["foot_force_N"] + p["shell_force_N"]
    window = z >= z[-1] - advance_m
    if window.sum() < 2:
        return float("nan")
    return float(np.mean(total[window]) * advance_m)


def summary_rows(forces_csv: str | Path, report: dict, penetration_csv: str | Path | None = None) -> list[dict]:
    f = read_forces(forces_csv)
    slips = {(ph["cycle"], ph["phase"]): ph.get("slip") for ph in report["phases"]}
    rows = []
    for k in sorted(set(int(c) for c in f["cycle"])):
        in_cycle = f["cycle"] == k
        first, last = np.argmax(in_cycle), len(in_cycle) - 1 - np.argmax(in_cycle[::-1])
        row = {"cycle": k,
               "shell_advance_m": float(f["shell_z_m"][first] - f["shell_z_m"][last]),
               "foot_advance_m": float(f["foot_z_m"][first] - f["foot_z_m"][last]),
               "shell_dr_end_m": float(f["shell_dr_m"][last]), "foot_dr_end_m": float(f["foot_dr_m"][last])}
        for body, phase in (("shell", "foot_probes"), ("foot", "shell_pulled")):
            s = slips.get((k, phase)) or {}
            row[f"{body}_slip_mean_m"] = s.get("slip_mean_m", float("nan"))
            row[f"{body}_slip_max_m"] = s.get("slip_max_m", float("nan"))
            row[f"{body}_slip_grains"] = s.get("grains", 0)
        work = 0.0
        for phase in PHASES:
            m = in_cycle & (f["phase"] == phase)
            for body in ("shell", "foot"):
                x = f[f"{body}_force_N"][m]
                row[f"{phase}_peak_{body}_N"] = _peak(x)
                row[f"{phase}_mean_{body}_N"] = float(x.mean()) if x.size else float("nan")
            w = phase_work(f, m) if m.any() else 0.0
            row[f"{phase}_work_J"] = w
            work += w
        row["work_J"] = work
        advance = row["shell_advance_m"]
        row["direct_work_J"] = direct_work(penetration_csv, advance)
        row["cost_of_transport"] = (work / row["direct_work_J"]
                                    if np.isfinite(row["direct_work_J"]) and row["direct_work_J"] != 0
                                    else float("nan"))
        for phase, i in report.get("inertial_number", {}).items():
            row[f"inertial_{phase}"] = i
        rows.append(row)
    return rows


def write_summary(forces_csv, report_json, out, penetration_csv=None) -> list[dict]:
    report = json.loads(Path(report_json).read_text())
    rows = summary_rows(forces_csv, report, penetration_csv)
    out = Path(out)
    tmp = out.with_name(out.name + ".part")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(tmp, out)
    return rows


def figure(forces_csv, out, *, title: str = "", dpi: int = 150) -> None:
    """Force and position of both bodies against time, phases shaded."""
    f = read_forces(forces_csv)
    t = f["time_s"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    # shade each phase once per cycle (rows of a phase are contiguous)
    bounds = np.flatnonzero((f["phase"][1:] != f["phase"][:-1]) | (f["cycle"][1:] != f["cycle"][:-1]))
    starts, ends = np.r_[0, bounds + 1], np.r_[bounds, len(t) - 1]
    seen = set()
    for a in axes:
        for s, e in zip(starts, ends):
            ph = f["phase"][s]
            a.axvspan(t[s], t[e], color=PHASE_COLOURS[ph], lw=0,
                      label=ph.replace("_", " ") if a is axes[0] and ph not in seen else None)
            if a is axes[0]:
                seen.add(ph)
    axes[0].plot(t, f["shell_force_N"], color="tab:blue", lw=1, label="shell")
    axes[0].plot(t, f["foot_force_N"], color="tab:red", lw=1, label="foot")
    axes[0].set_ylabel("vertical soil force (N)\n(+ up)")
    axes[0].legend(fontsize=7, ncol=4, loc="upper left")
    axes[1].plot(t, (f["shell_z_m"] - f["shell_z_m"][0]) * 1e3, color="tab:blue", label="shell")
    axes[1].plot(t, (f["foot_z_m"] - f["foot_z_m"][0]) * 1e3, color="tab:red", label="foot")
    axes[1].set_ylabel("z - z0 (mm)")
    axes[1].legend(fontsize=7)
    axes[2].plot(t, f["shell_dr_m"] * 1e3, color="tab:blue", label="shell")
    axes[2].plot(t, f["foot_dr_m"] * 1e3, color="tab:red", label="foot")
    axes[2].set_ylabel("radius increment (mm)")
    axes[2].set_xlabel("time since the cycle began (s)")
    axes[2].legend(fontsize=7)
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    out = Path(out)
    tmp = out.with_name(out.stem + ".part.png")
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    os.replace(tmp, out)

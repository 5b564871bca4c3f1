"""The shell-curvature sweep's table and figure (issue 16).

``sweep_summary.csv``: one row per shape, in the order of ``sweep.w2_mm``:

- the shape: ``shape`` (its name), ``w2_mm``, ``foot_half_angle_deg``, ``kind``
  (waisted / cylinder / spheroid), ``paper_case`` (the study case with exactly this
  shape: w2 = 25 -> case1, 29 -> case2), ``burial_method``;
- its geometry (exact, meshes/profile.py): ``curvature_1_per_m`` = d2r/dz2 of the
  profile at mid-length (< 0 fusiform, > 0 waisted), ``shell_volume_cm3``,
  ``lateral_area_cm2`` (the opening surface, without the end discs);
- the study's quantities, from the Set 2 forces with the study's own
  :func:`postprocess.summary.case_quantities`: ``expansion_force_at_12pct_N``,
  ``expansion_force_at_20pct_N``, ``foot_force_before_opening_N``,
  ``foot_force_after_opening_N``, ``shell_force_uplift_min_N``,
  ``shell_force_uplift_stable_N``, ``uplift_displacement_first_negative_mm``;
- ``expansion_work_J`` = the integral of F_exp over the radial opening dr (trapezoids
  over the opening's rows, dr = diameter increment x w3 / 2);
- ``anchor_efficiency_N_per_J`` = |shell_force_uplift_stable| / expansion_work;
- ``paper_<column>``: the paper's value (``postprocess.paper_values`` of the row's
  paper case), where it gives one, else empty.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from burrow.forces import read_forces
from burrow.liggghts import atomic_write_text
from meshes.profile import Penetrator

from .summary import case_quantities

# the study's quantities the sweep reports (postprocess.summary names) and their units
QUANTITIES = {
    "expansion_force_at_12pct": "N",
    "expansion_force_at_20pct": "N",
    "foot_force_before_opening": "N",
    "foot_force_after_opening": "N",
    "shell_force_uplift_min": "N",
    "shell_force_uplift_stable": "N",
    "uplift_displacement_first_negative": "mm",
}
MARKS_PCT = (12, 20)
COLUMNS = (["shape", "w2_mm", "foot_half_angle_deg", "kind", "paper_case", "burial_method",
            "curvature_1_per_m", "shell_volume_cm3", "lateral_area_cm2"]
           + [f"{q}_{u}" for q, u in QUANTITIES.items()]
           + ["expansion_work_J", "anchor_efficiency_N_per_J"])


def expansion_work(opening: pd.DataFrame, w3_m: float) -> float:
    """The integral of F_exp dr over the opening (J), dr the radial displacement of the shell."""
    order = np.argsort(opening["diameter_increment"].to_numpy(), kind="stable")
    dr = opening["diameter_increment"].to_numpy()[order] * 0.5 * w3_m
    f = opening["expansion_force_N"].to_numpy()[order]
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(dr)))


def shape_row(p: Penetrator, opening_csv: str | Path, uplift_csv: str | Path, settings: Mapping, *,
              paper_case: str | None = None, burial_method: str = "", half_angle_deg: float | None = None) -> dict:
    """One shape's row of the sweep table (without the paper columns)."""
    opening = read_forces(opening_csv, "opening")
    uplift = read_forces(uplift_csv, "uplift")
    marks = sorted(set(MARKS_PCT) | set(settings.get("expansion_marks_pct", [])))
    q = {name: v for name, v, _ in case_quantities(None, opening, uplift, dict(settings, expansion_marks_pct=marks))}
    work = expansion_work(opening, 2.0 * p.r_bottom)
    stable = q["shell_force_uplift_stable"]
    row = {
        "shape": p.name, "w2_mm": p.dims_mm()["w2_mm"],
        "foot_half_angle_deg": p.cone_half_angle_deg if half_angle_deg is None else half_angle_deg,
        "kind": p.shape, "paper_case": paper_case or "", "burial_method": burial_method,
        "curvature_1_per_m": float(p.shell_second_derivative(0.5 * p.ls)),
        "shell_volume_cm3": p.shell_volume() * 1e6,
        "lateral_area_cm2": p.shell_lateral_area() * 1e4,
    }
    row.update({f"{name}_{unit}": q[name] for name, unit in QUANTITIES.items()})
    row["expansion_work_J"] = work
    row["anchor_efficiency_N_per_J"] = abs(stable) / work if work > 0 else float("nan")
    return row


def paper_columns(rows: list[dict], paper_values: Mapping) -> pd.DataFrame:
    """The table with a ``paper_<column>`` beside every column the paper gives a value of."""
    table = pd.DataFrame(rows, columns=COLUMNS)
    for name, unit in QUANTITIES.items():
        vals = [(paper_values.get(r["paper_case"]) or {}).get(name) if r["paper_case"] else None for r in rows]
        if any(v is not None for v in vals):
            col = f"{name}_{unit}"
            table.insert(table.columns.get_loc(col) + 1, f"paper_{col}",
                         [float("nan") if v is None else float(v) for v in vals])
    return table


def build_table(cfg: Mapping, opening_csvs, uplift_csvs) -> pd.DataFrame:
    """The sweep table from the shapes' opening and uplift forces.csv, in the shapes' order.

    ``cfg`` needs the sections cases, sweep, burial, meshes, sample, postprocess."""
    from meshes import generate
    from sweep import shapes

    m = generate.settings(cfg["meshes"], cfg["sample"])
    pens = shapes.shapes(cfg["sweep"], m["tip_z_m"])
    opening_csvs, uplift_csvs = list(opening_csvs), list(uplift_csvs)
    if not len(opening_csvs) == len(uplift_csvs) == len(pens):
        raise ValueError(f"sweep table: {len(pens)} shapes but {len(opening_csvs)} opening and "
                         f"{len(uplift_csvs)} uplift force files")
    angles = cfg["sweep"].get("foot_half_angles_deg") or [None]
    half = {shapes.shape_name(w2, a): a for w2 in cfg["sweep"]["w2_mm"] for a in angles}
    method = shapes.burial_method(cfg)
    rows = [shape_row(p, o, u, cfg["postprocess"], paper_case=shapes.paper_case(cfg, p), burial_method=method,
                      half_angle_deg=half[name])
            for (name, p), o, u in zip(pens.items(), opening_csvs, uplift_csvs)]
    return paper_columns(rows, cfg["postprocess"].get("paper_values") or {})


def write_table(table: pd.DataFrame, out: str | Path) -> None:
    atomic_write_text(out, table.to_csv(index=False, float_format="%.6g", na_rep=""))


def read_table(path: str | Path) -> pd.DataFrame:
    table = pd.read_csv(path)
    table["paper_case"] = table["paper_case"].fillna("").astype(str)
    return table


# --------------------------------------------------------------------------- figure

PANELS = [
    ("curvature_1_per_m", "d$^2$r/dz$^2$ at mid-length (1/m)"),
    ("shell_volume_cm3", "shell volume (cm$^3$)"),
    ("lateral_area_cm2", "lateral area (cm$^2$)"),
    (("expansion_force_at_12pct_N", "expansion_force_at_20pct_N"), "F$_{exp}$ (N) at 12 % / 20 %"),
    (("foot_force_before_opening_N", "foot_force_after_opening_N"), "foot force (N) before / after opening"),
    (("shell_force_uplift_min_N", "shell_force_uplift_stable_N"), "uplift F$_s$ (N): minimum / stable"),
    ("uplift_displacement_first_negative_mm", "uplift where F$_s$ < 0 (mm)"),
    ("expansion_work_J", "expansion work $\\int$F$_{exp}$ dr (J)"),
    ("anchor_efficiency_N_per_J", "anchor efficiency |F$_s$| / work (N/J)"),
]

# legend names of the panels with two curves
LEGEND = {"expansion_force_at_12pct_N": "at 12 %", "expansion_force_at_20pct_N": "at 20 %",
          "foot_force_before_opening_N": "before opening", "foot_force_after_opening_N": "after opening",
          "shell_force_uplift_min_N": "minimum", "shell_force_uplift_stable_N": "stable"}


def figure(table: pd.DataFrame, out, labels: Mapping[str, str] | None = None, dpi: int = 150,
           title: str = "") -> None:
    """The sweep's quantities against w2, the paper's cases marked, the paper's values beside ours."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = labels or {}
    ncol = 3
    nrow = math.ceil(len(PANELS) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False, sharex=True)
    groups = table.groupby("foot_half_angle_deg", sort=True)
    paper = table[table["paper_case"].astype(str) != ""]
    for ax, (cols, ylabel) in zip(axes.ravel(), PANELS):
        cols = (cols,) if isinstance(cols, str) else cols
        for k, col in enumerate(cols):
            for angle, g in groups:
                g = g.sort_values("w2_mm")
                parts = [LEGEND.get(col, col)] if len(cols) > 1 else []
                if groups.ngroups > 1:
                    parts.append(f"foot {2 * angle:.3g} deg")
                ax.plot(g["w2_mm"], g[col], marker="os"[k], ls="-" if k == 0 else "--", color=f"C{k}",
                        label=", ".join(parts) or None, ms=5)
            pcol = f"paper_{col}"
            if pcol in table:
                ax.plot(paper["w2_mm"] + 0.35, paper[pcol], ls="none", marker="*", ms=11, color=f"C{k}",
                        mec="k", label=f"paper, {LEGEND.get(col, col)}")
        for _, r in paper.iterrows():
            ax.axvline(r["w2_mm"], color="0.6", lw=0.8, ls=":")
        ax.axhline(0, color="0.8", lw=0.6)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.tick_params(labelsize=8)
        if len(cols) > 1 or any(f"paper_{c}" in table for c in cols):
            ax.legend(fontsize=6)
    for ax in axes.ravel()[len(PANELS):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("mid-length diameter w2 (mm)", fontsize=8)
    # the paper's cases named on the first panel
    ax0 = axes[0, 0]
    for _, r in paper.iterrows():
        ax0.annotate(labels.get(r["paper_case"], r["paper_case"]), (r["w2_mm"], 1.0), xycoords=("data", "axes fraction"),
                     rotation=90, va="top", ha="right", fontsize=7, color="0.35")
    fig.suptitle(title or "Shell-curvature sweep (dotted lines: the paper's cases; stars: the paper's values)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=dpi, format="png", metadata={"Software": None})
    plt.close(fig)

"""The study's numbers, one row per (case, quantity), beside the paper's where it gives one.

Quantities (per case; the stage each comes from in brackets):

- ``tip_resistance_end_penetration`` (penetration): q_c averaged over the last
  ``stage_window_fraction`` of the stage time, kPa;
- ``foot_force_end_penetration`` (penetration): the same window, N;
- ``penetration_depth_end`` (penetration): tip depth at the end, mm;
- ``qc_fit_c0`` .. ``qc_fit_c<order>`` and ``qc_fit_r2`` (penetration): least-squares
  polynomial q_c(depth) = sum c_k depth^k (depth in m, q_c in kPa) over the rows with
  the tip below the surface;
- ``shell_force_mean_penetration`` (penetration): mean F_s over the stage, N;
- ``expansion_force_at_<p>pct`` (opening): F_exp interpolated at a diameter increment
  of p % (``expansion_marks_pct``), N (empty when the opening did not reach it);
- ``expansion_force_at_max_increment``, ``max_diameter_increment`` (opening);
- ``foot_force_before_opening`` / ``foot_force_after_opening`` (opening): foot force
  averaged over the first / last ``stage_window_fraction`` of the opening, N;
- ``shell_force_uplift_min`` (uplift): the most negative F_s, N;
- ``shell_force_uplift_stable`` (uplift): mean F_s over the last
  ``stable_window_fraction`` of the uplift displacement, N;
- ``uplift_displacement_first_negative`` (uplift): uplift displacement where F_s
  first turns negative, mm (empty if it never does);
- ``inertial_number_<stage>`` (penetration, opening, uplift; from the stage's
  ``stage_report.json``): I at the tip with the geostatic stress at the deepest
  tip depth (``burrow/inertial.py``), as checked before the run;
- ``inertial_number_tip_qc`` (penetration): I with the pressure the grains at
  the cone really carried, the measured q_c at the end of Set 1.

The paper's values come from the configuration (``postprocess.paper_values``),
never from here.

Column ``held`` (``postprocess/trends.py``): ``yes`` / ``no`` where a row's paper
value has a criterion (foot force before opening within ``trends.foot_force_within``
of the paper's, after opening below ``trends.relieved_below`` of the case's own
before, q_c fit R^2 at least ``trends.r2_at_least``), empty otherwise. After each
case's quantities come its ``trend_*`` rows, and at the end the two-case ones
(case ``both``, only with both ``case1`` and ``case2``): the findings of SPEC.md
section 7, each with the statistic its verdict is drawn from as the value.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from burrow.forces import read_forces
from burrow.liggghts import atomic_write_text

from . import layout
from . import trends as tr
from .fit import polyfit_r2

COLUMNS = ["case", "quantity", "value", "unit", "paper_value", "held"]


def _window(df: pd.DataFrame, frac: float, where: str) -> pd.DataFrame:
    """Rows in the first (where='start') or last (where='end') fraction of the stage time (>= 1 row)."""
    t = df["time_s"].to_numpy()
    span = t[-1] - t[0]
    if where == "start":
        sel = df[t <= t[0] + frac * span]
    else:
        sel = df[t >= t[-1] - frac * span]
    return sel if len(sel) else (df.iloc[:1] if where == "start" else df.iloc[-1:])


def qc_fit(pen: pd.DataFrame, order: int):
    """The polynomial fit of q_c against tip depth, over the rows with the tip in the soil."""
    inside = pen[pen["tip_depth_m"] > 0]
    if len(inside) < order + 1:
        inside = pen
    return polyfit_r2(inside["tip_depth_m"].to_numpy(), inside["tip_resistance_kPa"].to_numpy(), order)


def first_negative(displacement: np.ndarray, force: np.ndarray) -> float:
    """Displacement where ``force`` first crosses below zero (linear interpolation); NaN if never."""
    neg = np.flatnonzero(force < 0)
    if neg.size == 0:
        return float("nan")
    k = int(neg[0])
    if k == 0:
        return float(displacement[0])
    f0, f1 = force[k - 1], force[k]
    d0, d1 = displacement[k - 1], displacement[k]
    return float(d0 + (d1 - d0) * f0 / (f0 - f1))


def case_quantities(pen: pd.DataFrame | None, opening: pd.DataFrame | None, uplift: pd.DataFrame | None,
                    settings: Mapping) -> list[tuple[str, float, str]]:
    """(quantity, value, unit) rows of one case from its three stages' forces."""
    win = settings["stage_window_fraction"]
    rows: list[tuple[str, float, str]] = []
    if pen is not None:
        end = _window(pen, win, "end")
        rows += [
            ("tip_resistance_end_penetration", end["tip_resistance_kPa"].mean(), "kPa"),
            ("foot_force_end_penetration", end["foot_force_N"].mean(), "N"),
            ("penetration_depth_end", pen["tip_depth_m"].iloc[-1] * 1e3, "mm"),
        ]
        fit = qc_fit(pen, settings["poly_order"])
        for k, c in enumerate(fit.coeffs):
            rows.append((f"qc_fit_c{k}", float(c), "kPa" if k == 0 else ("kPa/m" if k == 1 else f"kPa/m^{k}")))
        rows.append(("qc_fit_r2", fit.r2, "-"))
        rows.append(("shell_force_mean_penetration", pen["shell_force_N"].mean(), "N"))
    if opening is not None:
        inc = opening["diameter_increment"].to_numpy()
        fexp = opening["expansion_force_N"].to_numpy()
        # the increment grows monotonically in the deck; sort guards against repeated rows
        order = np.argsort(inc, kind="stable")
        for p in settings["expansion_marks_pct"]:
            target = p / 100.0
            val = float(np.interp(target, inc[order], fexp[order])) if inc.max() >= target else float("nan")
            rows.append((f"expansion_force_at_{p:g}pct", val, "N"))
        kmax = int(np.argmax(inc))
        rows += [
            ("expansion_force_at_max_increment", float(fexp[kmax]), "N"),
            ("max_diameter_increment", float(inc[kmax]) * 100.0, "%"),
            ("foot_force_before_opening", _window(opening, win, "start")["foot_force_N"].mean(), "N"),
            ("foot_force_after_opening", _window(opening, win, "end")["foot_force_N"].mean(), "N"),
        ]
    if uplift is not None:
        d = uplift["displacement_m"].to_numpy()
        fs = uplift["shell_force_N"].to_numpy()
        stable = uplift[d >= d.min() + (1.0 - settings["stable_window_fraction"]) * (d.max() - d.min())]
        rows += [
            ("shell_force_uplift_min", float(fs.min()), "N"),
            ("shell_force_uplift_stable", float(stable["shell_force_N"].mean()), "N"),
            ("uplift_displacement_first_negative", first_negative(d, fs) * 1e3, "mm"),
        ]
    return [(q, float(v), u) for q, v, u in rows]


def inertial_quantities(reports: Mapping[str, Mapping], qc_end_kPa: float | None) -> list[tuple[str, float, str]]:
    """The stages' inertial numbers (from their reports) and I at the measured q_c."""
    from burrow import inertial

    rows = []
    for stage in layout.STAGES:
        rep = reports.get(stage) or {}
        if rep.get("inertial_number") is not None:
            rows.append((f"inertial_number_{stage}", float(rep["inertial_number"]), "-"))
    pen = reports.get("penetration") or {}
    needed = ("variables", "w3_m", "density_kg_m3", "d50_m")
    if qc_end_kPa is not None and all(k in pen for k in needed):
        v = float(pen["variables"]["v_p"])
        i = inertial.inertial_number(inertial.shear_rate("penetration", v, float(pen["w3_m"])),
                                     float(pen["d50_m"]), float(pen["density_kg_m3"]), 1e3 * qc_end_kPa)
        rows.append(("inertial_number_tip_qc", i, "-"))
    return rows


def _read_reports(paths: Mapping[str, str | Path] | None) -> dict:
    import json

    return {s: json.loads(Path(p).read_text()) for s, p in (paths or {}).items()}


def build_summary(forces_paths: Mapping[str, Mapping[str, str | Path]], settings: Mapping,
                  report_paths: Mapping[str, Mapping[str, str | Path]] | None = None) -> pd.DataFrame:
    """``forces_paths[case][stage]`` -> the summary table (columns COLUMNS).

    A stage missing from a case's mapping is skipped; ``settings`` is the
    ``postprocess`` configuration section; ``report_paths[case][stage]`` (the
    stages' ``stage_report.json``, optional) add the inertial numbers.
    """
    paper = settings.get("paper_values", {}) or {}
    tol = settings["trends"]
    rows = []
    known: set[str] = set()
    values: dict[str, dict[str, float]] = {}
    for case, stages in forces_paths.items():
        dfs = {s: (read_forces(stages[s], s) if s in stages else None) for s in layout.STAGES}
        try:
            q = case_quantities(dfs["penetration"], dfs["opening"], dfs["uplift"], settings)
        except ValueError as err:
            raise ValueError(f"summary of {case} ({', '.join(str(p) for p in stages.values())}): {err}") from err
        if report_paths and case in report_paths:
            qc_end = next((v for n, v, _ in q if n == "tip_resistance_end_penetration"), None)
            q += inertial_quantities(_read_reports(report_paths[case]), qc_end)
        known |= {name for name, _, _ in q}
        ref = paper.get(case, {}) or {}
        v = values[case] = {name: value for name, value, _ in q}
        for name, value, unit in q:
            pv = float("nan") if ref.get(name) is None else float(ref[name])
            rows.append((case, name, value, unit, pv, tr.quantity_verdict(name, value, pv, v, tol)))
        rows += tr.case_trends(case, v, _steep_share(dfs["uplift"], v, settings), tol)
    # a paper value under a name no quantity has would silently never be compared
    for case, ref in paper.items():
        if case in forces_paths:
            unknown = sorted(set(ref or {}) - known)
            if unknown:
                raise ValueError(f"postprocess.paper_values.{case}: unknown quantity name(s) {', '.join(unknown)} "
                                 f"(allowed: {', '.join(sorted(known))})")
    rows += tr.pair_trends(values, settings)
    return pd.DataFrame(rows, columns=COLUMNS)


def _steep_share(uplift: pd.DataFrame | None, v: Mapping[str, float], settings: Mapping) -> float | None:
    """Share of the uplift's F_s drop reached at ``trends.steep_span_mm`` (None without an uplift)."""
    if uplift is None:
        return None
    start = _window(uplift, settings["stage_window_fraction"], "start")["shell_force_N"].mean()
    return tr.drop_share(uplift["displacement_m"].to_numpy(), uplift["shell_force_N"].to_numpy(), float(start),
                         v["shell_force_uplift_stable"], settings["trends"]["steep_span_mm"] / 1e3)


def write_summary(table: pd.DataFrame, out: str | Path) -> None:
    atomic_write_text(out, table.to_csv(index=False, float_format="%.6g", na_rep=""))


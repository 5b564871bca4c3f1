"""The paper's findings (SPEC.md section 7) decided on the study's numbers: the ``held`` column of summary.csv.

``held`` is ``yes`` or ``no`` wherever the criterion can be decided, and left empty
where it cannot: an input is NaN (e.g. the uplift never turned F_s negative, the
opening never reached a mark), or the row has no criterion. Every tolerance is a
setting (``postprocess.trends``); the paper's numbers come from
``postprocess.paper_values``, never from here.

Verdicts on ordinary rows (only where ``paper_values`` gives the row a paper value):

- ``foot_force_before_opening``: ``|value - paper| <= foot_force_within * |paper|``;
- ``foot_force_after_opening``: ``value < relieved_below *`` the case's own
  ``foot_force_before_opening`` (the paper's 0.6 / 0.2 N after 36 / 37 N: "opening
  relieves the stress around the foot"; the criterion is the relief, not the number);
- ``qc_fit_r2``: ``value >= r2_at_least`` (the paper: R^2 "about 0.95");
- any other quantity given a paper value: empty (no criterion stated).

Trend rows (quantity ``trend_*``; value = the statistic the verdict is drawn from).
Per case (``case`` = the case's name):

- ``trend_qc_grows_with_depth``: the fitted q_c's mean slope over the penetrated
  depth, ``(q_fit(d_end) - q_fit(0)) / d_end`` in kPa/m (Set 1 starts with the tip
  at the surface; d_end = ``penetration_depth_end``); yes when > 0. The fit is a
  least-squares one over every row with the tip in the soil, so one noisy row at
  either end cannot flip it, as it could a late-against-early point comparison.
- ``trend_uplift_steep_drop``: the share of F_s's drop, from its start (the mean over
  the first ``stage_window_fraction`` of the uplift) to the stable value
  (``shell_force_uplift_stable``), that has happened at ``steep_span_mm`` of uplift
  (F_s interpolated there): ``(F_start - F(span)) / (F_start - F_stable)``; yes when
  >= ``steep_share`` and F_stable < 0 (a stable anchor). No drop at all
  (F_start <= F_stable) is a share of 0: no. An uplift shorter than the span: empty.

Two-case rows (``case`` = ``both``): the paper compares the configuration's
``case1`` (cylinder) with ``case2`` (fusiform); when either is not in the summary
(e.g. another set of shapes) these rows are not written. The relative difference
of two values a, b is ``|a - b| / ((|a| + |b|) / 2)`` (NaN when both are 0).

- ``trend_cylinder_lower_tip_resistance``: ``tip_resistance_end_penetration`` of
  case2 minus case1, kPa; yes when > 0.
- ``trend_shell_force_similar_penetration``: the relative difference of
  ``shell_force_mean_penetration``; yes when <= ``similar_within``.
- ``trend_expansion_force_comparable``: the largest relative difference of F_exp
  over the marks of ``expansion_marks_pct`` up to ``comparable_up_to_pct`` (which
  must be one of them); yes when <= ``similar_within``.
- ``trend_expansion_force_case2_higher_beyond``: F_exp of case2 minus case1 at the
  largest mark above ``comparable_up_to_pct`` that both reached, else at the largest
  increment (``expansion_force_at_max_increment``) when both exceeded
  ``comparable_up_to_pct``, N; yes when > 0.
- ``trend_fusiform_anchors_sooner``: ``uplift_displacement_first_negative`` of case2
  minus case1, mm; yes when < 0.
- ``trend_fusiform_anchors_weaker``: the anchor of case2 minus that of case1, the
  anchor being ``max(0, -shell_force_uplift_stable)``, N; yes when < 0.

Not decided here: the fields finding (strong chains around the opened shell, weak
ones and particles moving up below the cone) is in Figures 6 and 7, not in any
summary number.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

PAIR = ("case1", "case2")  # the paper's comparison: cylinder, fusiform (config cases)
BOTH = "both"
EMPTY = ""


def verdict(ok: bool | None) -> str:
    """'yes' / 'no', or empty for an undecidable (None) criterion."""
    return EMPTY if ok is None else ("yes" if ok else "no")


def _finite(*xs) -> bool:
    return all(x is not None and math.isfinite(float(x)) for x in xs)


def relative_difference(a: float, b: float) -> float:
    """|a - b| over the mean of |a| and |b|; NaN when either is NaN or both are 0."""
    if not _finite(a, b) or a == 0 and b == 0:
        return float("nan")
    return abs(a - b) / ((abs(a) + abs(b)) / 2.0)


def drop_share(displacement: np.ndarray, force: np.ndarray, f_start: float, f_stable: float,
               span_m: float) -> float:
    """Share of the drop f_start -> f_stable reached at ``span_m`` of displacement (NaN if not reached).

    No drop (f_start <= f_stable) is a share of 0: nothing of a drop happened.
    """
    d = np.asarray(displacement, dtype=float)
    f = np.asarray(force, dtype=float)
    at = d[0] + span_m
    if not _finite(f_start, f_stable) or d.size == 0 or d.max() < at:
        return float("nan")
    order = np.argsort(d, kind="stable")
    f_span = float(np.interp(at, d[order], f[order]))
    drop = f_start - f_stable
    return (f_start - f_span) / drop if drop > 0 else 0.0


def quantity_verdict(name: str, value: float, paper_value: float, case_values: Mapping[str, float],
                     tol: Mapping) -> str:
    """``held`` of an ordinary row (empty without a paper value or a criterion)."""
    if not _finite(paper_value):
        return EMPTY
    if name == "foot_force_before_opening":
        return verdict(abs(value - paper_value) <= tol["foot_force_within"] * abs(paper_value)
                       if _finite(value) else None)
    if name == "foot_force_after_opening":
        before = case_values.get("foot_force_before_opening", float("nan"))
        return verdict(value < tol["relieved_below"] * before if _finite(value, before) else None)
    if name == "qc_fit_r2":
        return verdict(value >= tol["r2_at_least"] if _finite(value) else None)
    return EMPTY


def _row(case, name, value, unit, ok):
    value = float(value) if value is not None else float("nan")
    return (case, name, value, unit, float("nan"), verdict(ok if math.isfinite(value) else None))


def case_trends(case: str, v: Mapping[str, float], steep: float | None, tol: Mapping) -> list[tuple]:
    """The per-case trend rows of one case (its quantities ``v``; ``steep``: the drop share)."""
    rows = []
    coeffs = []
    while f"qc_fit_c{len(coeffs)}" in v:
        coeffs.append(v[f"qc_fit_c{len(coeffs)}"])
    if coeffs and "penetration_depth_end" in v:
        d = v["penetration_depth_end"] / 1e3
        slope = sum(c * d ** (k - 1) for k, c in enumerate(coeffs) if k > 0) if d > 0 else float("nan")
        rows.append(_row(case, "trend_qc_grows_with_depth", slope, "kPa/m", slope > 0))
    if steep is not None and "shell_force_uplift_stable" in v:
        stable = v["shell_force_uplift_stable"]
        ok = None if not _finite(stable) or math.isnan(steep) else bool(steep >= tol["steep_share"] and stable < 0)
        rows.append((case, "trend_uplift_steep_drop", float(steep), "-", float("nan"), verdict(ok)))
    return rows


def pair_trends(values: Mapping[str, Mapping[str, float]], settings: Mapping) -> list[tuple]:
    """The two-case trend rows (none unless both cases of PAIR are in ``values``)."""
    if not all(c in values for c in PAIR):
        return []
    tol = settings["trends"]
    a, b = (values[c] for c in PAIR)
    nan = float("nan")
    g = lambda q: (a.get(q, nan), b.get(q, nan))  # noqa: E731
    rows = []
    qa, qb = g("tip_resistance_end_penetration")
    rows.append(_row(BOTH, "trend_cylinder_lower_tip_resistance", qb - qa, "kPa", qb - qa > 0))
    rd = relative_difference(*g("shell_force_mean_penetration"))
    rows.append(_row(BOTH, "trend_shell_force_similar_penetration", rd, "-", rd <= tol["similar_within"]))

    marks = [float(p) for p in settings["expansion_marks_pct"]]
    comp = float(tol["comparable_up_to_pct"])
    if comp not in marks:
        raise ValueError(f"postprocess.trends.comparable_up_to_pct {comp:g} is not one of "
                         f"postprocess.expansion_marks_pct ({', '.join(f'{p:g}' for p in marks)})")
    diffs = [relative_difference(*g(f"expansion_force_at_{p:g}pct")) for p in marks if p <= comp]
    worst = max(diffs) if all(map(math.isfinite, diffs)) else nan
    rows.append(_row(BOTH, "trend_expansion_force_comparable", worst, "-", worst <= tol["similar_within"]))
    beyond = nan
    for p in sorted((p for p in marks if p > comp), reverse=True):
        fa, fb = g(f"expansion_force_at_{p:g}pct")
        if _finite(fa, fb):
            beyond = fb - fa
            break
    else:
        ia, ib = g("max_diameter_increment")
        if _finite(ia, ib) and min(ia, ib) > comp:
            fa, fb = g("expansion_force_at_max_increment")
            beyond = fb - fa
    rows.append(_row(BOTH, "trend_expansion_force_case2_higher_beyond", beyond, "N", beyond > 0))

    da, db = g("uplift_displacement_first_negative")
    rows.append(_row(BOTH, "trend_fusiform_anchors_sooner", db - da, "mm", db - da < 0))
    sa, sb = g("shell_force_uplift_stable")
    weaker = max(0.0, -sb) - max(0.0, -sa) if _finite(sa, sb) else nan
    rows.append(_row(BOTH, "trend_fusiform_anchors_weaker", weaker, "N", weaker < 0))
    return rows

"""Regression: the quick study end to end, its summary.csv against committed references.

The default target (`snakemake all`, quick scale) runs here as a user runs it
(incrementally: stages already made by other tests are reused), then its
`results/quick/summary.csv` is compared with `tests/reference/quick_summary.csv`.

Tolerances, and why:
- the table's shape is exact: the same (case, quantity) rows, units and paper values;
- settings-driven kinematics are tight: the opening reaches 2 x 2.5 mm / 25 mm =
  20 % (1e-3); the penetration depth depends on the bed surface, which another CPU's
  rounding may shift by a fraction of a grain: 0.3 D50 (3.4 mm at quick);
- forces are DEM outputs of a 2,000-grain bed with about two grains across the
  shell: serial reruns on one machine are bit-identical (tests/test_study_runs.py),
  but the dynamics are chaotic, so a different CPU or libm (or a different packing)
  gives another force history. Two quick beds measured here (the epsd2 bed of 02:26
  and the rrlinear bed of 03:00, case 1) gave tip resistance 1056 vs 1200 kPa and foot
  force before opening 686 vs 816 N, after opening 157 vs 363 N: within a factor 2.3.
  So a force passes if it is within a factor 3 of the reference, or both are below a
  floor where single-grain contacts dominate; a sign flip of a large force, a unit
  error (x1000) or a lost stage fails. The uplift quantities, whose sign changes
  from bed to bed at this scale (-2.7 N vs +21.8 N), are checked for presence and
  finiteness only.
"""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from burrow import REPO

ENGINE = REPO / "results" / "engine" / "liggghts"
REFERENCE = Path(__file__).parent / "reference" / "quick_summary.csv"
SUMMARY = REPO / "results" / "quick" / "summary.csv"

pytestmark = [
    pytest.mark.engine,
    pytest.mark.slow,
    pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)"),
]

# quantity -> (kind, floor): kind "factor3" (floor in the quantity's unit), "abs" (absolute tolerance),
# "finite" (presence only)
RULES = {
    "tip_resistance_end_penetration": ("factor3", 200.0),
    "foot_force_end_penetration": ("factor3", 100.0),
    "shell_force_mean_penetration": ("factor3", 20.0),
    "foot_force_before_opening": ("factor3", 100.0),
    "foot_force_after_opening": ("factor3", 100.0),
    "expansion_force_at_max_increment": ("factor3", 100.0),
    "expansion_force_at_12pct": ("factor3", 100.0),
    "penetration_depth_end": ("abs", 3.4),
    "max_diameter_increment": ("abs", 1e-3),
    "qc_fit_r2": ("finite", None),
    "qc_fit_c0": ("finite", None),
    "qc_fit_c1": ("finite", None),
    "qc_fit_c2": ("finite", None),
    "shell_force_uplift_min": ("finite", None),
    "shell_force_uplift_stable": ("finite", None),
    "uplift_displacement_first_negative": ("any", None),
}


@pytest.fixture(scope="module")
def summary() -> pd.DataFrame:
    snake = Path(sys.executable).with_name("snakemake")
    subprocess.run([str(snake), "--cores", "2", "--nolock", "--rerun-triggers", "mtime", "--config", "scale=quick",
                    "--", "all"], cwd=REPO, check=True)
    return pd.read_csv(SUMMARY)


def test_summary_has_the_reference_rows(summary):
    ref = pd.read_csv(REFERENCE)
    assert list(summary.columns) == ["case", "quantity", "value", "unit", "paper_value"]
    key = ["case", "quantity"]
    assert sorted(map(tuple, summary[key].values)) == sorted(map(tuple, ref[key].values))
    merged = summary.merge(ref, on=key, suffixes=("", "_ref"))
    assert (merged["unit"] == merged["unit_ref"]).all()
    same_paper = (merged["paper_value"].isna() & merged["paper_value_ref"].isna()) | (
        merged["paper_value"] == merged["paper_value_ref"])
    assert same_paper.all()


def test_summary_values_match_the_reference(summary):
    ref = pd.read_csv(REFERENCE).set_index(["case", "quantity"])
    bad = []
    for _, row in summary.iterrows():
        q = row["quantity"]
        kind, tol = RULES.get(q, ("finite", None))
        v, r = float(row["value"]), float(ref.loc[(row["case"], q), "value"])
        if kind == "any":
            continue
        if kind == "finite":
            ok = math.isfinite(v)
        elif kind == "abs":
            ok = abs(v - r) <= tol
        else:  # factor3
            if abs(v) < tol and abs(r) < tol:
                ok = True
            else:
                ok = np.sign(v) == np.sign(r) and 1 / 3 <= abs(v) / max(abs(r), 1e-300) <= 3
        if not ok:
            bad.append(f"{row['case']}.{q}: {v:.6g} vs reference {r:.6g} ({kind}, {tol})")
    assert not bad, "\n".join(bad)

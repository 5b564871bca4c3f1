"""Regression: the quick study end to end, its summary.csv against committed references.

The default target (`snakemake all`, quick scale) runs here as a user runs it
(incrementally: stages already made by other tests are reused), then its
`summary.csv` (in the session's temporary results root) is compared with `tests/reference/quick_summary.csv`, the summary
of the configured packing seed.

Tolerances come from measurement, not from judgement:
`tests/reference/measure_spread.py` ran the quick study at packing seeds 20261214
(the configured one), 11 and 12 on one machine, and at 20261214 again (a CPU without
AVX-512: the chaotic quick study made another realization of the same seed),
13, 14 and 15 on another, and at 20261214 once more after the bed's equilibrium stop gained its
kinetic-energy condition (``20261214-kestop``: the same bed one check later; the reference since,
the earlier realizations kept as samples of the spread), and wrote `quick_spread.csv` (per quantity: the seeds' values, mean, standard
deviation, tolerance = max(3 sd, floor), the sign where all seeds agree, and
whether the quantity can be checked at all) and `quick_orderings.csv` (which
case is larger, where that holds on every seed). Here:

- the table's shape is exact: the same (case, quantity) rows, units and paper values
  (beyond the reference's rows: the ``held`` column and the ``trend_*`` rows of
  ``postprocess/trends.py``, whose cases are the reference's and ``both``);
- every checked quantity is within its tolerance of the reference;
- every quantity with a stable sign has that sign;
- every ordering of case 1 against case 2 that held on all seeds holds.

A quantity whose seed-to-seed spread exceeds its own mean is not compared (it is
listed in the spread table with ``checked`` false): such a row can only be
checked for NaN, which would test nothing.
"""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from burrow import REPO
from conftest import snakemake
from postprocess.summary import COLUMNS

ENGINE = REPO / "results" / "engine" / "liggghts"
HERE = Path(__file__).parent / "reference"
REFERENCE = HERE / "quick_summary.csv"
SPREAD = HERE / "quick_spread.csv"
ORDERINGS = HERE / "quick_orderings.csv"
KEY = ["case", "quantity"]

pytestmark = [
    pytest.mark.engine,
    pytest.mark.slow,
    pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)"),
]


@pytest.fixture(scope="module")
def summary(results_root) -> pd.DataFrame:
    """The quick study's summary.csv, made by the default target in the session's results root."""
    r = snakemake(results_root, "--nolock", "--rerun-triggers", "mtime", "--config", "scale=quick", "--", "all",
                  timeout=3600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return pd.read_csv(results_root / "quick" / "summary.csv")


def test_spread_table_is_consistent():
    """The committed tolerances are what the committed seed values imply."""
    spread = pd.read_csv(SPREAD)
    seeds = [c for c in spread.columns if c.startswith("seed_")]
    assert len(seeds) >= 3
    ref = pd.read_csv(REFERENCE).merge(spread, on=KEY)
    assert len(ref) == len(spread)
    # the reference is the first seed's run
    same = (ref["value"] - ref[seeds[0]]).abs() <= 1e-9 * ref["value"].abs().clip(lower=1)
    assert (same | ref["value"].isna()).all()
    sd = spread[seeds].std(axis=1, ddof=1)
    assert (spread["tolerance"] >= 3 * sd * (1 - 1e-5)).all()
    # seven realizations (21 Dec) leave 16 of 40 checkable: the kinematics, the depth, the
    # penetration's shell force, q_c fit quality and case 1's lowest uplift F_s; the opening's forces at two grains
    # across the shell jam now and then (case 2's F_exp at 12 %: 67 to 2,795 N)
    assert spread["checked"].sum() >= len(spread) // 3, "a third of the quantities should be checkable"


def _ordinary(table: pd.DataFrame) -> pd.DataFrame:
    """The quantities' rows, without the trend rows (postprocess/trends.py)."""
    return table[~table["quantity"].str.startswith("trend_")]


def test_summary_has_the_reference_rows(summary):
    ref = pd.read_csv(REFERENCE)
    # the reference predates the held column and the trend rows: it keeps the first five columns
    assert list(summary.columns) == COLUMNS and COLUMNS[:5] == list(ref.columns)[:5]
    assert sorted(map(tuple, _ordinary(summary)[KEY].values)) == sorted(map(tuple, _ordinary(ref)[KEY].values))
    trend = summary[summary["quantity"].str.startswith("trend_")]
    assert set(trend["case"]) == set(ref["case"]) | {"both"}
    assert set(summary["held"].dropna()) <= {"yes", "no"}
    merged = summary.merge(ref, on=KEY, suffixes=("", "_ref"))
    assert (merged["unit"] == merged["unit_ref"]).all()
    same_paper = (merged["paper_value"].isna() & merged["paper_value_ref"].isna()) | (
        merged["paper_value"] == merged["paper_value_ref"])
    assert same_paper.all()


def test_summary_values_within_the_seed_spread(summary):
    spread = pd.read_csv(SPREAD)
    merged = summary.merge(pd.read_csv(REFERENCE)[KEY + ["value"]], on=KEY, suffixes=("", "_ref")).merge(spread, on=KEY)
    bad = []
    for _, r in merged[merged["checked"]].iterrows():
        v, ref, tol = float(r["value"]), float(r["value_ref"]), float(r["tolerance"])
        if not (math.isfinite(v) and abs(v - ref) <= tol):
            bad.append(f"{r['case']}.{r['quantity']}: {v:.6g} vs reference {ref:.6g} (tolerance {tol:.3g} "
                       f"= max(3 sd, floor) over {int(r['n'])} seeds)")
        if r["sign"] != 0 and math.copysign(1, v) != r["sign"]:
            bad.append(f"{r['case']}.{r['quantity']}: {v:.6g} has the wrong sign (every seed gave {int(r['sign']):+d})")
    assert not bad, "\n".join(bad)


def test_case_orderings_that_held_on_every_seed(summary):
    orders = pd.read_csv(ORDERINGS)
    table = summary.set_index(KEY)["value"]
    bad = [f"{o.quantity}: {o.smaller} {table[(o.smaller, o.quantity)]:.6g} is not below "
           f"{o.larger} {table[(o.larger, o.quantity)]:.6g}"
           for o in orders.itertuples() if not table[(o.smaller, o.quantity)] < table[(o.larger, o.quantity)]]
    assert not bad, "\n".join(bad)

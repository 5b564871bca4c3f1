"""The missing-effect workflow (discrepancy/): hidden effects found, the null case left alone.

Fast unit tests first (no engine; the whole workflow on an analytic stand-in for the DEM:
tests/test_discrepancy_analytic.py). The engine tests run the real triaxial DEM
model at the quick preset: discrepancy.make_synthetic makes three datasets
(rolling resistance hidden, a change of friction hidden, and the baseline
itself), each with measurement noise; the workflow is then given each with the
effect off. All three share one design of DEM runs (cached by parameters), at 2
confining stresses, so the module costs the design once, the 6 synthetic runs and
the verification runs. Measured uncached on 2026-12-16, two DEM runs at a time on
this 2-core machine: 122 triaxial runs, 1,117 s for the three workflow tests; the
snakemake test then took 81 s on the fixture's cache. On 2026-12-17, with the triaxial
deck that evaluates each plate stress once per step: 1,070 s and 31 s (a held-out run
beside it for part of the time). Later that day, with the verification on three fresh
packings (36 more runs over the three datasets), on a fresh machine: 719 + 277 + 342 s
and 40 s (a held-out run at nice 19 beside them). BURROW_DISCREPANCY_WORKERS=1
runs one at a time. Set BURROW_DISCREPANCY_CACHE to a folder to keep the DEM cache
between sessions (the snakemake test then reuses it).
"""
from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from burrow import REPO
from burrow import config as burrow_config
from burrow import measured as measured_io
from discrepancy import features as F
from discrepancy import library as L
from discrepancy import make_synthetic as MS
from discrepancy import workflow as W
from discrepancy.ranges import PROFILE_POINTS, consistent_ranges, gap_grid
from discrepancy.surrogate import GridSurrogate, lagrange_weights

#: parallel DEM runs (CI: 2 cores); BURROW_DISCREPANCY_WORKERS=1 on a shared machine
WORKERS = int(os.environ.get("BURROW_DISCREPANCY_WORKERS", "2"))


def dcfg_default() -> dict:
    return copy.deepcopy(burrow_config.load()["discrepancy"])


# ------------------------------------------------------------------ unit tests
def test_noise_estimate_recovers_white_noise():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 0.2, 201)
    y = 300 * (1 - np.exp(-x / 0.02)) + 50 * x
    for sd in (0.5, 3.0):
        est = F.noise_sd(x, y + rng.normal(0, sd, len(x)))
        # 201 points: the MAD-based estimate scatters by about 6 %; 20 % leaves room for the curvature bias
        assert est == pytest.approx(sd, rel=0.2)
    assert F.noise_sd(x, y) < 0.05  # a smooth curve has (almost) no noise


def test_features_of_an_analytic_curve():
    x = np.arange(0, 0.2001, 0.001)
    q = 200 * np.minimum(x / 0.04, 1.0)              # linear to a plateau at 4 %
    ev = np.where(x < 0.02, 0.1 * x, 0.002 - 0.3 * (x - 0.02))  # contraction, then dilation at slope 0.3
    c = pd.DataFrame({"axial_strain": x, "deviator_kPa": q, "volumetric_strain": ev, "sigma3_kPa": 100.0})
    f = F.curve_features(c, 0.2)
    assert f["E50"] == pytest.approx(200 / 0.04, rel=0.01)     # secant = the linear slope
    assert f["q_peak"] == pytest.approx(200, rel=1e-3)
    assert f["dilatancy"] == pytest.approx(0.3, rel=0.02)
    assert f["q_residual"] == pytest.approx(200, rel=1e-3)


def test_lagrange_surrogate_is_exact_for_quadratics_and_fits_back():
    u = np.array([-0.7, 0.0, 0.7])
    t = np.array([0.0, 0.2, 0.7])
    g = np.linspace(0, 1, 30)

    def curve(a, b):
        return np.concatenate([1 + a * g + 0.5 * b * g ** 2 - 0.3 * a * b, (a - b) * g])

    vals = np.array([[curve(a, b) for b in t] for a in u])
    sur = GridSurrogate(u, t, vals)
    assert np.allclose(sur(0.3, 0.45), curve(0.3, 0.45))
    assert lagrange_weights(t, 0.2) == pytest.approx([0, 1, 0])
    uu, tt, rss = sur.fit(curve(-0.2, 0.5), np.ones(60))
    assert (uu, tt) == (pytest.approx(-0.2, abs=1e-4), pytest.approx(0.5, abs=1e-4))
    assert rss < 1e-12


def _linear_surrogate(alpha, beta, c, u0, t0):
    """A surrogate whose residuals against a zero target are (alpha (u - u0), beta (t - t0), c):
    gap^2 = (alpha^2 (u - u0)^2 + beta^2 (t - t0)^2 + c^2) / 3 (friction's box, 7 to 39 deg)."""
    u = np.log([0.5, 1.0, 2.0])
    t = np.array([7.0, 27.0, 39.0])
    vals = np.array([[[alpha * (a - u0), beta * (b - t0), c] for b in t] for a in u])
    return GridSurrogate(u, t, vals)


@pytest.mark.parametrize("floor, c", [(0.05, 0.01), (0.02, 0.1)])
def test_consistent_ranges_are_the_analytic_interval(floor, c):
    """gap^2 <= limit^2 = gap_min^2 + s^2, s = max(floor, gap_min): for the surrogate above the
    range of theta is t0 +- sqrt(3 (limit^2 - g0^2)) / beta and of ln E* the same over alpha
    (g0 = c / sqrt 3, the exact minimum), to a grid step; with floor > g0 about t0 +- sqrt(3) floor / beta."""
    alpha, beta, u0, t0 = 2.0, 0.02, 0.1, 20.0
    sur = _linear_surrogate(alpha, beta, c, u0, t0)
    prob = type("P", (), {"target": np.zeros(3), "weights": np.ones(3)})()
    base = {"effective_modulus_Pa": 2e8, "friction_deg": 27.0, "kratio": 5.0}
    grid = gap_grid(sur, prob, base, "friction")
    g0 = c / math.sqrt(3)
    cr = consistent_ranges(grid, floor)
    step_t, step_u = 32.0 / (PROFILE_POINTS - 1), math.log(4.0) / (PROFILE_POINTS - 1)
    # the grid's best point lies within half a step of (u0, t0) on each axis
    assert g0 <= cr["gap_min"] <= math.sqrt(g0 ** 2 + ((alpha * step_u) ** 2 + (beta * step_t) ** 2) / 12) + 1e-6
    s = max(floor, cr["gap_min"])
    assert cr["scale"] == pytest.approx(s)
    half_t, half_u = (math.sqrt(3 * (cr["gap_limit"] ** 2 - g0 ** 2)) / k for k in (beta, alpha))
    assert cr["gap_limit"] ** 2 == pytest.approx(cr["gap_min"] ** 2 + s ** 2)
    r = cr["friction_deg"]
    assert r["low"] == pytest.approx(max(7.0, t0 - half_t), abs=step_t)
    assert r["high"] == pytest.approx(min(39.0, t0 + half_t), abs=step_t)
    assert r["open_low"] == (t0 - half_t < 7.0) and r["open_high"] == (t0 + half_t > 39.0)
    assert r["includes_off"] == (abs(27.0 - t0) <= half_t) and r["contiguous"]
    e = cr["effective_modulus_Pa"]
    assert math.log(e["low"] / 2e8) == pytest.approx(u0 - half_u, abs=step_u)
    assert math.log(e["high"] / 2e8) == pytest.approx(u0 + half_u, abs=step_u)


def test_a_range_at_a_physical_limit_is_not_open():
    """Rolling resistance's box starts at its physical limit 0: a range reaching it is bounded."""
    u = np.log([0.5, 1.0, 2.0])
    t = np.array([0.0, 0.2, 0.7])
    vals = np.array([[[0.0, 0.5 * b, 0.05] for b in t] for a in u])   # the gap grows with mu_r
    prob = type("P", (), {"target": np.zeros(3), "weights": np.ones(3)})()
    base = {"effective_modulus_Pa": 2e8, "friction_deg": 27.0, "kratio": 5.0}
    cr = consistent_ranges(gap_grid(GridSurrogate(u, t, vals), prob, base, "rolling_resistance"), 0.05)
    r = cr["rolling_friction"]
    assert r["low"] == 0.0 and not r["open_low"] and r["includes_off"] and not r["open_high"]
    # E* does nothing here: its range is the whole box, open at both ends
    assert cr["effective_modulus_Pa"]["open_low"] and cr["effective_modulus_Pa"]["open_high"]


def test_the_baseline_value_is_judged_on_the_baseline_runs_not_the_correction():
    """A defect correction is fitted at the candidate's fit and is linear over the box, so it
    can spoil the effect's baseline value, where the design runs are the baseline's own: there
    the data are judged on those runs. Here the effect does nothing (every design row fits,
    gap 0.05/sqrt 3); two DEM corrections at mu_r 0.4 and 0.6 add a slope that misfits at 0."""
    u = np.log([0.5, 1.0, 2.0])
    t = np.array([0.0, 0.3, 0.7])
    vals = np.array([[[0.0, 0.0, 0.05] for b in t] for a in u])
    corr = [((0.0, 0.4), np.array([0.0, 0.0, -0.05])), ((0.0, 0.6), np.array([0.0, 0.1, -0.05]))]
    prob = type("P", (), {"target": np.zeros(3), "weights": np.ones(3)})()
    base = {"effective_modulus_Pa": 2e8, "friction_deg": 27.0, "kratio": 5.0}
    grid = gap_grid(GridSurrogate(u, t, vals, corr), prob, base, "damping")
    assert grid["gap_by_theta"][0] > 0.1                        # the corrected surrogate at 0
    assert grid["gap_off"] == pytest.approx(0.05 / math.sqrt(3), abs=1e-6)   # the baseline's runs
    r = consistent_ranges(grid, 0.05)["contact_damping_ratio"]
    assert r["includes_off"] and r["low"] == 0.0 and not r["contiguous"], r
    # the corrected surrogate fits exactly at 0.4 (gap_min 0, limit = the floor): 0.4 + sqrt(3) 0.05 / 0.5
    assert r["high"] == pytest.approx(0.4 + math.sqrt(3) * 0.1, abs=0.7 / (PROFILE_POINTS - 1))


def test_every_effect_is_off_at_its_off_value():
    base = L.baseline_params({"effective_modulus_Pa": 2e8, "kratio": 5.0, "friction_deg": 27, "void_ratio": 0.7})
    assert base["rolling_friction"] == 0 and base["cohesion_energy_density_J_m3"] == 0
    for name in ("rolling_resistance", "cohesion", "friction", "stiffness", "damping"):
        eff = L.EFFECTS[name]
        assert eff.params(base, eff.theta_off(base)) == base, name
        assert eff.note and eff.parameter
    coh = L.EFFECTS["cohesion"].params(base, 0.1)
    assert coh["cohesion_energy_density_J_m3"] == pytest.approx(2e7)


def test_design_shares_the_baseline_and_counts_runs():
    d = dcfg_default()
    groups = W.design(d, [100.0, 300.0])
    n_e = len(d["free_levels"])
    assert len(groups["baseline"]) == 2 * n_e
    for name in d["candidates"]:
        assert len(groups[name]) == 2 * len(d["effects"][name]["levels"])  # additive: at E* x 1 only
        for j in groups[name]:
            assert j["params"] != groups["baseline"][0]["params"]
    assert {j["seed"] for j in groups["seeds"]} == set(d["noise_seeds"])


@pytest.mark.parametrize("over,msg", [
    ({"free_levels": [0.5, 2.0]}, "discrepancy.free_levels"),
    ({"noise_seeds": [1]}, "discrepancy.noise_seeds"),
    ({"effects": {"friction": {"levels": [-30]}}}, "discrepancy.effects.friction"),
    ({"candidates": ["shape"]}, "discrepancy.candidates"),
    ({"none_factor": 0.5}, "discrepancy.none_factor"),
    ({"verify_seeds": [3, 6]}, "discrepancy.verify_seeds"),
    ({"verify_seeds": [1]}, "discrepancy.verify_seeds"),
    ({"weighting": "chi2"}, "discrepancy.weighting"),
    ({"weight_floor": 0.0}, "discrepancy.weight_floor"),
    ({"detection": {"seeds": [1, 2]}}, "discrepancy.detection.seeds"),
    ({"ladder": [400, 10]}, "discrepancy.ladder"),
    ({"budget_min": 0}, "discrepancy.budget_min"),
])
def test_bad_settings_fail_with_the_setting_named(over, msg):
    with pytest.raises(burrow_config.ConfigError, match=msg.replace(".", r"\.")):
        burrow_config.load(overrides={"discrepancy": over})


def test_bad_measured_data_fails_before_any_run(tmp_path):
    f = tmp_path / "bad.csv"
    pd.DataFrame({"test": ["a"] * 3, "sigma3_kPa": [100] * 3, "axial_strain": [0, 1, 2],
                  "deviator_kPa": [0, 10, 20]}).to_csv(f, index=False)

    def never(*a, **k):
        raise AssertionError("a DEM run started on bad input")

    with pytest.raises(measured_io.MeasuredDataError, match="volumetric_strain"):
        W.run_all(f, dcfg_default(), tmp_path / "out", model=W.DemModel(simulate=never))


def test_a_logged_sigma3_runs_at_its_median_and_a_wide_one_is_refused(tmp_path):
    x = np.linspace(0, 0.1, 21)
    rows = []
    for name, s3 in (("t100", 100.0), ("t300", 300.0)):
        drift = s3 * (1 + np.linspace(-0.02, 0.02, len(x)))   # a +-2 % ramp: within the 5 % default
        rows.append(pd.DataFrame({"test": name, "sigma3_kPa": drift, "axial_strain": x,
                                  "volumetric_strain": -0.1 * x, "deviator_kPa": 2 * s3 * np.tanh(50 * x)}))
    f = tmp_path / "logged.csv"
    pd.concat(rows).to_csv(f, index=False)
    meas, tests = W.load_measured(f, dcfg_default())
    assert tests == {"t100": 100.0, "t300": 300.0}
    assert meas.attrs["sigma3_spread"]["t300"]["spread"] == pytest.approx(0.04)
    d = dcfg_default()
    d["sigma3_max_spread"] = 0.01

    def never(*a, **k):
        raise AssertionError("a DEM run started on bad input")

    with pytest.raises(measured_io.MeasuredDataError, match=r"'t100'.*sigma3_max_spread"):
        W.run_all(f, d, tmp_path / "out", model=W.DemModel(simulate=never))


def test_local_surrogate_is_continuous_with_more_than_three_levels():
    from discrepancy.surrogate import local_weights
    lv = np.array([0.0, -0.7, 0.7, 1.4, 2.1])
    for node in lv:
        for eps in (-1e-9, 1e-9):
            w = local_weights(lv, node + eps)
            assert w @ lv == pytest.approx(node + eps, abs=1e-8)          # reproduces linear functions
            assert w[np.argmin(abs(lv - node))] == pytest.approx(1.0, abs=1e-6)
    assert np.count_nonzero(local_weights(lv, 1.0)) == 3


# ---------------------------------------------------------------- engine tests
@pytest.fixture(scope="module")
def workspace(engine, tmp_path_factory):
    cache = os.environ.get("BURROW_DISCREPANCY_CACHE") or str(tmp_path_factory.mktemp("dem_cache"))
    d = dcfg_default()
    d["cache_root"] = cache
    d["verify_runner_up"] = False    # CI budget: the baseline and the winner are verified by DEM
    # CI budget: one adaptive round (the leader at every E*, levels beyond a bound); the
    # refinement at the fit of round 2 is tested on the analytic model above
    d["adaptive_rounds"] = 1
    # CI budget: single effects only, one DEM correction of the best one; pairs (the cross grid,
    # their corrections and their null runs) are tested on the analytic model above
    d["pair_top"] = 0
    d["corrections"] = 1
    # CI budget: the detection limits from the design's own runs (no extra packings of the candidates'
    # levels) and no escalation to larger specimens; both are tested on the analytic model
    d["detection"] = dict(d["detection"], seeds=[])
    d["escalate"] = False
    root = tmp_path_factory.mktemp("discrepancy")
    return {"dcfg": d, "root": root, "model": W.DemModel(d["preset"], cache), "reports": {}}


def _report(ws, case):
    if case not in ws["reports"]:
        csv = MS.make_case(case, ws["dcfg"], ws["root"] / "data", model=ws["model"], workers=WORKERS)
        truth = json.loads(csv.with_name(csv.stem + ".truth.json").read_text())
        rep = W.run_all(csv, ws["dcfg"], ws["root"] / case, model=ws["model"], workers=WORKERS)
        ws["reports"][case] = (rep, truth, csv)
    return ws["reports"][case]


# Tolerances of the recovered parameter: about the spread of fitted values
# that the DEM's own seed-to-seed noise allows at 400 particles (the rolling
# moment's effect on q saturates above mu_r ~ 0.3, so its tolerance is wide).
TOLERANCE = {"rolling_resistance": 0.15, "friction": 4.0}


@pytest.mark.engine
@pytest.mark.timeout(1800)
@pytest.mark.parametrize("case", ["rolling_resistance", "friction"])
def test_hidden_effect_is_named_and_recovered(workspace, case):
    rep, truth, _ = _report(workspace, case)
    assert rep["named_effect"] == truth["hidden_effect"], json.dumps(rep["ranking"], indent=1)
    got = rep["parameters"][truth["parameter"]]
    assert abs(got - truth["theta"]) <= TOLERANCE[case], (got, truth["theta"])
    # 70 % smaller where the fits were made (the design seed); on the fresh packings of the
    # verification the data's own packing adds up to the noise floor (0.30 on the friction case,
    # whose after-gap there, 0.19, was 69 % smaller: the whole remaining gap is packing noise)
    assert rep["gap_after_design_seed"] <= 0.3 * rep["gap_before_design_seed"], rep["gaps_by_seed"]
    assert rep["gap_after"] <= max(0.3 * rep["gap_before"], rep["noise"]["floor"]), rep["gaps_by_seed"]
    singles = [r["name"] for r in rep["ranking"] if "+" not in r["name"]]
    assert sorted(singles) == sorted(workspace["dcfg"]["candidates"])
    assert not [r["name"] for r in rep["ranking"] if "+" in r["name"]]   # pair_top 0: no pairs
    out = workspace["root"] / case
    for f in ("report.json", "report.md", "curves.png", "features.png"):
        assert (out / f).stat().st_size > 0
    on_disk = json.loads((out / "report.json").read_text())
    for key in ("named_effect", "parameters", "gap_before", "gap_after", "ranking", "criterion", "runner_up"):
        assert key in on_disk
    assert {"name", "gap", "score"} <= set(on_disk["ranking"][0])
    # the three verdicts: named at the quick specimen, one rung, its detection limits beside it
    assert on_disk["verdict"] == truth["hidden_effect"] and on_disk["verdict_line"].startswith("Verdict: `")
    assert [r["particles"] for r in on_disk["rungs"]] == [400]
    lim = on_disk["detection_limits"]["candidates"]
    assert set(lim) == set(workspace["dcfg"]["candidates"]) and lim[case]["packings_per_level"] == [1]
    assert (out / "report.md").read_text().splitlines()[2].startswith("**Verdict: `")


@pytest.mark.engine
@pytest.mark.timeout(1800)
def test_null_case_names_none(workspace):
    rep, truth, _ = _report(workspace, "null")
    assert truth["hidden_effect"] == "none"
    assert rep["named_effect"] == "none", (rep["gap_before"], rep["noise"], rep["ranking"][0])
    assert rep["parameters"] == {}
    # the scatter read from the data is at least the noise that was added (the small
    # specimen's own stick-slip adds to it; the estimator itself is checked above)
    nz = rep["noise"]["measurement"]
    assert nz["stress_ratio_sd"] >= 0.8 * MS.NOISE["deviator_over_sigma3"]
    assert nz["volumetric_sd"] >= 0.8 * MS.NOISE["volumetric_strain"]


@pytest.mark.engine
@pytest.mark.timeout(1800)
def test_snakemake_interface(workspace, tmp_path):
    """`snakemake --cores 2 discrepancy --config measured=PATH` gives the same verdict (cached runs)."""
    rep, _, csv = _report(workspace, "null")
    data = tmp_path / "synthetic_null_smk.csv"
    shutil.copyfile(csv, data)
    # --rerun-triggers mtime: a change of the engine rule's metadata alone must not rebuild it here
    # every setting the fixture changed (its CI budget), so that every DEM run is one it made (cached)
    d, default = workspace["dcfg"], dcfg_default()
    budget = ", ".join(f"{k}: {json.dumps(v)}" for k, v in d.items() if v != default.get(k))
    smk = [sys.executable, "-m", "snakemake", "--cores", str(WORKERS), "discrepancy", "--rerun-triggers", "mtime",
           "--config", f"measured={data}", f"discrepancy={{{budget}}}", f"results_root={tmp_path / 'results'}"]
    dry = subprocess.run(smk + ["-n"], cwd=REPO, capture_output=True, text=True)
    assert dry.returncode == 0, dry.stdout + dry.stderr
    if "rule engine:" in dry.stdout:
        pytest.skip("snakemake would rebuild the engine first")
    # the folder is keyed by the file's content (two files named alike never share one)
    out = tmp_path / "results" / "discrepancy" / f"{data.stem}-{measured_io.content_key(data)}"
    shutil.rmtree(out, ignore_errors=True)
    r = subprocess.run(smk, cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    smk_rep = json.loads((out / "report.json").read_text())
    assert smk_rep["named_effect"] == rep["named_effect"]
    assert smk_rep["gap_before"] == pytest.approx(rep["gap_before"], rel=1e-6)
    assert smk_rep["gap_after"] == pytest.approx(rep["gap_after"], rel=1e-6)
    shutil.rmtree(out, ignore_errors=True)


def test_heldout_per_test_friction_angle_and_dilatancy():
    from discrepancy import heldout as H

    # q = sigma3 -> sigma1 / sigma3 = 2 -> sin phi = 1/3; q = 3 sigma3 -> sin phi = 3/5
    rep = {"features_measured": [{"test": "t", "q_peak": 300.0, "sigma3_kPa": 100.0, "dilatancy": 0.5}],
           "features_after": [{"test": "t", "q_peak": 100.0, "sigma3_kPa": 100.0, "dilatancy": 0.6}]}
    (row,) = H.per_test("case", rep)
    assert row["phi_peak_measured_deg"] == pytest.approx(math.degrees(math.asin(0.6)))
    assert row["phi_peak_model_deg"] == pytest.approx(math.degrees(math.asin(1 / 3)))
    assert row["phi_error_deg"] == pytest.approx(math.degrees(math.asin(1 / 3)) - math.degrees(math.asin(0.6)))
    assert row["dilatancy_rel_error"] == pytest.approx(0.2)


def test_heldout_counts_a_truth_beyond_an_open_end_as_inside():
    from discrepancy import heldout as H
    r = {"low": 2.5, "high": 10.0, "open_low": True, "open_high": True, "contiguous": True, "includes_off": True}
    e = {"low": 1.7e8, "high": 1.9e8, "open_low": False, "open_high": False, "contiguous": True}
    rep = {"consistent_ranges": {"stiffness": {"parameter": "kratio", "kratio": r, "effective_modulus_Pa": e}}}
    truth = {"hidden_effect": "stiffness", "parameters": {"kratio": 20.0}, "effective_modulus_Pa": 2.2e8}
    got = H._truth_in_range(rep, truth)
    assert got["theta_truth_in_range"] and not got["E_truth_in_range"]   # 20 beyond "10 or more"; E* bounded
    r["open_high"] = False
    assert not H._truth_in_range(rep, truth)["theta_truth_in_range"]

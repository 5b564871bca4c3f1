"""The missing-effect workflow (discrepancy/) on an analytic stand-in for the triaxial DEM (no engine).

The stand-in has the DEM's inputs and columns: strength from friction and rolling
resistance, stiffness from E* and kratio, dilatancy from rolling resistance and a
smooth packing "noise" set by the seed. The whole workflow runs on it in seconds:
the adaptive design, the null reference, fresh packings, a pair of effects, the
specimen's packing state and the packing-noise weights. The workflow on the real
DEM model, and its unit tests: tests/test_discrepancy.py.
"""
from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from burrow import config as burrow_config
from burrow import measured as measured_io
from discrepancy import features as F
from discrepancy import library as L
from discrepancy import workflow as W
from discrepancy.design import runs_table
from discrepancy.problem import Problem


def dcfg_default() -> dict:
    return copy.deepcopy(burrow_config.load()["discrepancy"])


def _analytic_triaxial(params, sigma3_kPa, seed=1, **_):
    """A cheap stand-in for the DEM triaxial test with the same inputs and columns.

    Strength from friction and rolling resistance, stiffness from E* and kratio,
    dilatancy from rolling resistance, and a smooth packing "noise" set by the seed.
    """
    x = np.linspace(0, 0.2, 81)
    loose = params.get("void_ratio", 0.7) - 0.7      # a looser box: weaker and less dilative
    phi = np.radians(min(params["friction_deg"] + 30 * params["rolling_friction"] - 25 * loose, 60.0))
    ratio = 2 * np.sin(phi) / (1 - np.sin(phi)) * (1 + 0.5 * params["cohesion_energy_density_J_m3"]
                                                   / params["effective_modulus_Pa"])
    e50 = params["effective_modulus_Pa"] * 5e-5 * (5.0 / params["kratio"]) ** 0.2 / sigma3_kPa
    rng = np.random.default_rng(int(seed))
    wobble = 1 + 0.01 * rng.normal() * np.sin(30 * x + rng.uniform(0, 6))
    q = sigma3_kPa * ratio * np.tanh(x * e50 / ratio) * wobble
    dil = 0.1 + 0.8 * params["rolling_friction"] + 0.005 * (params["friction_deg"] - 27) - 1.2 * loose
    ev = (0.004 + 0.05 * loose) * np.tanh(x / 0.01) - dil * np.maximum(x - 0.01, 0) * (1 - 0.2 * params["normal_damping_ratio"])
    return pd.DataFrame({"axial_strain": x, "volumetric_strain": ev, "deviator_kPa": q})


def _analytic_case(tmp_path, params, name):
    rows = [pd.DataFrame({"test": f"{name}_{s3:.0f}", "sigma3_kPa": s3, **_analytic_triaxial(params, s3, seed=7)})
            for s3 in (100.0, 300.0)]
    f = tmp_path / f"{name}.csv"
    pd.concat(rows).to_csv(f, index=False)
    return f


def test_adaptive_design_leaves_no_estimate_on_a_box_bound(tmp_path):
    d = dcfg_default()
    d["verify_runner_up"] = False
    truth = L.EFFECTS["rolling_resistance"].params(L.baseline_params(d["baseline"]), 0.9)   # beyond 0.7
    truth["effective_modulus_Pa"] *= 1.2
    f = _analytic_case(tmp_path, truth, "roll")
    model = W.DemModel(simulate=_analytic_triaxial)
    fixed = dict(d, adaptive_rounds=0, pair_top=0)   # singles only: the bound is the point here
    rep0 = W.run_all(f, fixed, tmp_path / "fixed", model=model, workers=1)
    assert rep0["ranking"][0]["name"] == "rolling_resistance"
    assert rep0["ranking"][0]["at_bound"] and rep0["parameters"]["rolling_friction"] == pytest.approx(0.7)
    rep = W.run_all(f, d, tmp_path / "adaptive", model=model, workers=1)
    assert rep["named_effect"] == "rolling_resistance"
    assert rep["design"]["rounds"], rep["design"]
    assert 1.0 in [round(v, 9) for v in rep["design"]["effect_levels"]["rolling_resistance"]]  # physical end
    assert rep["parameters"]["rolling_friction"] == pytest.approx(0.9, abs=0.03)
    assert rep["parameters"]["effective_modulus_Pa"] == pytest.approx(2.4e8, rel=0.10)
    assert not rep["ranking"][0]["at_bound"]
    assert "adaptive design, round 1" in (tmp_path / "adaptive" / "report.md").read_text()


def test_a_second_round_refines_at_the_fit(tmp_path):
    d = dcfg_default()
    d["verify_runner_up"] = False
    truth = L.EFFECTS["friction"].params(L.baseline_params(d["baseline"]), 20.0)   # inside the box
    truth["effective_modulus_Pa"] *= 0.7
    rep = W.run_all(_analytic_case(tmp_path, truth, "fric"), d, tmp_path / "fric",
                    model=W.DemModel(simulate=_analytic_triaxial), workers=1)
    assert rep["named_effect"] == "friction"
    added = [a for r in rep["design"]["rounds"] for a in r["added"]]
    assert "friction at every E* level" in added and any("(at the fit)" in a for a in added), added
    assert rep["parameters"]["friction_deg"] == pytest.approx(20.0, abs=0.5)
    assert rep["parameters"]["effective_modulus_Pa"] == pytest.approx(1.4e8, rel=0.10)
    # what the data cannot exclude: the truth, not the baseline's 27 deg
    cr = rep["consistent_ranges"]["friction"]
    assert cr["friction_deg"]["low"] <= 20.0 <= cr["friction_deg"]["high"] < 27.0, cr
    assert not cr["friction_deg"]["includes_off"]
    assert cr["effective_modulus_Pa"]["low"] <= 1.4e8 <= cr["effective_modulus_Pa"]["high"], cr
    assert rep["consistent_ranges"]["baseline"]["gap_min"] > cr["gap_limit"]
    assert "## What the data cannot exclude" in (tmp_path / "fric" / "report.md").read_text()


def test_the_null_reference_keeps_packing_noise_from_being_named(tmp_path):
    d = dcfg_default()
    d["verify_runner_up"] = False
    truth = L.baseline_params(d["baseline"])
    truth["effective_modulus_Pa"] *= 0.8
    rep = W.run_all(_analytic_case(tmp_path, truth, "null"), d, tmp_path / "null",
                    model=W.DemModel(simulate=_analytic_triaxial), workers=1)
    assert rep["named_effect"] == "none", rep["none_reasons"]
    assert len(rep["noise"]["null_explained"]) == len(d["noise_seeds"])
    assert any("noise seeds" in r for r in rep["none_reasons"]), rep["none_reasons"]


def test_a_lucky_design_packing_is_not_named_on_fresh_packings(tmp_path):
    """The winner's curse: on the design seed's packing, any shear stiffness other than the
    baseline's happens to give the data's curves (a stronger sand, which no candidate here
    makes); on every other packing it changes nothing. Judged on that packing alone
    (verify_seeds empty), stiffness is named; judged on the fresh packings, nothing is."""
    d = dcfg_default()
    d["candidates"] = ["stiffness", "damping"]
    truth = L.EFFECTS["friction"].params(L.baseline_params(d["baseline"]), 33.0)
    f = _analytic_case(tmp_path, truth, "lucky")
    kr = d["baseline"]["kratio"]

    def lucky(params, sigma3_kPa, seed=1, **_):
        if int(seed) == int(d["seed"]) and abs(params["kratio"] - kr) > 1e-9:
            return _analytic_triaxial(truth, sigma3_kPa, seed=7)        # the data's own curves
        return _analytic_triaxial(dict(params, kratio=kr), sigma3_kPa, seed=seed)

    fixed = dict(d, adaptive_rounds=0, pair_top=0, corrections=1)
    on_design = W.run_all(f, dict(fixed, verify_seeds=[]), tmp_path / "design_seed",
                          model=W.DemModel(simulate=lucky), workers=1)
    assert on_design["named_effect"] == "stiffness", on_design["none_reasons"]
    rep = W.run_all(f, fixed, tmp_path / "fresh", model=W.DemModel(simulate=lucky), workers=1)
    assert rep["named_effect"] == "none", rep["ranking"][:2]
    assert rep["verify_seeds"] == d["verify_seeds"]
    stiff = next(r for r in rep["ranking"] if r["name"] == "stiffness")
    by = rep["gaps_by_seed"]["stiffness"]
    assert sorted(by) == sorted(d["verify_seeds"])
    assert stiff["gap_dem"] == pytest.approx(np.sqrt(np.mean(np.square(list(by.values())))))
    assert stiff["gap_dem_design_seed"] < 0.2 * stiff["gap_dem"]   # the lucky draw, not what decides
    assert "DEM gaps per packing" in (tmp_path / "fresh" / "report.md").read_text()


def test_a_pair_of_effects_is_named_and_its_interaction_corrected(tmp_path):
    """Rolling resistance with a looser packing: neither alone gives the strength and the
    dilatancy together; the pair is named, with both parameters, after its DEM corrections."""
    d = dcfg_default()
    d["verify_runner_up"] = False
    base = L.baseline_params(d["baseline"])
    truth = L.EFFECTS["packing"].params(L.EFFECTS["rolling_resistance"].params(base, 0.45), 0.85)
    truth["effective_modulus_Pa"] *= 1.3
    rep = W.run_all(_analytic_case(tmp_path, truth, "pair"), d, tmp_path / "pair",
                    model=W.DemModel(simulate=_analytic_triaxial), workers=1)
    assert rep["named_effect"] == "rolling_resistance+packing", (rep["pair_reasons"], rep["ranking"][:3])
    assert rep["named_effects"] == ["rolling_resistance", "packing"]
    assert rep["parameters"]["rolling_friction"] == pytest.approx(0.45, abs=0.05)
    assert rep["parameters"]["void_ratio"] == pytest.approx(0.85, abs=0.02)
    assert rep["parameters"]["effective_modulus_Pa"] == pytest.approx(2.6e8, rel=0.15)
    single = next(r for r in rep["ranking"] if "+" not in r["name"] and r["gap_dem"] is not None)
    assert rep["gap_after"] < 0.5 * single["gap_dem"], (rep["gap_after"], single)
    corr = rep["design"]["corrections"]
    assert {c["candidate"] for c in corr} == {"rolling_resistance+packing", single["name"]}, corr
    assert sum(c.get("kept", False) for c in corr) == 2
    assert "correction 1 of `rolling_resistance+packing`" in (tmp_path / "pair" / "report.md").read_text()


def _packing_model(e_max=0.85, e_min=0.70):
    """A stand-in whose consolidated void ratio follows the box up to jamming: a box looser
    than e_max relaxes to it, a frictionless packing reaches e_min, a frictional one 0.72."""
    calls = []

    def simulate(params, sigma3_kPa, seed=1, return_meta=False, **_):
        calls.append(dict(params, sigma3_kPa=sigma3_kPa))
        floor = e_min if params["friction_deg"] == 0 else 0.72
        e_c = min(max(params["void_ratio"], floor), e_max)
        curve = _analytic_triaxial(dict(params, friction_deg=max(params["friction_deg"], 1.0)), sigma3_kPa, seed=seed)
        return (curve, {"void_ratio_consolidated": e_c}) if return_meta else curve

    return W.DemModel(simulate=simulate), calls


def _e0_file(tmp_path, e0s):
    x = np.linspace(0, 0.1, 21)
    rows = [pd.DataFrame({"test": f"t{s3:.0f}", "sigma3_kPa": s3, "axial_strain": x, "volumetric_strain": -0.1 * x,
                          "deviator_kPa": 2 * s3 * np.tanh(50 * x), "e0": e0})
            for s3, e0 in zip((100.0, 200.0, 300.0), e0s)]
    f = tmp_path / "e0.csv"
    pd.concat(rows).to_csv(f, index=False)
    return f


def test_relative_density_sets_the_specimen_on_the_models_own_index_void_ratios(tmp_path):
    from discrepancy import state as S

    d = dcfg_default()
    d["state"] = dict(d["state"], match="relative_density")
    f = _e0_file(tmp_path, [0.724] * 3)
    meas, tests = W.load_measured(f, d)
    model, calls = _packing_model()
    st = S.resolve(meas, tests, d, model)
    dr = (0.7389 - 0.724) / (0.7389 - 0.4915)          # the sand's D_r, 0.060
    assert st["sand_relative_density"] == pytest.approx(dr)
    assert (st["model_e_min"], st["model_e_max"]) == pytest.approx((0.70, 0.85))
    target = 0.85 - dr * 0.15
    assert st["model_void_ratio_target"] == pytest.approx(target)
    # on the ladder 0.8 -> 0.8 and 0.9 -> 0.85 (jammed): the box between them, linearly
    assert st["void_ratio"] == pytest.approx(0.8 + (target - 0.8) / 0.05 * 0.1)
    assert {c["sigma3_kPa"] for c in calls} == {200.0}   # the packing runs at the tests' median sigma3
    assert S.apply(d, st)["baseline"]["void_ratio"] == st["void_ratio"]
    # a dense sand maps below the ladder's densest frictional packing: clipped, and said so
    dense = S.resolve(*W.load_measured(_e0_file(tmp_path, [0.50] * 3), d), d, model)
    assert dense["clipped"] == "dense" and dense["void_ratio"] == min(d["state"]["packing_void_ratios"])
    assert "clipped" in S.describe(dense)
    # the default keeps the configured void ratio and runs nothing
    n = len(calls)
    assert S.resolve(meas, tests, dcfg_default(), model) == {"match": "void_ratio", "void_ratio": 0.70}
    assert len(calls) == n


def test_relative_density_without_one_e0_is_refused_before_any_run(tmp_path):
    from discrepancy import state as S

    d = dcfg_default()
    d["state"] = dict(d["state"], match="relative_density")

    def never(*a, **k):
        raise AssertionError("a DEM run started on bad input")

    f = _analytic_case(tmp_path, L.baseline_params(d["baseline"]), "no_e0")
    with pytest.raises(measured_io.MeasuredDataError, match=r"e0.*discrepancy\.state\.sand_e0"):
        W.run_all(f, d, tmp_path / "out", model=W.DemModel(simulate=never))
    with pytest.raises(measured_io.MeasuredDataError, match=r"e0_max_spread"):
        W.run_all(_e0_file(tmp_path, [0.72, 0.72, 0.75]), d, tmp_path / "out", model=W.DemModel(simulate=never))
    # the setting stands in for the column
    assert S.sand_e0(pd.read_csv(f, comment="#"), dict(d["state"], sand_e0=0.6)) == 0.6



def _analytic_problem(tmp_path, d):
    """The analytic stand-in's design runs and a null case, as a Problem (no engine)."""
    truth = L.baseline_params(d["baseline"])
    f = _analytic_case(tmp_path, truth, "null")
    meas, tests = W.load_measured(f, d)
    model = W.DemModel(simulate=_analytic_triaxial)
    jobs = [j for g in W.design(d, tests.values()).values() for j in g]
    runs = runs_table(jobs, model.run_many(jobs, 1))
    return Problem(meas, tests, runs, d), runs


def test_packing_noise_weights_count_the_quiet_points_more(tmp_path):
    """The stand-in's packing noise multiplies q, so it grows with the stress: small strains,
    where the packings agree, weigh more. The weights average 1 in the mean square per channel
    and are capped by weight_floor; uniform weighting is the plain normalised RMS."""
    d = dcfg_default()
    uni, runs = _analytic_problem(tmp_path, d)
    other = uni.sim_grids({float(s3): g for s3, g in runs[(runs["group"] == "seeds")
                                                         & (runs["seed"] == d["noise_seeds"][0])].groupby("sigma3_kPa")})
    assert uni.grid_gap(other) == pytest.approx(F.gap(other, uni.meas_grid, uni.sq, uni.sv), rel=1e-12)
    dq = np.concatenate([(other[k]["ratio"] - m["ratio"]) / uni.sq for k, m in uni.meas_grid.items()])
    dv = np.concatenate([(other[k]["ev"] - m["ev"]) / uni.sv for k, m in uni.meas_grid.items()])
    assert uni.channel_gaps(other) == pytest.approx({"stress_ratio": np.sqrt(np.mean(dq ** 2)),
                                                     "volumetric": np.sqrt(np.mean(dv ** 2))}, rel=1e-12)
    d["weighting"], d["weight_floor"] = "packing_noise", 0.25
    wtd = Problem(uni.measured, uni.tests, runs, d)
    rel = (wtd.weights / uni.weights).reshape(len(wtd.names), 2, -1)
    assert np.allclose(np.mean(rel ** 2, axis=2), 1.0)
    q = rel[:, 0]
    ng = q.shape[1]
    assert np.all(q[:, 1: ng // 10].mean(axis=1) > 1.2 * q[:, ng // 2:].mean(axis=1)), q
    assert rel.max() <= 1 / 0.25 + 1e-9   # a weight^2 is at most 1/weight_floor^2 x the mean
    # the measurement's white noise is a floor under every point's noise: more of it, flatter weights
    noisy = uni.measured.copy()
    noisy["deviator_kPa"] += np.random.default_rng(3).normal(0, 2.0, len(noisy))
    flat = (Problem(noisy, uni.tests, runs, d).weights / uni.weights).reshape(len(wtd.names), 2, -1)[:, 0]
    assert np.all(flat.max(axis=1) / flat.min(axis=1) < q.max(axis=1) / q.min(axis=1))
    d["noise_seeds"] = [2]
    with pytest.raises(ValueError, match="weighting packing_noise needs"):
        Problem(uni.measured, uni.tests, runs[runs["group"] != "seeds"], d)


def _sized(amplitude=0.06):
    """The stand-in with a packing noise that falls as 1/sqrt(N) (N: the preset's particles, 400 unless
    set): each packing's curves wobble by amplitude x sqrt(400/N) in q and a little in eps_v."""
    def simulate(params, sigma3_kPa, seed=1, preset=None, **_):
        n = preset.get("particles", 400) if isinstance(preset, dict) else 400
        c = _analytic_triaxial(params, sigma3_kPa, seed=seed)
        x = c["axial_strain"].to_numpy()
        rng = np.random.default_rng(1000 + int(seed))
        w = amplitude * np.sqrt(400 / n) * rng.normal() * np.sin(12 * x + rng.uniform(0, 6))
        c["deviator_kPa"] *= 1 + w
        c["volumetric_strain"] += 0.3 * w * x
        return c
    return simulate


def _sized_case(tmp_path, params, name, simulate):
    """Data of a sand (10^5 grains: its own packing noise small) at 100 and 300 kPa."""
    rows = [pd.DataFrame({"test": f"{name}_{s3:.0f}", "sigma3_kPa": s3,
                          **simulate(params, s3, seed=7, preset={"particles": 100000})}) for s3 in (100.0, 300.0)]
    f = tmp_path / f"{name}.csv"
    pd.concat(rows).to_csv(f, index=False)
    return f


def test_three_verdicts_and_a_rung_change(tmp_path):
    """On the stand-in whose packing noise falls as 1/sqrt(N), with friction the one candidate:
    5 deg less friction is named at 400 grains; 2 deg less lies within 400 grains' noise
    (`cannot tell`: the data fit the baseline and friction beyond its detection limit), so the
    workflow reruns it on 1,200 grains, where it is named; the null reads `cannot tell` at 400 and
    1,200 grains (its friction range reaches beyond the limit) and `none` at 4,000, where friction
    is excluded beyond its limits on both sides. The detection limits narrow as the noise falls."""
    from discrepancy import escalation as E

    d = dcfg_default()
    d.update(verify_runner_up=False, candidates=["friction"], cache_root=None)
    sim = _sized()
    model = W.DemModel(simulate=sim)
    base = L.baseline_params(d["baseline"])
    strong = W.run_all(_sized_case(tmp_path, L.EFFECTS["friction"].params(base, 22.0), "f22", sim), d,
                       tmp_path / "f22", model=model, workers=1)
    assert strong["verdict"] == "friction" and [r["particles"] for r in strong["rungs"]] == [400]
    assert strong["escalation"]["stopped"] == "decided" and strong["in_play"] == []
    lim = strong["detection_limits"]["candidates"]["friction"]
    assert lim["below"]["theta"] < 27.0 < lim["above"]["theta"], lim
    md = (tmp_path / "f22" / "report.md").read_text().splitlines()
    assert md[2].startswith("**Verdict: `friction` named"), md[:4]
    assert "## Detection limits" in md and "## Escalation" in md

    weak = W.run_all(_sized_case(tmp_path, L.EFFECTS["friction"].params(base, 25.0), "f25", sim), d,
                     tmp_path / "f25", model=model, workers=1)
    rungs = weak["rungs"]
    assert [(r["particles"], r["verdict"]) for r in rungs] == [(400, E.CANNOT), (1200, "friction")], rungs
    assert rungs[0]["in_play"] == ["friction"]
    assert weak["verdict"] == "friction" and weak["particles"] == 1200
    assert weak["parameters"]["friction_deg"] == pytest.approx(25.0, abs=1.0)
    first = __import__("json").loads((tmp_path / "f25" / "rungs" / "400" / "report.json").read_text())
    assert first["verdict"] == E.CANNOT and first["verdict_line"].startswith("Verdict: cannot tell")
    assert "friction_deg" in first["verdict_line"] and first["in_play"][0]["range"]["low"] <= 25.0
    lim400 = first["detection_limits"]["candidates"]["friction"]
    lim1200 = weak["detection_limits"]["candidates"]["friction"]
    assert 27.0 - lim1200["below"]["theta"] < 27.0 - lim400["below"]["theta"]
    assert (tmp_path / "f25" / "rungs" / "1200" / "report.md").exists()

    # no escalation: the first rung's verdict stands
    stay = W.run_all(tmp_path / "f25.csv", dict(d, escalate=False), tmp_path / "f25_stay", model=model, workers=1)
    assert stay["verdict"] == E.CANNOT and len(stay["rungs"]) == 1
    assert "escalate false" in stay["escalation"]["stopped"]

    null = W.run_all(_sized_case(tmp_path, base, "null", sim), d, tmp_path / "null", model=model, workers=1)
    assert [(r["particles"], r["verdict"]) for r in null["rungs"]] == [(400, E.CANNOT), (1200, E.CANNOT),
                                                                         (4000, "none")], null["rungs"]
    assert null["verdict"] == "none" and null["in_play"] == [] and null["escalation"]["stopped"] == "decided"
    assert null["verdict_line"] == "Verdict: none: every candidate is excluded beyond its detection limit"


def test_the_budget_stops_the_ladder_and_the_limits_halve_with_the_measured_exponent():
    """escalate(): a rung is not started when the time spent plus its estimate would pass budget_min;
    grains_to_halve uses the exponent measured in the cell (noise_vs_particles.csv), not 1/2."""
    from discrepancy import escalation as E
    from discrepancy import limits as LIM

    rep = {"verdict": E.CANNOT, "named_effect": "none", "in_play": [{"candidate": "friction"}], "ranking": [],
           "gap_before": 0.2, "gap_after": 0.2, "noise": {"floor": 0.1}, "best_candidate": "friction",
           "best_candidate_gap_dem": 0.19}
    ran = []

    def run_rung(d, n):
        ran.append((n, d["candidates"], d["particles"]))
        return dict(rep, verdict="friction" if n == 4000 else E.CANNOT)

    t0 = __import__("time").time() - 60.0       # rung 1 took a minute
    d = dict(dcfg_default(), budget_min=10.0)
    out = E.escalate(rep, run_rung, d, 400, t0, lambda dd: 10)
    # 1,200 grains: 1 min spent + 1 min x 3 estimated < 10, so it runs; 4,000 is estimated from 1,200's wall
    assert ran[0] == (1200, ["friction"], 1200)
    assert [r["particles"] for r in out["rungs"]][:2] == [400, 1200]
    tight = E.escalate(rep, run_rung, dict(d, budget_min=2.0), 400, t0, lambda dd: 10)
    assert len(tight["rungs"]) == 1 and tight["escalation"]["stopped"].startswith("budget"), tight["escalation"]
    wide = E.escalate(rep, run_rung, dict(d, ladder=[400, 1200, 4000, 8498]), 400, __import__("time").time(),
                      lambda dd: 10)
    assert [r["particles"] for r in wide["rungs"]] == [400, 1200, 4000] and wide["verdict"] == "friction"
    ex = LIM.noise_exponents("periodic")
    assert 0.4 < ex["ratio"] < 0.7 and ex["particles"] == [400, 1200, 4000]
    limits = {"candidates": {"friction": {"levels": [{"channel": "ratio"}], "below": {"theta": 16.0}},
                             "damping": {"levels": [{"channel": "ratio"}], "above": {"theta": None}}}}
    halve = LIM.grains_to_halve(limits, 400, "periodic")
    n = halve["friction"]["particles"]
    assert n == round(400 * 2 ** (1 / ex["ratio"])) and n != 1600
    assert halve["damping"]["particles"] is None          # a limit beyond the levels: nothing to halve

"""Calibration: measured-data reading, the misfit, the posterior (features, surrogate,
likelihood, coverage on an analytic stand-in) and the coverage of the DEM posterior on
synthetic cases.

Durations (2 shared cores): the engine-free tests take seconds to about a minute (the
stand-in coverage samples 8 posteriors); the DEM coverage runs 28 quick triaxial tests
to 3 % strain.
"""
from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

from burrow import DATA, REPO
from burrow import measured as burrow_measured
from burrow import triaxial
from calibration import fit as cfit
from calibration import misfit as mf
from calibration import posterior

ENGINE = REPO / "results" / "engine" / "liggghts"
META = DATA / "ottawa_f65_leap2015" / "tests_meta.csv"


# ----------------------------------------------------------- measured data
def test_reader_returns_the_files_peak_values():
    """q at max |q|, its axial strain, the final eps_v and sigma3' match tests_meta.csv.

    Tolerances are the rounding of tests_meta.csv: q to 5 significant digits
    (rel 1e-4), strains to 3 decimals of a percent (abs 6e-5 as fractions),
    sigma3' to 0.01 kPa.
    """
    meta = pd.read_csv(META, comment="#").set_index("test_id")
    df = burrow_measured.read_leap(modes=("TC", "TE"))
    assert set(df["test"]) == set(meta.index)
    for name, g in df.groupby("test"):
        m = meta.loc[name]
        q = g["deviator_kPa"].to_numpy()
        i = int(np.argmax(np.abs(q)))
        assert q[i] == pytest.approx(m["q_peak_signed_kPa"], rel=1e-4), name
        assert g["axial_strain"].iloc[i] == pytest.approx(m["eps_a_at_q_peak_pct"] / 100, abs=6e-5), name
        assert g["volumetric_strain"].iloc[-1] == pytest.approx(m["eps_v_end_pct"] / 100, abs=6e-5), name
        assert g["sigma3_kPa"].iloc[0] == pytest.approx(m["sigma3_eff_start_kPa"], abs=0.01), name
        assert len(g) == m["n_rows"], name


def test_targets_are_the_loose_tc_tests():
    targets = cfit.load_targets(triaxial.load_cfg())
    assert sorted(targets) == [100.0, 200.0, 300.0]
    for s3, g in targets.items():
        assert g["test"].iloc[0] == f"ottawa_f65_TC_e724_s{int(s3)}"
        assert (g["mode"] == "TC").all() and (g["e0"] == 0.724).all()
        # effective confining stress = total horizontal - pore pressure
        assert g["sigma3_kPa"].iloc[0] == pytest.approx(s3, rel=1e-3)


def test_measured_file_with_missing_column_stops(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("test,sigma3_kPa,axial_strain,volumetric_strain\nA,100,0,0\nA,100,0.01,0.001\nA,100,0.02,0.0\n")
    cfg = copy.deepcopy(triaxial.load_cfg())
    cfg["calibration"]["measured"]["file"] = str(bad)
    with pytest.raises(burrow_measured.MeasuredDataError, match="missing column.*deviator_kPa"):
        cfit.load_targets(cfg)


def test_no_measured_test_at_a_pressure(tmp_path):
    cfg = copy.deepcopy(triaxial.load_cfg())
    cfg["calibration"]["measured"]["sigma3_kPa"] = [150]
    with pytest.raises(burrow_measured.MeasuredDataError, match="no measured test at 150"):
        cfit.load_targets(cfg)


# ------------------------------------------------------------------ misfit
def _curve(ea, q, ev, s3=100.0):
    return pd.DataFrame({"axial_strain": ea, "deviator_kPa": q, "volumetric_strain": ev, "sigma3_kPa": s3})


def test_misfit_zero_for_identical_curves_and_analytic_offsets():
    ea = np.linspace(0, 0.2, 81)
    q = 300 * (1 - np.exp(-ea / 0.02))
    ev = 0.01 * np.sin(ea / 0.2 * np.pi) - 0.2 * ea
    meas = _curve(ea, q, ev)
    assert mf.misfit(meas, meas) == 0.0
    # eps_v shifted by delta: e_v = delta / range exactly, e_q = 0
    d = 0.003
    parts = mf.misfit_parts(_curve(ea, q, ev + d), meas)
    assert parts["deviator"] == pytest.approx(0.0, abs=1e-12)
    assert parts["volumetric"] == pytest.approx(d / (ev.max() - ev.min()), rel=1e-9)
    assert parts["total"] == pytest.approx(0.5 * parts["volumetric"], rel=1e-12)
    # q scaled by 1.1: e_q = 0.1 rms(q/s3) / max(q/s3) on the 0.25 % grid
    g = np.arange(81) * 0.0025
    r = np.interp(g, ea, q / 100.0)
    parts = mf.misfit_parts(_curve(ea, 1.1 * q, ev), meas, weights={"deviator": 1, "volumetric": 0})
    assert parts["total"] == pytest.approx(0.1 * np.sqrt(np.mean(r**2)) / r.max(), rel=1e-9)


def test_misfit_compares_only_the_common_strain_range():
    ea = np.linspace(0, 0.2, 81)
    meas = _curve(ea, 100 + 0 * ea, 0 * ea)
    short = _curve(ea[:41], 100 + 0 * ea[:41], 0 * ea[:41])
    assert mf.misfit_parts(short, meas)["strain_max"] == pytest.approx(0.1)
    assert mf.misfit(short, meas) == 0.0


# ------------------------------------------------------------ the posterior
def _standin_curve(theta, seed, s3, top=0.10):
    """An analytic stand-in of a triaxial curve with packing noise: stiffness from log10 E*,
    peak from friction and rolling resistance, dilatancy from rolling resistance and friction;
    a packing (seed) scales stiffness, strength and dilatancy together along the curve."""
    le, phi, mur = theta
    rng = np.random.default_rng([int(seed), int(s3)])
    ea = np.linspace(0, top, 41)
    k = 10 ** (le - 8.3) * 120 * (s3 / 100) ** -0.3 * (1 + 0.15 * rng.normal())
    peak = np.tan(np.radians(phi)) * (1.6 + 1.2 * mur) * (1 + 0.06 * rng.normal())
    r = peak * (1 - np.exp(-k * ea)) * (1 + 0.02 * rng.normal(size=ea.size))
    dil = 0.3 + 0.5 * mur + 0.01 * (phi - 27) + 0.05 * rng.normal()
    ev = 0.002 * (1 - np.exp(-ea / 0.005)) - 0.3 * dil * np.maximum(ea - 0.01, 0) + 3e-4 * rng.normal(size=ea.size)
    return pd.DataFrame({"axial_strain": ea, "deviator_kPa": r * s3, "volumetric_strain": ev})


def test_features_are_window_means_of_the_curve():
    ea = np.linspace(0, 0.2, 81)
    c = pd.DataFrame({"axial_strain": ea, "deviator_kPa": 200 * ea, "volumetric_strain": -ea})
    edges = posterior.windows(0.1)
    assert edges[0] == 0 and edges[-1] == pytest.approx(0.1) and np.all(np.diff(edges) > 0)
    f = posterior.features(c, 100.0, edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    n = len(mid)
    assert f[:n] == pytest.approx(2 * mid, rel=1e-9)       # q/sigma3 = 2 eps_a: its window mean
    assert f[n:] == pytest.approx(-mid, rel=1e-9)
    with pytest.raises(ValueError, match="covers axial strain"):
        posterior.features(c[c["axial_strain"] <= 0.05], 100.0, edges)


def test_surrogate_nugget_is_the_measured_packing_noise():
    """The GP nugget of each component is the packings' variance in it, not a fitted value."""
    s3s, edges = (100.0, 300.0), posterior.windows(0.10)
    model = lambda th, s: posterior.feature_vector({s3: _standin_curve(th, s, s3) for s3 in s3s}, edges)  # noqa: E731
    lo, hi = np.array([7.5, 15, 0.0]), np.array([9.0, 40, 1.0])
    x = cfit.design(list(zip(lo, hi)), 10, seed=1)
    y = np.array([model(t, 100 + i) for i, t in enumerate(x)])
    noise = np.array([model((lo + hi) / 2, s) for s in (1, 2, 3, 4, 5)])
    sur = posterior.Surrogate((x - lo) / (hi - lo), y, noise, len(edges) - 1)
    assert 1 <= sur.k <= 6
    u = np.random.default_rng(0).random((7, 3))
    mu, var = sur.predict(u)
    for j, gp in enumerate(sur.gps):
        assert gp.alpha == pytest.approx(sur.noise_cov[j, j])
        # the written-out prediction is sklearn's own
        m, sd = gp.predict(u, return_std=True)
        assert mu[:, j] == pytest.approx(m + gp.offset_, abs=1e-10)
        assert var[:, j] == pytest.approx(sd ** 2, abs=1e-10)
    # twice the packing spread: twice the noise sd of every feature (the whitening's scale)
    sur2 = posterior.Surrogate((x - lo) / (hi - lo), y, noise.mean(0) + 2 * (noise - noise.mean(0)), len(edges) - 1)
    assert sur2.sd / sur.sd == pytest.approx(2.0, rel=1e-9)
    # fewer than 3 packings: refused
    with pytest.raises(ValueError, match="at least 3 packings"):
        posterior.Surrogate((x - lo) / (hi - lo), y, noise[:2], len(edges) - 1)


def test_posterior_covers_the_truth_of_an_analytic_stand_in():
    """Coverage of the 90 % intervals on the stand-in (engine-free): 8 synthetic cases, each a
    known parameter set and a packing seed no fit saw; one design shared. A point estimate
    (zero width) holds the truth in none; the intervals must hold all three parameters in
    at least 6 of 8 cases, and no parameter may have an interval as wide as its whole box."""
    s3s, edges = (100.0, 300.0), posterior.windows(0.10)
    block = len(edges) - 1
    model = lambda th, s: posterior.feature_vector({s3: _standin_curve(th, s, s3) for s3 in s3s}, edges)  # noqa: E731
    names = ["log10_effective_modulus_Pa", "friction_deg", "rolling_friction"]
    lo, hi = np.array([7.5, 15, 0.0]), np.array([9.0, 40, 1.0])
    x = cfit.design(list(zip(lo, hi)), 12, seed=3)
    centre = (lo + hi) / 2
    y = np.array([model(t, 101 + i) for i, t in enumerate(x)])
    noise = np.array([model(centre, s) for s in (1, 2, 3, 4, 5)])
    sur = posterior.Surrogate(np.vstack([(x - lo) / (hi - lo), np.repeat([(centre - lo) / (hi - lo)], 5, 0)]),
                              np.vstack([y, noise]), noise, block)
    rng = np.random.default_rng(7)
    held, widths = 0, []
    for c in range(8):
        truth = lo + (0.15 + 0.7 * rng.random(3)) * (hi - lo)
        post = posterior.sample(sur, model(truth, 5000 + c), names, lo, hi, steps=1500, burn=500, seed=c)
        ci = np.array([post.summary()["credible_90"][n] for n in names])
        held += bool(np.all((ci[:, 0] <= truth) & (truth <= ci[:, 1])))
        widths.append(ci[:, 1] - ci[:, 0])
    print(f"stand-in coverage: {held} of 8; mean 90 % widths {np.mean(widths, axis=0)}")
    assert held >= 6
    assert np.all(np.mean(widths, axis=0) < 0.9 * (hi - lo))


def test_log_student_t_is_a_normalised_density():
    """The likelihood's density integrates to 1 (1-D, numerically) and tends to the normal for large nu."""
    from scipy.stats import norm

    r = np.linspace(-60, 60, 200001)[:, None]
    cov = np.full((len(r), 1, 1), 2.0)
    dens = np.exp(posterior.log_student_t(r, cov, 3.0))
    assert np.trapezoid(dens, r[:, 0]) == pytest.approx(1.0, abs=2e-3)
    big = posterior.log_student_t(np.array([[0.7]]), np.array([[[2.0]]]), 1e7)[0]
    assert big == pytest.approx(norm.logpdf(0.7, scale=np.sqrt(2.0)), abs=1e-5)


def test_readings_weighed_by_their_evidence_and_table1_inside():
    from calibration import report as crep

    fits = [{"reading": "a", "posterior": {"log_evidence": 0.0}}, {"reading": "b", "posterior": {"log_evidence": -np.log(3)}}]
    p = crep.reading_probabilities(fits)
    assert p["a"] == pytest.approx(0.75) and p["b"] == pytest.approx(0.25)
    inside = crep.table1_inside({"credible_90": {"friction_deg": [20, 30], "rolling_friction": [0.1, 0.5]}},
                                {"friction_deg": 27.0, "rolling_friction": 0.7})
    assert inside["friction_deg"]["inside_90"] and not inside["rolling_friction"]["inside_90"]


# ------------------------------------------------ synthetic coverage, DEM
COVERAGE_S3 = (100.0, 300.0)
COVERAGE_TRUTH = (18.0, 22.0, 26.0, 30.0, 33.0)   # friction (deg) of the 5 synthetic cases
COVERAGE_SEEDS = (901, 902, 903, 904, 905)         # their packings: no fit sees them


@pytest.mark.engine
@pytest.mark.slow
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_dem_posterior_covers_the_truth_of_synthetic_cases(tmp_path):
    """The project's model (quick preset, 400 grains, to 3 % axial strain, 100 and 300 kPa)
    at 5 known frictions, each at a packing seed no fit saw, is the "measured" data. One
    design (5 Latin-hypercube frictions in [15, 35] deg, seeds 101-105) and the noise (4
    packings at 25 deg) are shared by the 5 cases. The 90 % interval must hold the truth
    in at least 4 of the 5 (a point estimate holds it in none)."""
    preset = {"base": "quick", "final_axial_strain": 0.03}
    truths = triaxial.simulate_many([({"friction_deg": f}, s3, s) for f, s in zip(COVERAGE_TRUTH, COVERAGE_SEEDS)
                                     for s3 in COVERAGE_S3], max_workers=2, preset=preset, cache_root=tmp_path)
    held, report = 0, []
    for i, f in enumerate(COVERAGE_TRUTH):
        target = {s3: truths[2 * i + j].assign(test=f"synthetic_{f:g}") for j, s3 in enumerate(COVERAGE_S3)}
        res = cfit.calibrate({"friction_deg": [15, 35]}, {}, target, preset, n_design=5,
                             noise_point={"friction_deg": 25.0}, noise_seeds=[1, 2, 3, 4], workers=2,
                             cache_root=tmp_path, sampler={"steps": 1500, "burn": 500})
        lo, hi = res["posterior"]["credible_90"]["friction_deg"]
        held += lo <= f <= hi
        report.append((f, round(lo, 2), round(hi, 2), round(res["posterior"]["most_probable"]["friction_deg"], 2)))
    print(f"DEM coverage: {held} of 5; (truth, 90 % low, high, most probable): {report}")
    assert held >= 4, report
    assert all(h - lo < 20.0 for _, lo, h, _ in report), report   # narrower than the box (20 deg)


def test_peak_friction_angle_and_dilatancy_of_an_analytic_curve():
    from burrow.triaxial import strength
    from calibration import report as crep

    x = np.linspace(0, 0.2, 201)
    q = 300 * np.minimum(x / 0.05, 1.0)                          # peak q = 300 kPa at sigma3 = 100 kPa
    ev = np.where(x < 0.02, 0.1 * x, 0.002 - 0.4 * (x - 0.02))   # dilatancy 0.4 after contraction
    c = pd.DataFrame({"axial_strain": x, "deviator_kPa": q, "volumetric_strain": ev, "test": "t"})
    s = strength.summary(c, 100.0)
    assert s["phi_peak_deg"] == pytest.approx(math.degrees(math.asin(300 / 500)), abs=0.05)   # 36.87 deg
    assert s["max_dilatancy"] == pytest.approx(0.4, rel=0.02)
    sim = c.assign(deviator_kPa=q * 1.1, volumetric_strain=np.where(x < 0.02, 0.1 * x, 0.002 - 0.5 * (x - 0.02)))
    pt = crep.per_test({"measured": {100.0: c}, "fitted": {100.0: sim}})["100"]
    phi_sim = math.degrees(math.asin(330 / 530))
    assert pt["phi_peak_error_deg"] == pytest.approx(phi_sim - math.degrees(math.asin(0.6)), abs=0.05)
    assert pt["dilatancy_rel_error"] == pytest.approx(0.25, abs=0.01)

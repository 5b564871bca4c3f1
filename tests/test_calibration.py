"""Calibration: measured-data reading, the misfit, the optimiser, and a synthetic recovery.

Durations (2 shared cores): everything but the last test takes < 5 s; the
synthetic recovery runs 7 quick triaxial tests to 10 % strain (about 1-1.5 min).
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
from calibration import optimise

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


# --------------------------------------------------------------- optimiser
def test_optimiser_finds_the_minimum_of_a_noisy_bowl():
    """2-D bowl with 1 % noise, 20 evaluations in batches of 4: within 0.1 of (0.3, -0.5)."""
    rng = np.random.default_rng(3)

    def f(points):
        return [float((x[0] - 0.3) ** 2 + 2 * (x[1] + 0.5) ** 2 + 0.01 * rng.normal()) for x in points]

    res = optimise.minimise(f, [(-1, 1), (-1, 1)], n_evals=20, batch=4, seed=1)
    assert len(res.ys) == 20
    assert abs(res.x_best[0] - 0.3) < 0.1 and abs(res.x_best[1] + 0.5) < 0.1


def test_optimiser_uses_start_points_first():
    seen = []

    def f(points):
        seen.extend(points)
        return [float(np.sum(np.asarray(p) ** 2)) for p in points]

    optimise.minimise(f, [(-1, 1)], n_evals=5, batch=2, start=[[0.7]])
    assert seen[0][0] == pytest.approx(0.7)


# ------------------------------------------------ synthetic target recovery
@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_recovers_known_friction_from_a_synthetic_target(tmp_path):
    """Target = the model's own curve at friction 21 deg (quick preset, 100 kPa, 10 % strain).

    Fitting the friction alone in [12, 35] deg with 6 evaluations (Table 1's 27
    deg first, then a design point and two rounds of 2) must come back within
    2.5 deg. Why that tolerance: the packing is the same for every friction
    (the growth is frictionless), so the misfit is exactly 0 at 21 deg, but a
    400-particle curve is noisy enough that neighbouring frictions within a
    couple of degrees fit almost as well.
    """
    preset = {"base": "quick", "final_axial_strain": 0.10}
    truth = 21.0
    target = triaxial.simulate({"friction_deg": truth}, 100.0, preset=preset, cache_root=tmp_path)
    target = target.assign(test="synthetic")
    res = cfit.fit({"friction_deg": [12, 35]}, {}, {100.0: target}, preset, n_evals=6, batch=2,
                   start=[{"friction_deg": 27.0}], workers=2, cache_root=tmp_path)
    got = res["best"]["params"]["friction_deg"]
    tried = [(round(e["params"]["friction_deg"], 2), round(e["misfit"], 4)) for e in res["evaluations"]]
    print(f"synthetic recovery: truth {truth}, fitted {got:.2f} deg; (friction, misfit) tried: {tried}")
    assert len(res["evaluations"]) == 6
    assert abs(got - truth) <= 2.5, f"fitted {got:.2f} deg, truth {truth} deg; tried {tried}"
    assert res["best"]["misfit"] < res["evaluations"][0]["misfit"]  # better than the start (27 deg)
    assert math.isfinite(res["best"]["misfit"])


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

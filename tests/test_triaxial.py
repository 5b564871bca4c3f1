"""The drained triaxial test (burrow/triaxial/ + liggghts_inputs/in.triaxial.liggghts).

One real run (quick preset: 400 particles, 20 % axial strain, about 15-20 s on
one core) is shared by the tests through a session fixture; bad input is
refused before anything runs.

The specimen is "dense": radius expansion without friction (the paper's
preparation) to a target void ratio of 0.60. In a box only five grains wide the
expansion jams above that (wall effect), so the consolidated void ratio is
about 0.73, but it is still far denser than a frictional packing of these
grains (about 1.0 when grown with the contact friction), and it behaves dense.
"""
from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest

from burrow import REPO
from burrow import contact, triaxial

ENGINE = REPO / "results" / "engine" / "liggghts"

SIGMA3 = 100.0
DENSE = {"void_ratio": 0.60}
PRESET = {"base": "quick", "growth_friction_deg": 0}


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("triaxial_cache")


@pytest.fixture(scope="session")
def dense_run(cache):
    if not ENGINE.exists():
        pytest.skip("engine not built")
    return triaxial.simulate(DENSE, SIGMA3, preset=PRESET, seed=1, cache_root=cache, return_meta=True)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("s3", [0.0, -100.0, float("nan")])
def test_confining_pressure_must_be_positive(s3, tmp_path):
    with pytest.raises(triaxial.TriaxialError, match="sigma3_kPa"):
        triaxial.simulate({}, s3, cache_root=tmp_path)
    assert not any(tmp_path.iterdir()), "nothing may run on bad input"


def test_dynamic_strain_rate_is_refused(tmp_path):
    # 1e5 /s at 100 kPa: I = 1e5 * 2.2e-4 * sqrt(2650/1e5) = 3.6, far beyond quasi-static
    with pytest.raises(triaxial.TriaxialError, match="inertial number.*dynamic"):
        triaxial.simulate({}, 100.0, preset={"base": "quick", "strain_rate_per_s": 1.0e5}, cache_root=tmp_path)
    assert not any(tmp_path.iterdir())


def test_unknown_parameter_is_named(tmp_path):
    with pytest.raises(ValueError, match="friction_angle"):
        triaxial.simulate({"friction_angle": 30}, 100.0, cache_root=tmp_path)


def test_out_of_range_parameter(tmp_path):
    with pytest.raises(triaxial.TriaxialError, match=r"friction_deg = 95.0 out of range"):
        triaxial.simulate({"friction_deg": 95}, 100.0, cache_root=tmp_path)


def test_bad_preset_setting_names_it(tmp_path):
    with pytest.raises(triaxial.TriaxialError, match="servo_gain"):
        triaxial.simulate({}, 100.0, preset={"base": "quick", "servo_gain": 5.0}, cache_root=tmp_path)


def test_inertial_number_definition():
    # I = rate d50 sqrt(rho / p): the rate from I and back
    pre = triaxial.resolve_preset("quick")
    rate, i = triaxial.strain_rate(pre, 200.0, 2.0e-4, 2650.0)
    assert i == pre["inertial_number"]
    assert rate * 2.0e-4 * np.sqrt(2650.0 / 2.0e5) == pytest.approx(i, rel=1e-12)


def test_deck_takes_the_contact_law_timestep_and_rolling_model():
    """One timestep rule everywhere: the deck gets dt from burrow.contact, it has no rule of its own."""
    cfg = triaxial.load_cfg()
    pre = triaxial.resolve_preset("quick", cfg)
    params = triaxial.normalise_params({"kratio": 0.5}, cfg)  # ks > kn: ks is the stiffer spring
    spec = triaxial.sample_specimen(pre, params["void_ratio"], 1)
    v, _, _ = triaxial.deck_variables(params, 100.0, pre, spec, cfg)
    rho = float(cfg["contact"]["density_kg_m3"])
    r_min = 0.5 * float(spec["d"].min())
    k = np.pi * r_min * params["effective_modulus_Pa"] / 0.5
    m = rho * 4 / 3 * np.pi * r_min ** 3
    assert v["dt"] == pytest.approx(cfg["contact"]["timestep_fraction"] * np.sqrt(m / k), rel=1e-12)
    assert v["dt"] == contact.timestep(cfg["contact"]["timestep_fraction"], r_min, rho,
                                       params["effective_modulus_Pa"], 0.5)
    assert v["rolling"] == "rrlinear"
    deck = triaxial.DECK.read_text()
    assert re.search(r"^variable dt +index", deck, re.M) and "sqrt(${mmin}" not in deck
    assert "rolling_friction rrlinear" not in deck  # the model is the ${rolling} variable


# ------------------------------------------------------------- the real run

@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_curve_layout_and_grid(dense_run):
    curve, meta = dense_run
    assert list(curve.columns) == list(triaxial.CURVE_COLUMNS)
    pre = meta["preset"]
    step = pre["output_strain_increment"]
    n = int(round(pre["final_axial_strain"] / step))
    assert len(curve) == n + 1
    np.testing.assert_allclose(curve["axial_strain"], step * np.arange(n + 1), atol=1e-12)
    assert curve["axial_strain"].iloc[-1] >= 0.20
    assert meta["inertial_number"] <= triaxial.load_cfg()["calibration"]["max_inertial_number"]
    assert meta["particles"] == pre["particles"]


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_servo_holds_confining_stress_within_2_percent(dense_run):
    """Every output row (the lateral-plate stress averaged over 0.25 % of strain) within 2 %.

    The row average filters the contact-by-contact noise of the plate force
    (a 400-particle specimen has a few tens of plate contacts); the 2 % is the
    issue's requirement. Both lateral directions are checked, from the raw rows.
    """
    curve, meta = dense_run
    dev = np.abs(curve["sigma3_kPa"] / SIGMA3 - 1.0)
    assert dev.max() < 0.02, f"lateral stress off by {100 * dev.max():.2f} % at eps_a = {curve['axial_strain'][dev.idxmax()]}"
    import pandas as pd

    raw = pd.read_csv(os.path.join(meta["run_dir"], "shear_raw.csv"))
    sx = 0.5 * (raw["sxlo"] + raw["sxhi"]) / 1e3
    sy = 0.5 * (raw["sylo"] + raw["syhi"]) / 1e3
    assert np.max(np.abs(sx / SIGMA3 - 1)) < 0.02
    assert np.max(np.abs(sy / SIGMA3 - 1)) < 0.02
    # consolidation reached sigma3 isotropically before shearing
    assert meta["consolidation_stress_error"] < meta["preset"]["consolidation_tolerance"] * 2


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_dense_specimen_peaks_and_softens(dense_run):
    curve, _ = dense_run
    q = curve["deviator_kPa"].to_numpy()
    ea = curve["axial_strain"].to_numpy()
    i_peak = int(np.argmax(q))
    # rises: from about 0 at the start to the peak
    assert abs(q[0]) < 0.1 * q[i_peak]
    assert q[i_peak] > 2.0 * SIGMA3  # stress ratio > 3 (friction angle > 30 deg)
    # peaks early and softens: over 12-20 % strain q is on average >= 8 % below the peak.
    # (A 400-grain specimen's q at large strain wanders by +-10 % as force chains
    # collapse and rebuild, so a band average, not the last point, is compared;
    # measured runs: peak at 6-9 % strain, band mean 0.73-0.82 of the peak.)
    assert ea[i_peak] < 0.12
    assert np.mean(q[(ea >= 0.12) & (ea <= 0.20)]) < 0.92 * q[i_peak]


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_dense_specimen_turns_dilative(dense_run):
    curve, _ = dense_run
    ev = curve["volumetric_strain"].to_numpy()
    ea = curve["axial_strain"].to_numpy()
    # contracts first (eps_v > 0 at small strain), then dilates well past the start volume
    assert ev[(ea > 0) & (ea <= 0.01)].max() > 0
    assert ev[-1] < -0.02
    i_max = int(np.argmax(ev))
    assert ea[i_max] < 0.05


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_volumetric_strain_from_plate_positions(dense_run):
    """eps_v of the curve = 1 - V/V0 with V = Lx Ly Lz of the plate positions."""
    curve, meta = dense_run
    import pandas as pd

    raw = pd.read_csv(os.path.join(meta["run_dir"], "shear_raw.csv"))
    v0 = meta["consolidated_Lx_m"] * meta["consolidated_Ly_m"] * meta["consolidated_Lz_m"]
    v = raw["Lx"] * raw["Ly"] * raw["Lz"]
    # row averages of a product vs product of averages: agree to 1e-4 over a row
    np.testing.assert_allclose(raw["ev"], 1 - v / v0, atol=2e-4)
    ea = 1 - raw["Lz"] / meta["consolidated_Lz_m"]
    np.testing.assert_allclose(raw["ea"], ea, atol=2e-4)


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_second_call_is_a_cache_hit(dense_run, cache):
    curve, meta = dense_run
    before = sorted(p.name for p in cache.iterdir())
    mtime = os.stat(os.path.join(meta["run_dir"], "curve.csv")).st_mtime_ns
    again, meta2 = triaxial.simulate(DENSE, SIGMA3, preset=PRESET, seed=1, cache_root=cache, return_meta=True)
    assert meta2["run_dir"] == meta["run_dir"]
    assert sorted(p.name for p in cache.iterdir()) == before
    assert os.stat(os.path.join(meta["run_dir"], "curve.csv")).st_mtime_ns == mtime
    assert again.equals(curve)
    info = json.loads(open(os.path.join(meta["run_dir"], "meta.json")).read())
    assert info["params"]["void_ratio"] == DENSE["void_ratio"]

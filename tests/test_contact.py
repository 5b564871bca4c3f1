"""The contact law's numbers (burrow.contact) against SPEC.md section 3's formulas,
and the one timestep rule every stage uses."""
from __future__ import annotations

import math

import pytest

from burrow import contact

E = 2.0e8


def test_kn_pair_is_deformability_form():
    # rbar = min(R1, R2), L = R1 + R2
    assert contact.kn_pair(0.002, 0.003, E) == pytest.approx(math.pi * 0.002 ** 2 * E / 0.005, rel=1e-15)
    assert contact.kn_pair(0.003, 0.002, E) == contact.kn_pair(0.002, 0.003, E)


def test_kn_wall_is_pi_r_e():
    assert contact.kn_wall(0.002, E) == pytest.approx(math.pi * 0.002 * E, rel=1e-15)
    # twice the pair form with equal radii
    assert contact.kn_wall(0.002, E) == pytest.approx(2 * contact.kn_pair(0.002, 0.002, E), rel=1e-15)


@pytest.mark.parametrize("ratio,reading,expected", [(0.2, "ks_over_kn", 5.0), (0.2, "kn_over_ks", 0.2),
                                                    (2.5, "kn_over_ks", 2.5)])
def test_kratio_readings(ratio, reading, expected):
    assert contact.kratio(ratio, reading) == pytest.approx(expected, rel=1e-15)
    kn = 1000.0
    assert contact.ks(kn, contact.kratio(ratio, reading)) == pytest.approx(kn / expected, rel=1e-15)


@pytest.mark.parametrize("ratio,reading,match", [(0.2, "ks/kn", "stiffness_ratio_reading.*allowed: ks_over_kn"),
                                                 (0.0, "ks_over_kn", "stiffness_ratio.*allowed: > 0")])
def test_bad_kratio_settings_are_named(ratio, reading, match):
    with pytest.raises(contact.ContactLawError, match=match):
        contact.kratio(ratio, reading)


def test_kr_is_ks_rbar2():
    ks = 1234.0
    assert contact.kr(ks, 0.002, 0.003) == pytest.approx(ks * (0.002 * 0.003 / 0.005) ** 2, rel=1e-15)
    assert contact.kr(ks, 0.002) == pytest.approx(ks * 0.002 ** 2, rel=1e-15)  # wall: Rbar = R


@pytest.mark.parametrize("kratio", [5.0, 1.0, 0.2])
def test_timestep_is_lightest_grain_on_its_stiffest_contact(kratio):
    r_min, rho, frac = 0.001, 2650.0 * 100, 0.2
    m = 4.0 / 3.0 * math.pi * r_min ** 3 * rho
    kn = math.pi * r_min * E
    k = max(kn, kn / kratio)
    assert contact.timestep(frac, r_min, rho, E, kratio) == pytest.approx(frac * math.sqrt(m / k), rel=1e-14)
    # every contact of that grain is softer: pairs with any partner, the wall's ks
    for r2 in (r_min, 2 * r_min, 10 * r_min):
        assert contact.kn_pair(r_min, r2, E) < contact.critical_stiffness(r_min, E, kratio)
    # a larger grain on a wall is stiffer but heavier: its own step is longer
    r = 3 * r_min
    assert math.sqrt(contact.sphere_mass(r, rho) / contact.critical_stiffness(r, E, kratio)) > \
        math.sqrt(m / k)


def test_timestep_honours_mass_scaling():
    base = contact.timestep(0.2, 0.001, 2650.0, E, 5.0)
    assert contact.timestep(0.2, 0.001, 2650.0 * 100, E, 5.0) == pytest.approx(10 * base, rel=1e-14)


def test_stages_share_the_rule():
    """sample preparation and the study runs call the same function on their own density:
    the study's is the material's x study.mass_scaling, whatever the bed was prepared at."""
    from study import stages

    cfg = {"contact": {"timestep_fraction": 0.2, "effective_modulus_Pa": E, "stiffness_ratio": 2.0,
                       "stiffness_ratio_reading": "kn_over_ks", "density_kg_m3": 2650.0},
           "study": {"mass_scaling": 4.0}}
    expected = contact.timestep(0.2, 0.001, 2650.0 * 4, E, 2.0)
    for bed_scaling in (1.0, 10.0):
        report = {"r_min_m": 0.001, "r_max_m": 0.003, "density_kg_m3": 2650.0 * bed_scaling,
                  "density_scaling": bed_scaling, "gravity_m_s2": 9.81 / bed_scaling}
        assert stages.timestep(cfg, report) == pytest.approx(expected, rel=1e-15)
        # gravity in the study decks keeps the weights physical at the study's density
        assert stages.study_gravity(cfg, report) == pytest.approx(9.81 / 4.0, rel=1e-15)


def test_rolling_model_setting():
    assert contact.rolling_model({}) == "rrlinear"
    assert contact.rolling_model({"rolling_model": "epsd2"}) == "epsd2"
    with pytest.raises(contact.ContactLawError, match="contact.rolling_model.*allowed: rrlinear"):
        contact.rolling_model({"rolling_model": "cdt"})

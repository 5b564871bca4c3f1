"""The inertial number of the study stages (burrow/inertial.py) and its check."""
import math

import pytest

from burrow import config as burrow_config
from burrow import inertial


def test_inertial_number_by_hand():
    # GDR MiDi: I = gamma_dot d sqrt(rho / p)
    assert inertial.inertial_number(4.0, 5e-3, 2650.0, 2650.0) == pytest.approx(0.02, rel=1e-12)
    assert inertial.inertial_number(4.0, 5e-3, 2650.0, 0.0) == math.inf
    assert inertial.geostatic_stress(0.4, 2650.0, 0.1, 10.0) == pytest.approx(0.6 * 2650 * 10 * 0.1)
    # the opening's shear rate is the radial rate over the radius
    assert inertial.shear_rate("opening", 0.01, 0.025) == pytest.approx(2 * inertial.shear_rate("uplift", 0.01, 0.025))


def test_quick_scale_is_dynamic_and_says_so():
    """The issue's figure for the quick scale: I about 0.6 at 10 cm depth
    (D50 11 mm, density x 100, 10 cm/s on a 25 mm cone)."""
    cfg = burrow_config.load(overrides={"scale": "quick"})
    i = inertial.stage_inertial_number(cfg, "penetration", d50_m=11e-3, porosity=0.412, rho_bed_kg_m3=2650.0,
                                       diameter_m=25e-3, tip_depth_m=0.1)
    assert 0.5 < i < 0.7
    assert inertial.stage_inertial_number(cfg, "burial", d50_m=11e-3, porosity=0.412, rho_bed_kg_m3=2650.0,
                                          diameter_m=25e-3, tip_depth_m=0.1) is None
    # density scaling raises I as its square root
    unscaled = dict(cfg, study=dict(cfg["study"], mass_scaling=1))
    i1 = inertial.stage_inertial_number(unscaled, "penetration", d50_m=11e-3, porosity=0.412,
                                        rho_bed_kg_m3=2650.0, diameter_m=25e-3, tip_depth_m=0.1)
    assert i / i1 == pytest.approx(10.0)


def test_density_scaling_above_the_limit_is_refused():
    with pytest.raises(burrow_config.ConfigError,
                       match=r"study\.mass_scaling: 100 puts the penetration at an inertial number .* "
                             r"above study\.max_inertial_number = 0\.01 \(allowed: mass_scaling <= "):
        burrow_config.load(overrides={"scale": "quick", "study": {"mass_scaling": 100, "max_inertial_number": 0.01}})
    # unscaled, the paper's kinematics are run as set, whatever their I
    cfg = burrow_config.load(overrides={"scale": "paper", "study": {"max_inertial_number": 1e-4}})
    assert cfg["study"]["mass_scaling"] == 1

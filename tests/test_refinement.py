"""Local particle refinement of the bed (issue 11, lever 3): a fine zone around the
axis with the scale's grains, coarser grains beyond it, in one bed.

Plan-level checks (no engine): the zones, their gradings, the solid volume, the
timestep and the absence of any overlap at generation; a bad radius is refused
naming the setting and its range. One small real bed checks that the decks take
a refined bed and that the zones stay apart after deposition.
"""
from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from burrow import config
from burrow import psd as psdmod
from burrow.config import ConfigError
from sample import plan as planmod

# a chamber wide enough for two zones of the quick grading (D about 0.21 m)
WIDE = dict(particles=6000, bed_height_to_diameter=0.8)


def cfg_with(**sample):
    return config.load(overrides={"scale": "quick", "scales": {"quick": {"sample": WIDE | sample}}})


def make(**sample):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", planmod.ChamberWarning)
        return planmod.make_plan(cfg_with(**sample))


@pytest.fixture(scope="module")
def uniform():
    return make()


@pytest.fixture(scope="module")
def refined():
    return make(refinement_radius_m=0.045, coarse_factor=2.0)


def test_uniform_bed_has_no_zones(uniform):
    assert uniform.refinement is None and not uniform.zone.any()
    assert uniform.measure_radius_m == uniform.chamber_radius_m
    assert "fine_particles" not in uniform.summary()


def test_refined_bed_keeps_the_chamber_and_the_solid(uniform, refined):
    assert refined.chamber_radius_m == uniform.chamber_radius_m
    assert refined.bed_height_expected_m == uniform.bed_height_expected_m
    vol = lambda d: np.sum(np.pi / 6 * d**3)  # noqa: E731
    # the coarse zone's count is drawn from the mean volume: the solid agrees within a few per cent
    assert vol(refined.diameters_m) == pytest.approx(vol(uniform.diameters_m), rel=0.05)
    s = refined.summary()
    assert s["fine_particles"] + s["coarse_particles"] == refined.n < uniform.n
    # the fine zone holds its share of the uniform bed's grains, (R_f / R)^2
    assert s["fine_particles"] == round(uniform.n * (0.045 / uniform.chamber_radius_m) ** 2)
    assert refined.measure_radius_m == 0.045


def test_zones_have_their_gradings(refined):
    fine = refined.diameters_m[refined.zone == 0]
    coarse = refined.diameters_m[refined.zone == 1]
    target_f = refined.psd
    target_c = refined.refinement["coarse_psd"]
    assert psdmod.d50(target_c) == pytest.approx(2.0 * psdmod.d50(target_f), rel=1e-9)
    # grains are numbered fine first (the bed's zone is read back from the ids)
    assert np.all(refined.zone[: fine.size] == 0)
    # each zone's draw follows its own mass curve (KS by mass, loose: a few hundred grains)
    assert psdmod.ks_distance(target_f, fine, by="mass") < 0.15
    assert psdmod.ks_distance(target_c, coarse, by="mass") < 0.15
    # the timestep is the fine grains': the coarse ones are heavier on a stiffer spring
    assert refined.r_min == pytest.approx(fine.min() / 2)


def test_zones_start_apart_and_nothing_overlaps(refined):
    p = refined
    r0 = 0.5 * p.initial_radius_factor * p.diameters_m
    rho = np.hypot(p.sites[:, 0], p.sites[:, 1])
    r_f = p.refinement["radius_m"]
    fine = p.zone == 0
    assert np.all(rho[fine] + r0[fine] <= r_f + 1e-12)
    assert np.all(rho[~fine] - r0[~fine] >= r_f - 1e-12)
    assert np.all(rho + r0 <= p.chamber_radius_m + 1e-12)
    assert np.all(p.sites[:, 2] - r0 >= 0)
    # no pair overlaps (brute force over neighbours within the largest diameter)
    from scipy.spatial import cKDTree

    tree = cKDTree(p.sites)
    pairs = np.array(sorted(tree.query_pairs(2 * r0.max())))
    gap = np.linalg.norm(p.sites[pairs[:, 0]] - p.sites[pairs[:, 1]], axis=1) - r0[pairs].sum(axis=1)
    assert gap.min() > 0


@pytest.mark.parametrize("setting,value,allowed", [
    ("refinement_radius_m", 0.5, "range ["),      # beyond the chamber
    ("refinement_radius_m", 0.001, "range ["),    # under two fine cells
    ("refinement_radius_m", 0.045, "too narrow"),  # with coarse_factor 10 below: no room for coarse cells
])
def test_bad_refinement_is_refused_naming_the_setting(setting, value, allowed):
    """A radius outside its range, or a chamber with no room for two zones."""
    over = {"refinement_radius_m": value} | ({"coarse_factor": 10.0} if allowed == "too narrow" else {})
    with pytest.raises(ConfigError) as err:
        make(**over)
    msg = str(err.value)
    assert f"sample.{setting}" in msg and allowed in msg, msg


def test_refinement_is_checked_before_any_run():
    """The cheap pre-flight check (what Snakemake runs at parse time) refuses it too."""
    with pytest.raises(ConfigError, match="sample.refinement_radius_m"):
        planmod.check_settings(cfg_with(refinement_radius_m=0.002, coarse_factor=2.0))


def test_paper_scale_is_refined_and_the_uniform_bed_is_a_setting():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", planmod.ChamberWarning)
        paper = config.load(overrides={"scale": "paper"})
        uniform = config.load(overrides={"scale": "paper", "set": "sample.refinement_radius_m=null"})
    assert paper["sample"]["refinement_radius_m"] is not None
    assert uniform["sample"]["refinement_radius_m"] is None and uniform["sample"]["particles"] == 343125
    p = planmod.make_plan(paper)
    # the paper's grains where the forces are made, the paper's chamber
    assert p.d50_m == pytest.approx(5.63e-3, rel=0.01)
    assert 2 * p.chamber_radius_m >= 0.38 and p.bed_height_expected_m >= 0.33
    assert p.n < 343125 / 4


@pytest.mark.engine
def test_small_refined_bed_deposits_with_its_zones_apart(engine, tmp_path):
    from sample import measure
    from sample.prepare import prepare

    small = dict(particles=2500, bed_height_to_diameter=1.2, refinement_radius_m=0.03, coarse_factor=1.5,
                 deposition_friction_deg=7.0, deposition_time_s=0.15, equilibrium_time_s=0.02,
                 expansion_stages=4, core_margin_d50=1)
    cfg = config.load(overrides={"scale": "quick", "scales": {"quick": {"sample": small}}})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", planmod.ChamberWarning)
        rep = prepare(cfg, tmp_path / "bed", binary=engine)
        p = planmod.make_plan(cfg)
    assert rep["particles"] == p.n == rep["fine_particles"] + rep["coarse_particles"]
    assert rep["refinement_radius_m"] == 0.03 and rep["coarse_factor"] == 1.5
    atoms, _ = measure.read_dump(tmp_path / "bed" / "bed.dump")
    fine = atoms["id"] <= rep["fine_particles"]
    # the ids carry the zones: the radii of the fine ids are the fine draw's
    assert 2 * atoms["radius"][fine].max() == pytest.approx(p.diameters_m[p.zone == 0].max(), rel=1e-6)
    # deposition mixes the interface (fines sift into the coarse skeleton's voids) over
    # about one coarse grain: 99 % of each zone stays within it (measured at the paper's
    # grains, 0.15 m chamber, R_f 0.04 m, x3: 99.9 % of the fines, 100 % of the coarse)
    rho = np.hypot(atoms["x"], atoms["y"])
    d_c = 2 * atoms["radius"][~fine].max()
    assert np.mean(rho[fine] < 0.03 + d_c) >= 0.99 and np.mean(rho[~fine] > 0.03 - d_c) >= 0.99
    assert rep["coarse_inside_refinement_radius"] == int(np.sum(~fine & (rho < 0.03)))
    # the core porosity is the fine zone's, the bulk the chamber's, both physical
    assert rep["core_radius_m"] < 0.03
    assert 0.3 < rep["porosity_core"] < 0.6 and 0.3 < rep["porosity_bulk"] < 0.6
    assert json.loads((tmp_path / "bed" / "sample_report.json").read_text())["porosity_measured_in"].startswith(
        "the fine zone")


def test_coarse_factor_outside_the_schema_is_a_configuration_error():
    with pytest.raises(ConfigError, match="sample.coarse_factor"):
        cfg_with(refinement_radius_m=0.045, coarse_factor=0.5)


def test_coarse_scale_buries_the_whole_penetrator_above_the_floor_check():
    """The coarse scale (sweep and cycle within about two hours): its planned tip
    depth (v_p t_p, where the removal burial puts the tip) puts the whole shell below
    the surface, and the planned bed leaves the floor check's 4 largest radii below
    the tip, so the stage plans accept it."""
    cfg = config.load(overrides={"scale": "coarse"})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", planmod.ChamberWarning)
        plan = planmod.make_plan(cfg)
    pen = cfg["penetration"]
    tip_depth = pen["speed_m_s"] * pen["duration_s"] - pen["start_height_m"]
    for case in cfg["cases"].values():
        assert tip_depth > (case["ls_mm"] + case["lc_mm"]) * 1e-3
    assert plan.bed_height_expected_m - tip_depth >= 4 * plan.r_max
    assert plan.refinement is not None and cfg["sweep"]["burial_method"] == "remove"


def test_clearance_counts_the_radii_of_the_grains_that_are_there():
    """The floor and wall clearances (study.geometry): a uniform bed keeps the
    old rule (4 largest radii); a refined bed counts the fine zone below the tip in
    the fine radius, and its width to the wall zone by zone."""
    from study import geometry as G

    uniform = {"r_max_m": 0.01}
    assert G.axis_r_max(uniform) == 0.01
    assert G.wall_reach(uniform, 0.1) == pytest.approx(0.1 - 4 * 0.01)
    refined = {"r_max_m": 0.02, "refinement_radius_m": 0.05, "coarse_factor": 2.0}
    assert G.axis_r_max(refined) == pytest.approx(0.01)
    # a coarse ring of 0.05 m holds 2.5 coarse radii; the other 1.5 are fine ones
    assert G.wall_reach(refined, 0.1) == pytest.approx(0.05 - 1.5 * 0.01)
    # a wide coarse ring holds all 4: the uniform rule in the coarse radius
    assert G.wall_reach(refined, 0.2) == pytest.approx(0.2 - 4 * 0.02)
    # a wider chamber never lets the surface reach less far
    reach = [G.wall_reach(refined, R) for R in np.linspace(0.05, 0.2, 31)]
    assert all(b >= a - 1e-12 for a, b in zip(reach, reach[1:]))

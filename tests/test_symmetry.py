"""study.symmetry (issue 30): the study in a half or a quarter of the chamber.

Engine-free: the rule (burrow/symmetry.py), the cut meshes (part volume x factor
= the whole's within 0.5 %), the wedge's bed plan, the forces x factor, the cut
stem of the cycle, the section on the mirror plane. With the engine: a small
study runs in each cut mode (the whole chamber's is the quick study of
tests/test_study.py), and (slow) the static check: a bed at rest around a
buried, unmoving penetrator gives the same lateral earth force on the quarter
shell x 4 as on the whole shell, within the packing spread.
"""
from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest

from burrow import config as burrow_config
from burrow import symmetry as sym
from burrow.config import ConfigError
from burrow.dump import Frame
from conftest import ENGINE, REPO

CUT = ("half", "quarter")


def quick(mode: str = "full", **sections) -> dict:
    raw = burrow_config.deep_merge(
        __import__("yaml").safe_load((REPO / "config" / "config.yaml").read_text()), {"scale": "quick"})
    raw = burrow_config.deep_merge(raw, {"study": {"symmetry": mode}, **sections})
    return burrow_config.resolve(raw)


def test_the_rule():
    assert [sym.factor(m) for m in sym.MODES] == [1, 2, 4]
    assert sym.deck_variables("full") == {} and sym.record("full") == {}
    assert sym.deck_variables("quarter") == {"mirror_x": 1, "mirror_y": 1}
    assert sym.deck_variables("half") == {"mirror_x": 0, "mirror_y": 1}
    assert sym.mode_of({}) == "full" and sym.mode_of(quick("half")) == "half"
    with pytest.raises(ConfigError, match="study.symmetry"):
        sym.mode_of({"study": {"symmetry": "eighth"}})
    with pytest.raises(ConfigError, match="study.symmetry"):
        burrow_config.resolve(burrow_config.deep_merge(
            __import__("yaml").safe_load((REPO / "config" / "config.yaml").read_text()),
            {"study": {"symmetry": "third"}}))
    with pytest.raises(ConfigError, match="prepared in 'full'"):
        sym.check_bed(quick("quarter"), {"particles": 10})
    assert sym.check_bed(quick("quarter"), {"symmetry": "quarter"}) == "quarter"
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.0]])
    assert sym.mode_of_points(pts) == "quarter"
    assert sym.mode_of_points(pts * [1, 1, 1] - [0.5, 0, 0]) == "half"
    assert sym.mode_of_points(pts - [0.5, 0.5, 0]) == "full"


def test_cut_meshes_volume_times_factor_is_the_whole():
    """The fusiform case (curved profile): shell and foot, each cut mode, at the quick scale's
    grain sizes with a 5 x looser deviation limit (fewer triangles: the cut is tested, not the sizes)."""
    from meshes import generate
    from meshes.profile import penetrators

    cfg = quick()
    m = generate.settings(dict(cfg["meshes"], max_deviation_fraction=0.1), cfg["sample"])
    p = penetrators({"cases": cfg["cases"], "meshes": m})["case2"]
    for part in generate.PARTS:
        whole = generate.mesh_part(p, part, m, "full")
        v_whole = generate.signed_volume(whole.nodes, whole.triangles)
        for mode in CUT:
            s = generate.mesh_part(p, part, m, mode)
            k = sym.factor(mode)
            v = k * generate.signed_volume(s.nodes, s.triangles)
            assert abs(v - v_whole) / v_whole < 5e-3, (part, mode, v, v_whole)
            assert abs(k * generate.area(s.nodes, s.triangles) - generate.area(whole.nodes, whole.triangles)) \
                < 5e-3 * generate.area(whole.nodes, whole.triangles)
            assert sym.mode_of_points(s.nodes) == mode
            assert s.max_deviation <= s.deviation_limit
            # open only along the cut: every edge in one triangle lies on a mirror plane
            e = np.sort(np.concatenate([s.triangles[:, [0, 1]], s.triangles[:, [1, 2]], s.triangles[:, [2, 0]]]), 1)
            edges, counts = np.unique(e, axis=0, return_counts=True)
            assert counts.max() == 2 and (counts == 1).any()
            ends = s.nodes[edges[counts == 1]]                   # (n, 2, 3)
            on_plane = (np.abs(ends[:, :, 0]).max(1) < 1e-12) | (np.abs(ends[:, :, 1]).max(1) < 1e-12)
            assert on_plane.all()
            # a shell part of about 1 / k of the triangles (the coarse foot's cut edges weigh more)
            assert part == "foot" or 0.5 / k < len(s.triangles) / len(whole.triangles) < 1.5 / k, (part, mode, len(s.triangles))


@pytest.mark.parametrize("refined", [False, True])
def test_wedge_bed_plan(refined):
    from sample.plan import make_plan

    extra = {"sample": {"refinement_radius_m": 0.025, "coarse_factor": 1.5, "core_margin_d50": 1.0}} if refined else {}
    full = make_plan(quick("full", **extra))
    for mode in CUT:
        k = sym.factor(mode)
        p = make_plan(quick(mode, **extra))
        assert p.symmetry == mode
        assert p.chamber_radius_m == full.chamber_radius_m
        # the lid: the whole's rule (a refined bed's lid may be raised to its generation height)
        assert p.chamber_height_m == full.chamber_height_m or refined
        assert p.chamber_height_m >= p.generation_height_m and p.chamber_height_m > 1.15 * p.bed_height_expected_m
        assert abs(p.n - full.n / k) <= 1 + (0.05 if refined else 0.0) * full.n / k   # the coarse count: from solid
        assert abs(p.bed_height_expected_m - full.bed_height_expected_m) < 0.02 * full.bed_height_expected_m
        r0 = 0.5 * p.diameters_m * p.initial_radius_factor
        assert sym.in_wedge(p.sites[:, 0], p.sites[:, 1], mode, r0 * (1 - 1e-9)).all()
        assert (np.hypot(p.sites[:, 0], p.sites[:, 1]) + r0 <= p.chamber_radius_m).all()
        assert p.summary()["symmetry_factor"] == k
        if refined:
            fine = p.zone == 0
            assert abs(fine.sum() - (full.zone == 0).sum() / k) <= 1 + 0.02 * fine.sum()
            assert (np.hypot(p.sites[fine, 0], p.sites[fine, 1]) <= 0.025).all()
    assert "symmetry_factor" not in full.summary()


def test_porosity_of_a_wedge_is_that_of_the_whole():
    """Spheres on a lattice in the chamber, and the quarter of them that lies in the
    wedge (none touching a plane): the same porosity within the lattice's granularity."""
    from sample import measure

    a, r, R = 0.01, 0.0049, 0.1
    g = (np.arange(-12, 13) + 0.5) * a
    X, Y, Z = np.meshgrid(g, g, np.arange(0, 20) * a + 0.5 * a, indexing="ij")
    keep = np.hypot(X, Y) < R - a
    atoms = {"x": X[keep], "y": Y[keep], "z": Z[keep], "radius": np.full(keep.sum(), r)}
    whole = measure.porosities(atoms, R, 2 * r, 2.0)
    q = sym.in_wedge(atoms["x"], atoms["y"], "quarter")
    part = measure.porosities({k: v[q] for k, v in atoms.items()}, R, 2 * r, 2.0, symmetry="quarter")
    assert abs(part["porosity_core"] - whole["porosity_core"]) < 0.01
    assert abs(part["porosity_bulk"] - whole["porosity_bulk"]) < 0.01


def test_forces_times_factor_and_the_raw_sums():
    from study import forces as F

    raw = np.array([[0, 0.0, *[0.0] * 8], [10, 0.01, *[0.0] * 8]])
    c = np.zeros((2, 15))
    c[:, 6] = [F.SHELL, F.FOOT]
    c[:, 7] = 0
    c[:, 11] = [-2.0, -3.0]                      # particles pushed down: meshes pushed up
    c[0, 12:15] = [1.0, 0.0, 0.0]                # normal force on the particle, outward
    walls = {0: c, 10: c}
    normals = np.array([[1.0, 0.0, 0.0]])
    kin = F.Kinematics("opening", 0.025)
    cols1, rows1 = F.forces_table(raw, walls, normals, kin)
    kin4 = F.Kinematics("opening", 0.025, symmetry_factor=4)
    cols4, rows4 = F.forces_table(raw, walls, normals, kin4)
    assert cols4[:len(cols1)] == cols1 and cols4[len(cols1):] == F.RAW_SUM_COLUMNS
    for name in ("foot_force_N", "shell_force_N", "expansion_force_N", "tip_resistance_kPa"):
        np.testing.assert_allclose(rows4[:, cols4.index(name)], 4 * rows1[:, cols1.index(name)])
    np.testing.assert_allclose(rows4[:, cols4.index("foot_force_part_N")], rows1[:, cols1.index("foot_force_N")])
    assert rows1[0, cols1.index("foot_force_N")] == 3.0 and rows4[0, cols4.index("expansion_force_N")] == 4.0


def test_cycle_stem_is_cut():
    from cycle.driver import stem_triangles

    whole = stem_triangles(0.01, 0.0, 0.05, 48)
    for mode in CUT:
        part = stem_triangles(0.01, 0.0, 0.05, 48, mode)
        assert len(part) * sym.factor(mode) == len(whole)
        assert sym.mode_of_points(part.reshape(-1, 3)) == mode
    np.testing.assert_array_equal(stem_triangles(0.01, 0.0, 0.05, 48, "full"), whole)


def test_section_on_the_mirror_plane():
    from postprocess import section

    rng = np.random.default_rng(3)
    n = 400
    x, y, z = rng.uniform(0.002, 0.05, n), rng.uniform(0.002, 0.05, n), rng.uniform(0, 0.1, n)
    cols = ("id", "x", "y", "z", "radius", "c_disp[3]")
    data = np.column_stack([np.arange(n), x, y, z, np.full(n, 0.002), rng.normal(size=n)])
    fr = Frame(0, np.zeros((3, 2)), cols, data)
    assert section.domain(fr) == "quarter"
    sec = section.displacement_section(fr, 0.01)
    sel = y < 0.01
    assert sec.x.size == 2 * sel.sum() and np.allclose(np.sort(sec.x), np.sort(np.concatenate([x[sel], -x[sel]])))
    assert "mirror plane y = 0" in section.caption(0.01, "quarter") and "mirrored" in section.caption(0.01, "quarter")
    fr_half = Frame(0, np.zeros((3, 2)), cols, np.column_stack([data[:, 0], x - 0.03, *data[:, 2:].T]))
    assert section.domain(fr_half) == "half"
    assert section.displacement_section(fr_half, 0.01).x.size == sel.sum()
    assert "mirrored" not in section.caption(0.01, "half")


# --------------------------------------------------------------------------- engine
def _bench():
    spec = importlib.util.spec_from_file_location("bench_symmetry", REPO / "benchmarks" / "bench_symmetry.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


SMALL = ("sample.particles=1000 penetration.duration_s=0.2 opening.duration_s=0.02 uplift.duration_s=0.02 "
         "study.max_inertial_number=10")


@pytest.mark.engine
@pytest.mark.parametrize("mode", CUT)
def test_small_study_runs_in_each_cut_mode(mode, tmp_path):
    """Bed, meshes, Set 1 and Set 2 of a small quick-scale wedge (1,000 grains / factor)."""
    if not ENGINE.exists():
        pytest.skip("engine not built")
    from burrow.forces import read_forces
    from sample import measure

    b = _bench()
    cfg = b.load_cfg("quick", mode, 1, tmp_path, SMALL)
    m = b.study_metrics(cfg, tmp_path, str(ENGINE), allow_short=True)
    k = sym.factor(mode)
    assert m["particles"] == round(1000 / k)
    rep = json.loads((tmp_path / "sample" / "sample_report.json").read_text())
    assert rep["symmetry"] == mode and rep["symmetry_factor"] == k and 0.3 < rep["porosity_core"] < 0.6
    for stage in ("penetration", "burial", "opening", "uplift"):
        d = tmp_path / "case1" / stage
        f = read_forces(d / "forces.csv")
        for name in ("foot_force", "shell_force", "expansion_force"):
            np.testing.assert_allclose(f[f"{name}_N"], k * f[f"{name}_part_N"], rtol=1e-9, atol=1e-12)
        st = json.loads((d / "stage_report.json").read_text())
        assert st["symmetry_factor"] == k and st["variables"]["mirror_y"] == 1
        atoms, _ = measure.read_dump(d / "particles_end.dump")
        # no grain crossed a mirror plane (the frictionless walls hold them)
        assert sym.in_wedge(atoms["x"], atoms["y"], mode, 0.5 * atoms["radius"]).all()
    assert np.abs(read_forces(tmp_path / "case1" / "penetration" / "forces.csv")["foot_force_N"]).max() > 0


@pytest.mark.engine
@pytest.mark.slow
@pytest.mark.validation
def test_static_lateral_earth_pressure_quarter_times_four(tmp_path):
    """Three packings each of the whole quick bed and its quarter, the penetrator
    buried 8 cm (wished in place) and held still while the bed settles: the lateral
    earth force on the shell (sum of its normal contact forces) x 4 against the
    whole's, within the packing spread (two standard errors of the difference).
    At the physical density (study.mass_scaling 1: at the quick preset's x 100, with gravity
    / 100, the grains around the wished-in-place cavity hardly move in the burial's 0.2 s and
    the quarter shell measured no contact at all). Measured 2026-12-24 on 2 shared cores:
    about 30 minutes (six beds, six burials): slow."""
    if not ENGINE.exists():
        pytest.skip("engine not built")
    b = _bench()
    res = b.run(["full", "quarter"], [1, 2, 3], "quick", tmp_path, "study.mass_scaling=1", str(ENGINE), True, 0.08, True,
                log=lambda m: None)
    ens = {mode: b.ensemble(rows)["lateral_force_N"] for mode, rows in res.items()}
    (mf, _, ef, _), (mq, _, eq, _) = ens["full"], ens["quarter"]
    assert mf > 0 and mq > 0
    assert abs(mq - mf) <= 2.0 * math.hypot(ef, eq), ens


@pytest.mark.parametrize("mode", ["half", "quarter"])
def test_core_area_and_solid_of_a_wedge_against_monte_carlo(mode):
    """The core's cross-section (the wedge's disk less the strips along the mirror planes)
    and the solid volume of random spheres inside the core, against Monte Carlo points
    (1e6 points: about 0.2 % statistical error)."""
    from sample import measure

    rng = np.random.default_rng(7)
    rc, m, z0, z1 = 0.05, 0.008, 0.01, 0.05
    n = 1_000_000
    px, py = rng.uniform(-rc, rc, n), rng.uniform(-rc, rc, n)
    inside = (np.hypot(px, py) < rc) & sym.in_wedge(px, py, mode, m)
    assert measure.segment_area(rc, m, mode) == pytest.approx(inside.mean() * 4 * rc * rc, rel=0.01)
    # a margin that leaves nothing: the quarter's corner (m, m) outside the disk, the half's strip wider than it
    assert measure.segment_area(rc, 0.75 * rc, "quarter") == 0.0
    assert measure.segment_area(rc, rc, "half") == 0.0
    # spheres scattered over the wedge, many cut by the margin planes, the wall and the slab's faces
    k = 300
    r = rng.uniform(0.002, 0.006, k)
    x, y = rng.uniform(-0.06, 0.06, k), rng.uniform(-0.06, 0.06, k)
    keep = sym.in_wedge(x, y, mode, r)
    x, y, r = x[keep], y[keep], r[keep]
    z = rng.uniform(0.0, 0.06, x.size)
    got = measure.solid_in_core(x, y, z, r, rc, z0, z1, mode, m)
    q = rng.uniform(-1, 1, (200_000, 3))
    q = q[(q**2).sum(axis=1) <= 1]
    want = 0.0
    for i in range(x.size):
        p = np.array([x[i], y[i], z[i]]) + r[i] * q
        ok = (np.hypot(p[:, 0], p[:, 1]) < rc) & (p[:, 2] > z0) & (p[:, 2] < z1) \
            & sym.in_wedge(p[:, 0], p[:, 1], mode, m)
        want += ok.mean() * 4 / 3 * np.pi * r[i] ** 3
    assert got == pytest.approx(want, rel=0.01)


def test_core_of_a_wedge_leaves_out_the_loose_layer_on_the_plane():
    """A lattice bed in the half domain, with its first layer along the mirror plane
    thinned to half its grains (the loose wall layer): the core porosity, which keeps the
    margin from the plane, reads the inside's lattice porosity; a core up to the plane
    would read looser."""
    from sample import measure

    a, r, R = 0.01, 0.0049, 0.1
    g = (np.arange(-12, 13) + 0.5) * a
    X, Y, Z = np.meshgrid(g, g, np.arange(0, 20) * a + 0.5 * a, indexing="ij")
    keep = (np.hypot(X, Y) < R - a) & (Y > 0)
    atoms = {"x": X[keep], "y": Y[keep], "z": Z[keep], "radius": np.full(keep.sum(), r)}
    whole = measure.porosities(atoms, R, 2 * r, 2.0, symmetry="half")
    first = atoms["y"] < a
    thin = ~first | (np.arange(first.size) % 2 == 0)
    loose = measure.porosities({k: v[thin] for k, v in atoms.items()}, R, 2 * r, 2.0, symmetry="half")
    assert loose["porosity_core"] == pytest.approx(whole["porosity_core"], abs=1e-9)
    assert loose["core_region"]["plane_margin_m"] == pytest.approx(2.0 * 2 * r)   # the wall's margin by default
    assert loose["porosity_bulk"] > whole["porosity_bulk"] + 0.005
    assert whole["particles_in_core"] == loose["particles_in_core"]

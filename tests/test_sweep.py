"""The shell-curvature sweep (issue 16): shapes, their checks, and the sweep's table.

* The family (no engine): w2 > w1 the spheroid, w2 = w1 the cylinder, w2 < w1
  the waisted shell; w2 = 29 is the paper's case 2 and w2 = 25 case 1 to the
  last digit (the same Penetrator, hence the same mesh); the mirror rule gives
  w2 = 21 the curvature of w2 = 29 with the other sign; volumes grow with w2.
* Bad settings stop with a message naming the setting, before anything runs.
* The shape check, on STL files written by the mesh generator: three shapes
  pass; a mesh checked against another shape (a waist of 1 mm) or a volume
  tolerance below the facets' own loss is refused, naming the shape, the measure
  and the setting.
* (engine) Set 2 (burial by removal, opening to 20 %, uplift) of three shapes
  (w2 = 23, 25, 29) from the quick bed with the study's driver, shortened
  (opening at 5 cm/s for 0.05 s: the same 2.5 mm; about 60 s of CPU for the
  three): every row of the table complete and finite, volumes increasing with
  w2, the paper's values beside case 1 and case 2's rows, the figure written.
* The Snakemake target's plan (dry run): per shape a mesh job, a check and
  three stage jobs (no penetration with burial by removal, one with pushing).
"""
from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pandas as pd
import pytest
import yaml

from burrow import REPO
from burrow import config as burrow_config
from burrow.config import ConfigError
from meshes import build as mesh_build
from meshes.profile import penetrator
from postprocess import sweep as pp_sweep
from study import smk as study_smk
from study import stages
from sweep import check, shapes

ENGINE = REPO / "results" / "engine" / "liggghts"
THREE = [23, 25, 29]
# coarser meshes than the quick scale's (0.1 mm deviation, 10 mm triangles): cheaper to make and to run
COARSE = {"smallest_particle_radius_mm": 5.0}
# Set 2 shortened for CI: the same opening (2.5 mm = 20 %) at 5 cm/s, 1 mm of uplift
SHORT = {"burial": {"method": "remove", "settle_s": 0.05, "relax_s": 0.01},
         "opening": {"rate_m_s": 0.05, "duration_s": 0.05},
         "uplift": {"speed_m_s": 0.02, "duration_s": 0.05}}


def quick_cfg(**sections) -> dict:
    raw = burrow_config.deep_merge(yaml.safe_load((REPO / "config" / "config.yaml").read_text()),
                                   {"scale": "quick"})
    return burrow_config.resolve(burrow_config.deep_merge(raw, sections))


# --------------------------------------------------------------------------- the family


def test_the_family_is_one_rule_in_w2():
    cfg = quick_cfg()
    pens = shapes.shapes(cfg["sweep"])
    assert list(pens) == [f"w2_{w}mm" for w in (21, 23, 25, 27, 29, 31, 33)]
    kinds = [p.shape for p in pens.values()]
    assert kinds == ["waisted"] * 2 + ["cylinder"] + ["spheroid"] * 4
    # the paper's cases, exactly: same analytic shape, found as such
    case1 = penetrator(cfg["cases"]["case1"], "case1")
    case2 = penetrator(cfg["cases"]["case2"], "case2")
    z = np.linspace(0, case2.ls, 301)
    assert np.array_equal(pens["w2_29mm"].shell_radius(z), case2.shell_radius(z))
    assert (pens["w2_29mm"].a, pens["w2_29mm"].c, pens["w2_29mm"].lc) == (case2.a, case2.c, case2.lc)
    assert np.array_equal(pens["w2_25mm"].shell_radius(z), case1.shell_radius(z))
    assert [shapes.paper_case(cfg, p) for p in pens.values()] == [None, None, "case1", None, "case2", None, None]
    # every shape: ends w1 = w3 = 25, w2 at mid-length, 60 deg foot
    for name, p in pens.items():
        w2 = float(name.split("_")[1][:-2])
        assert p.shell_radius([0.0, p.ls]) == pytest.approx([0.0125, 0.0125], abs=1e-15)
        assert 2e3 * p.r_mid == pytest.approx(w2, abs=1e-12)
        assert p.dims_mm()["w2_mm"] == pytest.approx(w2, abs=1e-12)
        assert p.cone_half_angle_deg == pytest.approx(30.0, abs=0.01)
    # the mirror: the waist of w2 = 21 is the bulge of w2 = 29 turned inside out
    assert np.allclose(pens["w2_21mm"].shell_radius(z) - 0.0125, 0.0125 - case2.shell_radius(z), atol=1e-15)
    curv = [float(p.shell_second_derivative(0.5 * p.ls)) for p in pens.values()]
    assert curv[0] == pytest.approx(-curv[4], rel=1e-12) and curv[2] == 0.0
    assert np.all(np.diff(curv) < 0)
    # an independent second derivative: the ellipse's, -a / c^2 at the equator
    assert curv[4] == pytest.approx(-case2.a / case2.c ** 2, rel=1e-12)
    vols = [p.shell_volume() for p in pens.values()]
    assert np.all(np.diff(vols) > 0)
    # the waisted shell's closed-form volume against quadrature of pi r^2
    zz, w = np.polynomial.legendre.leggauss(200)
    p = pens["w2_21mm"]
    num = float(np.sum(0.5 * p.ls * w * math.pi * p.shell_radius(0.5 * p.ls * (zz + 1)) ** 2))
    assert p.shell_volume() == pytest.approx(num, rel=1e-12)


def test_foot_half_angles_make_one_shape_per_angle():
    cfg = quick_cfg(sweep={"w2_mm": [25, 29], "foot_half_angles_deg": [20, 30]})
    pens = shapes.shapes(cfg["sweep"])
    assert list(pens) == ["w2_25mm_foot20deg", "w2_25mm_foot30deg", "w2_29mm_foot20deg", "w2_29mm_foot30deg"]
    assert [round(p.cone_half_angle_deg, 9) for p in pens.values()] == [20, 30, 20, 30]


@pytest.mark.parametrize("sweep, message", [
    ({"w2_mm": [25, 0]}, r"sweep\.w2_mm.*0"),
    ({"w2_mm": [25, 25]}, r"sweep\.w2_mm"),
    ({"w2_mm": []}, r"sweep\.w2_mm"),
    ({"foot_half_angles_deg": [90]}, r"sweep\.foot_half_angles_deg"),
    ({"burial_method": "dig"}, r"sweep\.burial_method"),
    ({"w1_mm": -3}, r"sweep\.w1_mm"),
])
def test_bad_sweep_settings_stop_before_anything_runs(sweep, message):
    with pytest.raises(ConfigError, match=message):
        quick_cfg(sweep=sweep)


def test_waisted_shape_refuses_a_bulge():
    with pytest.raises(ConfigError, match=r"cases\.x\.w2_mm: a waisted shell needs 0 < w2_mm < w1_mm"):
        penetrator({"shape": "waisted", "w1_mm": 25, "w2_mm": 27, "w3_mm": 25, "ls_mm": 150, "lc_mm": 21.65}, "x")


# --------------------------------------------------------------------------- the shape check


@pytest.fixture(scope="session")
def three_meshes(tmp_path_factory):
    """The meshes of w2 = 23, 25, 29 (coarse), as rule sweep_meshes writes them."""
    cfg = quick_cfg(sweep={"w2_mm": THREE}, meshes=COARSE)
    out = tmp_path_factory.mktemp("sweep_meshes")
    mesh_build.build({"cases": shapes.shape_cases(cfg["sweep"]), "meshes": cfg["meshes"], "sample": cfg["sample"]},
                     out, log=lambda msg: None)
    return cfg, out


def test_shape_check_passes_the_sweep_meshes(three_meshes, tmp_path):
    cfg, mesh_dir = three_meshes
    rows = check.check_all(cfg["sweep"], cfg["meshes"], cfg["sample"], mesh_dir)
    assert [(r["shape"], r["part"]) for r in rows] == [(f"w2_{w}mm", part) for w in THREE for part in check.PARTS]
    for r in rows:
        assert abs(r["volume_error_pct"]) <= r["volume_error_limit_pct"]
        assert 0 < r["max_deviation_mm"] <= r["deviation_limit_mm"] * (1 + 1e-6)
    # the meshes' volumes grow with w2 too (measured on the STL, not the formula)
    shell = [r["volume_cm3"] for r in rows if r["part"] == "shell"]
    assert np.all(np.diff(shell) > 0)
    check.write_rows(rows, tmp_path / "shape_check.csv")
    assert len(pd.read_csv(tmp_path / "shape_check.csv")) == 6


def test_shape_check_refuses_a_bad_shape(three_meshes):
    cfg, mesh_dir = three_meshes
    pens = shapes.shapes(cfg["sweep"])
    from meshes import generate

    m = generate.settings(cfg["meshes"], cfg["sample"])
    dev = generate.deviation_limit(m)
    # the w2 = 23 mesh presented as the cylinder: 1 mm off at the waist
    wrong = {part: mesh_dir / f"w2_23mm_{part}.stl" for part in check.PARTS}
    with pytest.raises(check.ShapeCheckError, match=r"w2_25mm.*shell mesh.*(deviates|from the exact).*allowed"):
        check.check_shape(pens["w2_25mm"], wrong, dev)
    with pytest.raises(check.ShapeCheckError, match=r"deviates 1\.0\d* mm from the exact profile"):
        check.check_shape(pens["w2_25mm"], wrong, dev, max_volume_error_pct=50)
    # a volume tolerance below the facets' own loss (about 0.3 %)
    right = {part: mesh_dir / f"w2_29mm_{part}.stl" for part in check.PARTS}
    with pytest.raises(check.ShapeCheckError, match=r"w2_29mm.*sweep\.max_volume_error_pct"):
        check.check_shape(pens["w2_29mm"], right, dev, max_volume_error_pct=0.01)


# --------------------------------------------------------------------------- Set 2 of three shapes


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)")
def test_three_shapes_give_complete_rows(quick_bed, three_meshes, tmp_path):
    cfg0, mesh_dir = three_meshes
    cfg = quick_cfg(sweep={"w2_mm": THREE, "burial_method": "remove"}, meshes=COARSE, **SHORT)
    run_cfg = shapes.study_settings(cfg, study_smk.CFG_KEYS)
    runs = tmp_path / "remove"
    for name in run_cfg["cases"]:
        for stage in ("burial", "opening", "uplift"):
            stages.run(run_cfg, stage, name, results=runs, sample_dir=quick_bed.dir, mesh_dir=mesh_dir)
    names = list(run_cfg["cases"])
    table = pp_sweep.build_table(cfg, [runs / n / "opening" / "forces.csv" for n in names],
                                 [runs / n / "uplift" / "forces.csv" for n in names])
    print(table.T.to_string())
    assert list(table["shape"]) == names
    assert list(table["w2_mm"]) == pytest.approx(THREE)
    assert list(table["paper_case"]) == ["", "case1", "case2"]
    assert set(table["burial_method"]) == {"remove"}
    for col in pp_sweep.COLUMNS:
        if col not in ("shape", "kind", "paper_case", "burial_method", "uplift_displacement_first_negative_mm"):
            assert np.all(np.isfinite(table[col].to_numpy(dtype=float))), col
    # F_s turns negative (a finite displacement) exactly on the rows whose F_s is ever negative;
    # at the quick scale a shortened uplift often meets no grain that pulls it down (empty, as documented)
    first = table["uplift_displacement_first_negative_mm"].to_numpy(dtype=float)
    ever_negative = table["shell_force_uplift_min_N"].to_numpy(dtype=float) < 0
    assert np.array_equal(np.isfinite(first), ever_negative), (first, table["shell_force_uplift_min_N"].tolist())
    assert np.all(np.diff(table["shell_volume_cm3"]) > 0)
    assert np.all(np.diff(table["lateral_area_cm2"]) > 0)
    assert np.all(table["expansion_work_J"] > 0)
    # the work is the area under F_exp(dr): between 0 and max F_exp x 2.5 mm
    assert np.all(table["expansion_work_J"] <= table["expansion_force_at_20pct_N"].abs().max() * 1e3 * 0.0025)
    eff = table["shell_force_uplift_stable_N"].abs() / table["expansion_work_J"]
    assert np.allclose(table["anchor_efficiency_N_per_J"], eff)
    # the paper's foot forces beside case 1 and case 2 only
    paper = cfg["postprocess"]["paper_values"]
    assert list(table["paper_foot_force_before_opening_N"].iloc[1:]) == [
        paper["case1"]["foot_force_before_opening"], paper["case2"]["foot_force_before_opening"]]
    assert math.isnan(table["paper_foot_force_before_opening_N"].iloc[0])
    pp_sweep.write_table(table, tmp_path / "sweep_summary.csv")
    back = pp_sweep.read_table(tmp_path / "sweep_summary.csv")
    assert list(back["paper_case"]) == ["", "case1", "case2"]
    pp_sweep.figure(back, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------- the Snakemake target


def test_sweep_target_plan():
    snake = REPO / ".venv" / "bin" / "snakemake"
    if not snake.exists():
        pytest.skip("no .venv/bin/snakemake")
    out = subprocess.run([str(snake), "-n", "-F", "--quiet", "rules", "--config", "scale=quick",
                          "sweep={w2_mm: [23, 25, 29], burial_method: remove}", "--", "sweep"],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    counts = {k: int(v) for k, v in re.findall(r"^(sweep\w*)\s+(\d+)$", out.stdout + out.stderr, flags=re.M)}
    assert counts == {"sweep_meshes": 3, "sweep_shape_check": 3, "sweep_burial": 3, "sweep_opening": 3,
                      "sweep_uplift": 3, "sweep_summary": 1, "sweep_figure": 1, "sweep": 1}
    # burial by pushing: a Set 1 penetration per shape first
    out = subprocess.run([str(snake), "-n", "-F", "--quiet", "rules", "--config", "scale=quick",
                          "sweep={w2_mm: [23, 25, 29], burial_method: push}", "--", "sweep"],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert re.search(r"^sweep_penetration\s+3$", out.stdout + out.stderr, flags=re.M)

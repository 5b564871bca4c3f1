"""Penetrator meshes (issue 3): the gmsh generator, its files and its checks.

Every measure is taken from the written STL files (their vertices and facets),
not from the generator's formulas, and compared with the paper (SPEC.md §1) or
with an independent analytic result:

* total volume (divergence theorem on the STL): case 1 = 77 cm3, case 2 = 94 cm3
  within 1 % -- the paper rounds to 1 cm3 (exact 77.17 and 94.14) and the
  inscribed facets lose about 0.1 %;
* cone half-angle atan(12.5 / 21.65) = 30.0 deg within 0.1 deg;
* closed (every edge in exactly two facets, run opposite ways) and outward
  (positive enclosed volume, and every facet's normal within 90 deg of the exact
  surface's outward normal, taken from the published profile CSV);
* case 2's shell nodes on the ellipse r^2/a^2 + (z - zc)^2/c^2 = 1 within 1e-6 m,
  a = 14.5 mm and c = 75 / sqrt(1 - (12.5/14.5)^2) = 148.0 mm from SPEC.md;
* same input, same bytes; bad input fails naming the setting, writing nothing;
* (engine) LIGGGHTS imports the meshes with no warning or error.

Takes about 25 s (the two paper cases at the default, fine mesh: ~10 s).
"""
from __future__ import annotations

import copy
import csv
import math
import re
from pathlib import Path

import meshio
import numpy as np
import pytest
import yaml

from burrow import REPO
from burrow import config as burrow_config
from burrow.config import ConfigError
from meshes import build as mesh_build
from meshes import generate

ENGINE = REPO / "results" / "engine" / "liggghts"

# SPEC.md §1, Table: the paper's two shells (mm)
PAPER_CASES = {
    "case1": {"shape": "cylinder", "w1_mm": 25, "w2_mm": 25, "w3_mm": 25, "ls_mm": 150, "lc_mm": 21.65},
    "case2": {"shape": "spheroid", "w1_mm": 25, "w2_mm": 29, "w3_mm": 25, "ls_mm": 150, "lc_mm": 21.65},
}
PAPER_TOTAL_CM3 = {"case1": 77.0, "case2": 94.0}

# a piecewise-conical (kinked) and a smooth profile; coarser mesh to keep the test short
PROFILE_CASES = {
    "kinked": {"shape": "profile", "interpolation": "linear", "lc_mm": 15.0,
               "profile_mm": [[0, 20], [40, 30], [100, 30], [120, 16]]},
    "smooth": {"shape": "profile", "interpolation": "pchip", "lc_mm": 21.65, "label": "smooth bulge",
               "profile_mm": [[0, 25], [50, 31], [100, 27], [150, 25]]},
}
# the paper scale's bed: Ottawa F65 x 25, fines cut at 0.15 mm (smallest radius 1.875 mm)
PAPER_SAMPLE = {"psd_scale_factor": 25, "truncate_below_mm": 0.15}
PAPER_R_MIN_MM = 25 * 0.15 / 2
COARSE = {"smallest_particle_radius_mm": 5.0, "tip_z_m": 0.3}   # 0.1 mm deviation, tip raised


# ---------------------------------------------------------------------------
# reading the files back (independently of the generator)
# ---------------------------------------------------------------------------
def read_stl(path: Path):
    """ASCII STL -> unique nodes (N, 3), facets (M, 3) in file order, file normals (M, 3)."""
    text = Path(path).read_text()
    assert text.startswith("solid "), "ASCII STL must start with 'solid'"
    assert text.rstrip().splitlines()[-1].startswith("endsolid")
    verts = np.array(re.findall(r"vertex\s+(\S+)\s+(\S+)\s+(\S+)", text), dtype=float)
    normals = np.array(re.findall(r"facet normal\s+(\S+)\s+(\S+)\s+(\S+)", text), dtype=float)
    assert len(verts) == 3 * len(normals)
    nodes, inv = np.unique(verts, axis=0, return_inverse=True)
    return nodes, inv.reshape(-1, 3), normals


def stl_volume(nodes, tris) -> float:
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def read_profile(path: Path) -> dict[str, np.ndarray]:
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for part in ("foot", "shell"):
        sel = [(float(r["z_m"]), float(r["radius_m"])) for r in rows if r["part"] == part]
        out[part] = np.array(sel)
    return out


def read_report(path: Path) -> dict[tuple[str, str], dict]:
    with open(path) as fh:
        return {(r["case"], r["part"]): r for r in csv.DictReader(fh)}


# ---------------------------------------------------------------------------
# fixtures: the meshes are made once per module
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper(tmp_path_factory) -> Path:
    """The paper cases meshed for the paper scale's bed (sizes follow its grains)."""
    out = tmp_path_factory.mktemp("paper_meshes")
    mesh_build.build({"cases": copy.deepcopy(PAPER_CASES), "meshes": {}, "sample": PAPER_SAMPLE}, out,
                     log=lambda m: None)
    return out


@pytest.fixture(scope="module")
def profiles(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("profile_meshes")
    mesh_build.build({"cases": copy.deepcopy(PROFILE_CASES), "meshes": dict(COARSE)}, out, log=lambda m: None)
    return out


# ---------------------------------------------------------------------------
# the paper's penetrators
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("case", sorted(PAPER_CASES))
def test_total_volume_matches_paper(paper, case):
    total = 0.0
    for part in ("shell", "foot"):
        nodes, tris, _ = read_stl(paper / f"{case}_{part}.stl")
        total += stl_volume(nodes, tris)
    total_cm3 = total * 1e6
    assert total_cm3 == pytest.approx(PAPER_TOTAL_CM3[case], rel=0.01)


@pytest.mark.parametrize("case", sorted(PAPER_CASES))
def test_cone_half_angle_is_30_degrees(paper, case):
    nodes, tris, _ = read_stl(paper / f"{case}_foot.stl")
    apex = nodes[np.argmin(nodes[:, 2])]
    assert np.hypot(*apex[:2]) < 1e-9, "the tip lies on the axis"
    height = nodes[:, 2].max() - apex[2]
    assert height == pytest.approx(21.65e-3, rel=1e-6)
    rel = nodes - apex
    r = np.hypot(rel[:, 0], rel[:, 1])
    # every node of the lateral surface (below the top disc) lies on the 30 deg cone
    lateral = (rel[:, 2] > 1e-6) & (rel[:, 2] < height - 1e-9)
    half_angles = np.degrees(np.arctan2(r[lateral], rel[lateral, 2]))
    assert np.all(np.abs(half_angles - 30.0) < 0.1)
    rim = r[rel[:, 2] > height - 1e-9].max()
    assert math.degrees(math.atan2(rim, height)) == pytest.approx(30.0, abs=0.1)
    # the foot's top diameter is the shell's bottom diameter
    shell, _, _ = read_stl(paper / f"{case}_shell.stl")
    bottom = shell[np.abs(shell[:, 2] - shell[:, 2].min()) < 1e-9]
    assert np.hypot(bottom[:, 0], bottom[:, 1]).max() == pytest.approx(rim, rel=1e-9)


def check_closed_outward(stl: Path, profile: np.ndarray):
    nodes, tris, normals = read_stl(stl)
    # closed and consistently oriented: every directed edge once, its reverse once
    directed = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    und, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.all(counts == 2), f"{stl.name}: {np.sum(counts != 2)} edges not shared by exactly two facets"
    uniq_dir = np.unique(directed, axis=0)
    assert len(uniq_dir) == len(directed), f"{stl.name}: two facets run an edge the same way"
    assert len(np.unique(np.sort(tris, axis=1), axis=0)) == len(tris), "duplicate facets"
    assert stl_volume(nodes, tris) > 0
    # outward, facet by facet, against the exact profile the generator publishes
    p = nodes[tris]
    nrm = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area2 = np.linalg.norm(nrm, axis=1)
    nrm /= area2[:, None]
    assert np.all(np.einsum("ij,ij->i", nrm, normals) > 0.999), "file normals follow the vertex order"
    # each facet's normal against the exact surface's outward normal there:
    # +-z on the closing discs, (e_r, -dR/dz) on the lateral surface r = R(z)
    z0, z1 = profile[0, 0], profile[-1, 0]
    on_disc = np.all(np.abs(p[..., 2] - z0) < 1e-9, axis=1) | np.all(np.abs(p[..., 2] - z1) < 1e-9, axis=1)
    centre = p.mean(axis=1)
    exact = np.zeros_like(centre)
    exact[on_disc, 2] = np.where(np.abs(centre[on_disc, 2] - z1) < 1e-9, 1.0, -1.0)
    lat = ~on_disc
    rc = np.hypot(centre[lat, 0], centre[lat, 1])
    slope = np.interp(centre[lat, 2], profile[:, 0], np.gradient(profile[:, 1], profile[:, 0]))
    exact[lat] = np.column_stack([centre[lat, 0] / rc, centre[lat, 1] / rc, -slope])
    exact /= np.linalg.norm(exact, axis=1)[:, None]
    cosines = np.einsum("ij,ij->i", nrm, exact)
    assert np.all(cosines > 0), f"{stl.name}: {np.sum(cosines <= 0)} facets point inward"
    # and they follow the surface closely away from the cone's apex fan
    assert np.median(cosines) > 0.999
    return nodes, tris


@pytest.mark.parametrize("case", sorted(PAPER_CASES))
@pytest.mark.parametrize("part", ["shell", "foot"])
def test_stl_closed_and_outward(paper, case, part):
    prof = read_profile(paper / f"{case}_profile.csv")[part]
    check_closed_outward(paper / f"{case}_{part}.stl", prof)


# meshio first tries the binary layout on every file, which overflows harmlessly on ASCII
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("case", sorted(PAPER_CASES))
@pytest.mark.parametrize("part", ["shell", "foot"])
def test_meshio_reads_back(paper, case, part):
    m = meshio.read(paper / f"{case}_{part}.stl")
    tri = m.get_cells_type("triangle")
    rep = read_report(paper / "mesh_report.csv")[(case, part)]
    assert len(tri) == int(rep["triangles"]) > 1000
    assert len(m.points) == int(rep["nodes"])
    # metres, on the axis, tip at z = 0
    assert np.abs(m.points[:, :2]).max() < 0.015
    assert m.points[:, 2].min() == pytest.approx(0.0 if part == "foot" else 21.65e-3, abs=1e-12)


def test_spheroid_nodes_on_the_ellipse(paper):
    a = 14.5e-3
    c = 75e-3 / math.sqrt(1 - (12.5 / 14.5) ** 2)
    assert c == pytest.approx(148.0e-3, abs=0.05e-3)      # SPEC.md §1
    nodes, _, _ = read_stl(paper / "case2_shell.stl")
    z0, z1 = nodes[:, 2].min(), nodes[:, 2].max()
    assert z1 - z0 == pytest.approx(150e-3, rel=1e-9)
    zc = 0.5 * (z0 + z1)
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    lateral = r > 12.5e-3 - 1e-9          # not the closing discs' inner nodes
    assert lateral.sum() > 5000
    # distance to the ellipse, to first order: |F| / |grad F| with F = r^2/a^2 + u^2/c^2 - 1
    u = nodes[lateral, 2] - zc
    rl = r[lateral]
    F = rl ** 2 / a ** 2 + u ** 2 / c ** 2 - 1
    dist = np.abs(F) / np.hypot(2 * rl / a ** 2, 2 * u / c ** 2)
    assert dist.max() < 1e-6
    # and the widest section is w2 = 29 mm at mid-length
    assert rl.max() == pytest.approx(a, abs=1e-5)


def test_report_table(paper):
    rep = read_report(paper / "mesh_report.csv")
    assert set(rep) == {(c, p) for c in PAPER_CASES for p in ("shell", "foot")}
    needed = {"case", "part", "volume_cm3", "area_cm2", "triangles", "min_angle_deg", "max_deviation_mm"}
    assert needed <= set(next(iter(rep.values())))
    for (case, part), row in rep.items():
        nodes, tris, _ = read_stl(paper / f"{case}_{part}.stl")
        assert int(row["triangles"]) == len(tris)
        assert float(row["volume_cm3"]) == pytest.approx(stl_volume(nodes, tris) * 1e6, abs=1e-4)
        p = nodes[tris]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
        assert float(row["area_cm2"]) == pytest.approx(area * 1e4, abs=1e-4)
        # the 2 % rule: 0.02 x 1.875 mm (smallest paper-scale particle radius)
        assert float(row["deviation_limit_mm"]) == pytest.approx(0.02 * PAPER_R_MIN_MM, rel=1e-9)
        assert 0 < float(row["max_deviation_mm"]) <= 0.02 * PAPER_R_MIN_MM
        # no triangle edge longer than one smallest grain diameter (plus gmsh's slack)
        assert float(row["max_edge_mm"]) <= 1.5 * 2 * PAPER_R_MIN_MM
        # LIGGGHTS wants no slivers (LIGGGHTS_NOTES §1); the Frontal mesher gives > 20 deg
        assert float(row["min_angle_deg"]) > 20
        assert float(row["min_angle_deg"]) == pytest.approx(
            generate.triangle_angles_deg(nodes, tris).min(), abs=0.01)
    # the exact areas: cylinder pi w ls + two discs; cone pi r s + disc
    r, ls, lc = 12.5, 150.0, 21.65
    assert float(rep[("case1", "shell")]["area_cm2"]) == pytest.approx(
        (2 * math.pi * r * ls + 2 * math.pi * r * r) / 100, rel=2e-3)
    assert float(rep[("case1", "foot")]["area_cm2"]) == pytest.approx(
        (math.pi * r * math.hypot(r, lc) + math.pi * r * r) / 100, rel=2e-3)


def test_measured_deviation_is_the_true_one(paper):
    """The report's deviation matches an independent estimate: the cylinder's facet sagitta."""
    nodes, tris, _ = read_stl(paper / "case1_shell.stl")
    p = nodes[tris]
    lateral = np.all(np.hypot(p[..., 0], p[..., 1]) > 12.5e-3 - 1e-9, axis=1)
    # the deepest point of a flat facet under a cylinder is at its centre at worst;
    # sample the facet densely and take R - r
    k = 12
    bary = np.array([(i / k, j / k, 1 - (i + j) / k) for i in range(k + 1) for j in range(k + 1 - i)])
    pts = np.einsum("pk,tkd->tpd", bary, p[lateral])
    depth = 12.5e-3 - np.hypot(pts[..., 0], pts[..., 1])
    rep = read_report(paper / "mesh_report.csv")[("case1", "shell")]
    assert float(rep["max_deviation_mm"]) == pytest.approx(depth.max() * 1e3, rel=0.02)


def test_profile_csv(paper):
    prof = read_profile(paper / "case2_profile.csv")
    foot, shell = prof["foot"], prof["shell"]
    assert len(shell) > 1000 and len(foot) > 100
    assert foot[0, 0] == 0 and foot[0, 1] == 0
    assert foot[-1, 0] == pytest.approx(shell[0, 0]) == pytest.approx(21.65e-3)
    assert foot[-1, 1] == pytest.approx(shell[0, 1]) == pytest.approx(12.5e-3)
    assert shell[:, 1].max() == pytest.approx(14.5e-3, rel=1e-6)
    assert np.all(np.diff(shell[:, 0]) > 0)


def test_profiles_figure(paper):
    """The figure draws one outline per case: each case's half of the picture has ink."""
    import matplotlib.image as mpimg

    img = mpimg.imread(paper / "profiles.png")[..., :3]
    h, w, _ = img.shape
    assert w > 600 and h > 400
    ink = img.mean(axis=2) < 0.5                       # dark pixels: outlines, dimensions, text
    columns = np.array_split(ink[int(0.1 * h):int(0.9 * h)], len(PAPER_CASES), axis=1)
    for case, part in zip(sorted(PAPER_CASES), columns):
        assert part.mean() > 0.005, f"{case}'s panel is blank"


# ---------------------------------------------------------------------------
# general profiles, placement, determinism
# ---------------------------------------------------------------------------
def test_kinked_profile_volume_and_nodes(profiles):
    case = PROFILE_CASES["kinked"]
    pts = np.array(case["profile_mm"], dtype=float) * 1e-3
    z, r = pts[:, 0], pts[:, 1] / 2
    # frusta, by hand
    exact_shell = float(np.sum(math.pi * np.diff(z) * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) / 3))
    nodes, tris = check_closed_outward(profiles / "kinked_shell.stl", read_profile(profiles / "kinked_profile.csv")["shell"])
    # nodes on the surface and a convex meridian: the facets lie inside it, by at most
    # the deviation limit, so exact - area * dev <= V <= exact
    dev = 0.02 * COARSE["smallest_particle_radius_mm"] * 1e-3

    def area(n, t):
        p = n[t]
        return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()

    assert exact_shell - area(nodes, tris) * dev <= stl_volume(nodes, tris) <= exact_shell * (1 + 1e-9)
    tip = COARSE["tip_z_m"]
    zn = nodes[:, 2] - tip - 15e-3
    rn = np.hypot(nodes[:, 0], nodes[:, 1])
    lateral = (zn > 1e-9) & (zn < z[-1] - 1e-9)
    assert np.abs(rn[lateral] - np.interp(zn[lateral], z, r)).max() < 1e-9
    # the kinks are mesh edges: nodes exist at the break heights on the surface
    for zb, rb in zip(z[1:-1], r[1:-1]):
        at = np.abs(zn - zb) < 1e-9
        assert at.sum() >= 20 and np.allclose(rn[at], rb, atol=1e-9)
    foot, ftris = check_closed_outward(profiles / "kinked_foot.stl", read_profile(profiles / "kinked_profile.csv")["foot"])
    assert foot[:, 2].min() == pytest.approx(tip, abs=1e-12)
    exact_foot = math.pi * r[0] ** 2 * 15e-3 / 3
    assert exact_foot - area(foot, ftris) * dev <= stl_volume(foot, ftris) <= exact_foot * (1 + 1e-9)


def test_smooth_profile_meets_its_deviation_limit(profiles):
    rep = read_report(profiles / "mesh_report.csv")
    for part in ("shell", "foot"):
        row = rep[("smooth", part)]
        assert float(row["max_deviation_mm"]) <= 0.02 * 5.0
        assert float(row["min_angle_deg"]) > 20
        check_closed_outward(profiles / f"smooth_{part}.stl", read_profile(profiles / "smooth_profile.csv")[part])
    # pchip through the points: the widest point is a given one (31 mm at z = 50 mm)
    nodes, _, _ = read_stl(profiles / "smooth_shell.stl")
    rn = np.hypot(nodes[:, 0], nodes[:, 1])
    assert rn.max() == pytest.approx(15.5e-3, abs=2e-6)
    assert nodes[np.argmax(rn), 2] == pytest.approx(COARSE["tip_z_m"] + 21.65e-3 + 50e-3, abs=3e-3)


def test_same_input_same_bytes(tmp_path):
    cases = {"kinked": copy.deepcopy(PROFILE_CASES["kinked"])}
    for d in ("a", "b"):
        # very coarse (0.4 mm deviation): the bytes, not the fineness, are tested here
        mesh_build.build({"cases": copy.deepcopy(cases),
                          "meshes": {"smallest_particle_radius_mm": 20.0, "max_element_size_mm": 2.5}},
                         tmp_path / d, log=lambda m: None)
    for name in mesh_build.output_names(cases):
        if name.endswith(".png"):
            continue
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


# ---------------------------------------------------------------------------
# bad input: a clear error naming the setting, no file written
# ---------------------------------------------------------------------------
def project_raw() -> dict:
    """The project's configuration file as written (the other stages' settings valid)."""
    return yaml.safe_load(burrow_config.DEFAULT_CONFIG.read_text())


def _bad(**changes):
    case = dict(PAPER_CASES["case2"])
    case.update(changes)
    return case


BAD_CASES = [
    (_bad(w1_mm=-1), r"cases\.bad\.w1_mm.*(> 0|minimum of 0)"),
    (_bad(w2_mm=0), r"cases\.bad\.w2_mm.*(> 0|minimum of 0)"),
    (_bad(lc_mm=0), r"cases\.bad\.lc_mm.*(> 0|minimum of 0)"),
    (_bad(lc_mm=-2.0), r"cases\.bad\.lc_mm.*(> 0|minimum of 0)"),
    (_bad(w3_mm=24), r"cases\.bad\.w3_mm.*w3_mm = w1_mm = 25"),
    (_bad(w2_mm=20), r"cases\.bad\.w2_mm.*w2_mm > w1_mm"),
    ({"shape": "cylinder", "w1_mm": 25, "w3_mm": 26, "ls_mm": 150, "lc_mm": 21.65},
     r"cases\.bad\.w3_mm.*= w1_mm = 25"),
    ({"shape": "profile", "lc_mm": 20, "profile_mm": [[0, 25]]},
     r"cases\.bad\.profile_mm.*at least two"),
    ({"shape": "profile", "lc_mm": 20, "profile_mm": [[0, 25], [50, 30], [40, 30]]},
     r"cases\.bad\.profile_mm\[2\].*strictly increasing"),
    ({"shape": "profile", "lc_mm": 20, "profile_mm": [[0, 25], [50, 0]]},
     r"cases\.bad\.profile_mm\[1\].*diameter must be > 0"),
    ({"shape": "profile", "lc_mm": 20, "profile_mm": [[5, 25], [50, 20]]},
     r"cases\.bad\.profile_mm\[0\].*start at 0"),
    ({"shape": "cone", "lc_mm": 20}, r"cases\.bad\.shape.*cylinder, spheroid, profile"),
]


@pytest.mark.parametrize("case,message", BAD_CASES)
def test_bad_case_fails_before_any_file(tmp_path, case, message):
    out = tmp_path / "out"
    # the generator, called directly
    with pytest.raises(ConfigError, match=message):
        mesh_build.build({"cases": {"ok": PAPER_CASES["case1"], "bad": case}, "meshes": {}}, out)
    assert not out.exists() or not any(out.iterdir())
    # the configuration loader (schema ranges + cross-field checks), as Snakemake runs it
    raw = project_raw()
    raw["cases"] = {"ok": PAPER_CASES["case1"], "bad": case}
    with pytest.raises(ConfigError, match=message):
        burrow_config.resolve(raw)


# ---------------------------------------------------------------------------
# the structured shell (meshes.shell_mesh: structured, meshes/structured.py)
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def structured(tmp_path_factory) -> Path:
    """The paper cases and the kinked and smooth profiles with the shell on a transfinite grid."""
    out = tmp_path_factory.mktemp("structured_meshes")
    cases = {**copy.deepcopy(PAPER_CASES), **copy.deepcopy(PROFILE_CASES)}
    mesh_build.build({"cases": cases, "meshes": {"shell_mesh": "structured"}, "sample": PAPER_SAMPLE}, out,
                     log=lambda m: None)
    return out


@pytest.mark.parametrize("case", [*sorted(PAPER_CASES), *sorted(PROFILE_CASES)])
def test_structured_shell_meets_the_same_limits_with_fewer_triangles(structured, paper, case):
    """Same deviation limit and longest edge as the frontal mesh, closed and outward, volume within
    0.5 % of the exact solid, and on the paper's shells at least 2 x fewer triangles."""
    dev_mm = 0.02 * PAPER_R_MIN_MM
    rep = read_report(structured / "mesh_report.csv")[(case, "shell")]
    assert float(rep["max_deviation_mm"]) <= dev_mm * (1 + 1e-9)
    assert float(rep["max_edge_mm"]) <= 2 * PAPER_R_MIN_MM * (1 + 1e-6)
    assert abs(float(rep["volume_error_pct"])) < 0.5
    check_closed_outward(structured / f"{case}_shell.stl", read_profile(structured / f"{case}_profile.csv")["shell"])
    nodes, tris, _ = read_stl(structured / f"{case}_shell.stl")
    # from the file: every lateral node (between the closing discs' planes) on the profile
    prof = read_profile(structured / f"{case}_profile.csv")["shell"]
    inside = (nodes[:, 2] > nodes[:, 2].min() + 1e-9) & (nodes[:, 2] < nodes[:, 2].max() - 1e-9)
    r_exact = np.interp(nodes[inside, 2], prof[:, 0], prof[:, 1])
    assert np.max(np.abs(np.hypot(nodes[inside, 0], nodes[inside, 1]) - r_exact)) < 1e-2 * dev_mm * 1e-3
    if case in PAPER_CASES:
        frontal = read_report(paper / "mesh_report.csv")[(case, "shell")]
        assert int(rep["triangles"]) * 2 <= int(frontal["triangles"]), (rep["triangles"], frontal["triangles"])


def test_structured_foot_is_the_frontal_one(structured, paper):
    """Only the shell is structured: the foot's file is byte for byte the frontal mesh's."""
    assert (structured / "case1_foot.stl").read_bytes() == (paper / "case1_foot.stl").read_bytes()


@pytest.mark.parametrize("setting,value,message", [
    ("shell_mesh", "grid", r"meshes\.shell_mesh.*(frontal, structured|is not one of)"),
    ("smallest_particle_radius_mm", 0, r"meshes\.smallest_particle_radius_mm.*(> 0|minimum of 0)"),
    ("max_deviation_fraction", 2, r"meshes\.max_deviation_fraction.*(\(0, 1\]|maximum of 1)"),
    ("min_element_size_mm", 50, r"meshes\.min_element_size_mm.*< meshes\.max_element_size_mm"),
    ("element_size", 1, r"meshes(\.element_size: unknown setting|: Additional properties .*element_size)"),
])
def test_bad_mesh_setting_fails(tmp_path, setting, value, message):
    out = tmp_path / "out"
    with pytest.raises(ConfigError, match=message):
        mesh_build.build({"cases": dict(PAPER_CASES), "meshes": {setting: value}}, out)
    assert not out.exists() or not any(out.iterdir())
    raw = project_raw()
    raw.setdefault("meshes", {})[setting] = value
    with pytest.raises(ConfigError, match=message):
        burrow_config.resolve(raw)


def test_project_config_cases_are_the_papers():
    """The configured cases make the paper's penetrators: SPEC's total volumes
    77 / 94 cm^3 (to 1 %) and a 30 deg cone, from the exact profiles."""
    from meshes.profile import penetrators

    cfg = burrow_config.load()
    pens = penetrators({"cases": cfg["cases"], "meshes": generate.settings(cfg["meshes"], cfg["sample"])})
    for name, total in (("case1", 77.0), ("case2", 94.0)):
        p = pens[name]
        assert (p.shell_volume() + p.foot_volume()) * 1e6 == pytest.approx(total, rel=0.01)
        assert math.degrees(math.atan2(p.r_bottom, p.lc)) == pytest.approx(30.0, abs=0.1)


def test_meshes_follow_the_scale_grains():
    """Each scale's meshes are sized to its own grains: quick (PSD x 50) gets twice
    the paper's deviation limit and largest triangle, an explicit value wins."""
    quick = burrow_config.load(overrides={"scale": "quick"})
    paper = burrow_config.load(overrides={"scale": "paper"})
    mq = generate.settings(quick["meshes"], quick["sample"])
    mp = generate.settings(paper["meshes"], paper["sample"])
    r_q = 0.5 * quick["sample"]["psd_scale_factor"] * quick["sample"]["truncate_below_mm"]
    assert mp["smallest_particle_radius_mm"] == pytest.approx(PAPER_R_MIN_MM)
    assert mq["smallest_particle_radius_mm"] == pytest.approx(r_q)
    assert mq["max_element_size_mm"] == pytest.approx(2 * r_q)
    assert generate.deviation_limit(mq) / generate.deviation_limit(mp) == pytest.approx(
        mq["max_deviation_fraction"] / mp["max_deviation_fraction"] * r_q / PAPER_R_MIN_MM)
    fixed = generate.settings({"smallest_particle_radius_mm": 1.0, "max_element_size_mm": 3.0}, quick["sample"])
    assert (fixed["smallest_particle_radius_mm"], fixed["max_element_size_mm"]) == (1.0, 3.0)


@pytest.mark.parametrize("fraction", [0.03, 0.05, 0.07])
def test_foot_closed_where_gmsh_folds_the_apex(fraction, tmp_path):
    """gmsh's first mesh of the foot at these deviations (the quick/coarse grains, r_min
    3.75 mm) has an edge in four triangles at the cone's apex; the retry at a finer size
    gives a closed, outward foot within its deviation limit."""
    cfg = {"cases": {"case1": copy.deepcopy(PAPER_CASES["case1"])},
           "meshes": {"smallest_particle_radius_mm": 3.75, "max_element_size_mm": 7.5,
                      "max_deviation_fraction": fraction}}
    mesh_build.build(cfg, tmp_path, log=lambda m: None)
    check_closed_outward(tmp_path / "case1_foot.stl", read_profile(tmp_path / "case1_profile.csv")["foot"])
    report = read_report(tmp_path / "mesh_report.csv")[("case1", "foot")]
    limit = fraction * 3.75
    assert float(report["max_deviation_mm"]) <= limit * (1 + 1e-4)


# ---------------------------------------------------------------------------
# LIGGGHTS imports them cleanly
# ---------------------------------------------------------------------------
@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)")
@pytest.mark.parametrize("case", sorted(PAPER_CASES))
def test_liggghts_imports_meshes_without_warnings(paper, case, tmp_path):
    from burrow import liggghts

    rundir = tmp_path / case
    liggghts.run(REPO / "meshes" / "in.mesh_check.liggghts", rundir,
                 {"shell_stl": "shell.stl", "foot_stl": "foot.stl"},
                 extra_files={"shell.stl": paper / f"{case}_shell.stl", "foot.stl": paper / f"{case}_foot.stl"},
                 echo=False, timeout=120)
    text = (rundir / "screen.log").read_text()
    assert "WARNING" not in text, [ln for ln in text.splitlines() if "WARNING" in ln]
    rep = read_report(paper / "mesh_report.csv")
    for part in ("shell", "foot"):
        n = int(rep[(case, part)]["triangles"])
        assert f"mesh {part} containing {n} triangle(s) successful" in text

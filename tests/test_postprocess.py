"""Post-processing (postprocess/): the polynomial fit, summary.csv, the section, Figures 4-7, VTK.

The study outputs are synthetic, written in exactly the study stages' formats
(forces.csv columns of burrow/forces.py, LIGGGHTS dumps), with answers known in
closed form: q_c an exact quadratic of depth, F_exp a quadratic of the increment,
F_s crossing zero at 0.2 mm of uplift, a designed force network. About 5 s in all.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from burrow.dump import DumpFile, write_dump
from postprocess import figures, layout, section, trends
from postprocess.fit import polyfit_r2, r_squared
from postprocess.summary import COLUMNS, build_summary, first_negative, write_summary

SETTINGS = {
    "slice_thickness_m": None, "poly_order": 2, "dpi": 60, "expansion_marks_pct": [12],
    "stage_window_fraction": 0.025, "stable_window_fraction": 0.25, "force_chain_sigma": 5,
    "force_chain_statistics": "all", "force_chain_max_width_pt": 2.5, "vtk_contacts": True,
    "paper_values": {"case1": {"foot_force_before_opening": 36, "qc_fit_r2": 0.95}},
    "trends": {"foot_force_within": 0.3, "relieved_below": 0.05, "r2_at_least": 0.9, "similar_within": 0.3,
               "comparable_up_to_pct": 12, "steep_span_mm": 0.3, "steep_share": 0.8},
}
PCOLS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "radius",
         "c_disp[1]", "c_disp[2]", "c_disp[3]"]
QC = (20.0, 400.0, 8000.0)  # q_c = 20 + 400 d + 8000 d^2 (kPa, d in m)


# --------------------------------------------------------------------------- the fit
def test_polyfit_noise_free_quadratic_is_exact():
    x = np.linspace(0, 0.15, 50)
    fit = polyfit_r2(x, QC[0] + QC[1] * x + QC[2] * x**2, 2)
    np.testing.assert_allclose(fit.coeffs, QC, rtol=1e-9)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(fit([0.1]), [20 + 40 + 80])


def test_polyfit_designed_r2():
    # y = x^2 +- 1 at x = -1, 0, 1: the fit is x^2 exactly, SS_res = 6, SS_tot = 66/9, R^2 = 2/11
    x = np.array([-1, -1, 0, 0, 1, 1.0])
    y = x**2 + np.array([1, -1, 1, -1, 1, -1.0])
    fit = polyfit_r2(x, y, 2)
    np.testing.assert_allclose(fit.coeffs, [0, 0, 1], atol=1e-12)
    assert fit.r2 == pytest.approx(2 / 11, rel=1e-12)
    # straight line through (+-1, -2/0/0/2): slope 1, SS_res 4, SS_tot 8
    lin = polyfit_r2(np.array([-1, -1, 1, 1.0]), np.array([-2, 0, 0, 2.0]), 1)
    np.testing.assert_allclose(lin.coeffs, [0, 1], atol=1e-12)
    assert lin.r2 == pytest.approx(0.5, rel=1e-12)
    assert np.isnan(r_squared([1, 1, 1], [1, 1, 1]))
    with pytest.raises(ValueError, match="at least 3 distinct x"):
        polyfit_r2([1, 1, 2], [1, 2, 3], 2)


def test_polyfit_recovers_noisy_quadratic():
    rng = np.random.default_rng(0)
    x = np.linspace(-2, 2, 2000)
    y = 3 + 2 * x - 0.5 * x**2 + rng.normal(0, 0.01, x.size)
    fit = polyfit_r2(x, y, 2)
    # standard errors are ~1e-3 or less here: 0.01 is > 10 of them
    np.testing.assert_allclose(fit.coeffs, [3, 2, -0.5], atol=0.01)
    assert 0.999 < fit.r2 < 1.0


def test_first_negative_interpolates():
    d = np.array([0.0, 1.0, 2.0, 3.0])
    assert first_negative(d, np.array([3.0, 1.0, -1.0, -2.0])) == pytest.approx(1.5)
    assert np.isnan(first_negative(d, np.ones(4)))


# --------------------------------------------------------------------------- synthetic study
def forces_table(stage: str, case_shift: float = 0.0) -> pd.DataFrame:
    if stage == "penetration":
        t = np.linspace(0, 1.5, 151)
        d = 0.1 * t
        qc = QC[0] + QC[1] * d + QC[2] * d**2 + case_shift
        return pd.DataFrame({"time_s": t, "displacement_m": d, "diameter_increment": 0.0,
                             "foot_force_N": qc * np.pi * 0.0125**2, "tip_resistance_kPa": qc,
                             "shell_force_N": 30 * d, "expansion_force_N": 0.0, "tip_depth_m": d})
    if stage == "opening":
        t = np.linspace(0, 0.25, 126)
        inc = 2 * 0.01 * t / 0.025
        foot = np.interp(t, [0, 0.01, 0.2, 0.25], [36, 36, 0.6, 0.6])
        return pd.DataFrame({"time_s": t, "displacement_m": 0.0, "diameter_increment": inc,
                             "foot_force_N": foot, "tip_resistance_kPa": foot / (np.pi * 0.0125**2) / 1e3,
                             "shell_force_N": 1.0, "expansion_force_N": 50 * inc + 500 * inc**2 + case_shift})
    t = np.linspace(0, 0.2, 101)
    d = 0.01 * t
    fs = np.where(d < 3e-4, 3 - 15000 * d, -1.5)
    return pd.DataFrame({"time_s": t, "displacement_m": d, "diameter_increment": 0.2,
                         "foot_force_N": 0.0, "tip_resistance_kPa": 0.0, "shell_force_N": fs,
                         "expansion_force_N": 20.0})


def packing(spacing=0.006, radius=0.002, half=0.03, height=0.06):
    """Particles on a grid with y = 0 in it; up (c_disp[3] > 0) where x > 0."""
    g = np.arange(-half, half + 1e-12, spacing)
    zz = np.arange(radius, height, spacing)
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, zz, indexing="ij"))
    n = x.size
    d = np.zeros((n, len(PCOLS)))
    d[:, 0] = np.arange(1, n + 1)
    d[:, 1] = 1
    d[:, 2], d[:, 3], d[:, 4] = x, y, z
    d[:, 5:8] = 1e-3
    d[:, 11] = radius
    d[:, 14] = np.where(x > 0, 1e-4, -2e-4)
    return d


def contact_network(p: np.ndarray):
    """Pairs of x-neighbours; forces 1 N, except one strong 500 N contact in the section."""
    x, y, z, ids = p[:, 2], p[:, 3], p[:, 4], p[:, 0]
    key = {(round(a, 6), round(b, 6), round(c, 6)): k for k, (a, b, c) in enumerate(zip(x, y, z))}
    rows = []
    for k in range(len(p)):
        j = key.get((round(x[k] + 0.006, 6), round(y[k], 6), round(z[k], 6)))
        if j is not None:
            rows.append([x[k], y[k], z[k], x[j], y[j], z[j], ids[k], ids[j], 0, 0.0, 0.0, 1.0])
    rows = np.array(rows)
    insec = np.flatnonzero(np.abs(rows[:, 1]) < 1e-9)
    rows[insec[len(insec) // 2], 9:12] = [0.0, 300.0, 400.0]  # |F| = 500 N
    return rows


# three penetrator contacts: two on the shell (mesh 0), one on the foot (mesh 1)
WALL = np.zeros((3, 15))
WALL[:, 0:3] = [[0.0125, 0, 0.03], [-0.0125, 0, 0.03], [0, 0, 0.001]]
WALL[:, 6] = [0, 0, 1]
WALL[:, 9:12] = [[-2.0, 0, 0], [2.0, 0, 0], [0, 0, -5.0]]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("results") / "quick"
    p = packing()
    c = contact_network(p)
    ccols = [f"c_pc[{k}]" for k in range(1, 13)]
    for i, case in enumerate(("case1", "case2")):
        for stage in layout.STAGES:
            sd = layout.stage_dir(root, case, stage)
            sd.mkdir(parents=True)
            forces_table(stage, case_shift=5.0 * i).to_csv(sd / "forces.csv", index=False)
            write_dump(layout.particles(root, case, stage), [(1000, p, PCOLS)])
            write_dump(layout.contacts(root, case, stage), [(1000, c, ccols)], kind="entries")
            write_dump(layout.wall_contacts(root, case, stage), [(1000, WALL, [f"c_cw[{k}]" for k in range(1, 16)])],
                       kind="entries")
            # the placed meshes the study driver writes: square tubes around the axis
            write_tube_stl(sd / "shell_end.stl")
            write_tube_stl(sd / "foot_end.stl", r=0.006, z0=0.005, z1=0.02)
        opening = layout.stage_dir(root, case, "opening")
        # intermediate frames; the last has the end dump's timestep (a resumed run repeats it)
        (opening / "frames").mkdir()
        for step in (500, 1000, 250):
            write_dump(opening / "frames" / f"particles.{step}.dump", [(step, p, PCOLS)])

    return root, p, c


def write_tube_stl(path, r=0.0125, z0=0.02, z1=0.05):
    corners = [(r, r), (-r, r), (-r, -r), (r, -r)]
    facets = []
    for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1]):
        a0, b0, a1, b1 = (ax, ay, z0), (bx, by, z0), (ax, ay, z1), (bx, by, z1)
        facets += [(a0, b0, b1), (a0, b1, a1)]
    lines = ["solid tube"]
    for tri in facets:
        lines += ["facet normal 0 0 0", " outer loop"] + [f"  vertex {x} {y} {z}" for x, y, z in tri]
        lines += [" endloop", "endfacet"]
    path.write_text("\n".join(lines + ["endsolid tube", ""]))


def paths(root, stages=layout.STAGES, kind=layout.forces):
    return {c: {s: kind(root, c, s) for s in stages} for c in ("case1", "case2")}


def test_summary_known_values(study, tmp_path):
    root, _, _ = study
    table = build_summary(paths(root), SETTINGS)
    assert list(table.columns) == COLUMNS
    v = {(r.case, r.quantity): r for r in table.itertuples()}
    c1 = lambda q: v[("case1", q)].value  # noqa: E731
    np.testing.assert_allclose([c1("qc_fit_c0"), c1("qc_fit_c1"), c1("qc_fit_c2")], QC, rtol=1e-8)
    assert c1("qc_fit_r2") == pytest.approx(1.0, abs=1e-12)
    assert v[("case2", "qc_fit_c0")].value == pytest.approx(QC[0] + 5.0, rel=1e-8)
    assert c1("tip_resistance_end_penetration") == pytest.approx(
        np.mean([QC[0] + QC[1] * d + QC[2] * d**2 for d in (0.147, 0.148, 0.149, 0.15)]),
        rel=1e-9)  # last 2.5 % of 1.5 s: t >= 1.4625 s, rows at 1.47 ... 1.50 s
    assert c1("penetration_depth_end") == pytest.approx(150.0)
    assert c1("shell_force_mean_penetration") == pytest.approx(30 * 0.075, rel=1e-9)
    assert c1("expansion_force_at_12pct") == pytest.approx(50 * 0.12 + 500 * 0.12**2, rel=1e-6)
    assert c1("expansion_force_at_max_increment") == pytest.approx(50 * 0.2 + 500 * 0.04, rel=1e-9)
    assert c1("max_diameter_increment") == pytest.approx(20.0)
    assert c1("foot_force_before_opening") == pytest.approx(36.0)
    assert c1("foot_force_after_opening") == pytest.approx(0.6)
    assert c1("shell_force_uplift_min") == pytest.approx(-1.5)
    assert c1("shell_force_uplift_stable") == pytest.approx(-1.5)
    assert c1("uplift_displacement_first_negative") == pytest.approx(0.2, rel=1e-9)
    assert v[("case1", "foot_force_before_opening")].paper_value == 36
    assert np.isnan(v[("case2", "foot_force_before_opening")].paper_value)
    assert v[("case1", "qc_fit_r2")].unit == "-" and v[("case1", "qc_fit_c2")].unit == "kPa/m^2"
    # held: only where a paper value has a criterion; the ordinary rows otherwise empty
    assert v[("case1", "foot_force_before_opening")].held == "yes" and v[("case1", "qc_fit_r2")].held == "yes"
    ordinary = table[~table["quantity"].str.startswith("trend_")]
    assert set(ordinary["held"]) == {"", "yes"} and (ordinary["held"] != "").sum() == 2

    out = tmp_path / "summary.csv"
    write_summary(table, out)
    back = pd.read_csv(out)
    assert list(back.columns) == COLUMNS and len(back) == len(table)
    assert list(back["held"].fillna("")) == list(table["held"])
    assert not (tmp_path / "summary.csv.part").exists()

    # an unknown quantity among the paper values is a typo that would never be compared
    bad = dict(SETTINGS, paper_values={"case1": {"foot_force_befor_opening": 36}})
    with pytest.raises(ValueError, match="unknown quantity name.*foot_force_befor_opening"):
        build_summary(paths(root), bad)


# --------------------------------------------------------------------------- held and trends (SPEC.md section 7)
def uplift_table(f0=3.0, slope=15000.0, stable=-1.5, d_max=2e-3) -> pd.DataFrame:
    """F_s falling linearly from f0 at ``slope`` N/m of uplift, then flat at ``stable``."""
    df = forces_table("uplift")
    df["displacement_m"] = d = d_max / 0.2 * df["time_s"]
    df["shell_force_N"] = np.maximum(f0 - slope * d, stable)
    return df


def case_tables(qc_shift=0.0, qc_slope=1.0, qc_noise=0.0, shell=1.0, fexp=lambda inc, f: f, before=36.0,
                after=0.6, uplift=None, inc_max=0.2):
    pen = forces_table("penetration")
    d = pen["tip_depth_m"]
    pen["tip_resistance_kPa"] = (QC[0] + qc_slope * (QC[1] * d + QC[2] * d**2) + qc_shift
                                 + qc_noise * (-1.0) ** np.arange(len(d)))
    pen["shell_force_N"] *= shell
    op = forces_table("opening")
    op["diameter_increment"] *= inc_max / 0.2
    op["expansion_force_N"] = fexp(op["diameter_increment"], op["expansion_force_N"])
    op["foot_force_N"] = np.interp(op["time_s"], [0, 0.01, 0.2, 0.25], [before, before, after, after])
    return {"penetration": pen, "opening": op, "uplift": uplift_table() if uplift is None else uplift}


def summary_of(tmp_path, tables, **settings):
    for case, stages in tables.items():
        for stage, df in stages.items():
            layout.stage_dir(tmp_path, case, stage).mkdir(parents=True, exist_ok=True)
            df.to_csv(layout.forces(tmp_path, case, stage), index=False)
    paper = {c: {"foot_force_before_opening": 36, "foot_force_after_opening": 0.6, "qc_fit_r2": 0.95} for c in tables}
    table = build_summary({c: {s: layout.forces(tmp_path, c, s) for s in st} for c, st in tables.items()},
                          dict(SETTINGS, paper_values=paper, **settings))
    assert list(table.columns) == COLUMNS
    return {(r.case, r.quantity): r for r in table.itertuples()}, table


PAIR_TRENDS = ["trend_cylinder_lower_tip_resistance", "trend_shell_force_similar_penetration",
               "trend_expansion_force_comparable", "trend_expansion_force_case2_higher_beyond",
               "trend_fusiform_anchors_sooner", "trend_fusiform_anchors_weaker"]
CASE_TRENDS = ["trend_qc_grows_with_depth", "trend_uplift_steep_drop"]
PAPER_ROWS = ("foot_force_before_opening", "foot_force_after_opening", "qc_fit_r2")


def test_every_trend_holds(tmp_path):
    # case 2: higher q_c, F_exp equal up to 12 % and higher beyond, F_s negative sooner (0.15 mm) but weaker
    tables = {"case1": case_tables(),
              "case2": case_tables(qc_shift=5.0, fexp=lambda inc, f: f + 40 * np.maximum(inc - 0.12, 0), before=37,
                                   after=0.2, uplift=uplift_table(slope=20000.0, stable=-1.0))}
    v, table = summary_of(tmp_path, tables)
    held = lambda c, q: v[(c, q)].held  # noqa: E731
    for c in ("case1", "case2"):
        assert [held(c, q) for q in PAPER_ROWS] == ["yes"] * 3
        assert [held(c, q) for q in CASE_TRENDS] == ["yes", "yes"]
        assert v[(c, "trend_qc_grows_with_depth")].value == pytest.approx(QC[1] + QC[2] * 0.15, rel=1e-6)
        assert v[(c, "trend_uplift_steep_drop")].value == pytest.approx(1.0)  # flat at the stable value by 0.3 mm
    assert [held("both", q) for q in PAIR_TRENDS] == ["yes"] * 6
    assert v[("both", "trend_cylinder_lower_tip_resistance")].value == pytest.approx(5.0)
    assert v[("both", "trend_expansion_force_comparable")].value == pytest.approx(0.0, abs=1e-9)
    assert v[("both", "trend_expansion_force_case2_higher_beyond")].value == pytest.approx(40 * 0.08)
    assert v[("both", "trend_fusiform_anchors_sooner")].value == pytest.approx(0.15 - 0.2)
    assert v[("both", "trend_fusiform_anchors_weaker")].value == pytest.approx(-0.5)
    assert table["paper_value"][table["quantity"].str.startswith("trend_")].isna().all()
    # the two-case rows come last; a mark above 12 % both reached is used instead of the largest increment
    assert list(table["case"].iloc[-6:]) == ["both"] * 6
    v16, _ = summary_of(tmp_path / "marks", tables, expansion_marks_pct=[6, 12, 16])
    assert v16[("both", "trend_expansion_force_case2_higher_beyond")].value == pytest.approx(40 * 0.04)
    with pytest.raises(ValueError, match="comparable_up_to_pct 12 is not one of"):
        summary_of(tmp_path / "bad", tables, expansion_marks_pct=[10, 20])


def test_every_trend_fails(tmp_path):
    # case 1's q_c falls with depth (from 320 kPa); case 2: lower q_c (noisy: R^2 low), twice the shell force,
    # F_exp 5 N lower, a foot force far from the paper's and not relieved, F_s negative later (0.3 mm) and stronger
    tables = {"case1": case_tables(qc_shift=300.0, qc_slope=-0.01),
              "case2": case_tables(qc_shift=-5.0, qc_noise=300.0, shell=2.0, fexp=lambda inc, f: f - 5.0, before=20.0,
                                   after=5.0, uplift=uplift_table(slope=10000.0, stable=-3.0))}
    v, _ = summary_of(tmp_path, tables)
    held = lambda c, q: v[(c, q)].held  # noqa: E731
    assert [held("case1", q) for q in CASE_TRENDS] == ["no", "yes"]
    assert [held("case2", q) for q in PAPER_ROWS] == ["no"] * 3
    assert held("case2", "trend_uplift_steep_drop") == "no"
    # start: mean of 3.0, 2.8, 2.6 N; at 0.3 mm F_s = 0, stable -3 N
    assert v[("case2", "trend_uplift_steep_drop")].value == pytest.approx(2.8 / 5.8)
    assert [held("both", q) for q in PAIR_TRENDS] == ["no"] * 6
    assert v[("both", "trend_shell_force_similar_penetration")].value == pytest.approx(2 / 3)
    assert v[("both", "trend_fusiform_anchors_weaker")].value == pytest.approx(1.5)


def test_undecidable_trends_are_empty_and_one_case_has_no_pair_rows(tmp_path):
    # case 2: the opening stops at 10 %, F_s never turns negative; case 1's uplift stops at 0.2 mm (stable at 0.1)
    tables = {"case1": case_tables(uplift=uplift_table(slope=45000.0, d_max=2e-4)),
              "case2": case_tables(inc_max=0.1, uplift=uplift_table(stable=0.5))}
    v, _ = summary_of(tmp_path, tables)
    for c, q in [("case1", "trend_uplift_steep_drop"), ("both", "trend_expansion_force_comparable"),
                 ("both", "trend_expansion_force_case2_higher_beyond"), ("both", "trend_fusiform_anchors_sooner")]:
        assert v[(c, q)].held == "" and np.isnan(v[(c, q)].value), (c, q)
    # decidable: case 2's F_s falls at once but to a positive value (no anchor); no anchor is weaker than one
    assert v[("case2", "trend_uplift_steep_drop")].held == "no"
    assert v[("both", "trend_fusiform_anchors_weaker")].held == "yes"
    one, table = summary_of(tmp_path / "one", {"case1": tables["case1"]})
    assert "both" not in set(table["case"]) and ("case1", "trend_qc_grows_with_depth") in one
    # a case named otherwise (a sweep shape) has its own trends, never the paper's two-case ones
    _, table = summary_of(tmp_path / "other", {"case1": tables["case1"], "shape3": tables["case2"]})
    assert "both" not in set(table["case"])


def test_trend_helpers():
    assert trends.relative_difference(1.0, 3.0) == pytest.approx(1.0)
    assert np.isnan(trends.relative_difference(0.0, 0.0)) and np.isnan(trends.relative_difference(np.nan, 1))
    d = np.linspace(0, 1e-3, 11)
    assert trends.drop_share(d, 2 - 4000 * d, 2.0, -2.0, 3e-4) == pytest.approx(0.3)
    assert trends.drop_share(d, np.ones(11), 1.0, 1.5, 3e-4) == 0.0  # no drop
    assert np.isnan(trends.drop_share(d, np.ones(11), 1.0, 0.0, 2e-3))  # not reached
    assert [trends.verdict(True), trends.verdict(False), trends.verdict(None)] == ["yes", "no", ""]


def test_section_and_force_chains(study):
    _, p, c = study
    frame = DumpFile(layout.particles(study[0], "case1", "penetration")).last_frame()
    t = section.slice_thickness(frame, None)
    assert t == pytest.approx(0.004)  # one mean diameter
    sec = section.displacement_section(frame, t)
    on_plane = np.abs(p[:, 3]) < 1e-9
    assert sec.x.size == on_plane.sum()
    assert sec.up.sum() == (on_plane & (p[:, 2] > 0)).sum()
    assert np.all(sec.up == (sec.x > 0))

    cframe = DumpFile(layout.contacts(study[0], "case1", "penetration")).last_frame()
    ch = section.force_chains(cframe, t, sigma=5, statistics="all")
    f = np.linalg.norm(c[:, 9:12], axis=1)
    assert ch.mean == pytest.approx(f.mean()) and ch.std == pytest.approx(f.std())
    # only the 500 N contact is above the mean (all others are 1 N), and it is above mean + 5 sd
    assert ch.force.size == 1 and ch.force[0] == pytest.approx(500.0) and ch.strong.all()
    assert ch.n_section == (np.abs(c[:, 1]) < 1e-9).sum()
    # "section" statistics: the mean over the section's contacts only
    ch_s = section.force_chains(cframe, t, statistics="section")
    insec = np.abs(c[:, 1]) < 1e-9
    assert ch_s.mean == pytest.approx(f[insec].mean())
    seg = ch.segments[0]
    k = np.argmax(f)
    np.testing.assert_allclose(seg, [[c[k, 0], c[k, 2]], [c[k, 3], c[k, 5]]], atol=1e-9)  # %g in the dump


def test_mesh_section_of_a_tube(study):
    pts, tri = section.read_stl(layout.stage_dir(study[0], "case1", "opening") / "shell_end.stl")
    assert pts.shape == (24, 3) and tri.shape == (8, 3)
    seg = section.mesh_section(pts, tri)
    # the square tube |x|,|y| <= r cut at y = 0: vertical segments at x = +-r from z0 to z1
    assert seg.shape[1:] == (2, 2) and len(seg) == 4
    np.testing.assert_allclose(np.sort(np.unique(np.round(seg[:, :, 0], 9))), [-0.0125, 0.0125])
    np.testing.assert_allclose([seg[:, :, 1].min(), seg[:, :, 1].max()], [0.02, 0.05])


def test_mesh_section_with_nodes_on_the_plane():
    """An octagonal tube with nodes exactly at y = 0 (as structured meshes have): both sides are cut."""
    r, z0, z1, n = 0.0125, 0.02, 0.05, 8
    ang = 2 * np.pi * np.arange(n) / n          # nodes at angle 0 and pi lie on y = 0
    ring = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
    pts = np.vstack([np.column_stack([ring, np.full(n, z0)]), np.column_stack([ring, np.full(n, z1)])])
    tri = np.array([t for k in range(n) for t in ((k, (k + 1) % n, n + (k + 1) % n), (k, n + (k + 1) % n, n + k))])
    seg = section.mesh_section(pts, tri)
    for x_side in (r, -r):
        on = np.all(np.isclose(seg[:, :, 0], x_side, atol=1e-12), axis=1)
        assert on.any(), f"no cut at x = {x_side}"
        # the cut segments on that side span the tube's height
        zs = seg[on][:, :, 1]
        assert zs.min() == pytest.approx(z0) and zs.max() == pytest.approx(z1)


def test_figures_are_written(study, tmp_path):
    import matplotlib.image as mpimg

    root, _, _ = study
    labels = {"case1": "cylinder", "case2": "fusiform"}
    out = {k: tmp_path / v for k, v in layout.FIGURES.items()}
    pen = {c: layout.forces(root, c, "penetration") for c in ("case1", "case2")}
    figures.fig4(pen, out["fig4"], SETTINGS, labels)
    figures.fig5({c: layout.forces(root, c, "opening") for c in pen},
                 {c: layout.forces(root, c, "uplift") for c in pen}, out["fig5"], SETTINGS, labels)
    parts = paths(root, layout.FIELD_STAGES, layout.particles)
    meshes = {c: {s: layout.stage_meshes(root, c, s) for s in layout.FIELD_STAGES} for c in pen}
    assert [m.name for m in meshes["case1"]["opening"]] == ["foot_end.stl", "shell_end.stl"]
    assert meshes["case1"]["opening"] == sorted(layout.meshes(root, "case1", "opening"))
    figures.fig6(parts, out["fig6"], SETTINGS, labels, meshes)
    figures.fig7(paths(root, layout.FIELD_STAGES, layout.contacts), parts, out["fig7"], SETTINGS, labels, meshes)
    for k, f in out.items():
        img = mpimg.imread(f)
        assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100, k
        assert not f.with_name(f.name + ".part").exists()
    # Figure 6 really shows both colours: black (up) and grey (down) pixels
    img = mpimg.imread(out["fig6"])[..., :3]
    assert (np.abs(img - 0.0).max(axis=-1) < 0.05).sum() > 100
    assert (np.abs(img - 0.65).max(axis=-1) < 0.05).sum() > 100


def test_vtk_export_reads_back(study, tmp_path):
    import meshio

    from postprocess.vtk import export_stage

    root, p, c = study
    out = tmp_path / "vtk" / "case1" / "opening"
    frames = layout.stage_frames(root, "case1", "opening")
    assert [f.name for f in frames] == ["particles.250.dump", "particles.500.dump", "particles.1000.dump"]
    files = export_stage(out, frames + [layout.particles(root, "case1", "opening")],
                         contacts=layout.contacts(root, "case1", "opening"),
                         wall_contacts=layout.wall_contacts(root, "case1", "opening"),
                         meshes=layout.meshes(root, "case1", "opening"))
    names = sorted(f.name for f in files)
    # timestep 1000 is in a frame file and in the end dump: written once
    assert names == ["contacts_0000.vtu", "foot_end.vtu", "particles_0000.vtu", "particles_0001.vtu",
                     "particles_0002.vtu", "shell_end.vtu", "stage.pvd", "wall_contacts_0000.vtu"]
    pvd = (out / "stage.pvd").read_text()
    assert pvd.count('part="0"') == 3 and 'timestep="250" group="" part="0" file="particles_0000.vtu"' in pvd
    w = meshio.read(out / "wall_contacts_0000.vtu")
    np.testing.assert_allclose(w.point_data["force_magnitude"], [2, 2, 5])
    np.testing.assert_array_equal(w.point_data["mesh"], [0, 0, 1])
    m = meshio.read(out / "particles_0002.vtu")
    np.testing.assert_allclose(m.points, p[:, 2:5], rtol=1e-5)
    np.testing.assert_allclose(m.point_data["radius"], p[:, 11], rtol=1e-5)
    np.testing.assert_allclose(m.point_data["displacement"][:, 2], p[:, 14], rtol=1e-5)
    assert m.point_data["velocity"].shape == (len(p), 3)
    assert m.cells_dict["vertex"].shape == (len(p), 1)
    mc = meshio.read(out / "contacts_0000.vtu")
    assert mc.cells_dict["line"].shape == (len(c), 2)
    np.testing.assert_allclose(mc.cell_data["force_magnitude"][0], np.linalg.norm(c[:, 9:12], axis=1), rtol=1e-5)
    mm = meshio.read(out / "shell_end.vtu")
    assert mm.cells_dict["triangle"].shape == (8, 3)
    assert not out.with_name("opening.part").exists()


# ---------------------------------------------------------------- timing.csv (issue 11)
def _fake_stage(folder, case, stage, wall, runs):
    """A stage folder as stages.run leaves it: stage_report.json and one log per attempt."""
    import json as _json

    folder.mkdir(parents=True)
    attempts = []
    for part, lines in enumerate(runs):
        text = "\n".join(f"Loop time of {t} on {p} procs for {n} steps with {a} atoms" for t, p, n, a in lines)
        (folder / f"log.{part}.liggghts").write_text("header\n" + text + "\nfooter\n")
        attempts.append({"part": part, "wall_s": wall / len(runs)})
    (folder / "stage_report.json").write_text(_json.dumps({"case": case, "stage": stage, "wall_s_total": wall,
                                                           "attempts": attempts}))
    return folder / "stage_report.json"


def test_timing_table_sums_every_attempt_and_the_bed(tmp_path):
    import csv as _csv
    import json as _json

    from postprocess import timing

    sample = tmp_path / "sample_report.json"
    sample.write_text(_json.dumps({"particles": 100, "timesteps_total": 1000, "particle_steps": 1e5,
                                   "liggghts_loop_time_s": 2.0, "wall_time_s": 3.0, "mpi_ranks": 1,
                                   "deposition_trials": [{}, {}]}))
    # penetration interrupted once: two attempts, the first with a "run 0" set-up
    pen = _fake_stage(tmp_path / "case1" / "penetration", "case1", "penetration", 12.0,
                      [[(1e-6, 2, 0, 100), (4.0, 2, 400, 100)], [(6.0, 2, 600, 100)]])
    opn = _fake_stage(tmp_path / "case1" / "opening", "case1", "opening", 5.0, [[(4.0, 1, 200, 50)]])
    rows = timing.build(sample, [pen, opn])
    by = {(r["case"], r["stage"]): r for r in rows}
    p = by["case1", "penetration"]
    assert (p["timesteps"], p["particle_steps"], p["attempts"], p["mpi_ranks"]) == (1000, 1e5, 2, 2)
    assert p["loop_s"] == pytest.approx(10.0 + 1e-6) and p["wall_s"] == 12.0
    assert p["particle_steps_per_s"] == pytest.approx(1e4, rel=1e-6)
    assert p["us_per_grain_step"] == pytest.approx(100.0, rel=1e-6)   # 1e6 / 1e4 particle-steps per s
    assert p["attempt_wall_s"] == "6.0;6.0"
    assert by["all", "sample"]["attempts"] == 2 and by["all", "sample"]["particle_steps_per_s"] == 5e4
    total = by["all", "total"]
    assert total["particle_steps"] == 1e5 + 1e5 + 200 * 50
    assert total["wall_s"] == 3.0 + 12.0 + 5.0
    out = tmp_path / "timing.csv"
    timing.write(rows, out)
    with open(out) as f:
        read = list(_csv.DictReader(f))
    assert tuple(read[0]) == timing.COLUMNS and len(read) == 4 and not (tmp_path / "timing.csv.part").exists()

"""The burrowing cycle with shell contraction (issue 15), on the quick scale.

One module fixture runs 2 short cycles of case 1 (every amplitude shortened so
the 12 phases take 0.16 s of simulated time) from the pipeline's quick
burial state (results/quick/case1/burial; Snakemake makes it when missing), in
a temporary folder, and the tests check the mechanics on its files:

- the shell's radius after closing (and the foot's after contracting) equals
  its initial radius within 1e-9 m, node by node, in the meshes the engine
  wrote (dump mesh/stl, 15 digits), and after opening it is larger by the
  opening (so the check sees the mover act);
- each body is still when held: its logged position (the engine's mesh
  reference point) is constant to 1e-12 m over every phase that holds it, and
  moves by v t in the phases that move it;
- the work of each phase equals the integral of the logged forces over the
  logged positions (z from the engine, radius from the prescribed rate),
  recomputed here from forces.csv independently of the summary's F.v;
- a rerun keeps every finished phase (no LIGGGHTS run) and gives the same file;
- bad settings are refused before anything runs (no run folder is made).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from burrow import REPO
from burrow import config as burrow_config
from burrow.config import ConfigError
from postprocess import cycle as pcycle
from cycle import driver as cycle
from cycle.forces import read_forces
from conftest import snakemake
from study import geometry as G

ENGINE = REPO / "results" / "engine" / "liggghts"
CASE = "case1"
# 2 cycles of 0.08 s: radial phases 0.5 mm in 0.01 s, vertical ones 1 mm in 0.02 s (the
# radial mover costs about 3 ms a step on the 8,000-triangle shell, so the radial phases are short)
SHORT = {"cycles": 2, "shell_open_dr_m": 0.0005, "shell_rate_m_s": 0.05, "foot_probe_dz_m": 0.001,
         "foot_speed_m_s": 0.05, "foot_dilate_dr_m": 0.0005, "foot_rate_m_s": 0.05, "shell_speed_m_s": 0.05}

pytestmark = [pytest.mark.engine,
              pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)")]


def quick_cfg(**cycle_settings) -> dict:
    import yaml

    raw = burrow_config.deep_merge(yaml.safe_load((REPO / "config" / "config.yaml").read_text()),
                                   {"scale": "quick", "cycle": cycle_settings})
    return burrow_config.resolve(raw)


@pytest.fixture(scope="module")
def burial(results_root):
    """<results root>/quick with case 1's Set 1 and burial (shared with the study tests)."""
    res = results_root / "quick"
    need = [res / CASE / "burial" / "final.restart", res / CASE / "penetration" / "forces.csv"]
    if not all(p.exists() for p in need):
        r = snakemake(results_root, *map(str, need), "--nolock", "--rerun-triggers", "mtime",
                      "--config", "scale=quick", cores=1, timeout=3600)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return res


@pytest.fixture(scope="module")
def run(burial, tmp_path_factory):
    cfg = quick_cfg(**SHORT)
    rundir = tmp_path_factory.mktemp("cycle") / CASE / "cycle"
    out = cycle.run(cfg, CASE, results=burial, rundir=rundir)
    report = json.loads((rundir / "stage_report.json").read_text())
    rows = pcycle.write_summary(out, rundir / "stage_report.json", rundir / "cycle_summary.csv",
                                burial / CASE / "penetration" / "forces.csv")
    pcycle.figure(out, rundir / "cycle.png", title=CASE)
    return {"cfg": cfg, "dir": rundir, "forces": read_forces(out), "report": report, "summary": rows,
            "results": burial}


def _nodes(path: Path) -> np.ndarray:
    return np.unique(G.read_stl(path).reshape(-1, 3), axis=0)


def _radius_by_node(nodes: np.ndarray) -> dict:
    """{(z, angle): radius}: a radial move keeps each node's height and angle."""
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    th = np.arctan2(nodes[:, 1], nodes[:, 0])
    return {(round(z, 8), round(a, 6)): rr for z, a, rr in zip(nodes[:, 2], th, r) if rr > 1e-9}


def _radius_change(path: Path, original: Path, dz: float) -> np.ndarray:
    ref = _radius_by_node(_nodes(original) + np.array([0, 0, dz]))
    now = _radius_by_node(_nodes(path))
    keys = sorted(set(ref) & set(now))
    assert len(keys) > 0.95 * len(ref), "the dumped mesh does not match the original node for node"
    return np.array([now[k] - ref[k] for k in keys])


def test_radius_back_to_initial_after_closing(run):
    d, rep = run["dir"], run["report"]
    a = rep["amplitudes"]
    for ph in rep["phases"]:
        shell = d / ph["shell_end_stl"]
        foot = d / ph["foot_end_stl"]
        # vertical offset of each body at the phase's end, from the engine's log
        f = run["forces"]
        last = np.flatnonzero((f["cycle"] == ph["cycle"]) & (f["phase"] == ph["phase"]))[-1]
        dzs, dzf = f["shell_z_m"][last], f["foot_z_m"][last]
        ds = _radius_change(shell, run["results"] / "meshes" / f"{CASE}_shell.stl", dzs)
        df = _radius_change(foot, run["results"] / "meshes" / f"{CASE}_foot.stl", dzf)
        if ph["phase"] == "shell_opens":
            assert np.abs(ds - a["shell_open_dr_m"]).max() < 1e-9
        if ph["phase"] == "foot_dilates":
            assert np.abs(df - a["foot_dilate_dr_m"]).max() < 1e-9
        if ph["phase"] == "shell_closes":
            assert np.abs(ds).max() < 1e-9, f"shell radius after closing off by {np.abs(ds).max():.3g} m"
        if ph["phase"] == "foot_contracts":
            assert np.abs(df).max() < 1e-9, f"foot radius after contracting off by {np.abs(df).max():.3g} m"


def test_each_body_still_when_held_and_moved_when_driven(run):
    f = run["forces"]
    keys = sorted({(int(c), p) for c, p in zip(f["cycle"], f["phase"])})
    assert len(keys) == 12
    for c, p in keys:
        m = (f["cycle"] == c) & (f["phase"] == p)
        t = f["time_s"][m]
        for body in ("shell", "foot"):
            z, v = f[f"{body}_z_m"][m], f[f"{body}_vz_m_s"][m][0]
            if v == 0:
                assert np.ptp(z) < 1e-12, f"{body} moved by {np.ptp(z):.3g} m while held in {p}"
            else:
                assert z[-1] - z[0] == pytest.approx(v * (t[-1] - t[0]), rel=1e-9, abs=1e-12)
    # over a cycle both bodies advance by the probe (the shell pulled by as much)
    for row in run["summary"]:
        assert row["foot_advance_m"] == pytest.approx(SHORT["foot_probe_dz_m"], abs=1e-12)
        assert row["shell_advance_m"] == pytest.approx(SHORT["foot_probe_dz_m"], abs=1e-12)
    # anchor slip: measured wherever a grain touched the anchor (the quick bed's
    # coarse grains touch the penetrator at a few points only)
    held = [(row[f"{b}_slip_grains"], row[f"{b}_slip_mean_m"]) for row in run["summary"] for b in ("shell", "foot")]
    assert any(n > 0 for n, _ in held)
    for n, slip in held:
        assert np.isfinite(slip) == (n > 0)


def test_work_equals_the_integral_of_the_logged_force(run):
    f = run["forces"]
    total = {}
    for row in run["summary"]:
        k = row["cycle"]
        total[k] = 0.0
        for p in cycle.PHASES:
            m = (f["cycle"] == k) & (f["phase"] == p)
            # the actuators push against the soil: -F dz along the logged path, + F_r dr
            w = 0.0
            for body in ("shell", "foot"):
                w += -pcycle.trapezoid(f[f"{body}_force_N"][m], f[f"{body}_z_m"][m])
                w += pcycle.trapezoid(f[f"{body}_radial_force_N"][m], f[f"{body}_dr_m"][m])
            scale = max(1e-9, np.abs(f["shell_force_N"][m]).max() + np.abs(f["foot_force_N"][m]).max()) * 0.01
            assert row[f"{p}_work_J"] == pytest.approx(w, rel=1e-6, abs=1e-9 * scale)
            total[k] += w
        assert row["work_J"] == pytest.approx(total[k], rel=1e-6)
        assert math.isfinite(row["cost_of_transport"])
    # not a vacuous check: moving the bodies through the sand took work (the quick
    # bed's coarse grains touch the penetrator at a few points, not in every phase)
    assert sum(total.values()) > 0
    assert any(abs(row[f"{p}_work_J"]) > 1e-6 for row in run["summary"] for p in cycle.PHASES)


def test_rerun_keeps_finished_phases(run):
    before = (run["dir"] / "forces.csv").read_text()
    stamps = {p: p.stat().st_mtime for p in (run["dir"] / "phases").glob("*/final.restart")}
    cycle.run(run["cfg"], CASE, results=run["results"], rundir=run["dir"])
    assert (run["dir"] / "forces.csv").read_text() == before
    assert {p: p.stat().st_mtime for p in stamps} == stamps


@pytest.mark.parametrize("settings,key", [
    ({"shell_pull_dz_m": 0.02}, "cycle.shell_pull_dz_m"),
    ({"shell_close_dr_m": 0.003}, "cycle.shell_close_dr_m"),
    ({"foot_dilate_dr_m": 0.001, "foot_contract_dr_m": 0.002}, "cycle.foot_contract_dr_m"),
    ({"shell_open_dr_m": 0.00123}, "cycle.shell_open_dr_m"),
    ({"cycles": 0}, "cycle.cycles"),
])
def test_bad_settings_refused(settings, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.") + r".*allowed"):
        quick_cfg(**settings)


def test_bed_dependent_settings_refused_before_any_run(burial, tmp_path):
    rundir = tmp_path / "cycle"
    for settings, key in (({"cycles": 40, "foot_probe_dz_m": 0.01}, "cycle.foot_probe_dz_m"),
                          ({"shell_open_dr_m": 0.04}, "cycle.shell_open_dr_m"),
                          # quick's density x 100 puts SHORT's 5 cm/s phases far above 1e-2
                          ({"max_inertial_number": 0.01}, "cycle.max_inertial_number")):
        with pytest.raises(ConfigError, match=key.replace(".", r"\.") + r".*allowed"):
            cycle.run(quick_cfg(**settings), CASE, results=burial, rundir=rundir)
        assert not rundir.exists()

"""The periodic triaxial cell (liggghts_inputs/in.triaxial_periodic.liggghts, preset cell: periodic).

A simple cubic lattice of equal spheres has an exact answer: each grain touches
six neighbours, so along an axis the stress is the contact force over the
lattice cell's face, sigma_z = kn (d - a_z) / (a_x a_y), with a_i = L_i / n_i
the lattice spacing and kn = pi r E* / 2 (burrow.contact.kn_pair). The deck's
stresses (the contact virial over the volume), its box lengths and its
servo are checked against that, through consolidation and axial loading. Then
one random 400-grain run checks the servo on a real packing.
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from burrow import REPO
from burrow import contact, liggghts, triaxial
from burrow.triaxial import run as triaxial_run
from burrow.triaxial import settings
from burrow.triaxial.specimen import write_data_file

ENGINE = REPO / "results" / "engine" / "liggghts"
SIGMA3 = 100.0
NX, NZ = 4, 6           # lattice cells across and along the axis
D = 2.0e-4              # grain diameter (m)
S0 = 0.9                # placed at 0.9 d, grown to d: the grains just touch at the end of the growth


def _lattice_spec() -> dict:
    idx = np.array([(i, j, k) for i in range(NX) for j in range(NX) for k in range(NZ)], float)
    w, h = NX * D, NZ * D
    pos = (idx + 0.5) * D - np.array([w / 2, w / 2, h / 2])
    d = np.full(len(idx), D)
    return {"d": d, "pos": pos, "w": w, "h": h, "vs": float(np.sum(np.pi / 6 * d ** 3)), "d50": D, "s0": S0}


@pytest.fixture(scope="module")
def lattice_run(tmp_path_factory):
    if not ENGINE.exists():
        pytest.skip("engine not built")
    cfg = settings.load_cfg()
    params = settings.normalise_params({"friction_deg": 27.0, "rolling_friction": 0.0, "local_damping": 0.7}, cfg)
    preset = settings.resolve_preset({"base": "quick", "cell": "periodic", "final_axial_strain": 0.01,
                                      "output_strain_increment": 0.001}, cfg)
    rundir = tmp_path_factory.mktemp("lattice")
    spec = _lattice_spec()
    write_data_file(rundir / "specimen.data", spec, float(cfg["contact"]["density_kg_m3"]), pad=0.0, oversize=0.0)
    variables, _, _ = triaxial_run.deck_variables(params, SIGMA3, preset, spec, cfg)
    liggghts.run(settings.deck_of(preset), rundir, variables, binary=ENGINE, echo=False)
    curve, raw, state = triaxial_run.postprocess(rundir, preset)
    return params, curve, raw, state


def _lattice_stress(e_star, la, lb, lc, na, nb, nc):
    """Contact stress along a (Pa) of the lattice with box lengths la, lb, lc."""
    kn = contact.kn_pair(D / 2, D / 2, e_star)
    return kn * (D - la / na) / ((lb / nb) * (lc / nc))


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_lattice_consolidates_to_the_analytic_spacing(lattice_run):
    """At sigma3 the spacing is d - delta with kn delta = sigma3 a^2: delta within 2 % (the servo's
    1 % tolerance, averaged over a chunk, plus the lattice's residual vibration)."""
    params, _, _, state = lattice_run
    e_star = params["effective_modulus_Pa"]
    kn = contact.kn_pair(D / 2, D / 2, e_star)
    # kn delta = sigma (d - delta)^2, solved for delta (the small root)
    s = SIGMA3 * 1e3
    delta = ((2 * s * D + kn) - np.sqrt((2 * s * D + kn) ** 2 - 4 * s * s * D * D)) / (2 * s)
    for length, n in ((state["consolidated_Lx_m"], NX), (state["consolidated_Ly_m"], NX),
                      (state["consolidated_Lz_m"], NZ)):
        assert abs((D - length / n) / delta - 1) < 0.02, (length / n, D - delta)
    assert abs(state["consolidated_sigma_lateral_kPa"] / SIGMA3 - 1) < 0.02
    assert abs(state["consolidated_sigma_axial_kPa"] / SIGMA3 - 1) < 0.02


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_lattice_stresses_are_the_contact_forces_over_the_cell_faces(lattice_run):
    """Every output row of the axial loading: the deck's axial stress against the lattice's
    from the box lengths, within 2 % of the axial stress (0.1 % strain per row); the
    lateral stress held at sigma3 within 2 %, and the lattice's own lateral stress agrees."""
    params, curve, raw, _ = lattice_run
    e_star = params["effective_modulus_Pa"]
    s_ax = 0.5 * (raw["szlo"] + raw["szhi"])
    expect_ax = _lattice_stress(e_star, raw["Lz"], raw["Lx"], raw["Ly"], NZ, NX, NX)
    np.testing.assert_allclose(s_ax, expect_ax, rtol=0.02)
    expect_lat = _lattice_stress(e_star, raw["Lx"], raw["Ly"], raw["Lz"], NX, NX, NZ)
    np.testing.assert_allclose(0.5 * (raw["sxlo"] + raw["sxhi"]), expect_lat, rtol=0.02)
    np.testing.assert_allclose(curve["sigma3_kPa"], SIGMA3, rtol=0.02)
    # the lattice is loaded along its chains: at 1 % strain the axial stress is 16 x sigma3,
    # so the check above is not met by a lattice that stays at its consolidated state
    assert curve["deviator_kPa"].iloc[-1] > 10 * SIGMA3
    # no volume change but the axial one: the lateral spacing stays (Poisson ratio 0)
    np.testing.assert_allclose(curve["volumetric_strain"], curve["axial_strain"], atol=2e-4)


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built")
def test_periodic_random_packing_holds_sigma3(tmp_path):
    """A 400-grain random packing in the periodic cell: simulate() runs it from the preset
    (cached under its own key), the lateral stress within 2 % on every row, the deck recorded."""
    curve, meta = triaxial.simulate({"void_ratio": 0.70}, SIGMA3, preset={"base": "quick", "cell": "periodic"},
                                    seed=1, cache_root=tmp_path, return_meta=True)
    assert meta["cell"] == "periodic" and meta["deck"].endswith("in.triaxial_periodic.liggghts")
    dev = np.abs(curve["sigma3_kPa"] / SIGMA3 - 1.0)
    assert dev.max() < 0.02
    assert curve["deviator_kPa"].max() > 0.5 * SIGMA3
    # its void ratio is the box's: exactly the target before consolidation, a little less after
    assert 0.60 < meta["void_ratio_consolidated"] <= 0.70 + 1e-6
    walled_key = json.dumps(settings.resolve_preset({"base": "quick"}), sort_keys=True)
    assert '"cell": "walled"' in walled_key   # the default stays the walled cell
    raw = pd.read_csv(f"{meta['run_dir']}/shear_raw.csv")
    assert np.all(raw["sxlo"] == raw["sxhi"])   # one stress per axis, written for both faces

"""The radial mesh mover (fix move/mesh ... radial, custom_models/), by real runs of the built engine:
the cylinder grows at the rate, stacks with a linear move, and carries a resting particle at the rate.
The harness: tests/engine_deck.py."""
from __future__ import annotations

import re

import numpy as np
import pytest

from engine_deck import ENGINE, cylinder_stl, read_stl_nodes, run_deck

pytestmark = [
    pytest.mark.engine,
    pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)"),
]


MOVER = """\
fix             shell all mesh/surface/stress file cyl.stl type 2
fix             walls all wall/gran model pfc/linear tangential history rolling_friction epsd2 mesh n_meshes 1 meshes shell {wall_opts}
fix             open all move/mesh mesh shell radial origin 0 0 0 axis 0 0 1 rate {vr}
{lift}
{particle}
dump            m all mesh/stl {steps} shell_*.stl shell
run             {steps}
"""


@pytest.mark.parametrize("ranks,procs", [(1, "1 1 1"), (2, "2 1 1")])
def test_radial_mover_grows_cylinder_radius(tmp_path, ranks, procs):
    r0, vr, dt, steps = 0.01, 0.01, 1e-6, 2000
    cylinder_stl(tmp_path / "cyl.stl", r0, -0.02, 0.02)
    run_deck(tmp_path, MOVER, vr=vr, steps=steps, dt=dt, lift="", particle="", wall_opts="", ranks=ranks, procs=procs)
    nodes = read_stl_nodes(tmp_path / f"shell_{steps}.stl")
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    assert np.abs(r - (r0 + vr * steps * dt)).max() < 1e-9
    # z unchanged
    assert set(np.round(nodes[:, 2], 12)) <= set(np.round(np.linspace(-0.02, 0.02, 7), 12))


def test_radial_mover_stacks_with_linear(tmp_path):
    r0, vr, vz, dt, steps = 0.01, 0.01, 0.02, 1e-6, 2000
    cylinder_stl(tmp_path / "cyl.stl", r0, -0.02, 0.02)
    lift = f"fix             lift all move/mesh mesh shell linear 0 0 {vz}"
    run_deck(tmp_path, MOVER, vr=vr, steps=steps, dt=dt, lift=lift, particle="", wall_opts="")
    nodes = read_stl_nodes(tmp_path / f"shell_{steps}.stl")
    r = np.hypot(nodes[:, 0], nodes[:, 1])
    assert np.abs(r - (r0 + vr * steps * dt)).max() < 1e-9
    assert nodes[:, 2].min() == pytest.approx(-0.02 + vz * steps * dt, abs=1e-9)
    assert nodes[:, 2].max() == pytest.approx(0.02 + vz * steps * dt, abs=1e-9)


def test_radial_mover_pushes_resting_particle_at_the_rate(tmp_path):
    """A particle resting against the outside of the opening cylinder moves out at vr.

    The contact must see the wall's node velocities: compute wall/gran/local
    reports the wall velocity at the contact point, which must be vr e_r. With
    critical damping of the contact (beta_n = 1, limitForce on) the particle
    does not bounce off elastically (which would send it off at 2 vr): it is
    carried off at about the wall's speed (the clipped dashpot lets go while the
    relative velocity is still slightly positive: measured 1.08 vr), so its travel
    is the wall's within 10 %, where a wall that did not move would give 0 and
    an undamped (elastic) contact 2 vr.
    """
    r0, vr, dt, steps, rp = 0.01, 0.01, 1e-6, 20000, 0.002
    cylinder_stl(tmp_path / "cyl.stl", r0, -0.02, 0.02)
    x0 = r0 + rp * (1 + 1e-6)  # just not touching: an initial overlap would launch it
    particle = f"""
create_atoms    1 single {x0!r} 0 0 units box
set             atom 1 diameter {2 * rp!r} density 2650
velocity        all set 0 0 0 units box
fix             integr all nve/sphere
compute         cw all wall/gran/local vel
dump            w all local 10 wall_*.dump c_cw[1] c_cw[2] c_cw[3]
dump_modify     w format "%.15g %.15g %.15g"
variable        px equal x[1]
variable        pvx equal vx[1]
thermo_style    custom step v_px v_pvx
thermo_modify   format float %.15g
thermo          {steps}
"""
    props = ("fix m5 all property/global normalDampingRatio peratomtypepair 2 1 1 1 1\n"
             "fix m6 all property/global shearDampingRatio peratomtypepair 2 0 0 0 0")
    opts = "criticalDamping on limitForce on"
    out = run_deck(tmp_path, MOVER, vr=vr, steps=steps, dt=dt, lift="", particle=particle,
                   extra_props=props, model_opts=opts, wall_opts=opts)
    px, pvx = map(float, re.findall(rf"^\s*{steps}\s+(\S+)\s+(\S+)\s*$", out, re.M)[-1])
    travel = vr * steps * dt
    assert px - x0 == pytest.approx(travel, rel=0.10)
    # the wall velocity the contact model sees, wherever there was a contact
    seen = []
    for p in tmp_path.glob("wall_*.dump"):
        lines = p.read_text().split("ITEM: ENTRIES")[-1].strip().splitlines()[1:]
        seen += [list(map(float, l.split())) for l in lines if l.strip()]
    seen = np.array(seen)
    assert len(seen) >= 2
    assert np.allclose(seen, [vr, 0.0, 0.0], atol=1e-12)

"""Physics tests of the project's LIGGGHTS additions (issue 2), by real runs of a few particles.

Each test writes a tiny deck, runs the built engine (results/engine/liggghts) and
compares what LIGGGHTS reports with the analytic result of the PFC linear law (the
harness: tests/engine_deck.py; the radial mesh mover: tests/test_engine_mover.py):

    kn = pi rbar^2 E* / L   (particle-particle rbar = min(R1,R2), L = R1+R2;
                              particle-wall rbar = L = R1)
    ks = kn / kratio,   kr = ks Rbar^2,   Rbar = R1 R2/(R1+R2) (wall: R1)
    |Ft| <= mu kn delta (0 while the net normal force is tensile),
    |Mr| <= mu_r Rbar kn delta   (the linear force: a dashpot does not raise the caps)

Tolerances: the contact forces are evaluated in double precision from the
same formula, so 1e-6 relative leaves room only for the dump's printed digits
(LIGGGHTS writes %g-style numbers with 6 significant digits unless told
otherwise: we set `dump_modify format` to %.15g where it matters).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from engine_deck import ENGINE, KRATIO, MU, MU_R, RHO, cylinder_stl, kn_pair, kn_wall, read_local, run_deck

pytestmark = [
    pytest.mark.engine,
    pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)"),
]


TWO_SPHERES = """\
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d1} density 2650
set             atom 2 diameter {d2} density 2650
compute         pf all pair/gran/local id force
dump            d all local 1 pair.dump c_pf[1] c_pf[2] c_pf[3] c_pf[4] c_pf[5] c_pf[6]
dump_modify     d format "%d %d %d %.15g %.15g %.15g"
run             0
"""


@pytest.mark.parametrize("r1,r2", [(0.002, 0.002), (0.002, 0.0035), (0.003, 0.0011)])
def test_normal_force_two_spheres(tmp_path, r1, r2):
    overlap = 0.02 * min(r1, r2)
    x2 = r1 + r2 - overlap
    run_deck(tmp_path, TWO_SPHERES, x2=repr(x2), d1=repr(2 * r1), d2=repr(2 * r2))
    data = read_local(tmp_path / "pair.dump")
    fx = abs(data[0, 3])
    expected = kn_pair(r1, r2) * overlap
    assert fx == pytest.approx(expected, rel=1e-6)
    # the normal force acts along the line of centres only
    assert abs(data[0, 4]) < 1e-9 * fx and abs(data[0, 5]) < 1e-9 * fx


def plane_stl(path: Path, z: float = 0.0, half: float = 0.04) -> None:
    a, b = -half, half
    tris = [((a, a, z), (b, a, z), (b, b, z)), ((a, a, z), (b, b, z), (a, b, z))]
    with open(path, "w") as f:
        f.write("solid plane\n")
        for t in tris:
            f.write("facet normal 0 0 1\nouter loop\n")
            for v in t:
                f.write("vertex %.10g %.10g %.10g\n" % v)
            f.write("endloop\nendfacet\n")
        f.write("endsolid plane\n")


WALL_SPHERE = """\
fix             plate all mesh/surface/stress file plate.stl type 2
fix             walls all wall/gran model pfc/linear tangential history rolling_friction epsd2 mesh n_meshes 1 meshes plate
create_atoms    1 single 0 0 {z} units box
set             atom 1 diameter {d} density 2650
variable        fz equal f_plate[3]
thermo_style    custom step v_fz
thermo_modify   format float %.15g
thermo          1
# no integrator: the sphere stays put; the mesh force is summed during a step
run             1
"""


@pytest.mark.parametrize("r1", [0.002, 0.0045])
def test_wall_contact_uses_wall_form(tmp_path, r1):
    plane_stl(tmp_path / "plate.stl")
    overlap = 0.01 * r1
    out = run_deck(tmp_path, WALL_SPHERE, z=repr(r1 - overlap), d=repr(2 * r1))
    fz = float(re.findall(r"^\s*1\s+(\S+)\s*$", out, re.M)[-1])
    expected = kn_wall(r1) * overlap
    # force on the mesh is minus the force on the particle: downward
    assert -fz == pytest.approx(expected, rel=1e-6)
    # and it is not the particle-particle form with R2 = R1 (which is 2x smaller)
    assert abs(-fz - kn_pair(r1, r1) * overlap) > 0.4 * expected


SLIDING = """\
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d} density 2650
set             atom 2 diameter {d} density 2650
velocity        all set 0 0 0 units box
set             atom 2 vx 0 vy {vt} vz 0
# no integrator: positions stay, so the overlap (Fn) is fixed while the
# tangential spring integrates the relative velocity
compute         pf all pair/gran/local id force_normal force_tangential
dump            d all local 10 pair_*.dump c_pf[4] c_pf[5] c_pf[6] c_pf[7] c_pf[8] c_pf[9]
dump_modify     d format "%.15g %.15g %.15g %.15g %.15g %.15g"
run             {steps}
"""


def test_tangential_force_grows_with_ks_and_saturates(tmp_path):
    r, vt, dt = 0.002, 0.01, 1e-7
    overlap = 0.01 * r
    kn = kn_pair(r, r)
    fn = kn * overlap
    ks = kn / KRATIO
    t_slip = MU * fn / (ks * vt)
    steps = int(2.0 * t_slip / dt) // 10 * 10
    run_deck(tmp_path, SLIDING, x2=repr(2 * r - overlap), d=repr(2 * r), vt=vt, steps=steps, dt=dt)
    frames = sorted(tmp_path.glob("pair_*.dump"), key=lambda p: int(re.findall(r"\d+", p.name)[0]))
    t, ft, fnorm = [], [], []
    for p in frames:
        step = int(re.findall(r"\d+", p.name)[0])
        d = read_local(p)
        t.append(step * dt)
        fnorm.append(np.linalg.norm(d[0, 0:3]))
        ft.append(np.linalg.norm(d[0, 3:6]))
    t, ft, fnorm = map(np.array, (t, ft, fnorm))
    assert np.allclose(fnorm, fn, rtol=1e-6)
    early = (t > 0) & (t < 0.8 * t_slip)
    # elastic part: Ft = ks * vt * t
    assert np.allclose(ft[early], ks * vt * t[early], rtol=1e-3)
    late = t > 1.2 * t_slip
    assert late.sum() >= 3
    assert np.allclose(ft[late], MU * fn, rtol=1e-6)


ROLLING = """\
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d1} density 2650
set             atom 2 diameter {d2} density 2650
velocity        all set 0 0 0 units box
# counter-rotation without slip at the contact point: w1 R1 = -w2 R2, so the
# tangential spring stays at zero and the relative rotation is w1 - w2
set             atom 1 omegaz {w1}
set             atom 2 omegaz {w2}
dump            d all custom 10 atoms_*.dump id tqx tqy tqz fx fy fz
dump_modify     d format "%d %.15g %.15g %.15g %.15g %.15g %.15g"
run             {steps}
"""


@pytest.mark.parametrize("rolling", ["rrlinear", "epsd2"])
@pytest.mark.parametrize("r1,r2", [(0.002, 0.002), (0.002, 0.003)])
def test_rolling_moment_grows_with_kr_and_saturates(tmp_path, r1, r2, rolling):
    """rrlinear (and stock epsd2) with pfc/linear: kr = ks Rbar^2, |M| <= mu_r Rbar |Fn|."""
    dt, w1 = 1e-7, 2.0
    overlap = 0.01 * min(r1, r2)
    # LIGGGHTS takes the contact point at R - overlap/2 from each centre
    w2 = -w1 * (r1 - overlap / 2) / (r2 - overlap / 2)
    kn = kn_pair(r1, r2)
    fn = kn * overlap
    ks = kn / KRATIO
    rbar = r1 * r2 / (r1 + r2)
    kr = ks * rbar ** 2
    m_max = MU_R * rbar * fn
    t_cap = m_max / (kr * (w1 - w2))
    steps = int(2.0 * t_cap / dt) // 10 * 10
    run_deck(tmp_path, ROLLING, x2=repr(r1 + r2 - overlap), d1=repr(2 * r1), d2=repr(2 * r2),
             w1=w1, w2=w2, steps=steps, dt=dt, rolling=rolling)
    frames = sorted(tmp_path.glob("atoms_*.dump"), key=lambda p: int(re.findall(r"\d+", p.name)[0]))
    t, m = [], []
    for p in frames:
        d = read_local(p)
        d = d[np.argsort(d[:, 0])]
        t.append(int(re.findall(r"\d+", p.name)[0]) * dt)
        m.append(d[0, 3])  # tqz of particle 1
        # no tangential force: no slip at the contact point
        assert abs(d[0, 5]) < 1e-6 * fn
    t, m = np.array(t), np.abs(np.array(m))
    early = (t > 0) & (t < 0.8 * t_cap)
    assert np.allclose(m[early], kr * (w1 - w2) * t[early], rtol=1e-3)
    late = t > 1.2 * t_cap
    assert late.sum() >= 3
    assert np.allclose(m[late], m_max, rtol=1e-6)


ORBIT = """\
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d} density 2650
set             atom 2 diameter {d} density 2650
velocity        all set 0 0 0 units box
# phase 1: build a rolling moment about z (counter-rotation, no slip)
set             atom 1 omegaz {w}
set             atom 2 omegaz -{w}
dump            d all custom {steps} atoms_*.dump id x y z tqx tqy tqz
dump_modify     d format "%d %.15g %.15g %.15g %.15g %.15g %.15g"
run             {steps}
# phase 2: tilt the contact normal by 45 degrees towards the stored moment's
# axis (z), with no relative rotation, then hold: a PFC moment stays in the new
# contact plane; a stored moment that is never turned gets a component along
# the normal, i.e. a twisting moment
set             atom 1 omegaz 0
set             atom 2 omegaz 0
set             atom 2 x {xt} y 0 z {xt}
undump          d
dump            d2 all custom 1 phase2_*.dump id x y z tqx tqy tqz
dump_modify     d2 format "%d %.15g %.15g %.15g %.15g %.15g %.15g"
run             2
"""


@pytest.mark.parametrize("rolling,twist_expected", [("rrlinear", False), ("epsd2", True)])
def test_rolling_moment_stays_in_the_contact_plane(tmp_path, rolling, twist_expected):
    """Why rrlinear exists: epsd2 keeps the stored moment in the old frame, so a
    turned contact gets a twisting moment along its normal (energy from nowhere)."""
    r, w, dt = 0.002, 2.0, 1e-7
    overlap = 0.01 * r
    fn = kn_pair(r, r) * overlap
    m_max = MU_R * (r / 2) * fn
    steps = 200
    xt = (2 * r - overlap) / math.sqrt(2)
    run_deck(tmp_path, ORBIT, x2=repr(2 * r - overlap), xt=repr(xt), d=repr(2 * r), w=w, steps=steps, dt=dt,
             rolling=rolling)
    last = sorted(tmp_path.glob("phase2_*.dump"), key=lambda p: int(re.findall(r"\d+", p.name)[-1]))[-1]
    d = read_local(last)
    d = d[np.argsort(d[:, 0])]
    normal = np.array([1.0, 0.0, 1.0]) / math.sqrt(2)  # the tilted contact normal
    torque = d[0, 4:7]
    twist = abs(torque @ normal)
    assert np.linalg.norm(torque) > 1e-3 * m_max  # a moment is there
    if twist_expected:
        assert twist > 0.5 * np.linalg.norm(torque)  # 1/sqrt(2) of it
    else:
        assert twist < 1e-9 * m_max


DAMPED_FALL = """\
create_atoms    1 single 0 0 0 units box
set             atom 1 diameter 0.004 density 2650
velocity        all set 0 0 -0.01 units box
fix             integr all nve/sphere
fix             grav all gravity 9.81 vector 0 0 -1
fix             damp all damping/local {alpha}
variable        vz equal vz[1]
thermo_style    custom step v_vz
thermo_modify   format float %.15g
thermo          {steps}
run             {steps}
"""


@pytest.mark.parametrize("alpha", [0.0, 0.3, 0.7])
def test_local_damping_free_particle(tmp_path, alpha):
    dt, steps = 1e-5, 1000
    out = run_deck(tmp_path, DAMPED_FALL, alpha=alpha, steps=steps, dt=dt)
    vz = float(re.findall(rf"^\s*{steps}\s+(\S+)\s*$", out, re.M)[-1])
    expected = -0.01 - (1 - alpha) * 9.81 * steps * dt
    assert vz == pytest.approx(expected, rel=1e-9)


def test_local_damping_opposes_motion_against_force(tmp_path):
    """Moving against the force the damping adds to the force (PFC: -alpha|F|sign(v))."""
    body = DAMPED_FALL.replace("velocity        all set 0 0 -0.01", "velocity        all set 0 0 1.0")
    dt, steps, alpha = 1e-5, 1000, 0.5
    out = run_deck(tmp_path, body, alpha=alpha, steps=steps, dt=dt)
    vz = float(re.findall(rf"^\s*{steps}\s+(\S+)\s*$", out, re.M)[-1])
    assert vz == pytest.approx(1.0 - (1 + alpha) * 9.81 * steps * dt, rel=1e-9)


BAD = [
    ("fix damp all damping/local 1.5", "alpha must be in [0, 1)"),
    ("fix damp all damping/local 0.5 torque maybe", "torque must be yes or no"),
    ("fix damp all damping/local 0.5 speed 3", "unknown keyword 'speed'"),
    ("fix open all move/mesh mesh shell radial origin 0 0 0 axis 0 0 0 rate 0.01", "axis must be a non-zero vector"),
    ("fix open all move/mesh mesh shell radial origin 0 0 0 direction 0 0 1 rate 0.01", "expected keyword 'axis'"),
    ("fix open all move/mesh mesh shell radial origin 0 0 0 axis 0 0 1 rate v_nothere", "variable for 'rate' does not exist"),
    ("fix open all move/mesh mesh shell radial origin 0 0 0 axis 0 0 1", "expected 'radial origin x y z axis ax ay az rate vr'"),
]


@pytest.mark.parametrize("line,message", BAD)
def test_bad_keywords_stop_with_a_message(tmp_path, line, message):
    cylinder_stl(tmp_path / "cyl.stl", 0.01, -0.02, 0.02)
    body = ("fix shell all mesh/surface file cyl.stl type 2\n"
            "fix walls all wall/gran model pfc/linear tangential history mesh n_meshes 1 meshes shell\n"
            f"{line}\nrun 1\n")
    out = run_deck(tmp_path, body, expect_fail=True)
    assert message in out


@pytest.mark.parametrize("prop,value,name", [
    ("m1", "0", "effectiveModulus"),
    ("m2", "-1", "stiffnessRatio"),
])
def test_bad_contact_properties_stop_with_a_message(tmp_path, prop, value, name):
    body = TWO_SPHERES.replace("run             0", "") + (
        f"fix {prop} all property/global {name} peratomtypepair 2 {value} {value} {value} {value}\nrun 0\n")
    out = run_deck(tmp_path, body, x2="0.0039", d1="0.004", d2="0.004", expect_fail=True)
    assert f"{name} requires values between" in out


# --- issue 13: the contact law exactly PFC's --------------------------------

WALL_ROLLING = """\
# no friction with the wall: the particle's torque is the rolling moment alone
fix m3 all property/global coefficientFriction peratomtypepair 2 0 0 0 0
{wall}
create_atoms    1 single 0 0 {z} units box
set             atom 1 diameter {d} density 2650
velocity        all set 0 0 0 units box
set             atom 1 omegax {w}
dump            d all custom 100 atoms_*.dump id tqx tqy tqz
dump_modify     d format "%d %.15g %.15g %.15g"
run             300
"""

WALLS = {
    "mesh": ("fix plate all mesh/surface file plate.stl type 2\n"
             "fix walls all wall/gran model pfc/linear tangential history rolling_friction rrlinear "
             "mesh n_meshes 1 meshes plate"),
    "primitive": ("fix walls all wall/gran model pfc/linear tangential history rolling_friction rrlinear "
                  "primitive type 2 zplane 0.0"),
}


@pytest.mark.parametrize("wall", sorted(WALLS))
def test_wall_rolling_slope_is_ks_r2(tmp_path, wall):
    """On a wall rrlinear turns the stored moment at kr = ks R^2 per radian of the particle's own spin.

    LIGGGHTS' lever-scaled rate sidata.wr = (R - delta/2)/(R - delta) omega made it
    2.6 % too stiff at delta/R = 0.05 (issue 13, defect 1)."""
    r, w, dt = 0.002, 2.0, 1e-7
    overlap = 0.05 * r
    plane_stl(tmp_path / "plate.stl")
    run_deck(tmp_path, WALL_ROLLING, wall=WALLS[wall], z=repr(r - overlap), d=repr(2 * r), w=w, dt=dt)
    m = {}
    for step in (100, 300):
        d = read_local(tmp_path / f"atoms_{step}.dump")
        m[step] = np.linalg.norm(d[0, 1:4])
    slope = (m[300] - m[100]) / (200 * dt * w)
    ks = kn_wall(r) / KRATIO
    assert slope == pytest.approx(ks * r ** 2, rel=1e-9)


DASHPOT_SLIDING = """\
fix m5 all property/global normalDampingRatio peratomtypepair 2 0.5 0.5 0.5 0.5
fix m6 all property/global shearDampingRatio peratomtypepair 2 0.5 0.5 0.5 0.5
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d} density 2650
set             atom 2 diameter {d} density 2650
velocity        all set 0 0 0 units box
# no integrator: the overlap stays, the normal velocity drives the dashpot and
# the tangential one makes the contact slide within a few tens of steps
set             atom 2 vx {vn} vy 10 vz 0
# the forces the step applied (a compute's re-evaluation at output time, without
# the shear increment, would see |Fs| = cap exactly and add the shear dashpot)
dump            d all custom 200 atoms_*.dump id fx fy fz
dump_modify     d format "%d %.15g %.15g %.15g"
run             200
"""


def dashpot_sliding(tmp_path, vn):
    """Two 2 mm spheres at delta/R = 0.01, sliding, the normal dashpot on (beta_n = 0.5).
    Returns (net normal force along +x on particle 2, |Ft|, kn delta, gamma_n |vn|)."""
    r = 0.002
    overlap = 0.01 * r
    run_deck(tmp_path, DASHPOT_SLIDING, x2=repr(2 * r - overlap), d=repr(2 * r), vn=vn,
             model_opts="criticalDamping on")
    d = read_local(tmp_path / "atoms_200.dump")
    d = d[np.argsort(d[:, 0])]
    kn = kn_pair(r, r)
    meff = RHO * 4.0 / 3.0 * math.pi * r ** 3 / 2
    gamma_n = 2 * 0.5 * math.sqrt(meff * kn)
    # particle 2 sits at +x: fx > 0 is compression, fy is the tangential force
    return d[1, 1], np.linalg.norm(d[1, 2:4]), kn * overlap, gamma_n * abs(vn)


def test_coulomb_cap_is_the_linear_force_with_the_dashpot_on(tmp_path):
    """Approaching, the dashpot adds compression; the cap stays mu kn delta (PFC), not mu (kn delta + gamma_n |vn|)."""
    fn, ft, fn_linear, f_dashpot = dashpot_sliding(tmp_path, vn=-0.5)
    assert fn == pytest.approx(fn_linear + f_dashpot, rel=1e-9)  # the dashpot is on and pushes
    assert f_dashpot > 0.1 * fn_linear
    assert ft == pytest.approx(MU * fn_linear, rel=1e-9)


def test_tensile_net_normal_force_gives_no_friction(tmp_path):
    """Separating fast, the dashpot pulls more than the spring pushes: no friction (not mu |Fn|)."""
    fn, ft, fn_linear, f_dashpot = dashpot_sliding(tmp_path, vn=5.0)
    assert fn == pytest.approx(fn_linear - f_dashpot, rel=1e-9)
    assert fn < 0  # net tensile
    assert ft == 0.0


SPIN = """\
create_atoms    1 single 0 0 0 units box
create_atoms    1 single {x2} 0 0 units box
set             atom 1 diameter {d} density 2650
set             atom 2 diameter {d} density 2650
velocity        all set 0 0 0 units box
# phase 1: store a shear displacement (along y) or a rolling moment (about z)
{phase1}
compute         pf all pair/gran/local id force_tangential
dump            d all custom {n1} atoms_*.dump id tqx tqy tqz
dump_modify     d format "%d %.15g %.15g %.15g"
dump            p all local {n1} pair_*.dump c_pf[4] c_pf[5] c_pf[6]
dump_modify     p format "%.15g %.15g %.15g"
run             {n1}
# phase 2: the pair spins rigidly about its normal (x): no relative motion at
# the contact, so in PFC3D the stored quantities turn with the pair
velocity        all set 0 0 0 units box
set             atom 1 omegax {w} omegaz 0
set             atom 2 omegax {w} omegaz 0
run             {n2}
"""


@pytest.mark.parametrize("stored", ["shear", "moment"])
@pytest.mark.parametrize("spin_rotation", [True, False])
def test_stored_shear_and_moment_turn_with_the_pair_spin(tmp_path, stored, spin_rotation):
    r, dt, w, n1, n2 = 0.002, 1e-7, 1000.0, 100, 5000
    overlap = 0.01 * r
    phase1 = {"shear": "set             atom 2 vy 0.01",
              "moment": "set             atom 1 omegaz 2.0\nset             atom 2 omegaz -2.0"}[stored]
    run_deck(tmp_path, SPIN, x2=repr(2 * r - overlap), d=repr(2 * r), w=w, n1=n1, n2=n2, phase1=phase1, dt=dt,
             model_opts="" if spin_rotation else "spinRotation off")

    def vector(step):
        if stored == "shear":
            return read_local(tmp_path / f"pair_{step}.dump")[0]
        d = read_local(tmp_path / f"atoms_{step}.dump")
        return d[np.argsort(d[:, 0])][0, 1:4]  # particle 1: its torque is the rolling moment

    before, after = vector(n1), vector(n1 + n2)
    assert abs(before[0]) < 1e-9 * np.linalg.norm(before) and np.linalg.norm(before) > 0
    assert np.linalg.norm(after) == pytest.approx(np.linalg.norm(before), rel=1e-9)  # turned, not scaled
    turned = (math.atan2(after[2], after[1]) - math.atan2(before[2], before[1]) + math.pi) % (2 * math.pi) - math.pi
    expected = w * n2 * dt if spin_rotation else 0.0
    assert abs(turned - expected) < 2 * w * dt


def test_rrlinear_spin_rotation_needs_tangential_history(tmp_path):
    """The shear displacement rrlinear turns is tangential history's: without it, a clear stop."""
    body = ("pair_style gran model pfc/linear tangential no_history rolling_friction rrlinear\n"
            "pair_coeff * *\ncreate_atoms 1 single 0 0 0 units box\n"
            "set atom 1 diameter 0.004 density 2650\nrun 0\n")
    out = run_deck(tmp_path, body, expect_fail=True)
    assert "rrlinear with spinRotation on requires 'tangential history'" in out

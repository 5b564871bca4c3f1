"""Energy drift of the timestep rule (issue 11 lever 1, issue 13 defect 3) on a small settled bed.

The rule (burrow.contact.timestep): dt = timestep_fraction x sqrt(m_min / k),
k = max(kn, ks) of the smallest grain's wall contact (kn = pi r_min E*).

A bed of a few hundred grains of the paper's grading (Ottawa F65 x 25, fines
truncated) is settled under gravity in a box with local damping, then made
conservative (no friction, no rolling resistance, no damping: pfc/linear is then
a set of linear springs), agitated with random velocities and run with velocity
Verlet for the same simulated time at every timestep tried (the same bed for
each: settled once at the rule's timestep, deterministically). The total energy

    E = kinetic + rotational + m g z + sum over contacts of kn delta^2 / 2

must stay put; its drift over the run, relative to the agitation energy, is what
the timestep costs. Printed for the rule at the configured fraction, for the old
rule (kn of the largest grain's wall contact paired with m_min, about
sqrt(r_max/r_min) shorter) and for larger fractions.

    python benchmarks/bench_timestep_drift.py [--particles 400] [--steps 20000]
"""
from __future__ import annotations

import argparse
import math
import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import burrow  # noqa: F401  (sets the isolated MPI singleton)
from burrow import REPO, contact
from burrow import config as burrow_config
from burrow import psd as burrow_psd

ENGINE = REPO / "results" / "engine" / "liggghts"

DECK = """\
atom_style      granular
atom_modify     map array
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          box block {lo} {hi} {lo} {hi} 0 {top} units box
create_box      2 box
neighbor        {skin} bin
neigh_modify    delay 0
fix m1 all property/global effectiveModulus peratomtypepair 2 {E} {E} {E} {E}
fix m2 all property/global stiffnessRatio peratomtypepair 2 {kratio} {kratio} {kratio} {kratio}
fix m3 all property/global coefficientFriction peratomtypepair 2 {mu} {mu} {mu} {mu}
pair_style      gran model pfc/linear tangential history
pair_coeff      * *
timestep        {settle_dt}
fix wz  all wall/gran model pfc/linear tangential history primitive type 2 zplane 0.0
fix wx0 all wall/gran model pfc/linear tangential history primitive type 2 xplane {lo}
fix wx1 all wall/gran model pfc/linear tangential history primitive type 2 xplane {hi}
fix wy0 all wall/gran model pfc/linear tangential history primitive type 2 yplane {lo}
fix wy1 all wall/gran model pfc/linear tangential history primitive type 2 yplane {hi}
include         atoms.in
fix integr all nve/sphere
fix grav all gravity 9.81 vector 0 0 -1
fix damp all damping/local 0.7
compute         pl all pair/gran/local delta force_normal
run             {settle}
# conservative from here: no friction, no damping; agitate
unfix           damp
timestep        {dt}
fix m3 all property/global coefficientFriction peratomtypepair 2 0 0 0 0
include         agitate.in
compute         erot all erotate/sphere
variable        pe atom mass*9.81*z
compute         pe all reduce sum v_pe
thermo_style    custom step ke c_erot c_pe   # screen header: Step KinEng erot pe
thermo_modify   format float %.15g
thermo          {every}
dump            p all local {every} pair_*.dump c_pl[1] c_pl[2] c_pl[3] c_pl[4]
dump_modify     p format "%.15g %.15g %.15g %.15g"
dump            a all custom {every} atoms_*.dump id x y z radius
dump_modify     a format "%d %.15g %.15g %.15g %.15g"
run             {steps}
"""


def _frame(path: Path, item: str) -> np.ndarray:
    text = path.read_text().split(item)[-1].strip().splitlines()[1:]
    rows = [l.split() for l in text if l.strip()]
    return np.array(rows, dtype=float) if rows else np.zeros((0, 5))


def pair_spring_energy(path: Path) -> float:
    """sum of Fn delta / 2 over the frame's pair contacts (linear springs: kn delta^2 / 2)."""
    a = _frame(path, "ITEM: ENTRIES")
    # columns in LIGGGHTS' fixed order: force_normal (3), then delta
    return float(0.5 * np.sum(np.linalg.norm(a[:, 0:3], axis=1) * a[:, 3])) if len(a) else 0.0


def wall_spring_energy(path: Path, half_width: float, e_star: float) -> float:
    """kn delta^2 / 2 of the wall contacts (floor z = 0, four side planes), kn = pi r E*."""
    a = _frame(path, "ITEM: ATOMS")
    x, y, z, r = a[:, 1], a[:, 2], a[:, 3], a[:, 4]
    e = 0.0
    for gap in (z, half_width - x, x + half_width, half_width - y, y + half_width):
        delta = np.clip(r - gap, 0.0, None)
        e += float(np.sum(0.5 * contact.kn_wall(1.0, e_star) * r * delta ** 2))
    return e


def bed(n: int, seed: int):
    """Diameters of the paper's grading and simple-cubic sites in a square box."""
    rng = np.random.default_rng(seed)
    d = burrow_psd.sample_diameters(burrow_psd.scaled(25, 0.15), n, rng)
    a = 1.05 * d.max()
    side = math.ceil((n / 6) ** (1 / 3) * 1.5)  # a column of about 3 x side layers
    width = side * a
    sites = [((i + 0.5) * a - width / 2, (j + 0.5) * a - width / 2, (k + 0.5) * a)
             for k in range(10 * side) for j in range(side) for i in range(side)][:n]
    return d, np.array(sites), width, (len(sites) // side ** 2 + 2) * a


def run(dt: float, d, sites, width, top, kratio, e_star, rho, steps, settle, every, workdir: Path,
        engine: Path = ENGINE, settle_dt: float | None = None) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    lines = []
    for i, (x, p) in enumerate(zip(d, sites), start=1):
        lines.append(f"create_atoms 1 single {p[0]:.15g} {p[1]:.15g} {p[2]:.15g} units box")
        lines.append(f"set atom {i} diameter {x:.15g} density {rho:.15g}")
    (workdir / "atoms.in").write_text("\n".join(lines) + "\n")
    v = np.random.default_rng(7).normal(0.0, 0.05, (len(d), 3))  # m/s: a strong shake of a settled bed
    (workdir / "agitate.in").write_text("".join(
        f"set atom {i} vx {a:.15g} vy {b:.15g} vz {c:.15g}\n" for i, (a, b, c) in enumerate(v, start=1)))
    deck = DECK.format(lo=-width / 2, hi=width / 2, top=top, skin=0.2 * d.min(), E=e_star, kratio=kratio, mu=0.5,
                       dt=dt, settle_dt=settle_dt or dt, settle=settle, every=every, steps=steps)
    (workdir / "in.drift").write_text(deck)
    p = subprocess.run([str(engine), "-in", "in.drift", "-log", "log.drift"], cwd=workdir, capture_output=True,
                       text=True, errors="replace")
    if p.returncode != 0 or "ERROR" in p.stdout:
        raise RuntimeError(p.stdout[-3000:] + p.stderr[-2000:])
    # thermo rows of the conservative run (after its header): step ke erot pe
    rows = []
    for line in re.split(r"Step\s+KinEng\s+erot\s+pe", p.stdout)[-1].splitlines():
        t = line.split()
        if len(t) == 4 and t[0].isdigit():
            try:
                rows.append([float(x) for x in t])
            except ValueError:
                pass
    rows = np.array(rows)
    rows = rows[rows[:, 0] >= settle]  # LIGGGHTS counts steps on across the timestep change
    el = np.array([pair_spring_energy(workdir / f"pair_{int(s)}.dump")
                   + wall_spring_energy(workdir / f"atoms_{int(s)}.dump", width / 2, e_star) for s in rows[:, 0]])
    total = rows[:, 1] + rows[:, 2] + rows[:, 3] + el
    agit = rows[0, 1]
    return {"dt": dt, "drift_rel_agitation": (total[-1] - total[0]) / agit,
            "max_dev_rel_agitation": float(np.max(np.abs(total - total[0])) / agit),
            "ke0": agit}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=400)
    ap.add_argument("--steps", type=int, default=20000,
                    help="conservative steps at the rule's dt; the other timesteps run the same simulated time")
    ap.add_argument("--settle-time", type=float, default=0.25, help="settling time (s) under local damping")
    ap.add_argument("--every", type=int, default=500)
    ap.add_argument("--engine", type=Path, default=ENGINE)
    ap.add_argument("--fractions", type=float, nargs="*", default=[0.5],
                    help="larger timestep fractions to try beside the configured one")
    args = ap.parse_args()
    cfg = burrow_config.load()
    c = cfg["contact"]
    e_star, rho, frac = float(c["effective_modulus_Pa"]), float(c["density_kg_m3"]), float(c["timestep_fraction"])
    kratio = contact.kratio_of(c)
    d, sites, width, top = bed(args.particles, 1)
    r_min, r_max = 0.5 * float(d.min()), 0.5 * float(d.max())
    m_min = contact.sphere_mass(r_min, rho)
    cases = [
        (f"rule, fraction {frac:g}", contact.timestep(frac, r_min, rho, e_star, kratio)),
        (f"old rule (kn(r_max), m_min), fraction {frac:g}", frac * math.sqrt(m_min / contact.kn_wall(r_max, e_star))),
    ] + [(f"rule, fraction {f:g}", contact.timestep(f, r_min, rho, e_star, kratio)) for f in args.fractions]
    print(f"{args.particles} grains, d = {2e3 * r_min:.3g}..{2e3 * r_max:.3g} mm, kratio = {kratio:g}, "
          f"{args.settle_time:g} s of settling")
    # One settled bed for every timestep: settled at the rule's own dt (deterministic, serial),
    # then agitated and run for the same simulated time at each dt.
    dt0 = cases[0][1]
    settle = int(round(args.settle_time / dt0 / args.every)) * args.every
    sim_time = args.steps * dt0
    print(f"every timestep: the same bed, settled at dt = {dt0:.4g} s, then {1e3 * sim_time:.3g} ms conservative")
    with tempfile.TemporaryDirectory(prefix="drift-") as tmp:
        for i, (name, dt) in enumerate(cases):
            steps = max(1, int(round(sim_time / dt / args.every))) * args.every
            res = run(dt, d, sites, width, top * 3, kratio, e_star, rho, steps, settle, args.every,
                      Path(tmp) / str(i), args.engine, settle_dt=dt0)
            print(f"{name:45s} dt = {dt:.4g} s: energy drift {100 * res['drift_rel_agitation']:+.3g} % "
                  f"of the agitation energy (max deviation {100 * res['max_dev_rel_agitation']:.3g} %)")


if __name__ == "__main__":
    main()

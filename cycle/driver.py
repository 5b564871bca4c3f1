"""The full burrowing cycle with shell contraction (issue 15), for one case.

From Set 2's buried state (the burial stage's final.restart), N cycles of six
phases; each phase is one run of liggghts_inputs/in.cycle.liggghts from the
previous phase's final.restart:

    shell_opens     shell radius + shell_open_dr_m   foot held
    foot_probes     foot (and its stem) down          shell held (the anchor)
    foot_dilates    foot radius + foot_dilate_dr_m    shell held
    shell_closes    shell radius - shell_close_dr_m   foot held
    shell_pulled    shell down toward the foot        foot held (the anchor)
    foot_contracts  foot radius - foot_contract_dr_m  shell held

A held body has no mover at all, so it is exactly still. The foot carries a
stem (an open tube a smallest grain radius under the shell's bottom radius,
from the foot's top up into the shell, moving with the foot, never dilating):
it closes the gap that probing opens between the bodies, so no grain gets
between them.

Run folder results/{scale}/{case}/cycle/: phases/cNN_<phase>/ (one run each,
resumable like the study stages: restart files plus a fingerprint; a finished
phase with the same fingerprint is kept), then forces.csv (every phase's rows,
its start and its end included: a boundary time appears twice), shell_end.stl,
foot_end.stl (the engine's meshes after the last phase), final.restart and
stage_report.json (settings, phases, anchor slip, inertial numbers).
"""
from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burrow import REPO
from burrow import inertial
from burrow import liggghts
from burrow import symmetry as sym
from burrow.config import ConfigError

from cycle.forces import anchor_slip, phase_rows, raw_forces, write_forces
from study import geometry as G
from study import resume, stages

DECK = REPO / "liggghts_inputs" / "in.cycle.liggghts"
PHASES = ("shell_opens", "foot_probes", "foot_dilates", "shell_closes", "shell_pulled", "foot_contracts")
# the anchor of each phase whose slip is recorded: the held body that carries the other's push
ANCHOR = {"foot_probes": "shell", "shell_pulled": "foot"}

def amplitudes(cyc: dict) -> dict:
    """The six amplitudes with the null defaults filled in."""
    return {
        "shell_open_dr_m": float(cyc["shell_open_dr_m"]),
        "shell_close_dr_m": float(cyc["shell_open_dr_m"] if cyc["shell_close_dr_m"] is None
                                  else cyc["shell_close_dr_m"]),
        "foot_probe_dz_m": float(cyc["foot_probe_dz_m"]),
        "foot_dilate_dr_m": float(cyc["foot_dilate_dr_m"]),
        "foot_contract_dr_m": float(cyc["foot_dilate_dr_m"] if cyc["foot_contract_dr_m"] is None
                                    else cyc["foot_contract_dr_m"]),
        "shell_pull_dz_m": float(cyc["foot_probe_dz_m"] if cyc["shell_pull_dz_m"] is None
                                 else cyc["shell_pull_dz_m"]),
    }


@dataclass
class Phase:
    cycle: int               # 1-based
    name: str
    duration_s: float
    vz_shell: float = 0.0    # m/s, + up
    vz_foot: float = 0.0
    vr_shell: float = 0.0    # m/s, + out
    vr_foot: float = 0.0
    step_start: int = 0
    step_end: int = 0

    @property
    def label(self) -> str:
        return f"c{self.cycle:02d}_{self.name}"


def phases(cfg: dict) -> list[Phase]:
    """The phases of every cycle with their speeds and durations (amplitude / speed).

    A zero amplitude gives no phase (e.g. foot_dilate_dr_m 0: a foot that never dilates)."""
    cyc = cfg["cycle"]
    a = amplitudes(cyc)
    vs, vf = float(cyc["shell_rate_m_s"]), float(cyc["foot_rate_m_s"])
    one = [("shell_opens", "shell_open_dr_m", vs, dict(vr_shell=vs)),
           ("foot_probes", "foot_probe_dz_m", float(cyc["foot_speed_m_s"]), dict(vz_foot=-float(cyc["foot_speed_m_s"]))),
           ("foot_dilates", "foot_dilate_dr_m", vf, dict(vr_foot=vf)),
           ("shell_closes", "shell_close_dr_m", vs, dict(vr_shell=-vs)),
           ("shell_pulled", "shell_pull_dz_m", float(cyc["shell_speed_m_s"]), dict(vz_shell=-float(cyc["shell_speed_m_s"]))),
           ("foot_contracts", "foot_contract_dr_m", vf, dict(vr_foot=-vf))]
    out = []
    for k in range(1, int(cyc["cycles"]) + 1):
        for name, key, speed, motion in one:
            if a[key] > 0:
                out.append(Phase(k, name, a[key] / speed, **motion))
    return out


def check_settings(cfg: dict) -> None:
    """Checks that need only the settings (registered with burrow.config in
    cycle/checks.py): the bodies never overlap, no radius below its initial one,
    whole output intervals."""
    if "cycle" not in cfg:
        return
    cyc = cfg["cycle"]
    a = amplitudes(cyc)
    if a["shell_pull_dz_m"] > a["foot_probe_dz_m"] + 1e-12:
        raise ConfigError(
            f"invalid setting cycle.shell_pull_dz_m: {a['shell_pull_dz_m']:g} m would pull the shell into the "
            f"foot, which probed only cycle.foot_probe_dz_m = {a['foot_probe_dz_m']:g} m "
            f"(allowed: 0 <= shell_pull_dz_m <= {a['foot_probe_dz_m']:g} m, or null)")
    for body, grow, shrink in (("shell", "shell_open_dr_m", "shell_close_dr_m"),
                               ("foot", "foot_dilate_dr_m", "foot_contract_dr_m")):
        if a[shrink] > a[grow] + 1e-12:
            raise ConfigError(
                f"invalid setting cycle.{shrink}: {a[shrink]:g} m would shrink the {body} below its initial "
                f"radius (it grows by cycle.{grow} = {a[grow]:g} m per cycle) "
                f"(allowed: 0 < {shrink} <= {a[grow]:g} m, or null)")
    unit = float(cfg["output"]["force_interval_s"])
    speeds = {"shell_open_dr_m": "shell_rate_m_s", "shell_close_dr_m": "shell_rate_m_s",
              "foot_probe_dz_m": "foot_speed_m_s", "foot_dilate_dr_m": "foot_rate_m_s",
              "foot_contract_dr_m": "foot_rate_m_s", "shell_pull_dz_m": "shell_speed_m_s"}
    for key, spd in speeds.items():
        if a[key] == 0:
            continue
        t = a[key] / float(cyc[spd])
        k = round(t / unit)
        if k < 1 or abs(t / unit - k) > 1e-6 * max(1.0, k):
            raise ConfigError(
                f"invalid setting cycle.{key}: {a[key]:g} m at cycle.{spd} = {cyc[spd]:g} m/s lasts {t:g} s, "
                f"not a whole multiple of output.force_interval_s = {unit:g} s "
                f"(allowed: {key} = k x {unit * float(cyc[spd]):g} m, k = 1, 2, ...)")


# --------------------------------------------------------------------------- plan


@dataclass
class Plan:
    case: str
    rundir: Path
    base: dict                 # deck variables shared by every phase
    phases: list[Phase]
    extra: dict                # files the first phase reads
    meta: dict = field(default_factory=dict)


def stem_triangles(radius: float, z0: float, length: float, nseg: int, symmetry: str = "full") -> np.ndarray:
    """An open tube (no caps) about the z axis from z0 to z0 + length, in mesh
    coordinates (tip at 0); rings about one segment length apart; in a cut domain
    (burrow/symmetry.py) the part in the wedge (nseg / factor segments)."""
    nz = max(1, math.ceil(length / (2 * math.pi * radius / nseg)))
    k_sym = sym.factor(symmetry)
    full = k_sym == 1
    nseg_part = nseg if full else nseg // k_sym
    th = np.linspace(0, 2 * np.pi, nseg, endpoint=False) if full else np.linspace(0, sym.angle(symmetry), nseg_part + 1)
    if not full:
        th[-1] = sym.angle(symmetry)
    zs = np.linspace(z0, z0 + length, nz + 1)
    tri = []
    for k in range(nz):
        for i in range(nseg_part):
            j = (i + 1) % nseg if full else i + 1
            p = [(radius * math.cos(th[a]), radius * math.sin(th[a]), zs[b])
                 for a, b in ((i, k), (j, k), (j, k + 1), (i, k + 1))]
            tri += [(p[0], p[1], p[2]), (p[0], p[2], p[3])]
    return np.asarray(tri)


def plan(cfg: dict, case: str, *, results: str | Path | None = None, sample_dir: str | Path | None = None,
         mesh_dir: str | Path | None = None, rundir: str | Path | None = None) -> Plan:
    """Everything the cycle needs, checked against the bed and the meshes before
    anything runs (ConfigError naming the setting and the allowed range)."""
    check_settings(cfg)
    results = Path(results) if results else REPO / "results" / cfg["scale"]
    rundir = Path(rundir) if rundir else results / case / "cycle"
    # the opening stage's plan has every shared variable (contact law, chamber, dt)
    # and the burial's state as its previous.restart; the cycle runs in its own folder
    base_plan = stages.plan(cfg, "opening", case, results=results, sample_dir=sample_dir,
                            mesh_dir=mesh_dir, rundir=results / case / "opening")
    v = {k: val for k, val in base_plan.variables.items()
         if k not in ("v_open", "t_open", "n_frames", "restart_in")}
    meta = base_plan.meta
    report = json.loads((Path(sample_dir) if sample_dir else results / "sample").joinpath(
        "sample_report.json").read_text())
    dt, t_out = float(v["dt"]), float(v["t_out"])
    r_min = float(report["r_min_m"])
    cyc = cfg["cycle"]
    a = amplitudes(cyc)
    n = int(cyc["cycles"])
    w3 = float(meta["w3_m"])
    z_tip0 = float(meta["tip_z0_m"])
    profile = base_plan.shell_stl.parent / f"{case}_profile.csv"
    zp, rp = G.read_profile(profile)
    r_shell_max = float(rp.max())
    floor, chamber_r = float(v["chamber_floor"]), float(v["chamber_radius"])

    z_tip_end = z_tip0 - n * a["foot_probe_dz_m"]
    k, r_axis = G.CLEARANCE_RADII, G.axis_r_max(report)
    if z_tip_end - floor < k * r_axis:
        raise ConfigError(
            f"invalid setting cycle.foot_probe_dz_m: {n} cycles of {a['foot_probe_dz_m']:g} m take the tip to "
            f"{z_tip_end - floor:.4g} m above the chamber floor (allowed: cycles x foot_probe_dz_m <= "
            f"{max(0.0, z_tip0 - floor - k * r_axis):.4g} m, {k} largest radii near the axis above the floor)")
    reach = G.wall_reach(report, chamber_r)
    open_net = (n - 1) * (a["shell_open_dr_m"] - a["shell_close_dr_m"]) + a["shell_open_dr_m"]
    if r_shell_max + open_net > reach:
        raise ConfigError(
            f"invalid setting cycle.shell_open_dr_m: the opened shell would reach {r_shell_max + open_net:.4g} m "
            f"from the axis, within {k} largest grain radii of the chamber wall at {chamber_r:.4g} m "
            f"(allowed: net opening <= {reach - r_shell_max:.4g} m)")
    foot_net = (n - 1) * (a["foot_dilate_dr_m"] - a["foot_contract_dr_m"]) + a["foot_dilate_dr_m"]
    if 0.5 * w3 + foot_net > reach:
        raise ConfigError(
            f"invalid setting cycle.foot_dilate_dr_m: the dilated foot would reach {0.5 * w3 + foot_net:.4g} m "
            f"from the axis (allowed: net dilation <= {reach - 0.5 * w3:.4g} m)")
    # the widest gap the probing opens, which the stem must bridge inside the shell
    gap_max = n * a["foot_probe_dz_m"] - (n - 1) * a["shell_pull_dz_m"]
    foot_top = float(G.cone_length(profile))      # the foot's top (tip at 0)
    shell_len = float(zp.max()) - foot_top
    stem_len = gap_max + 0.5 * w3
    if stem_len > 0.9 * shell_len:
        raise ConfigError(
            f"invalid setting cycle.foot_probe_dz_m: the foot would end {gap_max:.4g} m below the shell, more "
            f"than the shell's length allows its stem (allowed: cycles x foot_probe_dz_m - (cycles - 1) x "
            f"shell_pull_dz_m <= {0.9 * shell_len - 0.5 * w3:.4g} m)")
    stem_r = 0.5 * w3 - r_min

    ph = phases(cfg)
    step = 0
    n_out = round(t_out / dt)
    for p in ph:
        k = round(p.duration_s / t_out)
        p.step_start, p.step_end = step, step + k * n_out
        step = p.step_end
    v.update(stem_stl="stem.stl", z_stem0=z_tip0)

    # the inertial number of each phase (burrow/inertial.py's rule; p at the deepest tip depth)
    porosity = float(report.get("porosity_core", report.get("porosity_target")))
    rho_bed = float(cfg["contact"]["density_kg_m3"])
    rho = stages.study_density(cfg)
    g = stages.physical_gravity(report)
    surface = float(meta["surface_z_m"])
    inertia = {}
    for name, speed, radial in (("shell_opens", cyc["shell_rate_m_s"], True),
                                ("foot_probes", cyc["foot_speed_m_s"], False),
                                ("foot_dilates", cyc["foot_rate_m_s"], True),
                                ("shell_closes", cyc["shell_rate_m_s"], True),
                                ("shell_pulled", cyc["shell_speed_m_s"], False),
                                ("foot_contracts", cyc["foot_rate_m_s"], True)):
        rate = (2.0 if radial else 1.0) * float(speed) / w3
        p_geo = inertial.geostatic_stress(porosity, rho_bed, surface - z_tip_end, g)
        inertia[name] = inertial.inertial_number(rate, float(report["d50_m"]), rho, p_geo)
    if cyc.get("max_inertial_number") is not None:
        limit, limit_key = float(cyc["max_inertial_number"]), "cycle.max_inertial_number"
    else:
        limit, limit_key = float(cfg["study"].get("max_inertial_number", 1e-2)), "study.max_inertial_number"
    if float(cfg["study"]["mass_scaling"]) > 1:
        for name, i in inertia.items():
            if i > limit:
                raise ConfigError(
                    f"invalid setting study.mass_scaling: {cfg['study']['mass_scaling']:g} puts the cycle's {name} "
                    f"phase at an inertial number of {i:.3g}, above {limit_key} = {limit:g} "
                    f"(allowed: slower cycle speeds, a smaller mass_scaling, or raise {limit_key})")

    extra = {"shell.stl": base_plan.shell_stl, "foot.stl": base_plan.foot_stl,
             "burial.restart": base_plan.extra_files["previous.restart"]}
    meta = dict(tip_z0_m=z_tip0, surface_z_m=surface, w3_m=w3, dt_s=dt, steps=step,
                duration_s=step * dt, stem_radius_m=stem_r, stem_length_m=stem_len, stem_z0_m=foot_top,
                amplitudes=a, cycles=n, inertial_number=inertia, max_inertial_number=limit,
                inertial_number_rule="(v/D) D50 sqrt(rho s / p) (2 v_r / D for radial phases), "
                                     "p geostatic at the deepest tip depth of the cycle",
                mass_scaling=float(cfg["study"]["mass_scaling"]), d50_m=float(report["d50_m"]),
                r_min_m=r_min, shell_radius_max_m=r_shell_max)
    return Plan(case, rundir, v, ph, extra, meta)


# --------------------------------------------------------------------------- run


def _phase_variables(pl: Plan, p: Phase, restart_in: str) -> dict:
    return dict(pl.base, restart_in=restart_in, vz_shell=p.vz_shell, vz_foot=p.vz_foot,
                vr_shell=p.vr_shell, vr_foot=p.vr_foot, step_start=p.step_start, step_end=p.step_end)


def run_phase(cfg: dict, pl: Plan, p: Phase, previous: Path, *, ranks: int = 1,
              log: Path | None = None, stop_at_s: float | None = None) -> Path | None:
    """Run (or resume, or keep) one phase; return its folder (None when stopped, tests)."""
    d = pl.rundir / "phases" / p.label
    d.mkdir(parents=True, exist_ok=True)
    files = {"previous.restart": previous, "shell.stl": pl.extra["shell.stl"],
             "foot.stl": pl.extra["foot.stl"], "stem.stl": pl.rundir / "stem.stl"}
    variables = _phase_variables(pl, p, "previous.restart")
    fp = resume.fingerprint(DECK, variables, files)
    state_file = d / "attempts.json"
    state = json.loads(state_file.read_text()) if state_file.exists() else None
    if state and state.get("fingerprint") == fp and state.get("done") and (d / "final.restart").exists():
        return d
    last = resume.latest_restart(d, "phase")
    if state and state.get("fingerprint") == fp and last is not None and last[0] < p.step_end:
        part = len(state["attempts"])
        start = last[0]
        run_vars = dict(variables, resume=1, resume_file=str(last[1].relative_to(d)), part=part)
    else:
        for f in list(d.glob("forces_raw.*.txt")) + list(d.glob("wall_contacts.*.dump")):
            f.unlink()
        for f in ["final.restart", "particles_end.dump", "shell_end.stl", "foot_end.stl",
                  *d.glob("*_end.*.stl")]:
            (d / f).unlink(missing_ok=True)
        shutil.rmtree(d / "restart", ignore_errors=True)
        state = {"fingerprint": fp, "attempts": [], "done": False}
        part, start = 0, p.step_start
        run_vars = dict(variables, resume=0, part=0)
    if stop_at_s is not None:
        run_vars["t_stop"] = float(stop_at_s)
    state["attempts"].append({"part": part, "start_step": start})
    liggghts.atomic_write_text(state_file, json.dumps(state, indent=1))
    t0 = time.time()
    liggghts.run(DECK, d, run_vars, binary=cfg["engine"]["binary"], ranks=ranks, screen_log=log,
                 echo=False, extra_files=files)
    state["attempts"][-1]["wall_s"] = time.time() - t0
    if stop_at_s is None:
        for body in ("shell", "foot"):
            (d / f"{body}_end.{p.step_end}.stl").replace(d / f"{body}_end.stl")
        state["done"] = True
        for f in (d / "restart").glob("*.restart"):
            f.unlink()
    liggghts.atomic_write_text(state_file, json.dumps(state, indent=1))
    return None if stop_at_s is not None else d


def run(cfg: dict, case: str, *, ranks: int = 1, log: str | Path | None = None,
        stop_after: int | None = None, **plan_kw) -> Path | None:
    """Run (or resume) the whole cycle of one case; return forces.csv.

    stop_after (tests): stop after that many phases, as an interruption would."""
    pl = plan(cfg, case, **plan_kw)
    pl.rundir.mkdir(parents=True, exist_ok=True)
    for name, src in pl.extra.items():
        if not Path(src).exists():
            raise FileNotFoundError(f"{src} is missing (input of the cycle stage: run the burial first)")
    stem = stem_triangles(pl.meta["stem_radius_m"], pl.meta["stem_z0_m"], pl.meta["stem_length_m"], 48,
                          str(pl.meta.get("symmetry", "full")))
    stem_file = pl.rundir / "stem.stl"
    old = G.read_stl(stem_file) if stem_file.exists() else None
    if old is None or old.shape != stem.shape or not np.allclose(old, stem, atol=1e-12):
        G.write_stl(stem_file, stem, "stem")
    log = Path(log) if log else pl.rundir / "cycle.log"
    previous = Path(pl.extra["burial.restart"])
    rows, report_phases = [], []
    dr = (0.0, 0.0)
    t0 = time.time()
    for k, p in enumerate(pl.phases):
        if stop_after is not None and k >= stop_after:
            return None
        d = run_phase(cfg, pl, p, previous, ranks=ranks, log=pl.rundir / "phases" / p.label / "screen.log")
        with open(log, "a") as f:
            f.write(f"[cycle {time.strftime('%H:%M:%S')}] {p.label} done (steps {p.step_start}-{p.step_end})\n")
        if k == 0:
            first = raw_forces(d)[0]
            z0 = (pl.meta["tip_z0_m"] - first[8], pl.meta["tip_z0_m"] - first[9])
        prow = phase_rows(d, p, float(pl.base["dt"]), dr, z0, int(pl.meta.get("symmetry_factor", 1)))
        rows += prow
        dr = (prow[-1]["shell_dr_m"], prow[-1]["foot_dr_m"])
        info = {"cycle": p.cycle, "phase": p.name, "step_start": p.step_start, "step_end": p.step_end,
                "duration_s": p.duration_s, "vz_shell": p.vz_shell, "vz_foot": p.vz_foot,
                "vr_shell": p.vr_shell, "vr_foot": p.vr_foot,
                "inertial_number": pl.meta["inertial_number"][p.name],
                "wall_s": sum(a.get("wall_s", 0.0) for a in json.loads((d / "attempts.json").read_text())["attempts"]),
                "shell_end_stl": str((d / "shell_end.stl").relative_to(pl.rundir)),
                "foot_end_stl": str((d / "foot_end.stl").relative_to(pl.rundir))}
        if p.name in ANCHOR:
            info["slip"] = anchor_slip(d, p, ANCHOR[p.name])
        report_phases.append(info)
        previous = d / "final.restart"
    last = pl.rundir / "phases" / pl.phases[-1].label
    for name in ("shell_end.stl", "foot_end.stl", "final.restart", "particles_end.dump"):
        shutil.copyfile(last / name, pl.rundir / name)
    report = dict(pl.meta, case=case, stage="cycle", phases=report_phases, wall_s_total=time.time() - t0,
                  variables=pl.base,
                  sign_convention="vertical forces ON the bodies (soil on penetrator), z up; radial forces = "
                                  "the bodies' outward push on the soil; power = actuator F.v")
    liggghts.atomic_write_text(pl.rundir / "stage_report.json", json.dumps(report, indent=1, default=str))
    out = pl.rundir / "forces.csv"
    write_forces(out, rows)
    return out

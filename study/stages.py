"""Run one stage of the study (penetration, burial, opening, uplift) for one case.

The driver derives the deck's `-var` values from the validated configuration
and the sample report, runs the deck with `burrow.liggghts.run`, and writes
`forces.csv`, `shell_end.stl`, `foot_end.stl` and `stage_report.json` into the
run folder `results/{scale}/{case}/{stage}/`.

Resume: the deck writes restart files every `output.restart_interval_s` into
`restart/`; `restart/attempts.json` records a fingerprint of the deck and its
variables (and the input files). A rerun with the same fingerprint resumes from
the latest whole restart file (`study.resume`), running only the remaining steps, and its force output
(one file per attempt) is merged with the earlier attempts'; a rerun with a
different fingerprint starts over. After a successful run the restart files are
removed (final.restart hands the state on to the next stage).
"""
from __future__ import annotations

import json
import math
import os
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burrow import REPO
from burrow import contact
from burrow import inertial
from burrow import liggghts
from burrow import progress
from burrow import symmetry
from burrow.config import ConfigError

from . import forces as F
from . import geometry as G
from . import smk
from .resume import attempt_wall_s, fingerprint, latest_restart

STAGES = smk.STAGES
PREVIOUS = {"opening": "burial", "uplift": "opening"}
DECK_DIR = REPO / "liggghts_inputs"
# run-control variables: they change from attempt to attempt, not the physics

def deck_path(stage: str) -> Path:
    return DECK_DIR / f"in.{stage}.liggghts"


def rolling_model(report: dict) -> str:
    """The rolling resistance model the bed was made with (its pair_style), so the
    study runs use the same contact law; rrlinear (PFC's) when the report has none."""
    toks = str(report.get("pair_style", "")).split()
    if "rolling_friction" in toks and toks.index("rolling_friction") + 1 < len(toks):
        return toks[toks.index("rolling_friction") + 1]
    return contact.ROLLING_MODEL


def bed_density(cfg: dict, report: dict) -> float:
    """Particle density in the bed's restart (the sample's density scaling included)."""
    if "density_kg_m3" in report:
        return float(report["density_kg_m3"])
    return float(cfg["contact"]["density_kg_m3"]) * float(report.get("density_scaling", 1.0))


def study_density(cfg: dict) -> float:
    """The particle density of every study stage: the material's
    (contact.density_kg_m3) x study.mass_scaling. A bed prepared with
    sample.density_scaling (a device of the preparation only, issue 11 lever 5)
    hands on its packing, not its density."""
    return float(cfg["contact"]["density_kg_m3"]) * float(cfg["study"]["mass_scaling"])


def physical_gravity(report: dict) -> float:
    """The physical g of the bed (its report; an older one: the deck's gravity x the
    bed's density scaling)."""
    g = report.get("gravity_physical_m_s2")
    if g is None:
        g = float(report.get("gravity_m_s2", 9.81)) * float(report.get("density_scaling", 1.0))
    return float(g)


def study_gravity(cfg: dict, report: dict) -> float:
    """Gravity in the study decks: physical g / study.mass_scaling, so the weights
    stay physical."""
    return physical_gravity(report) / float(cfg["study"]["mass_scaling"])


def timestep(cfg: dict, report: dict) -> float:
    """The contact law's timestep rule (burrow.contact.timestep) at the study's
    density (:func:`study_density`)."""
    c = cfg["contact"]
    rho = study_density(cfg)
    return contact.timestep(c["timestep_fraction"], float(report["r_min_m"]), rho,
                            float(c["effective_modulus_Pa"]), contact.kratio_of(c))


def _whole(x: float, unit: float, what: str, setting: str) -> int:
    n = x / unit
    k = round(n)
    if k < 1 or abs(n - k) > 1e-6 * max(1.0, k):
        raise ConfigError(
            f"invalid setting {setting}: {what} = {x:g} s must be a whole multiple (>= 1) of "
            f"output.force_interval_s = {unit:g} s (allowed: k x {unit:g}, k = 1, 2, ...)"
        )
    return k


@dataclass
class Plan:
    stage: str
    case: str
    rundir: Path
    deck: Path
    variables: dict
    extra_files: dict
    kin: F.Kinematics
    meta: dict = field(default_factory=dict)
    shell_stl: Path | None = None
    foot_stl: Path | None = None


def stage_dir(results: Path, case: str, stage: str) -> Path:
    return Path(results) / case / stage


@dataclass
class _Bed:
    """What a stage reads from the bed, the meshes and the settings (one place)."""
    cfg: dict
    report: dict
    sample_dir: Path
    rundir: Path
    profile: Path
    surface: float
    floor: float
    r_max: float
    length: float
    w3: float
    depth_end: float        # tip depth at the end of Set 1, from the settings
    tip_depth: float        # tip depth of Set 2
    z_tip_bur: float        # tip height of Set 2

    @property
    def margin(self) -> float:
        return 4 * self.r_max + 0.01


def _stage_inputs(cfg: dict, case: str, results: Path, sample_dir: Path | None, mesh_dir: Path | None):
    sample_dir = Path(sample_dir) if sample_dir else results / "sample"
    mesh_dir = Path(mesh_dir) if mesh_dir else results / "meshes"
    report = json.loads((sample_dir / "sample_report.json").read_text())
    meshes = {part: mesh_dir / f"{case}_{part}.stl" for part in ("shell", "foot")}
    profile = mesh_dir / f"{case}_profile.csv"
    for p in (*meshes.values(), profile):
        if not p.exists():
            raise FileNotFoundError(f"{p} is missing: run 'snakemake meshes' first")
    return sample_dir, report, meshes, profile


def _output_timing(cfg: dict, report: dict) -> tuple[float, float, int]:
    """The timestep (the contact law's rule, shortened to a whole number of
    steps per force output), the rule's own value and the steps per output."""
    out = cfg["output"]
    t_out = float(out["force_interval_s"])
    if float(out["restart_interval_s"]) <= 0:
        raise ConfigError("invalid setting output.restart_interval_s: must be > 0")
    dt0 = timestep(cfg, report)
    n_out = math.ceil(t_out / dt0 - 1e-9)
    _whole(float(out["restart_interval_s"]), t_out, "the restart interval", "output.restart_interval_s")
    return t_out / n_out, dt0, n_out


def _bed(cfg: dict, stage: str, report: dict, sample_dir: Path, rundir: Path, profile: Path) -> _Bed:
    """The bed's geometry and the tip depths, checked against the settings."""
    pen, bur = cfg["penetration"], cfg["burial"]
    surface = float(report["surface_z_m"])
    floor = float(report.get("chamber_bottom_z_m", report.get("chamber_floor_z_m", 0.0)))
    r_max = float(report["r_max_m"])
    k, r_axis = G.CLEARANCE_RADII, G.axis_r_max(report)
    depth_end = float(pen["speed_m_s"]) * float(pen["duration_s"]) - float(pen["start_height_m"])
    tip_depth = depth_end if bur["tip_depth_m"] is None else float(bur["tip_depth_m"])
    if surface - tip_depth - floor < k * r_axis:
        raise ConfigError(
            f"invalid setting {'burial.tip_depth_m' if bur['tip_depth_m'] is not None else 'penetration.duration_s'}: "
            f"the tip would reach {tip_depth:.4g} m below the surface, but the bed is only "
            f"{surface - floor:.4g} m deep (allowed: depth <= {surface - floor - k * r_axis:.4g} m, "
            f"{k} largest radii of the grains near the axis above the floor)"
        )
    if bur["method"] == "push" and bur["tip_depth_m"] is not None and abs(tip_depth - depth_end) > 1e-9:
        raise ConfigError(
            f"invalid setting burial.tip_depth_m: {tip_depth:g} m differs from the depth where Set 1 "
            f"ends ({depth_end:g} m), which burial.method push reuses (allowed: null, {depth_end:g}, "
            f"or burial.method remove)")
    z_tip_bur = surface - tip_depth
    if stage in ("burial", "opening", "uplift") and bur["method"] == "push":
        # where Set 1 really ended (its start clears the rough surface)
        pen_report = rundir.parent / "penetration" / "stage_report.json"
        if not pen_report.exists():
            raise FileNotFoundError(f"{pen_report} is missing: burial.method push starts from Set 1, "
                                    f"run the penetration stage first")
        z_tip_bur = float(json.loads(pen_report.read_text())["tip_z_end_m"])
        tip_depth = surface - z_tip_bur
    return _Bed(cfg, report, sample_dir, rundir, profile, surface, floor, r_max, G.penetrator_length(profile),
                G.bottom_diameter(profile), depth_end, tip_depth, z_tip_bur)


def common_variables(cfg: dict, report: dict, dt: float, t_out: float) -> dict:
    """The -var values every study deck takes: the contact law, the chamber, the outputs."""
    out = cfg["output"]
    return {
        "dt": dt, "gravity": study_gravity(cfg, report),
        # particle density of the study (0 = as in the restart): applied once, from the bed
        "rho_study": study_density(cfg) if study_density(cfg) != bed_density(cfg, report) else 0,
        **contact.deck_variables(cfg["contact"], rolling=rolling_model(report)),
        "skin": float(report.get("skin_m", report["r_max_m"])),
        "chamber_radius": float(report["chamber_radius_m"]),
        "chamber_floor": float(report.get("chamber_bottom_z_m", report.get("chamber_floor_z_m", 0.0))),
        "chamber_lid": float(report["chamber_height_m"]),
        "t_out": t_out, "t_restart": float(out["restart_interval_s"]),
        "n_frames": int(out["frames"]), "thermo_every": float(out["thermo_interval_s"]),
        "shell_stl": "shell.stl", "foot_stl": "foot.stl",
        # the mirror planes of a cut domain (none for the whole chamber)
        **symmetry.deck_variables(symmetry.check_bed(cfg, report)),
    }


def _penetration(b: _Bed, duration_s: float | None, no_particles: bool):
    pen = b.cfg["penetration"]
    z0 = b.surface + float(pen["start_height_m"])
    dur = float(pen["duration_s"]) if duration_s is None else duration_s
    alpha = math.atan2(0.5 * b.w3, G.cone_length(b.profile))          # cone half-angle
    variables = dict(restart_in="bed.restart", z_tip0=z0, v_p=float(pen["speed_m_s"]), t_p=dur,
                     cone_radius=0.5 * b.w3, sin_cone=math.sin(alpha), tan_cone=math.tan(alpha),
                     box_top=z0 + 3 * b.r_max + b.length + b.margin, no_particles=int(no_particles))
    extra = {"bed.restart": b.sample_dir / "bed.restart"}
    kin = F.Kinematics("penetration", b.w3, speed_m_s=float(pen["speed_m_s"]),
                       tip_depth0_m=-float(pen["start_height_m"]))
    return dur, variables, extra, kin, {"tip_z0_m": z0, "duration_s": dur}


def _burial(b: _Bed, duration_s: float | None, no_particles: bool):
    bur, upl = b.cfg["burial"], b.cfg["uplift"]
    dur = float(bur["settle_s"]) + float(bur["relax_s"]) if duration_s is None else duration_s
    lift = float(upl["speed_m_s"]) * float(upl["duration_s"])
    wished = bur["method"] == "remove"
    variables = dict(restart_in="bed.restart" if wished else "previous.restart", wished=int(wished),
                     z_tip0=b.z_tip_bur, t_settle=float(bur["settle_s"]),
                     t_relax=dur - float(bur["settle_s"]), alpha=float(bur["damping_alpha"]),
                     box_top=b.z_tip_bur + b.length + lift + b.margin, overlap_file="overlap.in")
    if variables["t_relax"] < 0:
        variables["t_settle"], variables["t_relax"] = dur, 0.0
    extra = ({"bed.restart": b.sample_dir / "bed.restart"} if wished
             else {"previous.restart": b.rundir.parent / "penetration" / "final.restart"})
    _whole(variables["t_settle"], float(b.cfg["output"]["force_interval_s"]), "burial.settle_s", "burial.settle_s")
    meta = {"tip_z0_m": b.z_tip_bur, "tip_depth_m": b.tip_depth, "duration_s": dur, "method": bur["method"]}
    return dur, variables, extra, F.Kinematics("burial", b.w3), meta


def _opening(b: _Bed, duration_s: float | None, no_particles: bool):
    opn = b.cfg["opening"]
    dur = float(opn["duration_s"]) if duration_s is None else duration_s
    variables = dict(restart_in="previous.restart", v_open=float(opn["rate_m_s"]), t_open=dur)
    kin = F.Kinematics("opening", b.w3, opening_rate_m_s=float(opn["rate_m_s"]))
    return dur, variables, _previous(b, "opening"), kin, _set2_meta(b, dur)


def _uplift(b: _Bed, duration_s: float | None, no_particles: bool):
    opn, upl = b.cfg["opening"], b.cfg["uplift"]
    dur = float(upl["duration_s"]) if duration_s is None else duration_s
    dr = float(opn["rate_m_s"]) * float(opn["duration_s"])
    variables = dict(restart_in="previous.restart", v_up=float(upl["speed_m_s"]), t_up=dur)
    kin = F.Kinematics("uplift", b.w3, speed_m_s=float(upl["speed_m_s"]), opened_dr_m=dr)
    return dur, variables, _previous(b, "uplift"), kin, _set2_meta(b, dur)


def _previous(b: _Bed, stage: str) -> dict:
    """The state a Set 2 stage starts from: the stage before, same case."""
    return {"previous.restart": b.rundir.parent / PREVIOUS[stage] / "final.restart"}


def _set2_meta(b: _Bed, dur: float) -> dict:
    return {"tip_z0_m": b.z_tip_bur, "tip_depth_m": b.tip_depth, "duration_s": dur}


_STAGE_PLANS = {"penetration": _penetration, "burial": _burial, "opening": _opening, "uplift": _uplift}


def _stage_meta(b: _Bed, stage: str, dt: float, dt0: float, n_out: int, dur: float) -> dict:
    """Bookkeeping of a stage: timestep, steps, density, inertial number."""
    cfg, report = b.cfg, b.report
    pen, upl, opn = cfg["penetration"], cfg["uplift"], cfg["opening"]
    mass_scale = float(cfg["study"]["mass_scaling"])
    rho_eff = study_density(cfg)
    meta = dict(mass_scaling=mass_scale, density_kg_m3=rho_eff,
                inertial_pressure_Pa=rho_eff * max(float(pen["speed_m_s"]), float(upl["speed_m_s"]),
                                                   float(opn["rate_m_s"])) ** 2,
                dt_s=dt, dt_rule_s=dt0, steps=round(dur / dt), steps_per_output=n_out,
                w3_m=b.w3, surface_z_m=b.surface, penetrator_length_m=b.length, d50_m=float(report["d50_m"]))
    if stage in inertial.DRIVEN:
        deepest = b.depth_end if stage == "penetration" else b.tip_depth
        meta["inertial_number"] = inertial.stage_inertial_number(
            cfg, stage, d50_m=float(report["d50_m"]),
            porosity=float(report.get("porosity_core", report.get("porosity_target"))),
            rho_bed_kg_m3=float(cfg["contact"]["density_kg_m3"]), diameter_m=b.w3, tip_depth_m=deepest,
            gravity_m_s2=physical_gravity(report))
        meta["inertial_number_rule"] = "(v/D) D50 sqrt(rho s / p), p geostatic at the deepest tip depth"
    return meta


def plan(cfg: dict, stage: str, case: str, *, results: str | Path | None = None,
         sample_dir: str | Path | None = None, mesh_dir: str | Path | None = None,
         rundir: str | Path | None = None, no_particles: bool = False,
         duration_s: float | None = None) -> Plan:
    """Everything a stage run needs, derived from the configuration; checks the
    settings against the bed (clear message, before any simulation starts)."""
    if stage not in STAGES:
        raise ConfigError(f"invalid stage {stage!r} (allowed: one of {', '.join(STAGES)})")
    if case not in cfg.get("cases", {}):
        raise ConfigError(f"invalid case {case!r} (allowed: one of {', '.join(sorted(cfg.get('cases', {})))})")
    results = Path(results) if results else REPO / "results" / cfg["scale"]
    rundir = Path(rundir) if rundir else stage_dir(results, case, stage)
    sample_dir, report, meshes, profile = _stage_inputs(cfg, case, results, sample_dir, mesh_dir)
    dt, dt0, n_out = _output_timing(cfg, report)
    b = _bed(cfg, stage, report, sample_dir, rundir, profile)
    dur, own, extra, kin, meta = _STAGE_PLANS[stage](b, duration_s, no_particles)
    mode = symmetry.check_bed(cfg, report)
    for part, path in meshes.items():
        got = symmetry.mode_of_points(G.read_stl(path))
        if got != mode:
            raise ConfigError(f"invalid setting study.symmetry: {mode!r}, but {path} is the {part} of a "
                              f"{got!r} domain (make the meshes again with study.symmetry={mode})")
    kin.symmetry_factor = symmetry.factor(mode)
    meta.update(symmetry.record(mode))
    _whole(dur, float(cfg["output"]["force_interval_s"]), f"the {stage} duration", f"{stage}.duration_s")
    variables = {**common_variables(cfg, report, dt, float(cfg["output"]["force_interval_s"])), **own}
    extra = {"shell.stl": meshes["shell"], "foot.stl": meshes["foot"], **extra}
    meta.update(_stage_meta(b, stage, dt, dt0, n_out, dur))
    return Plan(stage, case, rundir, deck_path(stage), variables, extra, kin, meta, meshes["shell"], meshes["foot"])


def plan_fingerprint(p: Plan) -> str:
    """The fingerprint a run of plan ``p`` records (restart/attempts.json): what a resume, and a
    restored state (stage_states), must match."""
    return fingerprint(p.deck, p.variables, p.extra_files)


# --------------------------------------------------------------------------- run


def _clean(rundir: Path) -> None:
    for pat in ("forces_raw.*.txt", "wall_contacts.*.dump", "log.*.liggghts", "tip_start.txt"):
        for f in rundir.glob(pat):
            f.unlink()
    for d in ("restart", "frames"):
        if (rundir / d).exists():
            shutil.rmtree(rundir / d)


def run(cfg: dict, stage: str, case: str, *, ranks: int = 1, log: str | Path | None = None,
        echo: bool = False, stop_at_s: float | None = None, **plan_kw) -> Path | None:
    """Run (or resume) one stage; return the path of forces.csv.

    stop_at_s (tests): stop the run at that stage time, as an interruption
    would, leaving its restart files; forces.csv is not written and None is
    returned. The next call resumes.
    """
    p = plan(cfg, stage, case, **plan_kw)
    rundir = p.rundir
    rundir.mkdir(parents=True, exist_ok=True)
    for name, src in p.extra_files.items():
        if not Path(src).exists():
            raise FileNotFoundError(f"{src} is missing (input of the {stage} stage)")
    if stage == "burial":
        (rundir / "overlap.in").write_text(
            G.overlap_variables(p.extra_files["shell.stl"].parent / f"{case}_profile.csv",
                                p.variables["z_tip0"], float(cfg["burial"]["clearance_m"])))
    fp = plan_fingerprint(p)
    state_file = rundir / "restart" / "attempts.json"
    state = json.loads(state_file.read_text()) if state_file.exists() else None
    last = latest_restart(rundir, stage)
    if state and state.get("fingerprint") == fp and last is not None and last[0] < p.meta["steps"]:
        part = len(state["attempts"])
        start = last[0]
        variables = dict(p.variables, resume=1, resume_file=str(last[1].relative_to(rundir)), part=part)
    else:
        _clean(rundir)
        (rundir / "restart").mkdir(parents=True, exist_ok=True)
        state = {"fingerprint": fp, "attempts": []}
        part, start = 0, 0
        variables = dict(p.variables, resume=0, part=0)
    if stop_at_s is not None:
        variables["t_stop"] = float(stop_at_s)
    state["attempts"].append({"part": part, "start_step": start, "stop_at_s": stop_at_s})
    liggghts.atomic_write_text(state_file, json.dumps(state, indent=1))

    t0 = time.time()
    try:
        liggghts.run(p.deck, rundir, variables, binary=cfg["engine"]["binary"], ranks=ranks,
                     screen_log=log, echo=echo, extra_files=p.extra_files,
                     progress=_progress(cfg, p, case, rundir / f"forces_raw.{part}.txt"))
    except BaseException:
        # an interrupted attempt's wall time counts too (timing.csv sums every attempt), under its
        # own key: "wall_s" marks an attempt that ended by itself (resume.latest_restart trusts its
        # restarts as whole)
        state["attempts"][-1]["interrupted_wall_s"] = time.time() - t0
        liggghts.atomic_write_text(state_file, json.dumps(state, indent=1))
        raise
    wall = time.time() - t0
    if (rundir / "log.liggghts").exists():
        shutil.copyfile(rundir / "log.liggghts", rundir / f"log.{part}.liggghts")
    state["attempts"][-1]["wall_s"] = wall
    liggghts.atomic_write_text(state_file, json.dumps(state, indent=1))
    if stop_at_s is not None:
        return None
    return finish(cfg, p, state, wall)


def _progress(cfg: dict, p: Plan, case: str, step_file: Path) -> progress.Progress:
    """The stage's progress lines and progress.json, about once a minute from the force output
    (``step_file``, a row every output.force_interval_s); the study's summary in the scale's
    folder when this is one of the study's cases (results/{scale}/{case}/{stage})."""
    dt = float(p.variables["dt"])
    steps = progress.study_steps(cfg, dt)
    order = progress.STUDY_ORDER
    later = sum(steps[s] for s in order[order.index(p.stage) + 1:]) if p.stage in order else 0
    study = case in cfg.get("cases", {}) and p.rundir.parent.name == case
    return progress.Progress(p.rundir / progress.PROGRESS_FILE, stage=p.stage, case=case, dt_s=dt,
                             target_steps=int(p.meta["steps"]), later_steps=later,
                             cases_steps={c: sum(steps.values()) for c in cfg["cases"]} if study else None,
                             study_dir=p.rundir.parent.parent if study else None, interval_s=60.0,
                             step_file=step_file)


def finish(cfg: dict, p: Plan, state: dict, wall: float) -> Path:
    rundir = p.rundir
    raw_parts, dump_parts = [], []
    for a in state["attempts"]:
        raw_parts.append((a["start_step"], F.read_raw(rundir / f"forces_raw.{a['part']}.txt")))
        dump_parts.append((a["start_step"], F.read_local_dump(rundir / f"wall_contacts.{a['part']}.dump")))
    raw = F.merge_parts(raw_parts)
    walls = F.merge_dumps(dump_parts)
    shell_tri = G.read_stl(p.shell_stl)
    foot_tri = G.read_stl(p.foot_stl)
    # moved meshes at the end of the stage, from the prescribed motion (exact
    # up to rounding: the movers add v dt every step)
    T = p.meta["steps"] * float(p.variables["dt"])
    if p.stage == "penetration":
        start = rundir / "tip_start.txt"
        z_start = float(start.read_text().split()[0]) if start.exists() else p.meta["tip_z0_m"]
        p.meta["tip_z0_m"] = z_start
        p.meta["tip_z_end_m"] = z_start - float(p.variables["v_p"]) * T
        p.meta["tip_depth_end_m"] = p.meta["surface_z_m"] - p.meta["tip_z_end_m"]
        p.kin.tip_depth0_m = p.meta["surface_z_m"] - z_start
    z_tip0 = p.meta["tip_z0_m"]
    if p.stage == "penetration":
        dz = z_tip0 - float(p.variables["v_p"]) * T
        shell_end, foot_end = G.translated(shell_tri, dz), G.translated(foot_tri, dz)
    elif p.stage == "burial":
        shell_end, foot_end = G.translated(shell_tri, z_tip0), G.translated(foot_tri, z_tip0)
    elif p.stage == "opening":
        shell_end = G.opened(G.translated(shell_tri, z_tip0), float(p.variables["v_open"]) * T)
        foot_end = G.translated(foot_tri, z_tip0)
    else:
        shell_end = G.translated(G.opened(G.translated(shell_tri, z_tip0), p.kin.opened_dr_m),
                                 float(p.variables["v_up"]) * T)
        foot_end = G.translated(foot_tri, z_tip0)
    cols, rows = F.forces_table(raw, walls, G.outward_normals(shell_tri), p.kin)
    if rows.shape[0] == 0 or int(rows[-1, cols.index("step")]) != p.meta["steps"]:
        raise liggghts.LiggghtsError(
            f"{rundir}: the force output ends at step {int(rows[-1, cols.index('step')]) if rows.size else None}, "
            f"expected {p.meta['steps']} (incomplete run?)")
    G.write_stl(rundir / "shell_end.stl", shell_end, "shell")
    G.write_stl(rundir / "foot_end.stl", foot_end, "foot")
    report = dict(p.meta, stage=p.stage, case=p.case, wall_s_last_attempt=wall,
                  wall_s_total=sum(attempt_wall_s(a) or 0.0 for a in state["attempts"]),
                  attempts=state["attempts"], variables=p.variables,
                  sign_convention="vertical components positive upward (soil on penetrator); "
                                  "F_exp positive when the soil pushes the shell inward")
    deleted = _deleted_count(rundir / "log.liggghts") if p.stage == "burial" else None
    if deleted is not None:
        report["particles_removed"] = deleted
    liggghts.atomic_write_text(rundir / "stage_report.json", json.dumps(report, indent=1, default=str))
    # the restarts were only resume points; final.restart hands the state on
    for f in (rundir / "restart").glob("*.restart"):
        f.unlink()
    out = rundir / "forces.csv"
    liggghts.atomic_write_text(out, F.format_csv(cols, rows))
    return out


def _deleted_count(log: Path) -> int | None:
    if not log.exists():
        return None
    m = re.findall(r"Deleted (\d+) atoms", log.read_text())
    return int(m[-1]) if m else None

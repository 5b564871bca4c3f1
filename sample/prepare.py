"""Prepare the bed: plan -> expand -> deposition-friction tuning -> equilibrate -> report.

Usage (what ``snakemake --cores 2 sample`` runs)::

    python -m sample.prepare --out results/quick/sample [--config-file config/config.yaml]
        [--set sample.particles=500 ...] [--scale quick]

Stages (decks in ``liggghts_inputs/``):

1. ``in.sample_expand.liggghts``: particles on a seeded lattice at reduced radius
   in the closed cylinder (primitive walls), radii grown in ``expansion_stages``
   geometric steps, friction 0, local damping, no gravity; cycled until the mean
   contact force per particle is below ``expansion_force_ratio`` x mean weight.
2. ``in.sample_deposit.liggghts``: gravity deposition with friction mu_dep and
   local damping. The friction is TUNED to the target porosity: each trial
   starts from the same expanded cloud; the core porosity rises with mu_dep, so
   the search is a bracketing one (bisection, secant step once both sides are
   known) over ``deposition_friction_range_deg``, at most ``tuning_trials``
   trials, stopping within ``porosity_tolerance``; the trial closest to the
   target is kept.
3. ``in.sample_equilibrate.liggghts``: from the kept trial: friction set back to
   contact.friction_deg (same fix ID), damping fix removed, cycled until the mean
   unbalanced-force ratio is below ``equilibrium_force_ratio``; bed.restart,
   bed.data, dumps.

Then the bed is measured and reported (``sample_report.json``, ``psd.png``:
:mod:`sample.report`).

Resume: the phases run in ``<out>/work/<phase>/`` and write resume points every
``sample.restart_interval_s``; a rerun with the same fingerprint keeps every
completed phase and trial (``done.json``; the tuning history in
``work/tuning.json``) and continues the interrupted one from its last resume
point. Other settings, decks or code: the work folder starts over.

Times in the decks are physical times x sqrt(density_scaling): with density x s
and gravity / s every acceleration is divided by s, so the same motion takes
sqrt(s) longer.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from burrow import REPO
from burrow import config as burrow_config
from burrow import liggghts
from burrow import symmetry as sym
from sample import measure
from sample.plan import Plan, make_plan, penetrator_size, write_data_file
from sample.report import (cost_report, hand_on, history_report, measure_bed, psd_figure, psd_report,
                               refinement_report, run_cost, structure_report, study_interface_report,
                               zone_masks)

DECKS = REPO / "liggghts_inputs"
DECK_EXPAND = DECKS / "in.sample_expand.liggghts"
DECK_DEPOSIT = DECKS / "in.sample_deposit.liggghts"
DECK_EQUILIBRATE = DECKS / "in.sample_equilibrate.liggghts"



class Logger:
    def __init__(self, path: Path | None):
        self.fh = open(path, "a") if path else None

    def __call__(self, msg: str) -> None:
        line = f"[sample {time.strftime('%H:%M:%S')}] {msg}"
        print(line, file=sys.stderr, flush=True)
        if self.fh:
            self.fh.write(line + "\n")
            self.fh.flush()


def _common_vars(plan: Plan) -> dict:
    c = plan.contact
    return {
        "chamber_radius": float(plan.chamber_radius_m),
        "chamber_lid": float(plan.chamber_height_m),
        "dt": float(plan.timestep_s),
        "skin": float(plan.skin_m),
        "emod": c["effective_modulus_Pa"],
        "kratio": c["kratio_kn_over_ks"],
        "mu_r": c["rolling_friction"],
        "rolling": c["rolling_model"],
    } | sym.deck_variables(plan.symmetry)


def _time_scale(plan: Plan) -> float:
    return math.sqrt(float(plan.settings["density_scaling"]))


# --------------------------------------------------------------------------- resume
# Each phase runs in its own folder. A phase is complete when its done.json exists
# (written by Python after the deck returned, so the deck's outputs are whole). An
# unfinished phase continues from its last resume point, resume.<sub>.<count>.restart:
# the decks write it as resume.part and rename it, so a partial file never has that name.
_RESUME_RE = re.compile(r"^resume\.(\d+)\.(\d+)\.restart$")
DONE = "done.json"


def resume_point(rundir: Path) -> tuple[int, int, Path] | None:
    """The phase's latest complete resume point: (sub-phase, count, path), or None."""
    best = None
    for f in rundir.glob("resume.*.restart") if rundir.exists() else ():
        m = _RESUME_RE.match(f.name)
        if m and (best is None or (int(m.group(1)), int(m.group(2))) > best[:2]):
            best = (int(m.group(1)), int(m.group(2)), f)
    return best


def phase_result(rundir: Path) -> dict | None:
    """The recorded result of a completed phase, or None."""
    done = rundir / DONE
    return json.loads(done.read_text()) if done.exists() else None


def _keep_logs(rundir: Path) -> None:
    """Keep an interrupted attempt's LIGGGHTS log (its loops count in the cost)."""
    log = rundir / "log.liggghts"
    if log.exists():
        n = len(list(rundir.glob("log.attempt*.liggghts")))
        log.rename(rundir / f"log.attempt{n}.liggghts")


def run_phase(name: str, deck: Path, rundir: Path, variables: dict, binary, ranks, log,
              extra_files: dict | None = None, inputs=None) -> None:
    """Run one phase's deck, continuing from its last resume point if there is one.

    ``inputs(rundir)`` writes the files a fresh start needs; ``variables`` get the
    resume variables (``resume``/``resume_sub``, ``resume_at``, ``resume_file``).
    """
    point = resume_point(rundir)
    if point is None:
        if rundir.exists():
            shutil.rmtree(rundir)
        rundir.mkdir(parents=True)
        if inputs:
            inputs(rundir)
        run_vars = dict(variables, resume=0, resume_sub=0, resume_at=0, resume_file="none")
    else:
        sub, count, path = point
        _keep_logs(rundir)
        log(f"{name}: resuming from {path.name} (sub-phase {sub}, after {count})")
        run_vars = dict(variables, resume=1, resume_sub=sub, resume_at=count, resume_file=path.name)
        state = path.with_suffix(".ke")   # the equilibrium's previous kinetic energy (its deck's rule)
        if state.exists():
            run_vars["ke_resume"] = state.read_text().strip()
    liggghts.run(deck, rundir, run_vars, binary=binary, ranks=ranks, echo=False, extra_files=extra_files)


def finish_phase(rundir: Path, result: dict) -> dict:
    """Record the phase as complete and drop its resume points."""
    liggghts.atomic_write_text(rundir / DONE, json.dumps(result, indent=1) + "\n")
    for f in [*rundir.glob("resume.*.restart"), *rundir.glob("resume.*.ke")]:
        f.unlink()
    return result


def restart_every(plan: Plan, steps_per_unit: float) -> int:
    """Resume-point spacing in units of ``steps_per_unit`` timesteps (at least 1)."""
    steps = float(plan.settings["restart_interval_s"]) * _time_scale(plan) / plan.timestep_s
    return max(1, int(round(steps / steps_per_unit)))


def open_work(out: Path, cfg: dict, log) -> Path:
    """The work folder, kept from an earlier run with the same fingerprint, else emptied."""
    work = out / "work"
    fp = fingerprint(cfg)
    stamp = work / "fingerprint.txt"
    if work.exists() and not (stamp.exists() and stamp.read_text().strip() == fp):
        log("work folder from other settings, decks or code: starting over")
        shutil.rmtree(work)
    elif work.exists():
        log("work folder from the same settings: completed phases are kept, an interrupted one resumes")
    work.mkdir(parents=True, exist_ok=True)
    liggghts.atomic_write_text(stamp, fp + "\n")
    return work


# --------------------------------------------------------------------------- phases


def run_expand(plan: Plan, rundir: Path, binary, ranks, log) -> Path:
    s = plan.settings
    if phase_result(rundir) is not None:
        log("expansion: done before, kept")
        return rundir / "expand.restart"
    ns = int(s["expansion_stages"])
    grow = (1.0 / plan.initial_radius_factor) ** (1.0 / ns)
    m_mean = float(np.mean(plan.density_kg_m3 * np.pi / 6 * plan.diameters_m**3))
    weight = m_mean * plan.gravity_deck_m_s2  # = physical weight
    check = max(1, int(round(s["check_interval_s"] * _time_scale(plan) / plan.timestep_s)))
    v = _common_vars(plan) | {
        "alpha": float(s["damping_alpha"]),
        "grow": float(grow),
        "nstages": ns,
        "stage_steps": int(s["expansion_stage_steps"]),
        "check_steps": check,
        "max_checks": 200,
        "force_ratio": float(s["expansion_force_ratio"]),
        "weight": float(weight),
        "rs_stages": restart_every(plan, int(s["expansion_stage_steps"])),
        "rs_checks": restart_every(plan, check),
    }
    log(f"expansion: {plan.n} particles, radius x{plan.initial_radius_factor:.3f} -> 1 in {ns} steps")
    run_phase("expansion", DECK_EXPAND, rundir, v, binary, ranks, log,
              inputs=lambda d: write_data_file(plan, d / "particles.data"))
    text = (rundir / "log.liggghts").read_text(errors="replace")
    m = re.search(r"EXPANSION_DONE fratio ([-+0-9.eE]+)", text)
    log(f"expansion done: mean contact force per particle / weight = {m.group(1) if m else '?'}")
    finish_phase(rundir, {"fratio": float(m.group(1)) if m else None})
    return rundir / "expand.restart"


def deposit_variables(plan: Plan, mu_deg: float) -> dict:
    s = plan.settings
    ts = _time_scale(plan)
    g = plan.gravity_deck_m_s2
    alpha = float(s["damping_alpha"])
    # shortest deposition: the cloud must have fallen (local damping leaves (1 - alpha) g
    # to a freely falling particle), with a 50 % margin
    h_fall = max(plan.generation_height_m - plan.bed_height_expected_m, plan.d50_m)
    t_max = float(s["deposition_time_s"]) * ts
    t_min = min(1.5 * math.sqrt(2 * h_fall / max((1 - alpha) * g, 1e-12)), 0.8 * t_max) if g > 0 else 0.0
    return _common_vars(plan) | {
        "mu_dep": math.tan(math.radians(mu_deg)),
        "alpha": alpha,
        "gravity": float(g),
        "t_min": float(t_min),
        "t_max": t_max,
        "t_check": float(s["check_interval_s"]) * ts,
        "ratio_stop": float(s["deposition_force_ratio"]),
        "rs_checks": restart_every(plan, float(s["check_interval_s"]) * ts / plan.timestep_s),
    }


def run_deposit(plan: Plan, mu_deg: float, expand_restart: Path, rundir: Path, binary, ranks, log) -> dict:
    """One deposition trial at friction ``mu_deg``: its porosities and restart."""
    s = plan.settings
    run_phase(f"deposition trial at {mu_deg:.3f} deg", DECK_DEPOSIT, rundir, deposit_variables(plan, mu_deg),
              binary, ranks, log, extra_files={"expand.restart": expand_restart})
    atoms, _ = measure.read_dump(rundir / "deposit.dump")
    por = measure.porosities(atoms, plan.measure_radius_m, plan.d50_m, float(s["core_margin_d50"]),
                              plan.chamber_radius_m, plan.symmetry,
                              float(s["core_plane_margin_d50"]))
    text = (rundir / "log.liggghts").read_text(errors="replace")
    m = re.search(r"DEPOSITION_DONE t ([-+0-9.eE]+) ratio ([-+0-9.eE]+)", text)
    res = {
        "friction_deg": float(mu_deg),
        "porosity_core": por["porosity_core"],
        "porosity_bulk": por["porosity_bulk"],
        "surface_z_m": por["surface_z_m"],
        "time_s": float(m.group(1)) if m else None,
        "ratio_damped": float(m.group(2)) if m else None,
        "restart": str(rundir / "deposit.restart"),
    }
    log(f"deposition trial at {mu_deg:.3f} deg: porosity core {res['porosity_core']:.4f} "
        f"bulk {res['porosity_bulk']:.4f} after {res['time_s']} s")
    return finish_phase(rundir, res)


def deposit_trial(plan: Plan, mu_deg: float, expand_restart: Path, rundir: Path, binary, ranks, log) -> dict:
    """A deposition trial, or its recorded result when it completed before at this friction."""
    done = phase_result(rundir)
    if done is not None and done["friction_deg"] == float(mu_deg) and Path(done["restart"]).exists():
        log(f"deposition trial at {mu_deg:.3f} deg: done before, kept "
            f"(porosity core {done['porosity_core']:.4f})")
        return done
    if done is not None:  # another friction (the tuning took another path): not this trial
        shutil.rmtree(rundir)
    return run_deposit(plan, mu_deg, expand_restart, rundir, binary, ranks, log)


def _record_tuning(workdir: Path, trials: list) -> None:
    """The tuning history so far (work/tuning.json): one entry per completed trial."""
    liggghts.atomic_write_text(workdir / "tuning.json", json.dumps(
        [{k: t[k] for k in ("friction_deg", "porosity_core", "porosity_bulk", "time_s")} for t in trials],
        indent=1) + "\n")


def tune_friction(plan: Plan, expand_restart: Path, workdir: Path, binary, ranks, log) -> tuple[dict, list]:
    """Bracketing search for the deposition friction that gives the target core porosity."""
    s = plan.settings
    target = float(s["porosity"])
    tol = float(s["porosity_tolerance"])
    if s.get("deposition_friction_deg") is not None:
        r = deposit_trial(plan, float(s["deposition_friction_deg"]), expand_restart, workdir / "deposit_fixed",
                          binary, ranks, log)
        _record_tuning(workdir, [r])
        return r, [r]
    lo, hi = map(float, s["deposition_friction_range_deg"])
    if not lo < hi:
        raise burrow_config.ConfigError(
            f"invalid setting sample.deposition_friction_range_deg: {[lo, hi]} (allowed: increasing pair)")
    trials: list[dict] = []
    below = above = None  # (friction, porosity) with porosity below / above target
    first = s.get("deposition_friction_first_deg")
    mu = 0.5 * (lo + hi) if first is None else float(np.clip(first, lo, hi))
    for k in range(int(s["tuning_trials"])):
        # the search is deterministic: a rerun meets the same frictions and keeps the completed trials
        r = deposit_trial(plan, mu, expand_restart, workdir / f"deposit_{k:02d}", binary, ranks, log)
        trials.append(r)
        _record_tuning(workdir, trials)
        n = r["porosity_core"]
        if abs(n - target) <= tol:
            break
        if n < target:
            below = (mu, n)
            lo = mu
        else:
            above = (mu, n)
            hi = mu
        if below and above and above[1] > below[1]:
            # secant (regula falsi) between the bracketing trials, kept inside the bracket
            x = below[0] + (target - below[1]) * (above[0] - below[0]) / (above[1] - below[1])
            span = hi - lo
            mu = float(np.clip(x, lo + 0.1 * span, hi - 0.1 * span))
        else:
            mu = 0.5 * (lo + hi)
    best = min(trials, key=lambda t: abs(t["porosity_core"] - target))
    log(f"deposition friction chosen: {best['friction_deg']:.3f} deg (core porosity {best['porosity_core']:.4f}, "
        f"target {target} +- {tol}, {len(trials)} trials)")
    return best, trials


def run_equilibrate(plan: Plan, best: dict, rundir: Path, binary, ranks, log) -> None:
    s = plan.settings
    key = {"friction_deg": best["friction_deg"], "restart": best["restart"]}
    if phase_result(rundir) == key:
        log("equilibrium: done before, kept")
        return
    if phase_result(rundir) is not None:  # equilibrated from another trial
        shutil.rmtree(rundir)
    ts = _time_scale(plan)
    c = plan.contact
    check = float(s["check_interval_s"]) * ts
    v = _common_vars(plan) | {
        "mu_dep": math.tan(math.radians(best["friction_deg"])),
        "mu": c["friction"],
        "mu_w": c["wall_friction"],
        "alpha": float(s["damping_alpha"]),
        "gravity": float(plan.gravity_deck_m_s2),
        "t_handover": check,
        "t_settle": float(s["settle_time_s"]) * ts,
        "settle_stop": float(s["settle_force_ratio"]),
        "t_max": float(s["equilibrium_time_s"]) * ts,
        "t_check": check,
        # the deck's mean contact force is the branch-length weighted normal force (from
        # the pair virial), larger than the plain mean |F_c| of the report: it stops at
        # 3/4 of the threshold so that the reported ratio is below the threshold
        "ratio_stop": 0.75 * float(s["equilibrium_force_ratio"]),
        "rs_checks": restart_every(plan, check / plan.timestep_s),
    }
    log(f"equilibrium: friction back to {c['friction_deg']} deg, damping removed")
    run_phase("equilibrium", DECK_EQUILIBRATE, rundir, v, binary, ranks, log,
              extra_files={"deposit.restart": best["restart"]})
    finish_phase(rundir, key)


# settings that change how a run is split into restarts, not the bed
_RUN_CONTROL = ("restart_interval_s",)


def fingerprint(cfg: dict) -> str:
    """Hash of everything the bed depends on: the sample/contact settings, decks and code."""
    import hashlib

    h = hashlib.sha256()
    sample = {k: v for k, v in (cfg.get("sample") or {}).items() if k not in _RUN_CONTROL}
    h.update(json.dumps({"sample": sample, "contact": cfg.get("contact")}, sort_keys=True, default=str).encode())
    h.update(json.dumps(penetrator_size(cfg)).encode())
    if sym.mode_of(cfg) != sym.DEFAULT:  # a whole bed's fingerprint as before
        h.update(json.dumps(sym.record(sym.mode_of(cfg))).encode())
    for f in (DECK_EXPAND, DECK_DEPOSIT, DECK_EQUILIBRATE, REPO / "sample" / "prepare.py",
              REPO / "sample" / "plan.py", REPO / "sample" / "measure.py",
              REPO / "sample" / "report.py", REPO / "burrow" / "psd.py"):
        h.update(f.read_bytes())
    return h.hexdigest()[:16]



def prepare(cfg: dict, outdir: str | Path, *, binary=None, ranks: int = 1, log_path: str | Path | None = None) -> dict:
    """Prepare the bed described by ``cfg['sample']`` into ``outdir``; return the report.

    A rerun with the same settings, decks and code keeps the completed phases
    (and tuning trials) of ``outdir/work`` and continues an interrupted one from
    its last resume point.
    """
    t0 = time.time()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    log = Logger(Path(log_path) if log_path else None)
    plan = make_plan(cfg)  # raises ConfigError on bad settings, before LIGGGHTS
    for w in plan.warnings:
        log("WARNING: " + w)
    log("plan: " + ", ".join(f"{k} {v:.5g}" for k, v in plan.summary().items()))
    binary = binary or cfg.get("engine", {}).get("binary")
    liggghts.engine_path(binary)  # fail early if the engine is missing
    work = open_work(out, cfg, log)
    expand_restart = run_expand(plan, work / "expand", binary, ranks, log)
    best, trials = tune_friction(plan, expand_restart, work, binary, ranks, log)
    eq_dir = work / "equilibrate"
    run_equilibrate(plan, best, eq_dir, binary, ranks, log)

    bed = measure_bed(plan, eq_dir)
    hand_on(eq_dir, out)
    psd_figure(plan, bed["diam"][zone_masks(plan, bed["atoms"])[0]], out / "psd.png")
    wall = time.time() - t0
    report = ({"scale": plan.scale, "particles": int(bed["atoms"]["id"].size), "seed": int(plan.settings["seed"])}
              | structure_report(plan, bed)
              | psd_report(plan, bed["diam"], bed["atoms"])
              | study_interface_report(plan, bed["por"]["surface_z_m"])
              | history_report(plan, best, trials, bed)
              | refinement_report(plan, bed["atoms"])
              | cost_report(run_cost(work), wall, ranks)
              | {"fingerprint": fingerprint(cfg)})
    liggghts.atomic_write_text(out / "sample_report.json", json.dumps(report, indent=1) + "\n")
    log(f"bed ready in {wall:.1f} s: porosity core {report['porosity_core']:.4f} bulk {report['porosity_bulk']:.4f}, "
        f"Z {report['coordination_number']:.2f}, unbalanced ratio {bed['ubf']:.3g}, "
        f"{report['particle_steps_per_s'] or 0:.3g} particle-steps/s")
    if not report["equilibrium_reached"]:
        # handed on all the same (the study stages settle it further), but said
        log(f"WARNING: the bed did not reach equilibrium: unbalanced force ratio {bed['ubf']:.3g} is above "
            f"sample.equilibrium_force_ratio = {report['unbalanced_force_ratio_threshold']:g} after "
            f"sample.equilibrium_time_s; a longer equilibrium_time_s gives it more time")
    return report


def _parse_set(items: list[str]) -> dict:
    import yaml

    over: dict = {}
    for it in items or []:
        key, _, val = it.partition("=")
        d = over
        parts = key.split(".")
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = yaml.safe_load(val)
    return over


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--config-file", default=str(burrow_config.DEFAULT_CONFIG))
    ap.add_argument("--scale", default=None)
    ap.add_argument("--set", action="append", default=[], help="override, e.g. sample.particles=500")
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--log", default=None)
    a = ap.parse_args(argv)
    import yaml

    raw = yaml.safe_load(Path(a.config_file).read_text())
    scale = a.scale or raw.get("scale", "quick")
    # --set values go into the preset of the chosen scale, so they win over it
    over = {"scale": scale, "scales": {scale: _parse_set(a.set)}}
    try:
        cfg = burrow_config.load(a.config_file, over)
        prepare(cfg, a.out, ranks=a.ranks, log_path=a.log)
    except burrow_config.ConfigError as e:
        print(f"Configuration error (nothing was run):\n{e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

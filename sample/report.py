"""The prepared bed's report: what the equilibrated bed measures, how it was made, what it cost, and
what the study decks need around bed.restart (``sample_report.json``), with its PSD figure.

Read by :func:`sample.prepare.prepare` after the last phase; the study reads the report.
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np

from burrow import liggghts
from burrow import psd as psdmod
from burrow import symmetry as sym
from sample import measure
from sample.plan import Plan


def final_state(log_path: Path) -> dict:
    """What the equilibrate deck left defined at the end: friction values and damping fixes.

    Read from the commands LIGGGHTS echoed into its log (the log has every
    command after variable substitution), so it reflects what actually ran.
    """
    friction = None
    damping = set()
    for line in log_path.read_text(errors="replace").splitlines():
        t = line.split()
        if len(t) >= 4 and t[0] == "fix" and t[3] == "damping/local":
            damping.add(t[1])
        elif len(t) >= 2 and t[0] == "unfix":
            damping.discard(t[1])
        elif len(t) >= 9 and t[0] == "fix" and t[3] == "property/global" and t[4] == "coefficientFriction":
            try:
                friction = [float(x) for x in t[7:11]]
            except ValueError:
                pass
    return {"final_friction_matrix": friction, "damping_fixes_left": sorted(damping)}


def psd_figure(plan: Plan, diameters_m: np.ndarray, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    full = psdmod.Psd.ottawa_f65()
    f = plan.psd.scale_factor
    d = np.sort(diameters_m) * 1e3
    cm = np.cumsum(d**3) / np.sum(d**3)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(full.diam_mm * f, full.frac * 100, "o--", color="0.6", label=f"Ottawa F65 x {f:g} (untruncated)")
    ax.plot(plan.psd.diam_mm, plan.psd.frac * 100, "s-", color="k", label="target (truncated, renormalised)")
    ax.step(d, cm * 100, where="post", color="tab:red", label=f"achieved ({d.size} particles)")
    ax.set_xscale("log")
    ax.set_xlabel("particle diameter (mm)")
    ax.set_ylabel("percent finer by mass (%)")
    ax.set_title(f"PSD of the bed ({plan.scale}): D50 {psdmod.d50(plan.psd):.2f} mm")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".part" + path.suffix)
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    tmp.replace(path)



def measure_bed(plan: Plan, eq_dir: Path) -> dict:
    """Measurements of the equilibrated bed from its dumps and log."""
    s = plan.settings
    atoms, _ = measure.read_dump(eq_dir / "bed.dump")
    local, _ = measure.read_dump(eq_dir / "contacts.dump")
    por = measure.porosities(atoms, plan.measure_radius_m, plan.d50_m, float(s["core_margin_d50"]),
                              plan.chamber_radius_m, plan.symmetry,
                              float(s["core_plane_margin_d50"]))
    cr = por["core_region"]
    core = measure.in_core(atoms["x"], atoms["y"], atoms["z"], cr, plan.symmetry)
    con, _ = measure.contacts(local, atoms, core)
    thermo = liggghts.read_thermo(eq_dir / "log.liggghts")
    m = re.search(r"EQUILIBRIUM_DONE t ([-+0-9.eE]+) ratio ([-+0-9.eE]+)",
                  (eq_dir / "log.liggghts").read_text(errors="replace"))
    return {
        "atoms": atoms, "por": por, "con": con, "diam": 2 * atoms["radius"],
        "ubf": measure.unbalanced_force_ratio(atoms, con["mean_contact_force_N"]),
        "ke": measure.kinetic_energy(atoms, plan.density_kg_m3),
        "state": final_state(eq_dir / "log.liggghts"),
        "thermo_last": thermo[-1] if thermo else {},
        "eq_time_s": float(m.group(1)) if m else None,
        "eq_ratio_deck": float(m.group(2)) if m else None,
    }


def run_cost(work: Path) -> dict:
    """LIGGGHTS loop time, timesteps and particle-steps over every log of the work folder
    (the interrupted attempts' logs included: that work was done)."""
    secs = steps = psteps = 0.0
    for lg in sorted(work.rglob("log*.liggghts")):
        a, b, c = liggghts.loop_stats(lg)
        secs += a
        steps += b
        psteps += c
    return {"secs": secs, "steps": int(steps), "psteps": psteps}


def hand_on(eq_dir: Path, out: Path) -> None:
    """Copy the bed files the study needs next to the report (.part, then renamed)."""
    for name in ("bed.restart", "bed.data", "bed.dump", "contacts.dump"):
        tmp = out / (name + ".part")
        shutil.copyfile(eq_dir / name, tmp)
        tmp.replace(out / name)


def structure_report(plan: Plan, bed: dict) -> dict:
    """Porosity, fabric and equilibrium of the bed."""
    s, por, con, cr = plan.settings, bed["por"], bed["con"], bed["por"]["core_region"]
    return {
        "porosity_target": float(s["porosity"]),
        "porosity_core": por["porosity_core"],
        "porosity_bulk": por["porosity_bulk"],
        "particles_in_core": por["particles_in_core"],
        "core_radius_m": cr["radius_m"],
        "core_z_min_m": cr["z_min_m"],
        "core_z_max_m": cr["z_max_m"],
        "core_margin_m": cr["margin_m"],
        "surface_chamber_z_m": por["surface_chamber_z_m"],
        **({"core_plane_margin_m": cr["plane_margin_m"]} if "plane_margin_m" in cr else {}),
        "coordination_number": con.get("coordination_number_core", con["coordination_number_bulk"]),
        "coordination_number_bulk": con["coordination_number_bulk"],
        "contacts": con["contacts"],
        "rattler_fraction": con["rattler_fraction"],
        "mean_contact_force_N": con["mean_contact_force_N"],
        "unbalanced_force_ratio": bed["ubf"],
        "unbalanced_force_ratio_threshold": float(s["equilibrium_force_ratio"]),
        "equilibrium_reached": bool(bed["ubf"] < float(s["equilibrium_force_ratio"])),
        "unbalanced_force_ratio_deck": bed["eq_ratio_deck"],
        "kinetic_energy_J": bed["ke"],
        "kinetic_energy_thermo_J": bed["thermo_last"].get("KinEng"),
        "rotational_energy_J": bed["thermo_last"].get("erot"),
    }


def zone_masks(plan: Plan, atoms: dict) -> tuple[np.ndarray, np.ndarray]:
    """(fine, coarse) grains of the bed. The data file numbers the fine zone's
    grains first (ids 1..n_fine) and ids survive every restart; a uniform bed is
    all fine."""
    ids = atoms["id"]
    if plan.refinement is None:
        return np.ones(ids.size, bool), np.zeros(ids.size, bool)
    fine = ids <= int(np.sum(plan.zone == 0))
    return fine, ~fine


def refinement_report(plan: Plan, atoms: dict) -> dict:
    """Where the coarse and fine grains of a refined bed ended up (empty when uniform)."""
    if plan.refinement is None:
        return {}
    fine, coarse = zone_masks(plan, atoms)
    rho = np.hypot(atoms["x"], atoms["y"])
    r_f = float(plan.refinement["radius_m"])
    pc = plan.refinement["coarse_psd"]
    return plan.refinement_summary() | {
        "fine_lattice_m": float(plan.refinement["fine_lattice_m"]),
        "coarse_lattice_m": float(plan.refinement["coarse_lattice_m"]),
        # the interface after deposition: how far the zones mixed
        "fine_max_radial_m": float(rho[fine].max()),
        "coarse_min_radial_m": float(rho[coarse].min()) if coarse.any() else None,
        "coarse_inside_refinement_radius": int(np.sum(coarse & (rho < r_f))),
        "coarse_psd_ks_distance": psdmod.ks_distance(pc, 2 * atoms["radius"][coarse], by="mass") if coarse.any()
        else None,
        "porosity_measured_in": "the fine zone (radius refinement_radius_m - core margin)",
    }


def psd_report(plan: Plan, diam: np.ndarray, atoms: dict) -> dict:
    """The achieved grading against the target (the fine zone's, when refined)."""
    diam = diam[zone_masks(plan, atoms)[0]]
    d = np.sort(diam)
    return {
        "psd_scale_factor": float(plan.settings["psd_scale_factor"]),
        "truncate_below_mm_unscaled": float(plan.psd.truncate_below_mm),
        "psd_ks_distance": psdmod.ks_distance(plan.psd, diam, by="mass"),
        "psd_ks_distance_number": psdmod.ks_distance(plan.psd, diam, by="number"),
        "psd_target": plan.psd.to_dict(),
        "d50_m": plan.d50_m,
        "d50_achieved_m": float(d[np.searchsorted(np.cumsum(d**3) / np.sum(diam**3), 0.5)]),
        "cu": psdmod.cu(plan.psd),
        "r_min_m": float(atoms["radius"].min()),
        "r_max_m": float(atoms["radius"].max()),
    }


def study_interface_report(plan: Plan, surface_z_m: float) -> dict:
    """What the study decks need around bed.restart: types, timestep, chamber, contact law."""
    s, c, R = plan.settings, plan.contact, plan.chamber_radius_m
    return {
        "n_types": 2,
        "atom_types": {"sand": 1, "walls_and_penetrator": 2},
        "timestep_s": plan.timestep_s,
        "timestep_rule": "contact.timestep_fraction * sqrt(m_min / max(kn, ks)) of the smallest particle's "
                         "wall contact, kn = pi r_min E*, m_min at the scaled density (burrow/contact.py)",
        "density_scaling": float(s["density_scaling"]),
        "density_kg_m3": plan.density_kg_m3,
        "gravity_m_s2": plan.gravity_deck_m_s2,
        "gravity_physical_m_s2": float(s["gravity_m_s2"]),
        "chamber_radius_m": R,
        "chamber_diameter_m": 2 * R,
        "chamber_height_m": plan.chamber_height_m,
        "chamber_bottom_z_m": 0.0,
        "chamber_walls": "primitive: fix wall_side ... zcylinder R 0 0, fix wall_floor ... zplane 0, "
                         "fix wall_lid ... zplane chamber_height_m (type 2, model pfc/linear tangential history "
                         f"rolling_friction {c['rolling_model']})",
        "chamber_shell_diameters": plan.summary()["chamber_shell_diameters"],
        "shell_diameter_m": plan.shell_diameter_m,
        "shell_diameter_source": plan.penetrator_source,
        "surface_z_m": surface_z_m,
        "surface_definition": "mean over 2xD50 square columns (inside R - d_max) of the highest particle top z + r; "
                              "in a refined bed over the fine zone (R its radius, d_max its largest grain)",
        "skin_m": plan.skin_m,
        "box": "x, y in [-1.01 R, 1.01 R], z in [-0.01 R, H + 0.01 R], boundary f f f",
        "box_m": {"xlo": -1.01 * R, "xhi": 1.01 * R, "ylo": -1.01 * R, "yhi": 1.01 * R,
                  "zlo": -0.01 * R, "zhi": plan.chamber_height_m + 0.01 * R},
        "wall_fix_ids": {"side": "wall_side", "floor": "wall_floor", "lid": "wall_lid"},
        "effective_modulus_Pa": c["effective_modulus_Pa"],
        "kratio_kn_over_ks": c["kratio_kn_over_ks"],
        "friction_deg": c["friction_deg"],
        "friction": c["friction"],
        "wall_friction_deg": c["wall_friction_deg"],
        "wall_friction": c["wall_friction"],
        "rolling_friction": c["rolling_friction"],
        "normal_damping_ratio": c["normal_damping_ratio"],
        "shear_damping_ratio": c["shear_damping_ratio"],
        "pair_style": f"gran model pfc/linear tangential history rolling_friction {c['rolling_model']}",
    } | sym.record(plan.symmetry) | ({"mirror_walls": "primitive: fix wall_mx ... xplane 0 and/or fix wall_my ... "
                                     "yplane 0 (type 2, model pfc/linear tangential off rolling_friction off: "
                                     "frictionless, no rolling resistance)"} if sym.factor(plan.symmetry) > 1 else {})


def history_report(plan: Plan, best: dict, trials: list, bed: dict) -> dict:
    """How the bed was made: the tuning trials and the final friction and damping."""
    return {
        "deposition_friction_deg": best["friction_deg"],
        "deposition_trials": [{k: t[k] for k in ("friction_deg", "porosity_core", "porosity_bulk", "time_s")}
                              for t in trials],
        "damping_alpha": float(plan.settings["damping_alpha"]),
        "final_friction_matrix": bed["state"]["final_friction_matrix"],
        "damping_fixes_left": bed["state"]["damping_fixes_left"],
        "equilibrium_time_s": bed["eq_time_s"],
        "warnings": plan.warnings,
    }


def cost_report(cost: dict, wall_s: float, ranks: int) -> dict:
    return {
        "wall_time_s": wall_s,
        "liggghts_loop_time_s": cost["secs"],
        "timesteps_total": cost["steps"],
        "particle_steps": cost["psteps"],
        "particle_steps_per_s": cost["psteps"] / cost["secs"] if cost["secs"] > 0 else None,
        "mpi_ranks": ranks,
    }

"""Cross-field checks of the study-run settings (registered with burrow.config)."""
from __future__ import annotations

from burrow.config import ConfigError, register_check


def _multiple(value: float, unit: float) -> bool:
    k = round(value / unit)
    return k >= 1 and abs(value / unit - k) <= 1e-6 * max(1.0, k)


@register_check
def check_study_times(cfg: dict) -> None:
    """Every stage time and the restart interval are whole multiples of the force
    output interval, so each row of forces.csv falls on a step and the last row on
    the end of the stage."""
    if "output" not in cfg:
        return
    unit = float(cfg["output"]["force_interval_s"])
    times = [("output.restart_interval_s", cfg["output"]["restart_interval_s"]),
             ("penetration.duration_s", cfg["penetration"]["duration_s"]),
             ("burial.settle_s", cfg["burial"]["settle_s"]),
             ("opening.duration_s", cfg["opening"]["duration_s"]),
             ("uplift.duration_s", cfg["uplift"]["duration_s"])]
    if float(cfg["burial"]["relax_s"]) > 0:
        times.append(("burial.relax_s", cfg["burial"]["relax_s"]))
    for key, value in times:
        if not _multiple(float(value), unit):
            raise ConfigError(
                f"invalid setting {key}: {value} s is not a whole multiple of output.force_interval_s = "
                f"{unit:g} s (allowed: k x {unit:g} s, k = 1, 2, ...)")
    start = float(cfg["penetration"]["start_height_m"])
    depth = float(cfg["penetration"]["speed_m_s"]) * float(cfg["penetration"]["duration_s"]) - start
    if cfg["burial"]["tip_depth_m"] is None and depth <= 0:
        raise ConfigError(
            f"invalid setting penetration.start_height_m: {start} m leaves the tip above the surface at the "
            f"end of Set 1, where the burial puts it (allowed: < speed_m_s x duration_s = {depth + start:g} m)")


def _foot_diameter_mm(case: dict) -> float:
    """The shell's bottom diameter (= the cone's base) of a case's settings."""
    if case.get("shape") == "profile" and case.get("profile_mm"):
        return float(case["profile_mm"][0][1])
    return float(case.get("w3_mm", case.get("w1_mm")))


def stage_tip_depths(cfg: dict) -> dict:
    """The deepest tip depth of each driven stage, from the settings (m)."""
    pen = cfg["penetration"]
    depth_end = float(pen["speed_m_s"]) * float(pen["duration_s"]) - float(pen["start_height_m"])
    buried = depth_end if cfg["burial"]["tip_depth_m"] is None else float(cfg["burial"]["tip_depth_m"])
    return {"penetration": depth_end, "opening": buried, "uplift": buried}


@register_check
def check_inertial_number(cfg: dict) -> None:
    """Density scaling must keep every driven stage within study.max_inertial_number
    at the tip (estimated from the scaled PSD's D50 and the target porosity)."""
    if "study" not in cfg or "sample" not in cfg or float(cfg["study"]["mass_scaling"]) <= 1:
        return
    from burrow import inertial
    from burrow import psd as psdmod

    s = cfg["sample"]
    try:
        d50 = psdmod.d50(psdmod.scaled(float(s["psd_scale_factor"]), s["truncate_below_mm"])) * 1e-3
    except (ValueError, FileNotFoundError):
        return          # the sample's own check names the bad PSD setting
    rho_bed = float(cfg["contact"]["density_kg_m3"])  # the study's material (stages.study_density)
    diameter = min(_foot_diameter_mm(c) for c in cfg["cases"].values()) * 1e-3
    limit = float(cfg["study"]["max_inertial_number"])
    for stage, depth in stage_tip_depths(cfg).items():
        i = inertial.stage_inertial_number(cfg, stage, d50_m=d50, porosity=float(s["porosity"]),
                                           rho_bed_kg_m3=rho_bed, diameter_m=diameter, tip_depth_m=depth)
        if i is not None and i > limit:
            raise ConfigError(
                f"invalid setting study.mass_scaling: {cfg['study']['mass_scaling']:g} puts the {stage} at an "
                f"inertial number of {i:.3g} at the tip, above study.max_inertial_number = {limit:g} "
                f"(allowed: mass_scaling <= {max(1.0, float(cfg['study']['mass_scaling']) * (limit / i) ** 2):.3g}, "
                f"or raise study.max_inertial_number)")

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

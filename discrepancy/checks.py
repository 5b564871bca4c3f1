"""Cross-field checks of the discrepancy settings (registered with burrow.config)."""
from __future__ import annotations

from burrow.config import ConfigError, register_check


@register_check
def check_discrepancy(cfg: dict) -> None:
    d = cfg.get("discrepancy")
    if not d:
        return
    if not any(abs(float(x) - 1.0) < 1e-12 for x in d["free_levels"]):
        raise ConfigError(
            f"invalid setting discrepancy.free_levels: {d['free_levels']} (allowed: must include 1, "
            "the configured E*, where the effects and the extra seeds are run)")
    if d["seed"] in d["noise_seeds"]:
        raise ConfigError(
            f"invalid setting discrepancy.noise_seeds: {d['noise_seeds']} contains discrepancy.seed = "
            f"{d['seed']} (allowed: seeds other than it, or the DEM spread would read 0)")
    clash = sorted(set(d["verify_seeds"]) & ({d["seed"]} | set(d["noise_seeds"])))
    if clash:
        raise ConfigError(
            f"invalid setting discrepancy.verify_seeds: {d['verify_seeds']} shares {clash} with discrepancy.seed "
            f"or discrepancy.noise_seeds (allowed: packings that neither the fits nor the noise floor use)")
    det = (d.get("detection") or {}).get("seeds", [])
    if d["seed"] in det:
        raise ConfigError(
            f"invalid setting discrepancy.detection.seeds: {det} contains discrepancy.seed = {d['seed']} "
            "(allowed: other packings; the design seed's runs are used beside them)")
    mu = float(d["baseline"]["friction_deg"])
    for off in d["effects"]["friction"]["levels"]:
        if not 0.0 < mu + float(off) <= 60.0:
            raise ConfigError(
                f"invalid setting discrepancy.effects.friction.levels: {off} makes the friction angle "
                f"{mu + float(off)} deg with baseline.friction_deg = {mu} (allowed: angles in (0, 60])")
    kr = float(d["baseline"]["kratio"])
    for m in d["effects"]["stiffness"]["levels"]:
        if not 0.1 <= kr * float(m) <= 100.0:
            raise ConfigError(
                f"invalid setting discrepancy.effects.stiffness.levels: {m} makes kratio {kr * float(m)} "
                f"with baseline.kratio = {kr} (allowed: kratio in [0.1, 100])")
    e = float(d["baseline"]["void_ratio"])
    for off in d["effects"]["packing"]["levels"]:
        if not 0.3 <= e + float(off) <= 1.5:
            raise ConfigError(
                f"invalid setting discrepancy.effects.packing.levels: {off} makes the box void ratio "
                f"{e + float(off):.3f} with baseline.void_ratio = {e} (allowed: void ratios in [0.3, 1.5])")

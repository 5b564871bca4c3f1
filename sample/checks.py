"""Cross-field checks of the `sample` settings, run when the configuration loads.

Bad settings stop here, before LIGGGHTS starts, with the setting named:
porosity outside (0.3, 0.6), a scale factor <= 0, a chamber no wider than the
largest shell (or shorter than the penetrator), a particle count that does not
fit the given chamber, an expansion porosity not above the target, a bed too
small for its measuring region (the bed minus core_margin_d50 x D50 from the
wall, the floor and the surface: empty, the bed's porosity could not be measured
after the whole deposition; in a cut domain, also core_plane_margin_d50 x D50 from
each mirror plane).
"""
from __future__ import annotations

import math

from burrow import psd as psdmod
from burrow import symmetry as sym
from burrow.config import ConfigError, register_check
from sample import measure
from sample.plan import check_settings, geometry


@register_check
def check_sample(cfg: dict) -> None:
    if "sample" in cfg:
        check_settings(cfg)
        check_measuring_region(cfg)


def check_measuring_region(cfg: dict) -> None:
    """The measuring region of the expected bed is not empty (sample.measure.porosities)."""
    s = cfg["sample"]
    p = psdmod.scaled(float(s["psd_scale_factor"]), s["truncate_below_mm"])
    d50 = psdmod.d50(p) * 1e-3
    geo = geometry(cfg, int(s["particles"]) * psdmod.mean_volume_m3(p), p.d_max_mm * 1e-3)
    radius = geo["R"] if s.get("refinement_radius_m") is None else min(geo["R"], float(s["refinement_radius_m"]))
    m = float(s["core_margin_d50"]) * d50
    if radius - m <= 0 or geo["h_bed"] - 2 * m <= 0:
        raise ConfigError(
            f"invalid setting sample.particles: {s['particles']} particles make a bed {2 * geo['R']:.3g} m across and "
            f"{geo['h_bed']:.3g} m high, with no measuring region left inside sample.core_margin_d50 = "
            f"{s['core_margin_d50']:g} x D50 ({m:.3g} m) of its wall, floor and surface (measuring radius "
            f"{radius:.3g} m) (allowed: more particles, a smaller core_margin_d50, or a wider chamber_diameter_m)")
    mode = sym.mode_of(cfg)
    if mode != sym.DEFAULT:
        mp = float(s["core_plane_margin_d50"]) * d50
        if measure.segment_area(radius - m, mp, mode) <= 0:
            raise ConfigError(
                f"invalid setting sample.core_plane_margin_d50: {s['core_plane_margin_d50']:g} x D50 ({mp:.3g} m) "
                f"from each mirror plane leaves no measuring region in the {mode} domain's core of radius "
                f"{radius - m:.3g} m (allowed: below {(radius - m) / d50 / (1.0 if mode == 'half' else math.sqrt(2)):.3g}"
                f" x D50, or a wider measuring radius)")

"""The sweep's shapes: the ``sweep:`` settings turned into case entries.

One rule in w2 (meshes/profile.py): with w1 = w3 and ls fixed, w2 > w1 is the
truncated prolate spheroid (w2 = 29 mm is the paper's case 2 exactly), w2 = w1 the
cylinder (case 1), w2 < w1 the waisted shell, the spheroid's arc of the same
|w2 - w1| mirrored about the end radius. The foot is the paper's cone of length
``foot_lc_mm``, or, per entry of ``foot_half_angles_deg``, the cone of that half-angle
on the w3 base.
"""
from __future__ import annotations

import math

from burrow.config import ConfigError, register_check
from meshes.profile import Penetrator, penetrator

METHODS = ("push", "remove")


def _tag(x: float) -> str:
    """A number as it may appear in a file name: 29 -> '29', 29.5 -> '29p5'."""
    return f"{x:g}".replace(".", "p").replace("-", "m")


def shape_name(w2_mm: float, half_angle_deg: float | None = None) -> str:
    name = f"w2_{_tag(w2_mm)}mm"
    return name if half_angle_deg is None else f"{name}_foot{_tag(half_angle_deg)}deg"


def shape_entry(sw: dict, w2_mm: float, half_angle_deg: float | None = None) -> dict:
    """The case entry (meshes/profile.py) of one shape of the family."""
    w1 = float(sw["w1_mm"])
    shape = "spheroid" if w2_mm > w1 else ("cylinder" if w2_mm == w1 else "waisted")
    if half_angle_deg is None:
        lc = float(sw["foot_lc_mm"])
    else:
        lc = 0.5 * w1 / math.tan(math.radians(half_angle_deg))
    label = f"w2 = {w2_mm:g} mm" + ("" if half_angle_deg is None else f", foot {2 * half_angle_deg:g} deg")
    return {"shape": shape, "label": label, "w1_mm": w1, "w2_mm": float(w2_mm), "w3_mm": w1,
            "ls_mm": float(sw["ls_mm"]), "lc_mm": lc}


def shape_cases(sw: dict) -> dict[str, dict]:
    """{shape name: case entry} of the sweep, in the order of the settings (w2, then angle)."""
    angles = sw.get("foot_half_angles_deg")
    out = {}
    for w2 in sw["w2_mm"]:
        for a in (angles or [None]):
            out[shape_name(w2, a)] = shape_entry(sw, w2, a)
    return out


def shapes(sw: dict, tip_z_m: float = 0.0) -> dict[str, Penetrator]:
    """The sweep's shapes, checked: a bad one raises ConfigError naming its setting."""
    angles = sw.get("foot_half_angles_deg") or [None]
    out = {}
    for i, w2 in enumerate(sw["w2_mm"]):
        for j, a in enumerate(angles):
            name = shape_name(w2, a)
            if name in out:
                raise ConfigError(f"invalid setting sweep.w2_mm[{i}]: {w2:g} is given twice (allowed: distinct values)")
            where = f"sweep.w2_mm[{i}]" + ("" if a is None else f" x sweep.foot_half_angles_deg[{j}]")
            try:
                out[name] = penetrator(shape_entry(sw, w2, a), name, tip_z_m, where=where)
            except ConfigError as err:
                raise ConfigError(f"invalid setting {err}") from err
    return out


def burial_method(cfg: dict) -> str:
    """The sweep's burial method: sweep.burial_method, or burial.method when it is null."""
    m = cfg["sweep"].get("burial_method") or cfg["burial"]["method"]
    if m not in METHODS:
        raise ConfigError(f"invalid setting sweep.burial_method: {m!r} (allowed: {', '.join(METHODS)}, or null)")
    return m


def paper_case(cfg: dict, p: Penetrator) -> str | None:
    """The study case (cases:) with exactly this shape, e.g. w2 = 29 mm -> case2; None if none."""
    tol = 1e-9
    for name, case in (cfg.get("cases") or {}).items():
        q = penetrator(case, name)
        same = (q.shape == p.shape and all(abs(getattr(q, k) - getattr(p, k)) <= tol
                                          for k in ("ls", "lc", "r_bottom", "r_top", "r_max", "a", "c")))
        if same:
            return name
    return None


def study_settings(cfg: dict, study_keys) -> dict:
    """The study-run settings of the sweep: the shapes as the cases, its burial method."""
    out = {k: cfg[k] for k in study_keys}
    out["cases"] = shape_cases(cfg["sweep"])
    out["burial"] = dict(cfg["burial"], method=burial_method(cfg))
    return out


def one_shape(run_cfg: dict, name: str) -> dict:
    """The study-run settings of one shape: its case entry only (so another shape's
    settings are no parameter of its jobs)."""
    return dict(run_cfg, cases={name: run_cfg["cases"][name]})


@register_check
def check_sweep(cfg: dict) -> None:
    """Every sweep shape is a valid shell, and the burial method is known (before any job)."""
    if cfg.get("sweep") is None:
        return
    shapes(cfg["sweep"])
    burial_method(cfg)

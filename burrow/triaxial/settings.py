"""The triaxial test's settings: the configuration it reads, its parameters and
presets, and the checks on its inputs (all before any run)."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

from burrow import REPO
from burrow import config as burrow_config
from burrow import contact
from burrow import psd as burrow_psd

DECK = REPO / "liggghts_inputs" / "in.triaxial.liggghts"
#: the deck of each specimen cell (calibration.presets.*.cell)
CELL_DECKS = {"walled": DECK, "periodic": REPO / "liggghts_inputs" / "in.triaxial_periodic.liggghts"}
CACHE_ROOT = REPO / "results" / "calibration" / "cache"
CURVE_COLUMNS = ("axial_strain", "volumetric_strain", "deviator_kPa", "mean_kPa", "sigma3_kPa")

#: The parameter keys simulate() accepts (each optional).
PARAM_KEYS = (
    "effective_modulus_Pa",
    "kratio",
    "friction_deg",
    "rolling_friction",
    "cohesion_energy_density_J_m3",
    "normal_damping_ratio",
    "shear_damping_ratio",
    "local_damping",
    "void_ratio",
)

#: Allowed ranges (inclusive unless noted), checked before any run.
PARAM_RANGES = {
    "effective_modulus_Pa": (1e5, 1e12),
    "kratio": (1e-3, 1e3),
    "friction_deg": (0.0, 89.0),
    "rolling_friction": (0.0, 10.0),
    "cohesion_energy_density_J_m3": (0.0, 1e12),
    "normal_damping_ratio": (0.0, 1.0),
    "shear_damping_ratio": (0.0, 1.0),
    "local_damping": (0.0, 0.99),
    "void_ratio": (0.3, 1.5),
}


class TriaxialError(ValueError):
    """Bad input of a triaxial test: names the setting and the allowed range."""


class TriaxialRunError(RuntimeError):
    """A triaxial run that ran but failed physically (the specimen never reached sigma3)."""


# the validated pipeline configuration, set once per process (Snakemake hands its own)
_CFG: dict | None = None


def load_cfg() -> dict:
    """The validated pipeline configuration (cached per process)."""
    global _CFG
    if _CFG is None:
        _CFG = burrow_config.load()
    return _CFG


def set_cfg(cfg: dict) -> None:
    """Use this (already validated) configuration, e.g. Snakemake's CFG with --config overrides."""
    global _CFG
    _CFG = cfg


def default_params(cfg: dict | None = None) -> dict:
    """Parameter defaults: contact law from ``contact``, specimen from ``calibration``."""
    cfg = cfg or load_cfg()
    c = cfg["contact"]
    return {
        "effective_modulus_Pa": float(c["effective_modulus_Pa"]),
        "kratio": contact.kratio_of(c),
        "friction_deg": float(c["friction_deg"]),
        "rolling_friction": float(c["rolling_friction"]),
        "cohesion_energy_density_J_m3": 0.0,
        "normal_damping_ratio": float(c.get("normal_damping_ratio", 0.0)),
        "shear_damping_ratio": float(c.get("shear_damping_ratio", 0.0)),
        "local_damping": 0.0,
        "void_ratio": float(cfg["calibration"]["void_ratio"]),
    }


def normalise_params(params: Mapping | None, cfg: dict | None = None) -> dict:
    """Defaults filled in, unknown keys and out-of-range values refused."""
    params = dict(params or {})
    unknown = sorted(set(params) - set(PARAM_KEYS))
    if unknown:
        raise ValueError(
            f"unknown triaxial parameter(s) {', '.join(unknown)} (allowed: {', '.join(PARAM_KEYS)})"
        )
    out = default_params(cfg)
    for k, v in params.items():
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise TriaxialError(f"triaxial parameter {k} = {v!r} is not a number") from None
        lo, hi = PARAM_RANGES[k]
        if not (math.isfinite(v) and lo <= v <= hi):
            raise TriaxialError(f"triaxial parameter {k} = {v} out of range (allowed: [{lo}, {hi}])")
        out[k] = v
    # round so that a cache key does not depend on float noise
    return {k: float(f"{out[k]:.10g}") for k in PARAM_KEYS}


def resolve_preset(preset: str | Mapping = "quick", cfg: dict | None = None) -> dict:
    """A preset as a full dict (named presets from ``calibration.presets``).

    A dict may name a base preset under ``"base"`` (default quick) and override
    any of its settings; it is validated against the preset schema.
    """
    cfg = cfg or load_cfg()
    presets = cfg["calibration"]["presets"]
    if isinstance(preset, str):
        if preset not in presets:
            raise TriaxialError(f"unknown triaxial preset {preset!r} (allowed: {', '.join(presets)})")
        out = dict(presets[preset])
        out["name"] = preset
        return out
    over = dict(preset)
    base = over.pop("base", "quick")
    name = over.pop("name", f"{base}+custom")
    raw = {"calibration": {"presets": {base: burrow_config.deep_merge(presets[base], over)}}}
    schema = burrow_config.load_schema()
    sub = {"$schema": schema["$schema"], "definitions": schema["definitions"],
           **schema["properties"]["calibration"]}
    errors = sorted(burrow_config._Validator(sub).iter_errors(raw["calibration"]),
                    key=lambda e: list(e.absolute_path))
    if errors:
        raise TriaxialError("\n".join(burrow_config._describe(e) for e in errors))
    out = raw["calibration"]["presets"][base]
    out["name"] = name
    return out


# ------------------------------------------------------------------ loading rate
def strain_rate(preset: Mapping, sigma3_kPa: float, d50: float, rho: float) -> tuple[float, float]:
    """(axial strain rate 1/s, inertial number) of the preset at sigma3."""
    p = sigma3_kPa * 1e3
    if preset.get("strain_rate_per_s"):
        rate = float(preset["strain_rate_per_s"])
        inertial = rate * d50 * math.sqrt(rho / p)
    else:
        inertial = float(preset["inertial_number"])
        rate = inertial * math.sqrt(p / rho) / d50
    return rate, inertial


def check_inputs(sigma3_kPa, preset: Mapping, cfg: dict, d50: float | None = None) -> None:
    """Refuse a non-positive confining stress or a dynamic (too fast) test."""
    try:
        s3 = float(sigma3_kPa)
    except (TypeError, ValueError):
        raise TriaxialError(f"sigma3_kPa = {sigma3_kPa!r} is not a number") from None
    if not (math.isfinite(s3) and s3 > 0):
        raise TriaxialError(f"confining stress sigma3_kPa = {sigma3_kPa} (allowed: > 0 kPa)")
    rho = float(cfg["contact"]["density_kg_m3"])
    if d50 is None:
        d50 = burrow_psd.d50(burrow_psd.scaled(1.0, preset["truncate_below_mm"])) * 1e-3
    rate, inertial = strain_rate(preset, s3, d50, rho)
    imax = float(cfg["calibration"]["max_inertial_number"])
    if inertial > imax:
        raise TriaxialError(
            f"strain rate {rate:.4g} 1/s at sigma3 = {s3} kPa gives inertial number I = {inertial:.3g}: "
            f"the test would be dynamic (allowed: I <= calibration.max_inertial_number = {imax}; "
            f"lower calibration.presets.{preset.get('name', '?')}.strain_rate_per_s or inertial_number)"
        )


def cell_of(preset: Mapping) -> str:
    """The preset's specimen cell (calibration.presets.*.cell; walled when unset)."""
    return preset.get("cell", "walled")


def deck_of(preset: Mapping) -> Path:
    """The deck that runs this preset's specimen cell."""
    return CELL_DECKS[cell_of(preset)]

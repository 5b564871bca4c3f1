"""The contact law's numbers, stated once (SPEC.md section 3; custom_models/README.md).

PFC's linear model with stiffnesses from the deformability method, as the
engine's ``pfc/linear`` computes them:

    kn = pi rbar^2 E* / L
         particle-particle: rbar = min(R1, R2), L = R1 + R2
         particle-wall:     rbar = L = R
    ks = kn / kratio                 kratio = kn/ks (PFC's convention)
    kr = ks Rbar^2                   Rbar = R1 R2 / (R1 + R2) (wall: R)

Timestep (issue 11, lever 1): the stiffest contact of the lightest grain, i.e. the
smallest grain on a wall (a pair contact of that grain is always softer), with
ks where it is the stiffer spring:

    dt = timestep_fraction * sqrt(m_min / max(kn_wall(r_min), ks_wall(r_min)))

m_min at the density the engine integrates with (density scalings included).
Every stage calls these functions; none keeps its own copy.
"""
from __future__ import annotations

import math

#: the readings of the paper's stiffness ratio (``contact.stiffness_ratio_reading``)
READINGS = ("ks_over_kn", "kn_over_ks")
#: the rolling resistance model of the study's law (PFC's rrlinear, custom_models/)
ROLLING_MODEL = "rrlinear"
ROLLING_MODELS = ("rrlinear", "epsd2", "off")


class ContactLawError(ValueError):
    """A contact-law setting outside its allowed values; the message names it."""


def kratio(stiffness_ratio: float, reading: str) -> float:
    """PFC's kratio = kn/ks (what the engine's ``stiffnessRatio`` takes) from the
    configured ratio and how it is read."""
    r = float(stiffness_ratio)
    if not (math.isfinite(r) and r > 0):
        raise ContactLawError(f"invalid setting contact.stiffness_ratio = {stiffness_ratio!r} (allowed: > 0)")
    if reading == "ks_over_kn":
        return 1.0 / r
    if reading == "kn_over_ks":
        return r
    raise ContactLawError(f"invalid setting contact.stiffness_ratio_reading = {reading!r} "
                          f"(allowed: {', '.join(READINGS)})")


#: where a study run's contact parameters come from (``study.contact``)
CONTACT_SOURCES = ("table1", "calibrated")


def calibrated(contact: dict, calibration: dict) -> dict:
    """The ``contact`` section with the calibration's most probable values (``study.contact:
    calibrated``): E*, friction, rolling resistance and the stiffness-ratio reading from
    calibration.json's ``fitted``; everything else (density, wall friction, timestep
    fraction, rolling model) as configured."""
    f = calibration["fitted"]
    out = dict(contact)
    out.update(effective_modulus_Pa=float(f["effective_modulus_Pa"]), friction_deg=float(f["friction_deg"]),
               rolling_friction=float(f["rolling_friction"]), stiffness_ratio_reading=str(f["stiffness_ratio_reading"]))
    k = kratio_of(out)
    if not math.isclose(k, float(f["kratio_kn_over_ks"]), rel_tol=1e-9):
        raise ContactLawError(
            f"invalid setting study.contact = calibrated: the calibration's kratio {f['kratio_kn_over_ks']} is not "
            f"contact.stiffness_ratio = {contact['stiffness_ratio']} read as {f['stiffness_ratio_reading']} ({k})")
    return out


def kratio_of(contact: dict) -> float:
    """kratio from a configuration's ``contact`` section."""
    return kratio(contact["stiffness_ratio"], contact.get("stiffness_ratio_reading", "ks_over_kn"))


def kn_pair(r1: float, r2: float, e_star: float) -> float:
    """Normal stiffness of a particle-particle contact (N/m)."""
    rbar = min(r1, r2)
    return math.pi * rbar ** 2 * e_star / (r1 + r2)


def kn_wall(r: float, e_star: float) -> float:
    """Normal stiffness of a particle-wall contact (N/m): rbar = L = r."""
    return math.pi * r * e_star


def ks(kn: float, kratio_: float) -> float:
    """Shear stiffness from the normal one and kratio = kn/ks."""
    return kn / kratio_


def rolling_radius(r1: float, r2: float | None = None) -> float:
    """Rbar of the rolling law: R1 R2/(R1 + R2), or R1 on a wall (r2 None)."""
    return r1 if r2 is None else r1 * r2 / (r1 + r2)


def kr(ks_: float, r1: float, r2: float | None = None) -> float:
    """Rolling stiffness ks Rbar^2 (N m/rad)."""
    return ks_ * rolling_radius(r1, r2) ** 2


def critical_stiffness(r_min: float, e_star: float, kratio_: float) -> float:
    """max(kn, ks) of the smallest grain's wall contact, its stiffest spring."""
    kn = kn_wall(r_min, e_star)
    return max(kn, ks(kn, kratio_))


def sphere_mass(r: float, density: float) -> float:
    return 4.0 / 3.0 * math.pi * r ** 3 * density


def timestep(fraction: float, r_min: float, density: float, e_star: float, kratio_: float) -> float:
    """fraction x sqrt(m_min / k): the lightest grain against its stiffest contact.

    ``density`` is the one the engine integrates with (scalings included)."""
    return float(fraction) * math.sqrt(sphere_mass(r_min, density) / critical_stiffness(r_min, e_star, kratio_))


def rolling_model(contact: dict) -> str:
    """The rolling resistance model named by ``contact.rolling_model`` (rrlinear when absent)."""
    name = contact.get("rolling_model", ROLLING_MODEL)
    if name not in ROLLING_MODELS:
        raise ContactLawError(f"invalid setting contact.rolling_model = {name!r} "
                              f"(allowed: {', '.join(ROLLING_MODELS)})")
    return name


def damped(contact: dict) -> bool:
    """Whether the contact dashpot (criticalDamping) is on: a damping ratio > 0."""
    return float(contact.get("normal_damping_ratio", 0)) > 0 or float(contact.get("shear_damping_ratio", 0)) > 0


def deck_variables(contact: dict, rolling: str | None = None) -> dict:
    """The contact law as the decks' -var values, in the one vocabulary of every
    deck: emod (E*), kratio (kn/ks, PFC's), mu_pp and mu_pw (tan of the
    friction angles), mu_r, rolling (the rolling model), damping / crit /
    beta_n / beta_s (the dashpot). ``rolling`` overrides the configured model
    (a stage runs with the model its bed was made with)."""
    on = damped(contact)
    return {
        "emod": float(contact["effective_modulus_Pa"]),
        "kratio": kratio_of(contact),
        "mu_pp": math.tan(math.radians(float(contact["friction_deg"]))),
        "mu_pw": math.tan(math.radians(float(contact["wall_friction_deg"]))),
        "mu_r": float(contact["rolling_friction"]),
        "rolling": rolling or rolling_model(contact),
        "damping": int(on),
        "beta_n": float(contact.get("normal_damping_ratio", 0.0)),
        "beta_s": float(contact.get("shear_damping_ratio", 0.0)),
        "crit": "on" if on else "off",
    }

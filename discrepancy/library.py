"""The library of effects a DEM model of sand can lack, and the baseline they are added to.

The baseline is "spheres with friction only": Coulomb friction at a fixed
interparticle angle, no rolling resistance, no cohesion, no damping during
shearing. Its own free parameter is the contact modulus E* (the one value every
DEM calibration refits, because the contact stiffness of scaled-up spheres has
no direct laboratory counterpart). E* is refitted for the baseline and again,
jointly with the effect's own parameter, for every candidate, so each candidate
gets the same budget and none wins because the baseline was badly fitted.

Because the baseline does *not* refit friction, "a change of interparticle
friction" is a genuine candidate: its parameter is the friction angle, which
the baseline keeps at its configured value. Likewise the baseline's modulus is
its free parameter, so the `stiffness` candidate changes the *other* contact
modulus, the shear stiffness (ks = kn / kratio, kratio free).

Every effect is one switch with one parameter ``theta``; ``theta_off`` is the
value at which the candidate *is* the baseline, so the baseline's runs are
shared by every candidate's design.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

#: the model's parameter names (burrow.triaxial.simulate)
MODEL_KEYS = ("effective_modulus_Pa", "kratio", "friction_deg", "rolling_friction",
              "cohesion_energy_density_J_m3", "normal_damping_ratio", "shear_damping_ratio",
              "local_damping", "void_ratio")

#: what "spheres with friction only" switches off
BASELINE_OFF = {
    "rolling_friction": 0.0,
    "cohesion_energy_density_J_m3": 0.0,
    "normal_damping_ratio": 0.0,
    "shear_damping_ratio": 0.0,
    "local_damping": 0.0,
}


@dataclass(frozen=True)
class Effect:
    """One candidate effect: a named switch with one parameter."""

    name: str
    parameter: str                 # the name of theta in reports
    unit: str
    note: str                      # a short physical note
    theta_off: Callable[[dict], float]   # theta at which the model is the baseline
    apply: Callable[[dict, float], dict]  # params with the effect at theta
    log: bool = False              # design and fit in log(theta)
    reported: Callable[[dict, float], dict] = field(default=None)  # model values to report
    #: the range theta can physically take; the adaptive design extends its levels up to it
    physical: tuple[float, float] = (0.0, float("inf"))

    def params(self, base: dict, theta: float) -> dict:
        return self.apply(dict(base), float(theta))

    def report(self, fitted: dict, theta: float) -> dict:
        out = {self.parameter: float(theta)}
        if self.reported is not None:
            out.update(self.reported(fitted, float(theta)))
        return out


def _set(key):
    def apply(p, t):
        p[key] = t
        return p
    return apply


def _cohesion(p, t):
    # theta = k / E*: the dimensionless SJKR strength. With linear springs the
    # SJKR force k*A_contact grows with the overlap like the spring force, so
    # its effect is set by k/E*, not by k alone; designing in k/E* keeps every
    # design point equally far from the k >= E*/2 limit where the net normal
    # stiffness vanishes.
    p["cohesion_energy_density_J_m3"] = t * p["effective_modulus_Pa"]
    return p


def _damping(p, t):
    p["normal_damping_ratio"] = t
    p["shear_damping_ratio"] = t
    return p


EFFECTS: dict[str, Effect] = {e.name: e for e in [
    Effect(
        "rolling_resistance", "rolling_friction", "-",
        "Grain shape. Angular, elongated grains resist rolling; spheres roll freely. "
        "A rolling moment capped at mu_r Rbar |Fn| (the deck's rolling-resistance law, PFC "
        "rrlinear) stands for shape: it raises the peak strength and the dilatancy strongly.",
        theta_off=lambda b: 0.0, apply=_set("rolling_friction"),
        # mu_r = rolling moment / (Rbar Fn): 1 = a lever arm of a whole radius
        physical=(0.0, 1.0),
    ),
    Effect(
        "cohesion", "cohesion_over_modulus", "-",
        "Bonding or capillary attraction between grains (LIGGGHTS SJKR: an attractive normal "
        "force k A_contact while in contact, k = cohesion energy density). Theta = k/E*. "
        "With linear springs the SJKR force scales with the overlap, so it acts like a softer "
        "spring with a higher friction limit, not as a tensile intercept.",
        theta_off=lambda b: 0.0, apply=_cohesion,
        reported=lambda f, t: {"cohesion_energy_density_J_m3": t * f["effective_modulus_Pa"]},
        # k/E* < 0.5 keeps the net normal stiffness positive (0.4 for unequal radii)
        physical=(0.0, 0.4),
    ),
    Effect(
        "friction", "friction_deg", "deg",
        "A change of the interparticle friction angle (surface roughness, mineralogy). The baseline "
        "keeps its configured angle; this candidate frees it. It raises the peak and the residual "
        "strength together, the dilatancy less.",
        theta_off=lambda b: b["friction_deg"], apply=_set("friction_deg"),
        physical=(0.0, 60.0),
    ),
    Effect(
        "stiffness", "kratio", "-",
        "A change of contact modulus beyond the baseline's own E*: the shear stiffness "
        "ks = kn / kratio (kratio free). It changes the initial slope and the early volumetric "
        "response, barely the peak.",
        theta_off=lambda b: b["kratio"], apply=_set("kratio"), log=True,
        # kratio = kn/ks >= 1: a non-negative Poisson's ratio of the packing
        physical=(1.0, 100.0),
    ),
    Effect(
        "damping", "contact_damping_ratio", "-",
        "Energy loss at contacts (viscous contact damping, beta = normal = shear critical-damping "
        "ratio; restitution e = exp(-pi beta / sqrt(1 - beta^2))). In a quasi-static test it should "
        "change little: its failure to help is itself a check that the test is quasi-static.",
        theta_off=lambda b: 0.0, apply=_damping,
        physical=(0.0, 0.9),
    ),
    Effect(
        "packing", "void_ratio", "-",
        "The specimen's packing state: the void ratio of the box the specimen is grown in before "
        "it is consolidated (burrow.triaxial.specimen). A void ratio says how dense a sand is only "
        "against its own e_min/e_max, and spheres pack denser than angular grains, so the sand's e0 "
        "may be a looser state for spheres than it reads. A looser box lowers the peak and the "
        "dilatancy and makes the specimen contract first; boxes looser than jamming all relax to "
        "the model's e_max.",
        theta_off=lambda b: b["void_ratio"], apply=_set("void_ratio"),
        # the triaxial model's own range of box void ratios (burrow.triaxial.settings)
        physical=(0.3, 1.5),
    ),
]}

#: the baseline's free parameter (refitted for the baseline and every candidate)
FREE = "effective_modulus_Pa"


def baseline_params(base: dict) -> dict:
    """The baseline model: the configured values with every effect switched off."""
    missing = [k for k in ("effective_modulus_Pa", "kratio", "friction_deg") if k not in base]
    if missing:
        raise KeyError(f"baseline configuration lacks {missing}")
    p = dict(base)
    p.update(BASELINE_OFF)
    return p


def design_levels(effect: Effect, base: dict, levels: list[float]) -> np.ndarray:
    """The effect's design levels of theta (the `theta_off` level is always included).

    ``levels`` are absolute theta values for effects that start from zero, and
    multipliers (log effects) or offsets (friction) of the baseline value for
    the others, as the configuration documents.
    """
    off = effect.theta_off(base)
    if effect.log:
        vals = [off * float(m) for m in levels]
    elif off != 0.0:
        vals = [off + float(d) for d in levels]
    else:
        vals = [float(v) for v in levels]
    vals = sorted(set(np.round(vals + [off], 12)))
    return np.array(vals, float)

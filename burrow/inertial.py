"""The inertial number of a study stage: is the flow at the penetrator quasi-static?

I = gamma_dot d sqrt(rho_s / p) (GDR MiDi 2004; da Cruz et al. 2005): the ratio of
the time a grain takes to rearrange under the pressure p to the time of the
imposed shearing. I below about 1e-3 is quasi-static, up to about 1e-2 the
forces still barely depend on the rate, above that they grow with it.

One rule for every stage with an imposed speed, evaluated at the tip:

* gamma_dot = v / D: the imposed speed over the penetrator's diameter D (for the
  opening, the radial rate over the radius, 2 v_r / D);
* d = D50 of the bed; rho_s = the particle density the stage runs with (density
  scaling included: this is what density scaling raises);
* p = the geostatic vertical stress at the tip's deepest depth in the stage,
  (1 - n) rho_bed g z, known before anything runs. The grains at the cone feel
  more (q_c), so this I errs on the dynamic side; the summary also gives I with
  the measured q_c.
"""
from __future__ import annotations

import math

#: stages whose motion is imposed, and the speed setting that drives them
DRIVEN = {"penetration": ("penetration", "speed_m_s"), "opening": ("opening", "rate_m_s"),
          "uplift": ("uplift", "speed_m_s")}


def inertial_number(shear_rate_s: float, d_m: float, rho_kg_m3: float, pressure_Pa: float) -> float:
    """I = gamma_dot d sqrt(rho / p); infinite at zero pressure."""
    if pressure_Pa <= 0:
        return math.inf
    return shear_rate_s * d_m * math.sqrt(rho_kg_m3 / pressure_Pa)


def geostatic_stress(porosity: float, rho_bed_kg_m3: float, depth_m: float, gravity_m_s2: float = 9.81) -> float:
    """Vertical stress of a dry bed at a depth, (1 - n) rho g z (Pa)."""
    return (1.0 - porosity) * rho_bed_kg_m3 * gravity_m_s2 * max(depth_m, 0.0)


def shear_rate(stage: str, speed_m_s: float, diameter_m: float) -> float:
    """The imposed shear rate of a stage: v / D, or 2 v_r / D for the opening."""
    return (2.0 if stage == "opening" else 1.0) * abs(speed_m_s) / diameter_m


def stage_inertial_number(cfg: dict, stage: str, *, d50_m: float, porosity: float, rho_bed_kg_m3: float,
                          diameter_m: float, tip_depth_m: float, gravity_m_s2: float = 9.81) -> float | None:
    """I of one stage at the tip (None for a stage with no imposed speed).

    rho_bed is the bed's particle density; the stage runs at rho_bed x
    study.mass_scaling with gravity / mass_scaling, so p is unchanged and I
    grows with the square root of the scaling."""
    if stage not in DRIVEN:
        return None
    section, key = DRIVEN[stage]
    rho = rho_bed_kg_m3 * float(cfg["study"]["mass_scaling"])
    p = geostatic_stress(porosity, rho_bed_kg_m3, tip_depth_m, gravity_m_s2)
    return inertial_number(shear_rate(stage, float(cfg[section][key]), diameter_m), d50_m, rho, p)

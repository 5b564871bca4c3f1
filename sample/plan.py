"""From settings to a preparation plan: PSD draw, chamber, generation lattice, timestep.

Everything a deck needs is derived here, in Python, before LIGGGHTS starts, and
every bad setting raises :class:`burrow.config.ConfigError` naming it.

Geometry (z up, chamber axis = z axis, bottom at z = 0):

* solid volume Vs = sum of the drawn particle volumes; expected bed volume
  Vs / (1 - porosity); when ``chamber_diameter_m`` is null, D follows from
  bed height = ``bed_height_to_diameter`` x D.
* generation: a simple cubic lattice of spacing a inside the cylinder, centres at
  least r_max from every wall; a is chosen so that the particles at FULL radius
  would fill the lattice region at ``expansion_porosity``; the N particles take N
  lattice sites at random (seeded) and start at radius s0 x final with s0 x d_max
  = 0.95 a, so nothing overlaps at the start.
* chamber height: given, or the larger of the generation height and 1.15 x the
  expected bed height + headroom (headroom defaults to the longest penetrator +
  d_max), so that a penetrator with its tip at the surface fits under the lid.

Local particle refinement (issue 11, lever 3; McDowell, Falagush & Yu 2012): with
``refinement_radius_m`` set, the bed keeps the uniform bed's chamber and solid
volume (from ``particles``), but only the grains within that radius of the axis
keep the PSD x ``psd_scale_factor``; those beyond it are the same grading x
``coarse_factor`` more (fewer grains for the same solid). Each zone has its own
generation lattice: fine sites at least a_f/2 inside the zone radius, coarse
sites at least a_c/2 outside it, so no grain straddles the interface at the
start, and one radius factor s0 for both (the expansion grows every radius by
the same factor). The bed's porosity is measured (and tuned) in the fine zone.

Mirror symmetry (issue 30, ``study.symmetry``, burrow/symmetry.py): a half or a
quarter bed keeps the whole bed's chamber radius, height and grains, but draws
``particles`` / factor grains and generates them on the lattice cells inside the
wedge (the lattice shifted by a/2 off each mirror plane, so no grain straddles a
plane at the start); the bed's expected height and porosity refer to the
wedge's cross-section pi R^2 / factor.

Timestep: the contact law's rule (:func:`burrow.contact.timestep`): the smallest
drawn particle (density x density_scaling) against its stiffest contact, a wall
contact (kn = pi r_min E*, or ks where kn/ks < 1).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from burrow import contact as contact_law
from burrow import psd as psdmod
from burrow import symmetry as sym
from burrow.config import ConfigError

#: Shell diameters of the paper's cases (SPEC §1), used only when the
#: configuration has no ``cases`` yet.
FALLBACK_SHELL_DIAMETER_M = 0.029
FALLBACK_PENETRATOR_LENGTH_M = 0.150 + 0.02165


class ChamberWarning(UserWarning):
    """The chamber is narrower than the recommended number of shell diameters."""


def penetrator_size(cfg: dict) -> tuple[float, float, str]:
    """(largest shell diameter, longest shell+cone length) in m from ``cfg['cases']``."""
    cases = cfg.get("cases")
    items = []
    if isinstance(cases, dict):
        items = list(cases.values())
    elif isinstance(cases, list):
        items = cases
    ws, ls = [], []
    for c in items:
        if not isinstance(c, dict):
            continue
        w = [c.get(k) for k in ("w1_mm", "w2_mm", "w3_mm") if isinstance(c.get(k), (int, float))]
        if w:
            ws.append(max(w) * 1e-3)
        if isinstance(c.get("ls_mm"), (int, float)):
            ls.append((c["ls_mm"] + (c.get("lc_mm") or 0.0)) * 1e-3)
    if ws:
        return max(ws), (max(ls) if ls else FALLBACK_PENETRATOR_LENGTH_M), "config cases"
    return FALLBACK_SHELL_DIAMETER_M, FALLBACK_PENETRATOR_LENGTH_M, "SPEC fallback (no cases in config)"


def contact_parameters(cfg: dict) -> dict:
    c = cfg["contact"]
    return {
        "effective_modulus_Pa": float(c["effective_modulus_Pa"]),
        "kratio_kn_over_ks": contact_law.kratio_of(c),
        "friction_deg": float(c["friction_deg"]),
        "friction": math.tan(math.radians(c["friction_deg"])),
        "wall_friction_deg": float(c["wall_friction_deg"]),
        "wall_friction": math.tan(math.radians(c["wall_friction_deg"])),
        "rolling_friction": float(c["rolling_friction"]),
        "rolling_model": contact_law.rolling_model(c),
        "normal_damping_ratio": float(c.get("normal_damping_ratio", 0.0)),
        "shear_damping_ratio": float(c.get("shear_damping_ratio", 0.0)),
        "density_kg_m3": float(c["density_kg_m3"]),
        "timestep_fraction": float(c["timestep_fraction"]),
    }


@dataclass
class Plan:
    scale: str
    settings: dict
    contact: dict
    psd: psdmod.Psd
    diameters_m: np.ndarray
    chamber_radius_m: float
    chamber_height_m: float
    bed_height_expected_m: float
    lattice_spacing_m: float
    initial_radius_factor: float
    sites: np.ndarray  # (N, 3) particle centres at generation
    generation_height_m: float
    timestep_s: float
    density_kg_m3: float  # scaled
    gravity_deck_m_s2: float
    skin_m: float
    shell_diameter_m: float
    penetrator_length_m: float
    penetrator_source: str
    warnings: list = field(default_factory=list)
    #: per particle: 0 = the fine zone (or a uniform bed), 1 = the coarse zone
    zone: np.ndarray | None = None
    #: None (uniform bed) or {"radius_m", "coarse_factor", "coarse_psd", "uniform_particles"}
    refinement: dict | None = None
    #: study.symmetry: full, half or quarter (the wedge holds 1 / factor of the bed)
    symmetry: str = sym.DEFAULT

    @property
    def measure_radius_m(self) -> float:
        """Radius of the region whose porosity is the bed's (the fine zone when refined)."""
        return self.chamber_radius_m if self.refinement is None else float(self.refinement["radius_m"])

    @property
    def n(self) -> int:
        return int(self.diameters_m.size)

    @property
    def r_min(self) -> float:
        return float(self.diameters_m.min() / 2)

    @property
    def r_max(self) -> float:
        return float(self.diameters_m.max() / 2)

    @property
    def d50_m(self) -> float:
        return psdmod.d50(self.psd) * 1e-3

    def summary(self) -> dict:
        return {
            "particles": self.n,
            "chamber_diameter_m": 2 * self.chamber_radius_m,
            "chamber_height_m": self.chamber_height_m,
            "bed_height_expected_m": self.bed_height_expected_m,
            "generation_height_m": self.generation_height_m,
            "d50_m": self.d50_m,
            "r_min_m": self.r_min,
            "r_max_m": self.r_max,
            "timestep_s": self.timestep_s,
            "chamber_shell_diameters": 2 * self.chamber_radius_m / self.shell_diameter_m,
        } | self.refinement_summary() | (
            {"symmetry_factor": sym.factor(self.symmetry)} if self.symmetry != sym.DEFAULT else {})

    def refinement_summary(self) -> dict:
        """The zones of a refined bed (empty for a uniform one)."""
        if self.refinement is None:
            return {}
        ref, zone = self.refinement, self.zone
        return {
            "refinement_radius_m": float(ref["radius_m"]),
            "coarse_factor": float(ref["coarse_factor"]),
            "fine_particles": int(np.sum(zone == 0)),
            "coarse_particles": int(np.sum(zone == 1)),
            "uniform_particles": int(ref["uniform_particles"]),
            "coarse_d50_m": psdmod.d50(ref["coarse_psd"]) * 1e-3,
        }


def _err(key: str, value, allowed: str) -> ConfigError:
    return ConfigError(f"invalid setting sample.{key}: {value!r} (allowed: {allowed})")


def wedge_count(cfg: dict) -> int:
    """The grains of the simulated part: ``sample.particles`` / the symmetry's factor."""
    return max(1, int(round(int(cfg["sample"]["particles"]) / sym.factor(sym.mode_of(cfg)))))


def geometry(cfg: dict, solid_volume_m3: float, d_max_m: float, whole_solid_m3: float | None = None) -> dict:
    """Chamber and lattice from settings (shared by the config check and :func:`make_plan`);
    ``solid_volume_m3`` is that of the simulated part (the wedge in a cut domain),
    ``whole_solid_m3`` the whole bed's, which sizes the chamber (default: the part's x factor)."""
    s = cfg["sample"]
    mode = sym.mode_of(cfg)
    k = sym.factor(mode)
    n = wedge_count(cfg)
    por = float(s["porosity"])
    if not 0.3 < por < 0.6:
        raise _err("porosity", por, "range (0.3, 0.6)")
    if not s["psd_scale_factor"] > 0:
        raise _err("psd_scale_factor", s["psd_scale_factor"], "> 0")
    n_gen = float(s["expansion_porosity"])
    if not n_gen > por:
        raise _err("expansion_porosity", n_gen, f"above sample.porosity = {por}")
    w_shell, l_pen, _ = penetrator_size(cfg)
    v_bed = solid_volume_m3 / (1.0 - por)
    if s.get("chamber_diameter_m") is None:
        hd = float(s["bed_height_to_diameter"])
        v_whole = v_bed * k if whole_solid_m3 is None else whole_solid_m3 / (1.0 - por)
        D = (4.0 * v_whole / (math.pi * hd)) ** (1.0 / 3.0)
    else:
        D = float(s["chamber_diameter_m"])
    if not D > w_shell:
        raise _err("chamber_diameter_m", D, f"> the largest shell diameter {w_shell} m")
    R = D / 2.0
    r_max = d_max_m / 2.0
    h_bed = (v_bed * k if whole_solid_m3 is None else whole_solid_m3 / (1.0 - por)) / (math.pi * R * R)
    # generation lattice: spacing a such that the full-size particles would fill the
    # chamber up to the lattice's top at expansion_porosity; sites a/2 from every
    # wall, so the reduced particles (diameter <= 0.95 a) touch nothing at the start
    # and the walls push the grown ones inwards during the expansion
    a = (solid_volume_m3 / ((1.0 - n_gen) * n)) ** (1.0 / 3.0)
    if not R > d_max_m:
        raise _err("chamber_diameter_m", D, f"> the largest particle diameter {d_max_m:.4g} m")
    lattice_xy = _lattice_xy(a, 0.0, R, mode)
    per_layer = len(lattice_xy)
    if per_layer < 1:
        raise _err("chamber_diameter_m", D, "wide enough for one lattice site per layer")
    layers = int(math.ceil(n / per_layer))
    h_gen = layers * a
    if s.get("chamber_height_m") is None:
        # the bed's surface ends up above the expected height (looser near the wall: bulk
        # porosity ~0.05 above the core's), hence the 15 % and one d_max of margin, so a
        # penetrator with its tip at the surface stays below the lid and inside the box
        head = l_pen + d_max_m if s.get("headroom_m") is None else float(s["headroom_m"])
        H = max(h_gen, 1.15 * h_bed + head)
    else:
        H = float(s["chamber_height_m"])
        if H < l_pen:
            raise _err("chamber_height_m", H, f">= the penetrator length {l_pen} m")
        if h_bed > H:
            raise _err("particles", n, f"fewer: {n} particles at porosity {por} need a bed {h_bed:.4g} m high, "
                       f"more than sample.chamber_height_m = {H}")
        if h_gen > H:
            raise _err("particles", n, f"fewer: generation at sample.expansion_porosity = {n_gen} needs "
                       f"{h_gen:.4g} m, more than sample.chamber_height_m = {H}")
    return {"D": D, "R": R, "H": H, "h_bed": h_bed, "a": a, "h_gen": h_gen, "layers": layers,
            "per_layer": per_layer, "lattice_xy": lattice_xy,
            "shell_diameter_m": w_shell, "penetrator_length_m": l_pen}


def _lattice_xy(a: float, r_in: float, r_out: float, mode: str = sym.DEFAULT) -> np.ndarray:
    """(x, y) of a square lattice of spacing a whose cells lie in the annulus
    r_in + a/2 <= rho <= r_out - a/2 (r_in = 0: the disc rho <= r_out - a/2);
    in a cut domain only the cells inside the wedge (shifted a/2 off each mirror plane)."""
    r_lat = r_out - 0.5 * a
    m = int(math.ceil(r_lat / a)) + 1
    g = np.arange(-m, m + 1) * a
    mx, my = sym.planes(mode)
    gx = g + 0.5 * a if mx else g
    gy = g + 0.5 * a if my else g
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    rr = X**2 + Y**2
    inside = (rr <= r_lat**2) & sym.in_wedge(X, Y, mode, 0.5 * a * (1 - 1e-9))
    if r_in > 0:
        inside &= rr >= (r_in + 0.5 * a) ** 2
    return np.column_stack([X[inside], Y[inside]])


def lattice_spacing(solid_volume_m3: float, n: int, expansion_porosity: float) -> float:
    """Spacing at which n full-size grains of that solid volume fill the lattice at
    the expansion porosity."""
    return (solid_volume_m3 / ((1.0 - expansion_porosity) * n)) ** (1.0 / 3.0)


def _place(rng: np.random.Generator, diam: np.ndarray, xy: np.ndarray, a: float, s0: float,
           r_in: float, r_out: float) -> tuple[np.ndarray, float]:
    """Centres for ``diam`` on the lattice ``xy`` (layer by layer, a seeded random
    choice of sites, a seeded jitter) and the generation height. A jitter that
    would take a grain (at s0 x its radius) across r_in or r_out is dropped: the
    site itself keeps a/2 >= s0 d/2 from both."""
    n = diam.size
    layers = int(math.ceil(n / len(xy)))
    z = 0.5 * a + a * np.arange(layers)
    sites = np.column_stack([np.tile(xy, (len(z), 1)), np.repeat(z, len(xy))])
    pick = np.sort(rng.choice(len(sites), size=n, replace=False))
    sites = sites[pick]
    # small seeded jitter so the lattice does not imprint a crystal on the bed
    jitter = 0.5 * (a - s0 * diam[:, None]) * (rng.random((n, 3)) * 2 - 1)
    moved = sites + jitter
    rho, half = np.hypot(moved[:, 0], moved[:, 1]), 0.5 * s0 * diam
    out = rho + half > r_out
    if r_in > 0:
        out |= rho - half < r_in
    moved[out, :2] = sites[out, :2]
    return moved, layers * a


def _refinement_settings(s: dict) -> tuple[float, float] | None:
    """(radius, coarse factor) of a refined bed, or None for a uniform one."""
    if s.get("refinement_radius_m") is None:
        return None
    return float(s["refinement_radius_m"]), float(s["coarse_factor"])  # ranges: config/schema/sample.yaml


def _check_refinement_radius(r_f: float, R: float, a_f: float, a_c: float) -> None:
    """Both zones must hold at least two lattice cells across."""
    lo, hi = 2.0 * a_f, R - 2.0 * a_c
    if not lo <= r_f <= hi:
        allowed = f"range [{lo:.4g}, {hi:.4g}] m for this chamber and grading" if lo < hi else \
            "none: the chamber is too narrow for two zones (use a smaller coarse_factor)"
        raise _err("refinement_radius_m", r_f, allowed)


def check_settings(cfg: dict) -> None:
    """Cheap pre-flight check from the PSD's mean particle volume (no draw)."""
    s = cfg["sample"]
    if not s["psd_scale_factor"] > 0:
        raise _err("psd_scale_factor", s["psd_scale_factor"], "> 0")
    try:
        p = psdmod.scaled(s["psd_scale_factor"], s["truncate_below_mm"])
    except ValueError as e:
        raise ConfigError(str(e)) from None
    vs = wedge_count(cfg) * psdmod.mean_volume_m3(p)
    geo = geometry(cfg, vs, p.d_max_mm * 1e-3)
    ref = _refinement_settings(s)
    if ref is not None:
        r_f, c = ref
        n_gen = float(s["expansion_porosity"])
        pc = psdmod.scaled(float(s["psd_scale_factor"]) * c, s["truncate_below_mm"])
        a_c = lattice_spacing(psdmod.mean_volume_m3(pc), 1, n_gen)
        _check_refinement_radius(r_f, geo["R"], geo["a"], a_c)


def make_plan(cfg: dict) -> Plan:
    s = cfg["sample"]
    check_settings(cfg)
    contact = contact_parameters(cfg)
    p = psdmod.scaled(s["psd_scale_factor"], s["truncate_below_mm"])
    rng = np.random.default_rng(int(s["seed"]))
    mode = sym.mode_of(cfg)
    n = wedge_count(cfg)
    # a cut domain's grains: the first 1 / factor of the whole bed's draw (the draw has no
    # order), so its chamber is the whole bed's to the last digit
    whole = psdmod.sample_diameters(p, int(s["particles"]), rng)
    diam = whole[:n]
    vs = float(np.sum(np.pi / 6.0 * diam**3))
    geo = geometry(cfg, vs, float(whole.max()), float(np.sum(np.pi / 6.0 * whole**3)))
    R, a = geo["R"], geo["a"]
    ref = _refinement_settings(s)
    refinement, zone, h_gen = None, np.zeros(n, dtype=np.int8), geo["h_gen"]
    if ref is None:
        s0 = min(1.0, 0.95 * a / float(diam.max()))
        sites, _ = _place(rng, diam, geo["lattice_xy"], a, s0, 0.0, R)
    else:
        diam, sites, zone, h_gen, s0, refinement = _refined_bed(s, rng, diam, vs, geo, ref, mode)
    H = geo["H"]
    if h_gen > H:
        if s.get("chamber_height_m") is not None:
            raise _err("particles", n, f"fewer: the refined bed's generation needs {h_gen:.4g} m, more than "
                       f"sample.chamber_height_m = {H}")
        H = h_gen
    rho = contact["density_kg_m3"] * float(s["density_scaling"])
    dt = contact_law.timestep(contact["timestep_fraction"], 0.5 * float(diam.min()), rho,
                              contact["effective_modulus_Pa"], contact["kratio_kn_over_ks"])
    d50 = psdmod.d50(p) * 1e-3
    warn = []
    D = geo["D"]
    nd = float(s["min_chamber_shell_diameters"])
    if D < nd * geo["shell_diameter_m"]:
        msg = (f"chamber diameter {D:.4g} m is under {nd:g} shell diameters "
               f"({nd:g} x {geo['shell_diameter_m']:.4g} m): wall effects on the penetrator forces")
        warn.append(msg)
        warnings.warn(msg, ChamberWarning, stacklevel=2)
    return Plan(
        scale=cfg.get("scale", "quick"), settings=dict(s), contact=contact, psd=p, diameters_m=diam,
        chamber_radius_m=R, chamber_height_m=H, bed_height_expected_m=geo["h_bed"],
        lattice_spacing_m=a, initial_radius_factor=s0, sites=sites, generation_height_m=h_gen,
        timestep_s=dt, density_kg_m3=rho, gravity_deck_m_s2=float(s["gravity_m_s2"]) / float(s["density_scaling"]),
        skin_m=float(s["skin_d50"]) * d50, shell_diameter_m=geo["shell_diameter_m"],
        penetrator_length_m=geo["penetrator_length_m"], penetrator_source=penetrator_size(cfg)[2], warnings=warn,
        zone=zone, refinement=refinement, symmetry=mode,
    )


def _refined_bed(s: dict, rng: np.random.Generator, diam: np.ndarray, vs: float, geo: dict,
                 ref: tuple[float, float], mode: str = sym.DEFAULT):
    """The two zones of a refined bed from the uniform bed's draw ``diam``.

    Fine zone: the first n (R_f/R)^2 grains of the uniform draw (a random subset,
    the draw has no order). Coarse zone: the grading x coarse_factor, as many
    grains as carry the uniform bed's solid beyond R_f."""
    r_f, c = ref
    R, n_gen = geo["R"], float(s["expansion_porosity"])
    frac = (r_f / R) ** 2
    fine = diam[: max(1, int(round(diam.size * frac)))]
    pc = psdmod.scaled(float(s["psd_scale_factor"]) * c, s["truncate_below_mm"])
    n_c = max(1, int(round(vs * (1.0 - frac) / psdmod.mean_volume_m3(pc))))
    coarse = psdmod.sample_diameters(pc, n_c, rng)
    vol = lambda d: float(np.sum(np.pi / 6.0 * d**3))  # noqa: E731
    a_f = lattice_spacing(vol(fine), fine.size, n_gen)
    a_c = lattice_spacing(vol(coarse), coarse.size, n_gen)
    _check_refinement_radius(r_f, R, a_f, a_c)
    # one radius factor for both zones: the expansion grows every radius alike
    s0 = min(1.0, 0.95 * a_f / float(fine.max()), 0.95 * a_c / float(coarse.max()))
    xy_f, xy_c = _lattice_xy(a_f, 0.0, r_f, mode), _lattice_xy(a_c, r_f, R, mode)
    sites_f, h_f = _place(rng, fine, xy_f, a_f, s0, 0.0, r_f)
    sites_c, h_c = _place(rng, coarse, xy_c, a_c, s0, r_f, R)
    zone = np.concatenate([np.zeros(fine.size, np.int8), np.ones(coarse.size, np.int8)])
    info = {"radius_m": r_f, "coarse_factor": c, "coarse_psd": pc, "uniform_particles": int(diam.size),
            "fine_lattice_m": a_f, "coarse_lattice_m": a_c}
    return (np.concatenate([fine, coarse]), np.vstack([sites_f, sites_c]), zone, max(h_f, h_c), s0, info)


def write_data_file(plan: Plan, path) -> None:
    """LIGGGHTS data file (atom_style granular): id type diameter density x y z.

    Two atom types (1 sand, 2 walls/penetrator) so that every later deck's
    peratomtypepair properties are 2 x 2. Diameters are the REDUCED ones
    (initial_radius_factor x final); the expansion deck grows them.
    """
    R, H = plan.chamber_radius_m, plan.chamber_height_m
    pad = 0.01 * R  # the box encloses the chamber; walls are primitives at R, 0, H
    lines = [
        "LIGGGHTS data file: burrow sample generation (reduced radii)",
        "",
        f"{plan.n} atoms",
        "2 atom types",
        "",
        f"{float(-R - pad)!r} {float(R + pad)!r} xlo xhi",
        f"{float(-R - pad)!r} {float(R + pad)!r} ylo yhi",
        f"{float(-pad)!r} {float(H + pad)!r} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    d0 = plan.diameters_m * plan.initial_radius_factor
    for i, (d, (x, y, z)) in enumerate(zip(d0, plan.sites), start=1):
        lines.append(f"{i} 1 {float(d)!r} {float(plan.density_kg_m3)!r} {float(x)!r} {float(y)!r} {float(z)!r}")
    from burrow.liggghts import atomic_write_text

    atomic_write_text(path, "\n".join(lines) + "\n")

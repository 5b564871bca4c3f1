"""Drained triaxial compression by DEM: one call = one cached LIGGGHTS run.

:func:`simulate` is the interface the calibration and the missing-effect stages
build on::

    simulate(params, sigma3_kPa, preset="quick", seed=1, cache_root=..., binary=None)
        -> DataFrame[axial_strain, volumetric_strain, deviator_kPa, mean_kPa, sigma3_kPa]

one row per point of a regular axial-strain grid (0, d, 2d, ... final strain of
the preset), with the stresses measured on the plates (force / current area) and
the volumetric strain from the plate positions (+ = contraction).

The test (``liggghts_inputs/in.triaxial.liggghts``): a cuboid specimen of the
unscaled Ottawa F65 grading (fines truncated) is placed without overlaps at a
reduced size inside six oversized rigid plates, grown to the target void ratio,
consolidated isotropically to sigma3 (lateral plates = LIGGGHTS servo walls, axial
plates = a P-controller), then sheared at a constant axial strain rate with both
axial plates moving and the lateral stress held (drained). The strain rate comes
from the preset's inertial number I = rate x d50 x sqrt(rho / sigma3) and must
not exceed ``calibration.max_inertial_number``.

Cache: each run lives in ``cache_root/<key>/`` where the key hashes the
normalised parameters, sigma3, the resolved preset, the seed, the deck's content
and the engine binary's content, so asking again is free. A run is done in a
temporary folder and renamed into place when complete, so concurrent callers
never see (or corrupt) a partial run.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np
import pandas as pd

from burrow import REPO
from burrow import config as burrow_config
from burrow import liggghts
from burrow import psd as burrow_psd

DECK = REPO / "liggghts_inputs" / "in.triaxial.liggghts"
CACHE_ROOT = REPO / "results" / "calibration" / "cache"
#: Bump when the run or post-processing logic here changes (the deck and the
#: engine are hashed by content).
CACHE_VERSION = 1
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


# ------------------------------------------------------------------ configuration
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


def kratio_from_reading(stiffness_ratio: float, reading: str) -> float:
    """PFC kratio = kn/ks from the paper's stiffness ratio and how it is read."""
    if reading == "ks_over_kn":
        return 1.0 / float(stiffness_ratio)
    if reading == "kn_over_ks":
        return float(stiffness_ratio)
    raise TriaxialError(f"invalid stiffness_ratio_reading {reading!r} (allowed: ks_over_kn, kn_over_ks)")


def default_params(cfg: dict | None = None) -> dict:
    """Parameter defaults: contact law from ``contact``, specimen from ``calibration``."""
    cfg = cfg or load_cfg()
    c = cfg["contact"]
    return {
        "effective_modulus_Pa": float(c["effective_modulus_Pa"]),
        "kratio": kratio_from_reading(c["stiffness_ratio"], c["stiffness_ratio_reading"]),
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


# ----------------------------------------------------------------- the specimen
def sample_specimen(preset: Mapping, void_ratio: float, seed: int) -> dict:
    """Diameters (m), positions at the reduced size, and the plate box.

    The box (square cross-section, height = aspect_ratio x width) holds the
    particles' final solid volume at ``void_ratio``. Particles are placed at
    ``initial_size_ratio`` of their diameter by random sequential addition,
    largest first, without overlap with each other or the plates.
    """
    rng = np.random.default_rng(seed)
    psd = burrow_psd.scaled(1.0, preset["truncate_below_mm"])
    n = int(preset["particles"])
    d = np.sort(burrow_psd.sample_diameters(psd, n, rng))[::-1]
    vs = float(np.sum(np.pi / 6.0 * d**3))
    vbox = vs * (1.0 + void_ratio)
    a = float(preset["aspect_ratio"])
    w = (vbox / a) ** (1.0 / 3.0)
    h = a * w
    s0 = float(preset["initial_size_ratio"])
    r0 = 0.5 * s0 * d
    half = np.array([w / 2, w / 2, h / 2])
    cell = 2.0 * r0.max()
    ncell = np.maximum(1, np.floor(2 * half / cell).astype(int))
    cell_size = 2 * half / ncell
    grid: dict[tuple, list[int]] = {}
    pos = np.zeros((n, 3))
    for i in range(n):
        ri = r0[i]
        lo = -half + ri * 1.02
        hi = half - ri * 1.02
        for _attempt in range(20000):
            p = lo + rng.random(3) * (hi - lo)
            c = tuple(np.minimum(((p + half) / cell_size).astype(int), ncell - 1))
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        for j in grid.get((c[0] + dx, c[1] + dy, c[2] + dz), ()):
                            if np.sum((pos[j] - p) ** 2) < (1.01 * (ri + r0[j])) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                pos[i] = p
                grid.setdefault(c, []).append(i)
                break
        else:
            raise TriaxialError(
                f"could not place particle {i} of {n} without overlap: lower "
                f"calibration.presets.*.initial_size_ratio (now {s0})"
            )
    dm = d[np.argsort(-d)]
    cm = np.cumsum(dm[::-1] ** 3)
    d50 = float(dm[::-1][np.searchsorted(cm, 0.5 * cm[-1])])
    return {"d": d, "pos": pos, "w": w, "h": h, "vs": vs, "d50": d50, "s0": s0}


def write_data_file(path: Path, spec: dict, rho: float, pad: float, oversize: float) -> None:
    n = len(spec["d"])
    w, h = spec["w"], spec["h"]
    ex = 0.5 * w * (1 + oversize) + pad
    ez = 0.5 * h * (1 + oversize) + pad
    lines = [
        "LIGGGHTS data file: triaxial specimen at the reduced size (calibration/triaxial.py)",
        "",
        f"{n} atoms",
        "2 atom types",
        "",
        f"{-ex:.10e} {ex:.10e} xlo xhi",
        f"{-ex:.10e} {ex:.10e} ylo yhi",
        f"{-ez:.10e} {ez:.10e} zlo zhi",
        "",
        "Atoms",
        "",
    ]
    s0 = spec["s0"]
    for i in range(n):
        x, y, z = spec["pos"][i]
        lines.append(f"{i + 1} 1 {s0 * spec['d'][i]:.10e} {rho:.6g} {x:.10e} {y:.10e} {z:.10e}")
    path.write_text("\n".join(lines) + "\n")


def _quad_stl(name: str, corners: list[tuple[float, float, float]]) -> str:
    a, b, c, d = corners
    out = [f"solid {name}"]
    for tri in ((a, b, c), (a, c, d)):
        out.append("  facet normal 0 0 0")
        out.append("    outer loop")
        for v in tri:
            out.append(f"      vertex {v[0]:.10e} {v[1]:.10e} {v[2]:.10e}")
        out.append("    endloop")
        out.append("  endfacet")
    out.append(f"endsolid {name}")
    return "\n".join(out) + "\n"


def write_plates(rundir: Path, w: float, h: float, oversize: float) -> None:
    """Six square plates (two triangles each), each (1 + oversize) x its face."""
    hw = 0.5 * w
    hh = 0.5 * h
    ew = hw * (1 + oversize)
    eh = hh * (1 + oversize)
    plates = {
        "xlo": [(-hw, -ew, -eh), (-hw, ew, -eh), (-hw, ew, eh), (-hw, -ew, eh)],
        "xhi": [(hw, -ew, -eh), (hw, ew, -eh), (hw, ew, eh), (hw, -ew, eh)],
        "ylo": [(-ew, -hw, -eh), (ew, -hw, -eh), (ew, -hw, eh), (-ew, -hw, eh)],
        "yhi": [(-ew, hw, -eh), (ew, hw, -eh), (ew, hw, eh), (-ew, hw, eh)],
        "zlo": [(-ew, -ew, -hh), (ew, -ew, -hh), (ew, ew, -hh), (-ew, ew, -hh)],
        "zhi": [(-ew, -ew, hh), (ew, -ew, hh), (ew, ew, hh), (-ew, ew, hh)],
    }
    for name, corners in plates.items():
        (rundir / f"plate_{name}.stl").write_text(_quad_stl(name, corners))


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


# ------------------------------------------------------------------------ cache
_HASHES: dict[tuple, str] = {}


def _file_hash(path: Path) -> str:
    st = path.stat()
    k = (str(path), st.st_mtime_ns, st.st_size)
    if k not in _HASHES:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
        _HASHES[k] = h.hexdigest()
    return _HASHES[k]


def run_key(params: dict, sigma3_kPa: float, preset: dict, seed: int, binary: Path, cfg: dict) -> str:
    blob = {
        "params": params,
        "sigma3_kPa": float(f"{float(sigma3_kPa):.10g}"),
        "preset": {k: v for k, v in preset.items() if k not in ("name", "seeds", "optimiser_evaluations",
                                                                  "optimiser_batch")},
        "seed": int(seed),
        "density": cfg["contact"]["density_kg_m3"],
        "timestep_fraction": cfg["contact"]["timestep_fraction"],
        "deck": _file_hash(DECK),
        "engine": _file_hash(binary),
        "code": CACHE_VERSION,
    }
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:20]


# ------------------------------------------------------------------- the run
def deck_variables(params: dict, sigma3_kPa: float, preset: dict, spec: dict, cfg: dict) -> dict:
    rho = float(cfg["contact"]["density_kg_m3"])
    rate, inertial = strain_rate(preset, sigma3_kPa, spec["d50"], rho)
    w, h = spec["w"], spec["h"]
    d = spec["d"]
    frac = preset.get("timestep_fraction") or cfg["contact"]["timestep_fraction"]
    chunk = int(preset["consolidation_chunk_steps"])
    gf = preset["growth_friction_deg"]
    return {
        "xlo0": -w / 2, "xhi0": w / 2, "ylo0": -w / 2, "yhi0": w / 2, "zlo0": -h / 2, "zhi0": h / 2,
        "dmin": float(d.min()), "dmax": float(d.max()), "d50": spec["d50"],
        "growfactor": 1.0 / spec["s0"],
        "growstages": int(preset["growth_stages"]), "growsteps": int(preset["growth_steps"]),
        "relaxsteps": int(preset["relax_steps"]),
        "mugrow_deg": float(params["friction_deg"] if gf is None else gf),
        "prepdamp": float(preset["prep_damping"]),
        "E": params["effective_modulus_Pa"], "kratio": params["kratio"],
        "mu_deg": params["friction_deg"], "muw_deg": float(preset["wall_friction_deg"]),
        "mur": params["rolling_friction"], "coh": params["cohesion_energy_density_J_m3"],
        "betan": params["normal_damping_ratio"], "betas": params["shear_damping_ratio"],
        "sheardamp": params["local_damping"], "rho": rho, "tsfrac": float(frac),
        "sigma3": float(sigma3_kPa) * 1e3, "erate": rate,
        "efinal": float(preset["final_axial_strain"]), "eout": float(preset["output_strain_increment"]),
        "servogain": float(preset["servo_gain"]), "servoTi": float(preset["servo_integral_steps"]),
        "servovmax": float(preset["servo_speed_factor"]) * rate * h,
        "consolchunk": chunk, "consolmax": int(preset["consolidation_max_chunks"]),
        "consoltol": float(preset["consolidation_tolerance"]), "keratio": float(preset["kinetic_ratio"]),
    }, inertial, rate


def _read_ave_time(path: Path, names: list[str]) -> pd.DataFrame:
    rows = [l.split() for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    arr = np.array(rows, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != len(names) + 1:
        raise liggghts.LiggghtsError(f"{path}: unexpected layout ({arr.shape})")
    return pd.DataFrame(arr, columns=["step"] + names)


SHEAR_NAMES = ["ea", "ev", "Lx", "Ly", "Lz", "sxlo", "sxhi", "sylo", "syhi", "szlo", "szhi", "ke"]
CONSOL_NAMES = ["Lx", "Ly", "Lz", "sxlo", "sxhi", "sylo", "syhi", "szlo", "szhi", "kerel"]


def postprocess(rundir: Path, preset: dict) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Curve on the regular strain grid, the raw rows, and the consolidated state."""
    sh = _read_ave_time(rundir / "triaxial_shear.txt", SHEAR_NAMES)
    co = _read_ave_time(rundir / "triaxial_consolidation.txt", CONSOL_NAMES)
    for df in (sh, co):
        df["s_lat"] = df[["sxlo", "sxhi", "sylo", "syhi"]].mean(axis=1)
        df["s_ax"] = df[["szlo", "szhi"]].mean(axis=1)
    last = co.iloc[-1]
    ea = np.concatenate([[0.0], sh["ea"].to_numpy()])
    ev = np.concatenate([[0.0], sh["ev"].to_numpy()])
    s_lat = np.concatenate([[last["s_lat"]], sh["s_lat"].to_numpy()])
    s_ax = np.concatenate([[last["s_ax"]], sh["s_ax"].to_numpy()])
    step = float(preset["output_strain_increment"])
    nfin = int(round(float(preset["final_axial_strain"]) / step))
    grid = np.arange(nfin + 1) * step
    if ea[-1] < grid[-1] - 1e-9:
        raise liggghts.LiggghtsError(f"{rundir}: shearing stopped at axial strain {ea[-1]:.4f} < {grid[-1]}")
    q = s_ax - s_lat
    p = (s_ax + 2 * s_lat) / 3
    curve = pd.DataFrame({
        "axial_strain": grid,
        "volumetric_strain": np.interp(grid, ea, ev),
        "deviator_kPa": np.interp(grid, ea, q) / 1e3,
        "mean_kPa": np.interp(grid, ea, p) / 1e3,
        "sigma3_kPa": np.interp(grid, ea, s_lat) / 1e3,
    })
    state = {
        "consolidated_Lx_m": float(last["Lx"]), "consolidated_Ly_m": float(last["Ly"]),
        "consolidated_Lz_m": float(last["Lz"]), "consolidated_sigma_lateral_kPa": float(last["s_lat"]) / 1e3,
        "consolidated_sigma_axial_kPa": float(last["s_ax"]) / 1e3,
        "consolidated_kinetic_ratio": float(last["kerel"]),
    }
    return curve, sh, state


def _log_value(text: str, tag: str) -> str | None:
    for line in text.splitlines():
        if line.startswith(tag):
            return line
    return None


def _run_into(rundir: Path, params: dict, sigma3_kPa: float, preset: dict, seed: int,
              binary: Path, cfg: dict) -> dict:
    t0 = time.time()
    spec = sample_specimen(preset, params["void_ratio"], seed)
    rho = float(cfg["contact"]["density_kg_m3"])
    oversize = float(preset["plate_oversize"])
    write_data_file(rundir / "specimen.data", spec, rho, pad=float(spec["d"].max()), oversize=oversize)
    write_plates(rundir, spec["w"], spec["h"], oversize)
    variables, inertial, rate = deck_variables(params, sigma3_kPa, preset, spec, cfg)
    variables["seed"] = int(seed)
    log = liggghts.run(DECK, rundir, variables, binary=binary, ranks=int(cfg["engine"]["mpi_ranks"]), echo=False)
    curve, raw, state = postprocess(rundir, preset)
    screen = (rundir / "screen.log").read_text()
    consol = _log_value(screen, "CONSOLIDATION END") or ""
    vol_c = state["consolidated_Lx_m"] * state["consolidated_Ly_m"] * state["consolidated_Lz_m"]
    err = max(abs(state["consolidated_sigma_lateral_kPa"] / sigma3_kPa - 1),
              abs(state["consolidated_sigma_axial_kPa"] / sigma3_kPa - 1))
    meta = {
        "params": params, "sigma3_kPa": float(sigma3_kPa), "preset": preset, "seed": int(seed),
        "particles": int(len(spec["d"])), "d50_m": spec["d50"],
        "d_min_m": float(spec["d"].min()), "d_max_m": float(spec["d"].max()),
        "specimen_width_m": spec["w"], "specimen_height_m": spec["h"],
        "target_void_ratio": params["void_ratio"],
        "void_ratio_consolidated": vol_c / spec["vs"] - 1.0,
        "consolidation": consol, "consolidation_stress_error": err,
        "strain_rate_per_s": rate, "inertial_number": inertial,
        "timestep_s": float(variables["tsfrac"]) * math.sqrt(
            rho * math.pi / 6 * variables["dmin"] ** 3
            / (math.pi * 0.5 * variables["dmax"] * variables["E"] * max(1.0, 1.0 / variables["kratio"]))),
        "wall_time_s": time.time() - t0,
        "engine": str(binary), "deck": str(DECK.relative_to(REPO)),
        **state,
    }
    raw.to_csv(rundir / "shear_raw.csv", index=False)
    liggghts.atomic_write_text(rundir / "meta.json", json.dumps(meta, indent=1))
    # a specimen that never reached sigma3 (e.g. a cohesion so strong that it collapses)
    # is a failed test, not a curve: refuse it (it is not cached; the folder is kept)
    if err > 0.25 or meta["void_ratio_consolidated"] < 0.2:
        raise TriaxialRunError(
            f"triaxial specimen did not consolidate to sigma3 = {sigma3_kPa} kPa: plate stress off by "
            f"{100 * err:.0f} %, void ratio {meta['void_ratio_consolidated']:.3f} ({consol.strip()}); "
            f"parameters {params}; run folder {rundir}"
        )
    curve.to_csv(rundir / "curve.csv.part", index=False)
    os.replace(rundir / "curve.csv.part", rundir / "curve.csv")
    (rundir / "specimen.data").unlink()  # regenerated from the seed; keep the cache small
    return meta


def simulate(params: Mapping | None, sigma3_kPa: float, preset: str | Mapping = "quick", seed: int = 1,
             cache_root: Path | str = CACHE_ROOT, binary=None, return_meta: bool = False):
    """One drained triaxial compression test (cached); see the module doc.

    Returns a DataFrame with columns ``axial_strain``, ``volumetric_strain``
    (+ = contraction), ``deviator_kPa``, ``mean_kPa``, ``sigma3_kPa`` (measured
    on the lateral plates); with ``return_meta`` also the run's meta dict
    (inertial number, consolidated void ratio, wall time, run folder...).
    """
    cfg = load_cfg()
    p = normalise_params(params, cfg)
    pre = resolve_preset(preset, cfg)
    check_inputs(sigma3_kPa, pre, cfg)
    exe = liggghts.engine_path(binary or cfg["engine"]["binary"])
    key = run_key(p, sigma3_kPa, pre, seed, exe, cfg)
    root = Path(cache_root)
    final = root / key
    if not (final / "curve.csv").exists():
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{key}-", dir=root))
        try:
            _run_into(tmp, p, float(sigma3_kPa), pre, int(seed), exe, cfg)
            try:
                os.rename(tmp, final)
            except OSError:
                # someone else finished the same run first: theirs is as good
                if not (final / "curve.csv").exists():
                    raise
                shutil.rmtree(tmp, ignore_errors=True)
        except BaseException:
            failed = root / f".failed-{key}"
            shutil.rmtree(failed, ignore_errors=True)
            if tmp.exists():
                os.rename(tmp, failed)  # keep the logs of a failed run for inspection
            raise
    curve = pd.read_csv(final / "curve.csv")
    if return_meta:
        meta = json.loads((final / "meta.json").read_text())
        meta["run_dir"] = str(final)
        return curve, meta
    return curve


def _simulate_job(args):
    params, sigma3, preset, seed, cache_root, binary = args
    return simulate(params, sigma3, preset=preset, seed=seed, cache_root=cache_root, binary=binary,
                    return_meta=True)


def simulate_many(jobs: Iterable, max_workers: int = 2, preset: str | Mapping = "quick", seed: int = 1,
                  cache_root: Path | str = CACHE_ROOT, binary=None, return_meta: bool = False) -> list:
    """Run many tests in parallel processes; ``jobs`` = iterable of (params, sigma3_kPa[, seed]).

    Input errors are raised before anything runs. Results come in the order of ``jobs``.
    """
    cfg = load_cfg()
    pre = resolve_preset(preset, cfg)
    todo = []
    for job in jobs:
        params, sigma3 = job[0], job[1]
        s = job[2] if len(job) > 2 else seed
        normalise_params(params, cfg)
        check_inputs(sigma3, pre, cfg)
        todo.append((dict(params or {}), float(sigma3), pre, int(s), str(cache_root), binary))
    if max_workers <= 1 or len(todo) <= 1:
        out = [_simulate_job(a) for a in todo]
    else:
        with ProcessPoolExecutor(max_workers=max_workers) as ex:
            out = list(ex.map(_simulate_job, todo))
    return out if return_meta else [c for c, _ in out]

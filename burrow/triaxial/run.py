"""One triaxial run: the deck's variables, the LIGGGHTS run, its post-processing,
and :func:`simulate` (one cached test)."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from burrow import REPO
from burrow import contact
from burrow import liggghts

from . import settings
from .cache import fill, run_key
from .settings import CACHE_ROOT
from .specimen import sample_specimen, write_data_file, write_plates


def deck_variables(params: dict, sigma3_kPa: float, preset: dict, spec: dict, cfg: dict) -> dict:
    rho = float(cfg["contact"]["density_kg_m3"])
    rate, inertial = settings.strain_rate(preset, sigma3_kPa, spec["d50"], rho)
    w, h = spec["w"], spec["h"]
    d = spec["d"]
    frac = preset.get("timestep_fraction") or cfg["contact"]["timestep_fraction"]
    dt = contact.timestep(frac, 0.5 * float(d.min()), rho, params["effective_modulus_Pa"], params["kratio"])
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
        "emod": params["effective_modulus_Pa"], "kratio": params["kratio"],
        "mu_deg": params["friction_deg"], "muw_deg": float(preset["wall_friction_deg"]),
        "mu_r": params["rolling_friction"], "coh": params["cohesion_energy_density_J_m3"],
        "betan": params["normal_damping_ratio"], "betas": params["shear_damping_ratio"],
        "sheardamp": params["local_damping"], "rho": rho, "dt": dt,
        "rolling": contact.rolling_model(cfg["contact"]),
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


def run_into(rundir: Path, params: dict, sigma3_kPa: float, preset: dict, seed: int,
             binary: Path, cfg: dict, deck: Path | None = None) -> dict:
    """One test in ``rundir`` (not cached: :func:`simulate` caches); ``deck`` for a variant
    (default: the preset's cell, :func:`settings.deck_of`)."""
    t0 = time.time()
    deck = deck or settings.deck_of(preset)
    spec = sample_specimen(preset, params["void_ratio"], seed)
    rho = float(cfg["contact"]["density_kg_m3"])
    if settings.cell_of(preset) == "periodic":
        # the box is the specimen: its faces are where the plates would be
        write_data_file(rundir / "specimen.data", spec, rho, pad=0.0, oversize=0.0)
    else:
        oversize = float(preset["plate_oversize"])
        write_data_file(rundir / "specimen.data", spec, rho, pad=float(spec["d"].max()), oversize=oversize)
        write_plates(rundir, spec["w"], spec["h"], oversize)
    variables, inertial, rate = deck_variables(params, sigma3_kPa, preset, spec, cfg)
    variables["seed"] = int(seed)
    log = liggghts.run(deck, rundir, variables, binary=binary, ranks=int(cfg["engine"]["mpi_ranks"]), echo=False)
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
        "timestep_s": float(variables["dt"]),
        "wall_time_s": time.time() - t0,
        "cell": settings.cell_of(preset),
        "engine": str(binary), "deck": str(deck.relative_to(REPO)) if deck.is_relative_to(REPO) else str(deck),
        **state,
    }
    raw.to_csv(rundir / "shear_raw.csv", index=False)
    liggghts.atomic_write_text(rundir / "meta.json", json.dumps(meta, indent=1))
    # a specimen that never reached sigma3 (e.g. a cohesion so strong that it collapses)
    # is a failed test, not a curve: refuse it (it is not cached; the folder is kept)
    if err > 0.25 or meta["void_ratio_consolidated"] < 0.2:
        raise settings.TriaxialRunError(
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
    cfg = settings.load_cfg()
    p = settings.normalise_params(params, cfg)
    pre = settings.resolve_preset(preset, cfg)
    settings.check_inputs(sigma3_kPa, pre, cfg)
    exe = liggghts.engine_path(binary or cfg["engine"]["binary"])
    key = run_key(p, sigma3_kPa, pre, seed, exe, cfg)
    final = fill(Path(cache_root), key, lambda tmp: run_into(tmp, p, float(sigma3_kPa), pre, int(seed), exe, cfg))
    curve = pd.read_csv(final / "curve.csv")
    if return_meta:
        meta = json.loads((final / "meta.json").read_text())
        meta["run_dir"] = str(final)
        return curve, meta
    return curve

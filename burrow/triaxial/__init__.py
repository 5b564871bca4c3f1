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
consolidated isotropically to sigma3 (all six plates P-controlled on their measured
stress by the deck's own servo: LIGGGHTS' servo walls stall once contact damping is
on), then sheared at a constant axial strain rate with both axial plates moving and
the lateral stress held by a PI servo (drained). The strain rate comes
from the preset's inertial number I = rate x d50 x sqrt(rho / sigma3) and must
not exceed ``calibration.max_inertial_number``.

Modules: :mod:`.settings` (configuration, parameters, presets, input checks),
:mod:`.specimen` (packing, data file, plates), :mod:`.cache` (run keys, atomic
run folders), :mod:`.run` (deck variables, one run, :func:`simulate`),
:mod:`.pool` (:func:`simulate_many`). Shared code: the calibration and the
missing-effect stages both call it.

Cache: each run lives in ``cache_root/<key>/`` where the key hashes the
normalised parameters, sigma3, the resolved preset, the seed, the deck's content
and the engine binary's content, so asking again is free. A run is done in a
temporary folder and renamed into place when complete, so concurrent callers
never see (or corrupt) a partial run.
"""
from __future__ import annotations

from .cache import CACHE_VERSION, run_key
from .pool import simulate_many
from .run import deck_variables, postprocess, simulate
from .settings import (CACHE_ROOT, CURVE_COLUMNS, DECK, PARAM_KEYS, PARAM_RANGES, TriaxialError,
                       TriaxialRunError, check_inputs, default_params, load_cfg, normalise_params,
                       resolve_preset, set_cfg, strain_rate)
from .specimen import sample_specimen, write_data_file, write_plates

__all__ = [
    "CACHE_ROOT", "CACHE_VERSION", "CURVE_COLUMNS", "DECK", "PARAM_KEYS", "PARAM_RANGES", "TriaxialError",
    "TriaxialRunError", "check_inputs", "deck_variables", "default_params", "load_cfg", "normalise_params",
    "postprocess", "resolve_preset", "run_key", "sample_specimen", "set_cfg", "simulate", "simulate_many",
    "strain_rate", "write_data_file", "write_plates",
]

"""Reader and validator of a study stage's ``forces.csv``.

Each study stage (penetration, opening, uplift) writes one row per saved step:

- ``time_s``: time since the stage start;
- ``displacement_m``: penetrator travel since the stage start (penetration: down
  positive; uplift: up positive);
- ``diameter_increment``: 2 delta_r / w, a fraction;
- ``foot_force_N``, ``shell_force_N``: vertical force of the soil on the foot and on
  the shell, positive upward (soil resisting penetration > 0, anchor resisting uplift < 0);
- ``tip_resistance_kPa``: foot force over the cone base area;
- ``expansion_force_N``: sum of the normal components on the shell, positive when
  the soil pushes back on the opening shell;
- penetration only: ``tip_depth_m``, the cone tip's depth below the sample surface.

:func:`read_forces` checks the columns, that there is at least one row, that every
value is a finite number and that time does not run backwards, and raises
:class:`ForcesFileError` naming the file and the offending column otherwise.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

REQUIRED = (
    "time_s",
    "displacement_m",
    "diameter_increment",
    "foot_force_N",
    "tip_resistance_kPa",
    "shell_force_N",
    "expansion_force_N",
)
STAGE_EXTRA = {"penetration": ("tip_depth_m",), "opening": (), "uplift": ()}
STAGES = tuple(STAGE_EXTRA)


class ForcesFileError(ValueError):
    """A forces.csv is missing, empty, incomplete or holds non-finite values."""


def required_columns(stage: str | None = None) -> tuple[str, ...]:
    if stage is not None and stage not in STAGE_EXTRA:
        raise ValueError(f"unknown stage {stage!r} (allowed: one of {', '.join(STAGES)})")
    return REQUIRED + (STAGE_EXTRA[stage] if stage else ())


def read_forces(path: str | os.PathLike, stage: str | None = None) -> pd.DataFrame:
    """Read and validate one forces.csv; ``stage`` adds that stage's own columns."""
    path = Path(path)
    if not path.is_file():
        raise ForcesFileError(f"{path}: file does not exist")
    try:
        df = pd.read_csv(path, comment="#")
    except pd.errors.EmptyDataError:
        raise ForcesFileError(f"{path}: empty file (no header, no rows)") from None
    df.columns = [str(c).strip() for c in df.columns]
    need = required_columns(stage)
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ForcesFileError(
            f"{path}: missing column(s) {', '.join(missing)} "
            f"(required{' for ' + stage if stage else ''}: {', '.join(need)}; found: {', '.join(df.columns)})"
        )
    if len(df) == 0:
        raise ForcesFileError(f"{path}: no rows (header only)")
    for c in need:
        vals = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(vals)
        if bad.any():
            k = int(np.argmax(bad))
            raise ForcesFileError(
                f"{path}: column {c} has {int(bad.sum())} non-finite or non-numeric value(s), "
                f"first in data row {k + 1}: {df[c].iloc[k]!r}"
            )
        df[c] = vals
    t = df["time_s"].to_numpy()
    if np.any(np.diff(t) < 0):
        k = int(np.argmax(np.diff(t) < 0)) + 1
        raise ForcesFileError(f"{path}: time_s runs backwards at data row {k + 1} ({t[k - 1]} -> {t[k]})")
    return df

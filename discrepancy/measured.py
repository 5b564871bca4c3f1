"""Measured data of the missing-effect workflow: the curves, and the stresses the model runs at."""
from __future__ import annotations

import pandas as pd

from burrow import measured as measured_io


def load_measured(path, dcfg: dict) -> tuple[pd.DataFrame, dict]:
    """The measured curves, and for each test the confining stress the model runs at.

    The model runs at sigma3 rounded to ``sigma3_round_kPa`` (q is compared as
    q/sigma3, so a 0.05 kPa difference is immaterial), which lets datasets
    measured at the same nominal stresses share the cached runs.
    """
    df = measured_io.read_tidy(path, sigma3_max_spread=dcfg["sigma3_max_spread"])
    step = float(dcfg["sigma3_round_kPa"])
    tests = {}
    for name, g in df.groupby("test", sort=False):
        s3 = float(g["sigma3_kPa"].iloc[0])
        tests[name] = round(s3 / step) * step if step > 0 else s3
    if (df["axial_strain"] < 0).any():
        raise measured_io.MeasuredDataError(
            f"{path}: negative axial strain (an extension test?); the model shears in compression only")
    return df, tests

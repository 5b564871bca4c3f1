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
    # the one reader of measured compression tests (the calibration's too): units,
    # negative strains and unload-reload loops are refused there, naming the test and row
    df = measured_io.read_compression(path, sigma3_max_spread=dcfg["sigma3_max_spread"])
    step = float(dcfg["sigma3_round_kPa"])
    tests = {}
    for name, g in df.groupby("test", sort=False):
        s3 = float(g["sigma3_kPa"].iloc[0])
        tests[name] = round(s3 / step) * step if step > 0 else s3
        if tests[name] <= 0:
            raise measured_io.MeasuredDataError(
                f"{path}: test {name!r} at sigma3_kPa = {s3:g} rounds to {tests[name]:g} kPa at "
                f"discrepancy.sigma3_round_kPa = {step:g} (allowed: sigma3_kPa >= {step / 2:g}, or a smaller step)")
    return df, tests

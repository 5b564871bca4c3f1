"""The model of the missing-effect workflow: the triaxial DEM with this stage's preset and cache."""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pandas as pd

CURVE_COLUMNS = ("axial_strain", "volumetric_strain", "deviator_kPa")


class DemModel:
    """The triaxial DEM model of the calibration stage, with this stage's preset and cache."""

    def __init__(self, preset="quick", cache_root=None, simulate=None):
        if simulate is None:
            from burrow.triaxial import simulate  # the real model; imported late (engine needed)
        self.simulate = simulate
        self.preset = preset
        self.cache_root = cache_root

    @classmethod
    def from_config(cls, dcfg: dict) -> "DemModel":
        """The model of a ``discrepancy`` section: its preset in its specimen cell, its cache."""
        preset = dcfg["preset"]
        if dcfg.get("cell", "walled") != "walled" or dcfg.get("particles"):
            preset = {"base": preset, "cell": dcfg.get("cell", "walled")}
            if dcfg.get("particles"):
                preset["particles"] = int(dcfg["particles"])
        return cls(preset, dcfg["cache_root"])

    def at_particles(self, n: int) -> "DemModel":
        """The same model (engine or stand-in, cell, cache) on a specimen of ``n`` grains."""
        preset = dict(self.preset) if isinstance(self.preset, dict) else {"base": self.preset}
        preset["particles"] = int(n)
        return DemModel(preset, self.cache_root, self.simulate)

    def run(self, params: dict, sigma3_kPa: float, seed: int) -> pd.DataFrame:
        kw = {"preset": self.preset, "seed": int(seed)}
        if self.cache_root is not None:
            kw["cache_root"] = self.cache_root
        df = self.simulate(dict(params), float(sigma3_kPa), **kw)
        missing = [c for c in CURVE_COLUMNS if c not in df.columns]
        if missing:
            raise RuntimeError(f"the model returned no column(s) {missing}")
        return df

    def consolidated_void_ratio(self, params: dict, sigma3_kPa: float, seed: int) -> float:
        """The specimen's void ratio after isotropic consolidation (the run's meta)."""
        kw = {"preset": self.preset, "seed": int(seed), "return_meta": True}
        if self.cache_root is not None:
            kw["cache_root"] = self.cache_root
        _, meta = self.simulate(dict(params), float(sigma3_kPa), **kw)
        return float(meta["void_ratio_consolidated"])

    @staticmethod
    def _map(fn, jobs: list[dict], workers: int) -> list:
        """fn(params, sigma3_kPa, seed) of every job on ``workers`` threads, in job order.

        Each DEM run is its own LIGGGHTS process, so threads are enough.
        """
        if workers <= 1 or len(jobs) <= 1:
            return [fn(j["params"], j["sigma3_kPa"], j["seed"]) for j in jobs]
        with ThreadPoolExecutor(max_workers=workers) as ex:
            futs = [ex.submit(fn, j["params"], j["sigma3_kPa"], j["seed"]) for j in jobs]
            return [f.result() for f in futs]

    def consolidated_void_ratios(self, jobs: list[dict], workers: int = 1) -> list[float]:
        return self._map(self.consolidated_void_ratio, jobs, workers)

    def run_many(self, jobs: list[dict], workers: int = 1) -> list[pd.DataFrame]:
        """Run jobs (dicts with params, sigma3_kPa, seed) on ``workers`` threads."""
        return self._map(self.run, jobs, workers)


def particles_of(dcfg: dict) -> int:
    """The specimen's particle count: discrepancy.particles, or its preset's."""
    if dcfg.get("particles"):
        return int(dcfg["particles"])
    from burrow.triaxial.settings import resolve_preset
    return int(resolve_preset(dcfg["preset"])["particles"])


def curve_of(df: pd.DataFrame, s3: float) -> pd.DataFrame:
    c = df[list(CURVE_COLUMNS)].copy()
    c["sigma3_kPa"] = s3
    return c

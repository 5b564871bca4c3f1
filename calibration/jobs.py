"""Snakemake jobs of the `calibrate` stage (rules/calibrate.smk): one function per rule,
named after it; the convention and the log: burrow/snakejob.py.

The rule hands the validated configuration over as ``params.cfg`` (so ``--config``
overrides apply to the triaxial runs too) and the run cache as ``params.cache``
(under the results root). Each triaxial run uses ``engine.mpi_ranks`` ranks, so a
job of ``threads`` cores runs ``threads // mpi_ranks`` of them at a time.
"""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
import json

from burrow import snakejob
from burrow import triaxial as cal_triaxial
from burrow.liggghts import atomic_write_text
from calibration import fit as cal_fit
from calibration import report as cal_report


def _workers(threads, cfg):
    return max(1, threads // cfg["engine"]["mpi_ranks"])


def calibration_fit(output, params, wildcards, threads, **_):
    cfg = params.cfg
    cal_triaxial.set_cfg(cfg)
    res = cal_fit.fit_reading(wildcards.reading, cfg, wildcards.cal_preset, workers=_workers(threads, cfg),
                              cache_root=params.cache)
    atomic_write_text(output[0], json.dumps(res, indent=1, default=float))
    p = res["posterior"]
    print(f"{wildcards.reading}: most probable {p['most_probable']}, 90 % {p['credible_90']}, log evidence "
          f"{p['log_evidence']:.2f}; {len(res['evaluations'])} DEM points, {res['wall_time_s']:.0f} s")


def calibration_report(input, output, params, **_):
    cfg = params.cfg
    cal_triaxial.set_cfg(cfg)
    doc = cal_report.write(input.fits, cfg, output.json, output.png, output.corner, output.predictive,
                           cache_root=params.cache)
    p = doc["posterior"]
    print(f"kept {doc['kept_reading']} (p = {p['reading_probability'][doc['kept_reading']]:.3f}): most probable "
          f"{p['most_probable']}, 90 % {p['credible_90']}; misfit {doc['misfit']:.4f} "
          f"(Table 1 {doc['table1_misfit']:.4f})")


def triaxial_run(input, output, params, **_):
    cfg = params.cfg
    cal_triaxial.set_cfg(cfg)
    job = json.loads(open(input.params).read())
    curve, meta = cal_triaxial.simulate(job.get("params", {}), job["sigma3_kPa"],
                                        preset=job.get("preset", cfg["calibration"]["preset"]),
                                        seed=job.get("seed", 1), cache_root=params.cache,
                                        return_meta=True)
    atomic_write_text(output.meta, json.dumps(meta, indent=1, default=float))
    atomic_write_text(output.curve, curve.to_csv(index=False))


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

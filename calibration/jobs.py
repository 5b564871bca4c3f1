"""Thin Snakemake script of the `calibrate` stage (rules/calibrate.smk): one function per rule.

The rule hands the validated configuration over as ``params.cfg`` (so ``--config``
overrides apply to the triaxial runs too) and the run cache as ``params.cache``
(under the results root); stdout/stderr go to the rule's log. Each triaxial run
uses ``engine.mpi_ranks`` ranks, so a job of ``threads`` cores runs
``threads // mpi_ranks`` of them at a time.
"""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
import contextlib
import json

from burrow.liggghts import atomic_write_text
from calibration import fit as cal_fit
from calibration import report as cal_report
from burrow import triaxial as cal_triaxial


def _workers(smk, cfg):
    return max(1, smk.threads // cfg["engine"]["mpi_ranks"])


def calibration_fit(smk, cfg):
    res = cal_fit.fit_reading(smk.wildcards.reading, cfg, smk.wildcards.cal_preset, workers=_workers(smk, cfg),
                              cache_root=smk.params.cache)
    atomic_write_text(smk.output[0], json.dumps(res, indent=1, default=float))
    print(f"{smk.wildcards.reading}: best misfit {res['best']['misfit']:.4f} at {res['best']['params']} "
          f"(Table 1 {res['table1_evaluation']['misfit']:.4f}), {len(res['evaluations'])} evaluations, "
          f"{res['wall_time_s']:.0f} s")


def calibration_report(smk, cfg):
    doc = cal_report.write(smk.input.fits, cfg, smk.output.json, smk.output.png, cache_root=smk.params.cache)
    print(f"kept {doc['kept_reading']}: misfit {doc['misfit']:.4f} (Table 1 {doc['table1_misfit']:.4f})")


def triaxial_run(smk, cfg):
    job = json.loads(open(smk.input.params).read())
    curve, meta = cal_triaxial.simulate(job.get("params", {}), job["sigma3_kPa"],
                                        preset=job.get("preset", cfg["calibration"]["preset"]),
                                        seed=job.get("seed", 1), cache_root=smk.params.cache,
                                        return_meta=True)
    atomic_write_text(smk.output.meta, json.dumps(meta, indent=1, default=float))
    atomic_write_text(smk.output.curve, curve.to_csv(index=False))


if "snakemake" in globals():
    _smk = globals()["snakemake"]
    _cfg = _smk.params.cfg
    cal_triaxial.set_cfg(_cfg)
    with open(_smk.log[0], "w") as _fh, contextlib.redirect_stdout(_fh), contextlib.redirect_stderr(_fh):
        {"calibration_fit": calibration_fit, "calibration_report": calibration_report,
         "triaxial_run": triaxial_run}[_smk.rule](_smk, _cfg)

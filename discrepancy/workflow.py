"""The missing-effect workflow: gap, candidates, verdict, evidence.

Steps (each a function, called by the Snakemake rules one per job, or all at
once by :func:`run_all`):

1. :func:`design` -- a fixed design of DEM runs, independent of the measured
   curves except for their confining stresses: the baseline at a few levels of
   its free parameter E*, each candidate at a few levels of its own parameter
   (``design: additive``: at the configured E* only, the effect's change of the
   curves added to the baseline's at every E*; ``factorial``: at every E*
   level), and the baseline at a few extra seeds (the DEM's own seed-to-seed
   spread). Every run is cached on disk by its
   parameters (burrow.triaxial), so datasets at the same confining
   stresses share the runs.
2. :func:`fit` -- per candidate, a surrogate through its design
   (discrepancy.surrogate) is fitted to the measured curves over (E*, theta);
   the baseline over E* alone. Scores: BIC from the normalised residual
   (n = all grid points of both channels of every test; k = 1 for the
   baseline, 2 for a candidate); beside it the leave-one-pressure-out
   cross-validated gap.
3. :func:`verify_jobs` -- the baseline, the winner and the runner-up (and the
   best pair) at their fitted parameters are run with DEM, on the design seed
   and on the ``verify_seeds`` packings that no fit saw: ``gap_before`` and
   ``gap_after`` are the RMS of these DEM gaps over the fresh packings (the
   design seed's, where the fits picked their points, would favour the
   candidate with the most draws), never surrogate values.
4. :func:`verdict` -- the named effect is the lowest-BIC candidate (among
   those run by DEM, by the BIC of their DEM residuals), or ``none`` when the
   baseline's DEM gap is within ``none_factor`` times the noise floor
   sqrt(seed_gap^2 + measurement_gap^2), when no candidate beats the
   baseline's BIC, or when the winner's DEM run does not shrink the gap.
   ``verdict_note`` and ``improvement_within_noise`` say when the named
   effect shrinks the gap by less than the noise floor: then the gap is real
   but no single effect of the library closes it. ``consistent_ranges`` says
   what the data cannot exclude: per single effect, the values of its
   parameter and of E* that fit within the noise of its best fit
   (:func:`discrepancy.ranges.consistent_ranges`). ``verdict`` is one of three:
   the named effect, ``none`` (every candidate excluded beyond its detection
   limit, :mod:`discrepancy.limits`) or ``cannot tell``.
5. :func:`discrepancy.escalation.escalate` -- on ``cannot tell``, the candidates
   still in play and the baseline on the next larger specimen of
   ``discrepancy.ladder``, within ``discrepancy.budget_min``.
"""
from __future__ import annotations

import time
from pathlib import Path

import pandas as pd

from . import escalation as esc
from . import state as state_mod
from .adaptive import fit_adaptive
from .design import design, run_group
from .measured import load_measured
from .model import DemModel
from .verdict import verdict
from .verification import verify_jobs

#: the steps, importable from here (the rules' jobs call them one a job, discrepancy/__main__.py)
__all__ = ["DemModel", "load_measured", "design", "run_group", "fit_adaptive", "verify_jobs", "verdict",
           "run_all", "escalate_report"]


def run_all(measured_path, dcfg: dict, out_dir, model: DemModel | None = None,
            workers: int | None = None, escalate: bool = True) -> dict:
    """Every step in one process (the rules do the same, one step a job); with ``escalate``,
    the rungs of the escalation in ``rungs/<N>/`` (discrepancy.escalation)."""
    from . import report as R

    t0 = time.time()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    workers = int(workers or dcfg["workers"])
    meas, tests = load_measured(measured_path, dcfg)
    model = model or DemModel.from_config(dcfg)
    spec_state = state_mod.resolve(meas, tests, dcfg, model, workers)
    dcfg = state_mod.apply(dcfg, spec_state)
    groups = design(dcfg, tests.values())
    jobs = [j for g in groups.values() for j in g]
    runs = run_group(jobs, model, workers)
    fitres, extra = fit_adaptive(meas, tests, runs, dcfg, model, workers)
    runs = pd.concat([runs, extra], ignore_index=True)
    vjobs = verify_jobs(fitres, dcfg)
    verify = run_group(vjobs, model, workers)
    rep = verdict(meas, tests, runs, fitres, verify, dcfg)
    rep["measured"] = str(measured_path)
    rep["state"] = spec_state
    if escalate:
        rep, verify = escalate_report(rep, meas, tests, verify, measured_path, dcfg, out, model, workers, t0)
    R.write_report(rep, meas, verify, out)
    if not escalate:
        rep["_verify"] = verify
    return rep


def escalate_report(rep: dict, meas: pd.DataFrame, tests: dict, verify: pd.DataFrame, measured_path, dcfg: dict,
                    out_dir, model: DemModel, workers: int, t0: float) -> tuple[dict, pd.DataFrame]:
    """The escalation of a report (discrepancy.escalation.escalate): on `cannot tell`, the rungs of
    the ladder, each the whole workflow in ``rungs/<N>/`` (the first rung's report there too).
    Returns the last rung's report, with every rung's verdict and gaps, and its verification runs."""
    from . import report as R

    out = Path(out_dir)
    verifies = {rep["particles"]: verify}
    if rep["verdict"] == esc.CANNOT and dcfg.get("escalate", True) and esc.ladder_above(dcfg, rep["particles"]):
        R.write_report(rep, meas, verify, out / "rungs" / str(rep["particles"]))

    def run_rung(d, n):
        r = run_all(measured_path, d, out / "rungs" / str(n), model=model.at_particles(n), workers=workers,
                    escalate=False)
        verifies[n] = r.pop("_verify")
        return r

    rep = esc.escalate(rep, run_rung, dcfg, rep["particles"], t0,
                       lambda d: sum(len(g) for g in design(d, tests.values()).values()))
    return rep, verifies[rep["rungs"][-1]["particles"]]

"""Command line of the missing-effect workflow (called by rules/discrepancy.smk).

    python -m discrepancy leap    --out CSV [--e0 0.724] [--sigma3 100 200 300]
    python -m discrepancy state   --measured CSV --out JSON [--dcfg JSON] [--workers N]
    python -m discrepancy design  --measured CSV --group NAME --out CSV [--state JSON] [--dcfg JSON] [--workers N]
    python -m discrepancy fit     --measured CSV --runs CSV... --out JSON --added-runs CSV [--state JSON] [--dcfg JSON] [--workers N]
    python -m discrepancy verify  --fit JSON --out CSV [--state JSON] [--dcfg JSON] [--workers N]
    python -m discrepancy report  --measured CSV --runs CSV... --fit JSON --verify CSV --out-dir DIR [--state JSON] [--dcfg JSON]
    python -m discrepancy all     --measured CSV --out-dir DIR [--dcfg JSON] [--workers N]

``--dcfg`` is the JSON of the validated ``discrepancy`` configuration section
(the rules pass it); without it the section is read from config/config.yaml.
``--engine`` (design, verify, all) is the JSON of the ``engine`` section: the
binary and the MPI ranks of every triaxial run (default: config/config.yaml's).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import pandas as pd

from burrow.liggghts import atomic_write_text


def _dcfg(text: str | None) -> dict:
    if text:
        return json.loads(text)
    from burrow import config
    return config.load()["discrepancy"]


def _set_engine(text: str | None) -> None:
    """Run the triaxial model with the pipeline's engine settings (binary, MPI ranks)."""
    if text:
        from burrow import config
        from burrow import triaxial
        triaxial.set_cfg(config.load(overrides={"engine": json.loads(text)}, checks=()))


def _write_csv(df: pd.DataFrame, out: str) -> None:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    df.to_csv(part, index=False)
    os.replace(part, out)


def _chain_start(out_dir, t0: float) -> float:
    """When the Snakemake chain of this report began (its state.json, the first output), for the budget."""
    p = Path(out_dir) / "state.json"
    return min(p.stat().st_mtime, t0) if p.exists() else t0


def main(argv=None) -> int:
    from . import workflow as W

    ap = argparse.ArgumentParser(prog="python -m discrepancy")
    sub = ap.add_subparsers(dest="step", required=True)
    p = sub.add_parser("leap")
    p.add_argument("--out", required=True)
    p.add_argument("--e0", type=float, default=0.724)
    p.add_argument("--sigma3", type=float, nargs="+", default=[100, 200, 300])
    p.add_argument("--dir", default=None)
    for name in ("state", "design", "fit", "verify", "report", "all"):
        q = sub.add_parser(name)
        q.add_argument("--dcfg", default=None)
        if name != "verify":
            q.add_argument("--measured", required=True)
        if name in ("state", "design", "fit", "verify", "report", "all"):
            q.add_argument("--workers", type=int, default=None)
            q.add_argument("--engine", default=None)
        if name in ("design", "fit", "verify", "report"):
            q.add_argument("--state", default=None,
                           help="state.json of the `state` step (the specimen's void ratio); default: as configured")
    sub.choices["state"].add_argument("--out", required=True)
    sub.choices["design"].add_argument("--group", required=True)
    sub.choices["design"].add_argument("--out", required=True)
    for name in ("fit", "report"):
        sub.choices[name].add_argument("--runs", nargs="+", required=True)
    sub.choices["fit"].add_argument("--out", required=True)
    sub.choices["fit"].add_argument("--added-runs", required=True,
                                    help="CSV of the runs the adaptive rounds added (the report reads it too)")
    sub.choices["verify"].add_argument("--fit", required=True)
    sub.choices["verify"].add_argument("--out", required=True)
    sub.choices["report"].add_argument("--fit", required=True)
    sub.choices["report"].add_argument("--verify", required=True)
    for name in ("report", "all"):
        sub.choices[name].add_argument("--out-dir", required=True)
    a = ap.parse_args(argv)
    t0 = time.time()

    if a.step == "leap":
        from burrow import measured
        df = measured.leap_to_tidy(a.dir, a.out, modes=("TC",), e0=a.e0, sigma3_kPa=a.sigma3)
        print(f"wrote {a.out}: {df['test'].nunique()} tests, {len(df)} rows")
        return 0
    dcfg = _dcfg(a.dcfg)
    _set_engine(getattr(a, "engine", None))
    from . import state as S
    spec_state = json.loads(Path(a.state).read_text()) if getattr(a, "state", None) else None
    if spec_state is not None:
        dcfg = S.apply(dcfg, spec_state)
    if a.step == "verify":
        fitres = json.loads(Path(a.fit).read_text())
        jobs = W.verify_jobs(fitres, dcfg)
        model = W.DemModel.from_config(dcfg)
        _write_csv(W.run_group(jobs, model, a.workers or dcfg["workers"]), a.out)
        print(f"verify: {len(jobs)} DEM runs in {time.time() - t0:.0f} s")
        return 0
    meas, tests = W.load_measured(a.measured, dcfg)  # bad data fails here, before any run
    if a.step == "state":
        # resolve() reads the sand's e0 (or refuses) before its first packing run
        model = W.DemModel.from_config(dcfg)
        st = S.resolve(meas, tests, dcfg, model, a.workers or dcfg["workers"])
        atomic_write_text(a.out, json.dumps(st, indent=1) + "\n")
        print(f"state: {S.describe(st)} ({time.time() - t0:.0f} s)")
    elif a.step == "design":
        groups = W.design(dcfg, tests.values())
        if a.group not in groups:
            raise SystemExit(f"unknown design group {a.group!r} (allowed: {', '.join(groups)})")
        model = W.DemModel.from_config(dcfg)
        _write_csv(W.run_group(groups[a.group], model, a.workers or 1), a.out)
        print(f"design {a.group}: {len(groups[a.group])} DEM runs in {time.time() - t0:.0f} s")
    elif a.step == "fit":
        runs = pd.concat([pd.read_csv(f) for f in a.runs], ignore_index=True)
        model = W.DemModel.from_config(dcfg)
        res, added = W.fit_adaptive(meas, tests, runs, dcfg, model, a.workers or dcfg["workers"])
        # the added runs first: fit.json (the declared output people look for) last
        _write_csv(added, a.added_runs)
        atomic_write_text(a.out, json.dumps(res, indent=1) + "\n")
        for r in res["design"]["rounds"]:
            print(f"adaptive round {r['round']}: {', '.join(r['added'])} ({r['dem_runs']} DEM runs)")
        print(f"fit: best {res['candidates'][0]['name']} in {time.time() - t0:.0f} s")
    elif a.step == "report":
        from .report import write_report
        runs = pd.concat([pd.read_csv(f) for f in a.runs], ignore_index=True)
        fitres = json.loads(Path(a.fit).read_text())
        verify = pd.read_csv(a.verify)
        rep = W.verdict(meas, tests, runs, fitres, verify, dcfg)
        rep["measured"] = a.measured
        rep["state"] = spec_state
        rep, verify = W.escalate_report(rep, meas, tests, verify, a.measured, dcfg, a.out_dir,
                                        W.DemModel.from_config(dcfg), a.workers or dcfg["workers"],
                                        _chain_start(a.out_dir, t0))
        write_report(rep, meas, verify, a.out_dir)
        print(f"named effect: {rep['named_effect']}; gap {rep['gap_before']:.4f} -> {rep['gap_after']:.4f}")
    elif a.step == "all":
        rep = W.run_all(a.measured, dcfg, a.out_dir, workers=a.workers)
        print(f"named effect: {rep['named_effect']}; gap {rep['gap_before']:.4f} -> {rep['gap_after']:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

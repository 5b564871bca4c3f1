"""Shared fixtures: the engine, and the quick bed prepared once per session.

* ``engine``: path of results/engine/liggghts; the test is skipped when it is absent.
* ``quick_bed``: the ``quick`` bed in results/quick/sample (bed.restart, bed.data,
  bed.dump, contacts.dump, sample_report.json, psd.png), prepared by
  ``sample_prep.prepare.prepare`` once per session, or reused when the report's
  fingerprint (sample/contact settings, the sample decks and code) matches.
  Returns a namespace: ``dir``, ``restart``, ``data``, ``dump``, ``contacts``,
  ``report_path``, ``report`` (the parsed JSON), ``cfg`` (the resolved config).
  Preparing it takes about 2-3 minutes on 2 cores.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

REPO = Path(__file__).resolve().parents[1]
ENGINE = REPO / "results" / "engine" / "liggghts"
QUICK_BED_DIR = REPO / "results" / "quick" / "sample"
_BED_FILES = ("bed.restart", "bed.data", "bed.dump", "contacts.dump", "sample_report.json", "psd.png")


@pytest.fixture(scope="session")
def engine() -> Path:
    if not (ENGINE.exists() and os.access(ENGINE, os.X_OK)):
        pytest.skip("engine not built: results/engine/liggghts (snakemake --cores 2 engine)")
    return ENGINE


@pytest.fixture(scope="session")
def quick_bed(engine) -> SimpleNamespace:
    from burrow import config
    from sample_prep.prepare import fingerprint, prepare

    cfg = config.load(overrides={"scale": "quick"})
    out = QUICK_BED_DIR
    rep = out / "sample_report.json"
    fresh = all((out / f).exists() for f in _BED_FILES)
    if fresh:
        try:
            fresh = json.loads(rep.read_text()).get("fingerprint") == fingerprint(cfg)
        except (OSError, ValueError):
            fresh = False
    if not fresh:
        prepare(cfg, out, binary=engine, ranks=1, log_path=out / "prepare_sample.log")
    return SimpleNamespace(
        dir=out,
        restart=out / "bed.restart",
        data=out / "bed.data",
        dump=out / "bed.dump",
        contacts=out / "contacts.dump",
        report_path=rep,
        report=json.loads(rep.read_text()),
        cfg=cfg,
    )

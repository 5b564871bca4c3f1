"""Shared fixtures: the engine, a temporary results root, the quick bed prepared once per session.

Tests never write into the repository's ``results/`` (a user's results): every
pipeline a test runs goes under a temporary results root (the setting
``results_root``). The engine stays where ``engine.binary`` says (the built
``results/engine/liggghts``, only read).

* ``engine``: path of results/engine/liggghts; the test is skipped when it is absent.
* ``results_root``: the session's results root (a temporary folder; the
  environment variable ``BURROW_TEST_RESULTS`` names a persistent one instead,
  to reuse the quick bed between sessions).
* ``quick_bed``: the ``quick`` bed in ``<results_root>/quick/sample`` (bed.restart,
  bed.data, bed.dump, contacts.dump, sample_report.json, psd.png), prepared by
  ``sample.prepare.prepare`` once per session, or reused when the report's
  fingerprint (sample/contact settings, the sample decks and code) matches.
  Returns a namespace: ``dir``, ``restart``, ``data``, ``dump``, ``contacts``,
  ``report_path``, ``report`` (the parsed JSON), ``cfg`` (the resolved config).
  Preparing it takes about 2-3 minutes on 2 cores.
* :func:`snakemake`: run this environment's Snakemake in the repository with a
  results root (``--config results_root=...``).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

# every stage's configuration checks (burrow.config.load/resolve run the registered ones)
import stage_checks  # noqa: F401

REPO = Path(__file__).resolve().parents[1]
ENGINE = REPO / "results" / "engine" / "liggghts"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
_BED_FILES = ("bed.restart", "bed.data", "bed.dump", "contacts.dump", "sample_report.json", "psd.png")


def snakemake(results_root: str | os.PathLike, *args: str, cwd: str | os.PathLike = REPO, cores: int = 2,
              timeout: int = 300) -> subprocess.CompletedProcess:
    """``snakemake --cores N ARGS`` with every output under ``results_root``.

    The results root joins the ``--config`` values of ``args`` (or starts its own ``--config``).
    """
    cmd = [SNAKEMAKE, "--cores", str(cores), *args]
    if "--config" in cmd:
        cmd.insert(cmd.index("--config") + 1, f"results_root={results_root}")
    else:
        cmd += ["--config", f"results_root={results_root}"]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def engine() -> Path:
    if not (ENGINE.exists() and os.access(ENGINE, os.X_OK)):
        pytest.skip("engine not built: results/engine/liggghts (snakemake --cores 2 engine)")
    return ENGINE


@pytest.fixture(scope="session")
def results_root(tmp_path_factory) -> Path:
    root = os.environ.get("BURROW_TEST_RESULTS")
    if root:
        root = Path(root).resolve()
        if root == (REPO / "results").resolve():
            raise pytest.UsageError("BURROW_TEST_RESULTS must not be the repository's results/")
        root.mkdir(parents=True, exist_ok=True)
        return root
    return tmp_path_factory.mktemp("results")


@pytest.fixture(scope="session")
def quick_bed(engine, results_root) -> SimpleNamespace:
    from burrow import config
    from sample.prepare import fingerprint, prepare

    cfg = config.load(overrides={"scale": "quick", "results_root": str(results_root)})
    out = results_root / "quick" / "sample"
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

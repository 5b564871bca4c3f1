"""The pipeline as users drive it (issue 6): every target dry-runs, bad
configurations stop before any job with a message naming the key, the
linter is clean."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from burrow import REPO
from burrow import config as bconfig

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TARGETS = ["all", "engine", "meshes", "sample", "paper", "calibrate", "discrepancy", "bench", "report", "sweep"]


def snakemake(*args: str, timeout: int = 300) -> subprocess.CompletedProcess:
    return subprocess.run([SNAKEMAKE, "--cores", "2", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("target", TARGETS)
def test_every_target_dry_runs(target):
    p = snakemake("-n", target)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]


def test_scale_switch_dry_runs():
    p = snakemake("-n", "sample", "--config", "scale=medium")
    assert p.returncode == 0, p.stderr[-3000:]
    assert "results/medium/sample" in p.stdout + p.stderr


# (override, the key the message must name, a fragment of the allowed range)
BAD = [
    ({"scale": "huge"}, "scale", "one of medium, paper, quick"),
    ({"contact": {"friction_deg": 95}}, "contact.friction_deg", "range [0, 89]"),
    ({"contact": {"effective_modulus_Pa": -1}}, "contact.effective_modulus_Pa", "range (0"),
    ({"contact": {"stiffness_ratio_reading": "sideways"}}, "contact.stiffness_ratio_reading", "one of ks_over_kn, kn_over_ks"),
    ({"contact": {"rolling_friction": "a lot"}}, "contact.rolling_friction", "type number"),
    ({"engine": {"mpi_ranks": 0}}, "engine.mpi_ranks", "range [1, 4096]"),
    ({"contact": {"timestep_fraction": 0.9}}, "contact.timestep_fraction", "range (0, 0.5]"),
    ({"contact": {"no_such_key": 1}}, "contact", "allowed keys"),
    ({"sample": {"porosity": 0.7}}, "sample.porosity", "0.6"),
    ({"sample": {"psd_scale_factor": 0}}, "sample.psd_scale_factor", "0"),
    ({"cases": {"case1": {"w1_mm": -1}}}, "cases.case1.w1_mm", "0"),
    ({"cases": {"case1": {"lc_mm": 0}}}, "cases.case1.lc_mm", "0"),
]


@pytest.mark.parametrize("override,key,allowed", BAD, ids=[b[1] for b in BAD])
def test_schema_rejects_bad_configuration(override, key, allowed):
    with pytest.raises(bconfig.ConfigError) as err:
        bconfig.load(overrides=override)
    msg = str(err.value)
    assert key in msg, msg
    assert allowed in msg, msg


@pytest.mark.parametrize("arg,key", [("scale=huge", "scale"), ("engine={'mpi_ranks':0}", "engine.mpi_ranks")])
def test_bad_configuration_stops_snakemake_before_any_job(arg, key):
    p = snakemake("-n", "--config", arg)
    assert p.returncode != 0
    out = p.stdout + p.stderr
    assert "Configuration error (nothing was run)" in out and key in out, out[-2000:]


def test_defaults_are_filled_and_documented():
    cfg = bconfig.load()
    schema = bconfig.load_schema()

    def walk(node, path=""):
        if not isinstance(node, dict):
            return
        for name, sub in node.get("properties", {}).items():
            assert "description" in sub or sub.get("type") == "object" or "$ref" in sub, f"{path}{name} has no description"
            walk(sub, f"{path}{name}.")

    walk(schema)
    assert cfg["contact"]["rolling_friction"] == 0.7


def test_lint_is_clean():
    p = snakemake("--lint")
    assert p.returncode == 0, p.stdout[-4000:]

"""study.contact (issue 33): table1 (default) runs the study with the paper's Table 1 values,
calibrated with the calibration's most probable values, calibration.json a declared input
of every stage. Seconds: two dry runs and pure functions."""
from __future__ import annotations

import json
from types import SimpleNamespace

import pytest

from burrow import config as bconfig
from burrow import contact
from conftest import snakemake

DOC = {"fitted": {"effective_modulus_Pa": 3.1e8, "stiffness_ratio_reading": "kn_over_ks", "kratio_kn_over_ks": 0.2,
                  "friction_deg": 24.5, "rolling_friction": 0.35}}


def test_calibrated_contact_takes_the_most_probable_values():
    c = bconfig.load()["contact"]
    out = contact.calibrated(c, DOC)
    assert out["effective_modulus_Pa"] == 3.1e8 and out["friction_deg"] == 24.5 and out["rolling_friction"] == 0.35
    assert contact.kratio_of(out) == pytest.approx(0.2)
    # what the calibration does not fit stays as configured
    for k in ("density_kg_m3", "wall_friction_deg", "timestep_fraction", "stiffness_ratio"):
        assert out[k] == c[k]
    assert c["friction_deg"] == 27   # the configuration itself is untouched
    bad = {"fitted": dict(DOC["fitted"], kratio_kn_over_ks=5.0)}
    with pytest.raises(contact.ContactLawError, match="study.contact"):
        contact.calibrated(c, bad)


def test_study_job_runs_with_the_calibrated_contact(tmp_path, monkeypatch):
    from study import jobs, stages

    (tmp_path / "calibration.json").write_text(json.dumps(DOC))
    seen = {}
    monkeypatch.setattr(stages, "run", lambda cfg, stage, case, **kw: seen.update(cfg=cfg, stage=stage))
    cfg = bconfig.load()
    for source, friction in (("table1", 27.0), ("calibrated", 24.5)):
        c = json.loads(json.dumps(cfg))
        c["study"]["contact"] = source
        jobs.penetration(input=SimpleNamespace(calibration=[str(tmp_path / "calibration.json")] if source ==
                                               "calibrated" else [], shell=str(tmp_path / "case1_shell.stl")),
                         output=SimpleNamespace(forces_csv=str(tmp_path / "quick/case1/penetration/forces.csv")),
                         params=SimpleNamespace(cfg=c, stage="penetration"), wildcards=SimpleNamespace(case="case1"),
                         log="x")
        assert seen["cfg"]["contact"]["friction_deg"] == friction, source


@pytest.mark.parametrize("source", ["table1", "calibrated"])
def test_calibrated_study_declares_the_calibration_as_input(source, tmp_path):
    p = snakemake(tmp_path, "-n", "-p", "all", "--config", f"set=study.contact={source}")
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    out = p.stdout + p.stderr
    cal = f"{tmp_path}/calibration/quick/calibration.json"
    blocks = [b for b in out.split("\nrule ") if b.startswith(("penetration:", "burial:", "opening:", "uplift:"))]
    assert len(blocks) == 8   # 2 cases x 4 stages
    for b in blocks:
        assert (cal in b.split("output:")[0]) == (source == "calibrated"), b[:400]
    assert ("rule calibration_report:" in out) == (source == "calibrated")

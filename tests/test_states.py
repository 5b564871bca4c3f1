"""Committed stage-boundary states (burrow/states.py): packed, restored on a new
machine, refused where they would mix with another run's files."""
import json
import os
import time

import pytest

from burrow import states


def make_results(root):
    """A results/{scale} folder with a finished bed, meshes and one finished Set 1."""
    res = root / "paper"
    (res / "sample" / "work").mkdir(parents=True)
    (res / "sample" / "work" / "fingerprint.txt").write_text("abc123\n")
    (res / "sample" / "work" / "deposit.restart").write_bytes(b"x" * 1000)   # intermediate: left out
    (res / "sample" / "bed.restart").write_bytes(os.urandom(4096))
    (res / "sample" / "sample_report.json").write_text('{"particles": 10}\n')
    (res / "meshes").mkdir()
    (res / "meshes" / "case1_shell.stl").write_text("solid shell\nendsolid shell\n")
    (res / "meshes" / "mesh_report.csv").write_text("case,triangles\ncase1,2\n")
    pen = res / "case1" / "penetration"
    (pen / "restart").mkdir(parents=True)
    (pen / "restart" / "penetration.500.restart").write_bytes(b"r" * 100)   # a resume point: left out
    (pen / "restart" / "attempts.json").write_text('{"fingerprint": "f00", "attempts": []}')
    (pen / "final.restart").write_bytes(os.urandom(2048))
    (pen / "forces.csv").write_text("step,foot_force_N\n0,0\n")
    (pen / "forces.csv.part").write_text("partial")
    os.symlink(res / "sample" / "bed.restart", pen / "bed.restart")        # a link: left out
    return res


def test_pack_then_restore_on_a_new_machine(tmp_path, monkeypatch):
    res = make_results(tmp_path / "old")
    store = tmp_path / "repo_states"
    assert states.main(["pack", "--scale", "paper", "--results-root", str(tmp_path / "old"),
                        "--states", str(store)]) == 0
    man = json.loads((store / "manifest.json").read_text())
    assert set(man["parts"]) == {"sample", "meshes", "case1/penetration"}
    assert set(man["parts"]["sample"]["files"]) == {"bed.restart", "sample_report.json"}
    assert set(man["parts"]["case1/penetration"]["files"]) == {"final.restart", "forces.csv"}
    assert man["parts"]["sample"]["fingerprint"] == "abc123"
    assert man["parts"]["case1/penetration"]["fingerprint"] == "f00"

    # a new machine: its code (and engine) is newer than anything packed
    new = tmp_path / "new"
    before = time.time()
    assert states.main(["restore", "--scale", "paper", "--results-root", str(new), "--states", str(store)]) == 0
    for part in man["parts"]:
        for name in man["parts"][part]["files"]:
            src, dst = res / part / name, new / "paper" / part / name
            assert dst.read_bytes() == src.read_bytes()
            assert dst.stat().st_mtime >= before
    # the stages' order: the bed older than the meshes, the meshes older than Set 1's end
    t = lambda p: (new / "paper" / p).stat().st_mtime  # noqa: E731
    assert t("sample/bed.restart") < t("meshes/mesh_report.csv") < t("case1/penetration/forces.csv")
    assert not (new / "paper" / "case1" / "penetration" / "restart").exists()
    # a second restore keeps what is there
    assert states.restore(new / "paper", store, log=lambda m: None) == []


def test_only_a_finished_part_is_packed(tmp_path):
    res = make_results(tmp_path)
    (res / "case1" / "penetration" / "forces.csv").unlink()
    with pytest.raises(states.StateError, match="not finished"):
        states.pack(res, "case1/penetration", tmp_path / "s")


def test_restore_refuses_a_mixed_folder_and_a_corrupt_archive(tmp_path):
    res = make_results(tmp_path / "old")
    store = tmp_path / "s"
    states.pack(res, "sample", store)
    new = tmp_path / "new" / "paper"
    (new / "sample").mkdir(parents=True)
    (new / "sample" / "sample_report.json").write_text("another run's\n")
    with pytest.raises(states.StateError, match="another run"):
        states.restore(new, store, log=lambda m: None)
    # a manifest whose checksum does not match the archive
    man = json.loads((store / "manifest.json").read_text())
    man["parts"]["sample"]["files"]["bed.restart"]["sha256"] = "0" * 64
    (store / "manifest.json").write_text(json.dumps(man))
    with pytest.raises(states.StateError, match="does not match"):
        states.restore(tmp_path / "other" / "paper", store, log=lambda m: None)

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
    packed = {"sample": "abc123", "case1/penetration": "f00"}   # the current code makes what was packed
    assert states.main(["restore", "--scale", "paper", "--results-root", str(new), "--states", str(store)],
                       current_for=lambda scale, results: packed.get) == 0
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


def test_restore_needs_the_current_fingerprints(tmp_path, capsys):
    """The ground's command line cannot tell a stale part (the stages make the fingerprints): it refuses."""
    res = make_results(tmp_path / "old")
    states.pack(res, "sample", tmp_path / "s")
    assert states.main(["restore", "--scale", "paper", "--results-root", str(tmp_path / "new"),
                        "--states", str(tmp_path / "s")]) == 2
    assert "stage_states" in capsys.readouterr().err
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("changed, restored", [
    ({}, {"sample", "meshes", "case1/penetration"}),
    ({"case1/penetration": "f01"}, {"sample", "meshes"}),        # a Set 1 of other settings: it runs again
    ({"sample": "abc124"}, {"meshes"}),                          # a stale bed: the Set 1 run on it goes too
])
def test_a_stale_part_is_not_restored(tmp_path, changed, restored):
    res = make_results(tmp_path / "old")
    store = tmp_path / "s"
    for part in ("sample", "meshes", "case1/penetration"):
        states.pack(res, part, store)
    current = {"sample": "abc123", "case1/penetration": "f00", **changed}
    lines = []
    got = states.restore(tmp_path / "new", store, log=lines.append, current=current.get)
    assert set(got) == restored
    for part in {"sample", "meshes", "case1/penetration"} - restored:
        assert not (tmp_path / "new" / part).exists(), part
        assert any(line.startswith(f"[states] {part}: ") and "runs again" in line for line in lines), lines
    for part in changed:
        assert any(f"{part}: stale" in line and current[part] in line for line in lines), lines


def test_a_part_whose_fingerprint_cannot_be_made_is_stale(tmp_path):
    res = make_results(tmp_path / "old")
    states.pack(res, "sample", tmp_path / "s")

    def current(part):
        raise FileNotFoundError("sample_report.json is missing")
    lines = []
    assert states.restore(tmp_path / "new", tmp_path / "s", log=lines.append, current=current) == []
    assert "cannot be made" in lines[0]


@pytest.mark.engine
def test_the_current_fingerprints_are_the_stages_own(quick_bed, tmp_path):
    """On a real quick bed: the fingerprint stage_states makes for it is the one the bed recorded,
    and another sample setting makes another (that bed is stale)."""
    import stage_checks
    import stage_states

    res = quick_bed.dir.parent
    store = tmp_path / "s"
    states.pack(res, "sample", store)
    cfg = stage_checks.load(overrides={"scale": "quick"})
    assert stage_states.current_fingerprints(cfg, res)("sample") == quick_bed.report["fingerprint"]
    new = tmp_path / "new" / "quick"
    assert states.restore(new, store, log=lambda m: None,
                          current=stage_states.current_fingerprints(cfg, new)) == ["sample"]
    other = stage_checks.load(overrides={"scale": "quick", "sample": {"seed": 7}})
    assert states.restore(tmp_path / "other" / "quick", store, log=lambda m: None,
                          current=stage_states.current_fingerprints(other, tmp_path / "other" / "quick")) == []

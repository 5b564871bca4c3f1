"""Bad input is refused when the workflow loads, before any job is planned, in one line (issue 34).

Each table row is an input a user gives and the one line it must produce; the
checks that run at load are tried with ``snakemake -n`` (the line, no traceback,
nothing made under the results root). Where a refused setting would have cost a
finished output (Snakemake deletes the outputs of a job it reruns), a real run
(not a dry one) on a results root holding a finished bed shows nothing was deleted.
"""
from __future__ import annotations

import fcntl
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from burrow import REPO
from burrow import config as bconfig
from burrow import liggghts
from burrow import measured as measured_io
from burrow import preflight
from burrow.triaxial import cache as tcache
from conftest import SNAKEMAKE, snakemake

HEADER = "test,sigma3_kPa,axial_strain,volumetric_strain,deviator_kPa"


def _csv(rows, header=HEADER, comment=None) -> str:
    lines = ([f"# {comment}"] if comment else []) + [header] + [",".join(map(str, r)) for r in rows]
    return "\n".join(lines) + "\n"


def _test(name, s3, strains=(0.0, 0.01, 0.02, 0.05), q=(0, 60, 90, 110)):
    return [(name, s3, e, -0.1 * e, qq) for e, qq in zip(strains, q)]


GOOD = _csv(_test("t100", 100) + _test("t200", 200))


def _one_line(p: subprocess.CompletedProcess, fragment: str) -> str:
    """The run was refused at load with one line holding ``fragment``, and no traceback."""
    out = p.stdout + p.stderr
    assert p.returncode != 0, out[-3000:]
    assert "Traceback" not in out and 'File "' not in out, out[-3000:]
    assert "Configuration error (nothing was run)" in out, out[-3000:]
    after = out.split("Configuration error (nothing was run):\n", 1)[1].strip().splitlines()
    assert len(after) == 1, after
    assert fragment in after[0], after[0]
    return after[0]


def _nothing_made(root: Path) -> None:
    made = [p for p in root.rglob("*")] if root.exists() else []
    assert not made, made


# ------------------------------------------------------------------ measured data
# (name, file content (str or bytes; None = a folder), the line's fragment)
BAD_MEASURED = [
    ("empty", "", "empty file"),
    ("header_only", HEADER + "\n", "no data rows"),
    ("missing_column", _csv([r[:4] for r in _test("t", 100)], header="test,sigma3_kPa,axial_strain,volumetric_strain"),
     "missing column(s) deviator_kPa"),
    ("nan", _csv(_test("t", 100)[:3] + [("t", 100, "nan", 0, 10)]), "column axial_strain has a missing or non-numeric"),
    ("inf", _csv(_test("t", 100)[:3] + [("t", 100, 0.06, 0, "inf")]), "column deviator_kPa has a missing or non-numeric"),
    ("sigma3_zero", _csv(_test("t", 0)), "the effective confining stress must be > 0 kPa"),
    ("sigma3_MPa", _csv(_test("t", 0.1) + _test("u", 0.2)), "a confining stress in MPa?"),
    ("strain_percent", _csv(_test("t", 100, strains=(0, 1, 2, 5))), "strain in percent?"),
    ("strain_percent_small", _csv(_test("t", 100, strains=(0, 0.2, 0.4, 0.8))), "strain in percent?"),
    ("one_row", _csv(_test("t", 100)[:1]), "has 1 rows; at least 3 points per test"),
    ("two_sigma3_one_name", _csv(_test("t", 100) + _test("t", 200)), "has sigma3_kPa from 100.0 to 200.0"),
    ("semicolons", _csv([], header=HEADER.replace(",", ";")) + "t;100;0;0;0\n", "separated by semicolons"),
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)), "not a text CSV file"),
    ("folder", None, "is a folder, not a CSV file"),
    ("negative_strain", _csv(_test("t", 100, strains=(0, -0.01, -0.02, -0.05))), "negative axial strain"),
    ("unload_reload", _csv(_test("t", 100, strains=(0, 0.02, 0.01, 0.05))), "unloads at data row 3"),
    ("not_there", "MISSING", "does not exist"),
]


def _write(tmp_path: Path, name: str, content) -> Path:
    path = tmp_path / "data" / f"{name}.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    if content is None:
        path.mkdir()
    elif content == "MISSING":
        pass
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


@pytest.mark.parametrize("name,content,fragment", BAD_MEASURED, ids=[b[0] for b in BAD_MEASURED])
def test_bad_measured_file_is_refused_at_load_by_discrepancy(name, content, fragment, tmp_path):
    path = _write(tmp_path, name, content)
    line = _one_line(snakemake(tmp_path / "results", "-n", "discrepancy", "--config", f"measured={path}"), fragment)
    assert line.startswith("invalid setting measured:") and str(path) in line, line
    _nothing_made(tmp_path / "results")


@pytest.mark.parametrize("name", ["negative_strain", "unload_reload", "sigma3_MPa", "binary", "folder"])
def test_bad_measured_file_is_refused_at_load_by_calibration_through_the_same_reader(name, tmp_path):
    _, content, fragment = next(b for b in BAD_MEASURED if b[0] == name)
    path = _write(tmp_path, name, content)
    p = snakemake(tmp_path / "results", "-n", "calibrate", "--config", f"set=calibration.measured.file={path}")
    line = _one_line(p, fragment)
    assert line.startswith("invalid setting calibration.measured.file:") and str(path) in line, line
    # the calibration's reader in the job (calibration.fit) is the same one
    from calibration import fit as cal_fit

    cfg = bconfig.load(overrides={"set": f"calibration.measured.file={path}"}, checks=())
    with pytest.raises(measured_io.MeasuredDataError, match=re.escape(fragment)):
        cal_fit.load_targets(cfg)
    _nothing_made(tmp_path / "results")


def test_calibration_needs_a_measured_test_at_each_sigma3_at_load(tmp_path):
    path = _write(tmp_path, "only100", _csv(_test("t100", 100)))
    p = snakemake(tmp_path / "results", "-n", "calibrate", "--config", f"set=calibration.measured.file={path}")
    _one_line(p, "no measured test at 200 kPa")


def test_a_hash_in_a_test_name_is_data_and_a_line_starting_with_hash_a_comment(tmp_path):
    path = _write(tmp_path, "hash", _csv(_test("Test #1", 100) + _test("Test #2", 200), comment="lab: #42"))
    df = measured_io.read_compression(path)
    assert list(dict.fromkeys(df["test"])) == ["Test #1", "Test #2"]
    assert len(df) == 8


def _dry_outputs(root: Path, *args) -> list[str]:
    p = snakemake(root, "-n", *args)
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    return re.findall(r"^    output: (.*)$", p.stdout + p.stderr, re.MULTILINE)


def test_measured_files_are_inputs_keyed_by_content(tmp_path):
    root = tmp_path / "results"
    a = _write(tmp_path / "A", "tests", GOOD)
    b = _write(tmp_path / "B", "tests", GOOD.replace(",110\n", ",111\n"))
    out_a = _dry_outputs(root, "discrepancy", "--config", f"measured={a}")
    out_b = _dry_outputs(root, "discrepancy", "--config", f"measured={b}")
    fa = {Path(f).parent for o in out_a for f in o.split(", ") if f.endswith("report.json")}
    fb = {Path(f).parent for o in out_b for f in o.split(", ") if f.endswith("report.json")}
    # two files of one name: two folders, each named after the file's content
    assert fa == {root / "discrepancy" / f"tests-{measured_io.content_key(a)}"}, fa
    assert fb == {root / "discrepancy" / f"tests-{measured_io.content_key(b)}"} and fa != fb, fb
    # ... and not the LEAP default's folder, even when named like it
    leap = _write(tmp_path / "C", "ottawa_f65_TC_e724", GOOD)
    out_l = _dry_outputs(root, "discrepancy", "--config", f"measured={leap}")
    assert not any(f"{root}/discrepancy/ottawa_f65_TC_e724/" in o for o in out_l)
    # the file is an input of the jobs that read it (an edit reruns them)
    p = snakemake(root, "-n", "-p", "discrepancy", "--config", f"measured={a}")
    assert re.search(rf"^    input: .*{re.escape(str(a))}", p.stdout, re.MULTILINE), p.stdout[-2000:]
    # the calibration's file too: an input of the fits, in a folder of its own
    p = snakemake(root, "-n", "calibrate", "--config", f"set=calibration.measured.file={a} "
                  "calibration.measured.sigma3_kPa=[100,200]")
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    fits = re.findall(r"^    input: (.*)\n    output: (.*fit_\w+\.json)", p.stdout, re.MULTILINE)
    assert fits and all(str(a) in i for i, _ in fits), fits
    assert all(f"{root}/calibration/tests-{measured_io.content_key(a)}/quick/" in o for _, o in fits), fits
    # ... where a study run with the calibrated contact reads it
    assert measured_io.calibration_folder({"results_root": str(root), "calibration": {"measured": {"file": str(a)}}}) \
        == f"{root}/calibration/tests-{measured_io.content_key(a)}"
    p = snakemake(root, "-n", "all", "--config", f"set=calibration.measured.file={a} "
                  "calibration.measured.sigma3_kPa=[100,200] study.contact=calibrated")
    assert p.returncode == 0, (p.stdout + p.stderr)[-3000:]
    assert f"{root}/calibration/tests-{measured_io.content_key(a)}/quick/calibration.json" in p.stdout, p.stdout[-3000:]


# ------------------------------------------------------------------ settings
# (--config entries, the line's fragment)
BAD_SETTINGS = [
    (["set=contact.friction_deg=.nan"], "invalid setting contact.friction_deg: nan is not a finite number"),
    (["set=contact.effective_modulus_Pa=.inf"], "invalid setting contact.effective_modulus_Pa: inf is not a finite"),
    (["set=contact.density_kg_m3=-.inf"], "invalid setting contact.density_kg_m3: -inf is not a finite number"),
    (["set=study.mass_scaling=.nan"], "invalid setting study.mass_scaling: nan"),
    (["set=penetration.speed_m_s=.nan"], "invalid setting penetration.speed_m_s: nan"),
    (["set=discrepancy.none_factor=.nan"], "invalid setting discrepancy.none_factor: nan"),
    (["set=sample.damping_alpha=.nan"], "invalid setting sample.damping_alpha: nan"),
    (["set=output.force_interval_s=.nan"], "invalid setting output.force_interval_s: nan"),
    (["set=sample.particles=.nan"], "invalid setting sample.particles: nan"),
    (["set=sample.particles=200"], "invalid setting sample.particles: 200 particles make a bed"),
    (["set=study.symmetry=quarter sample.core_plane_margin_d50=9"],
     "invalid setting sample.core_plane_margin_d50: 9 x D50"),
    (["set=scales.quik.sample.particles=5000"], "invalid setting scales.quik: set on the command line"),
    (["set=sample.seed=5", "set=sample.seed=6"], "invalid setting sample.seed: set twice, to 5 in set='sample.seed=5'"),
    (["set=contact.effective_modulus_Pa=2e"], "invalid setting contact.effective_modulus_Pa: '2e' is not of type"),
]


@pytest.mark.parametrize("args,fragment", BAD_SETTINGS, ids=[" ".join(b[0]) for b in BAD_SETTINGS])
def test_bad_setting_is_refused_at_load(args, fragment, tmp_path):
    _one_line(snakemake(tmp_path, "-n", "--config", *args), fragment)
    _nothing_made(tmp_path)


def test_config_given_twice_is_refused(tmp_path):
    p = subprocess.run([SNAKEMAKE, "-n", "--cores", "1", "--config", f"results_root={tmp_path}",
                        "--config", "set=sample.seed=5"], cwd=REPO, capture_output=True, text=True, timeout=300)
    _one_line(p, "invalid setting --config: given twice")


def test_ranks_beyond_the_cores_given_or_the_machines_are_refused_at_load(tmp_path):
    line = _one_line(snakemake(tmp_path, "-n", "sample", "--config", "set=engine.mpi_ranks=2", cores=1),
                     "invalid setting engine.mpi_ranks: 2 exceeds the 1 cores given to Snakemake (--cores 1)")
    many = liggghts.available_cores() + 1
    _one_line(snakemake(tmp_path, "-n", "sample", "--config", f"set=engine.mpi_ranks={many}", cores=many),
              f"invalid setting engine.mpi_ranks: {many} exceeds the {many - 1} cores of this machine")
    assert "machine" not in line


def _configfile(tmp_path: Path, text: str) -> Path:
    f = tmp_path / "extra.yaml"
    f.write_text(text)
    return f


# (a --configfile's text, the line's fragment)
BAD_FILES = [
    ("scales:\n  quik:\n    sample: {particles: 5000}\n",
     "invalid setting scales.quik: unknown scale preset (allowed keys: coarse, medium, paper, quick; did you mean quick?)"),
    ("scales:\n  quick:\n    sampel: {particles: 5000}\n", "invalid setting scales.quick.sampel: unknown setting"),
    ("scales:\n  paper:\n    sample: {particles: many}\n", "invalid setting scales.paper.sample.particles: 'many' is not of type"),
    ("scales:\n  medium:\n    contact: {friction_deg: .nan}\n", "invalid setting scales.medium.contact.friction_deg: nan"),
    ("scale: quick\nscale: paper\n", "found the key 'scale' twice (first on line 1)"),
    ("contact:\n  friction_deg: 30\n  friction_deg: 31\n", "found the key 'friction_deg' twice (first on line 2)"),
]


@pytest.mark.parametrize("text,fragment", BAD_FILES, ids=[b[1][:40] for b in BAD_FILES])
def test_bad_configuration_file_is_refused_at_load(text, fragment, tmp_path):
    f = _configfile(tmp_path, text)
    _one_line(snakemake(tmp_path / "results", "-n", "--configfile", str(f)), fragment)
    _nothing_made(tmp_path / "results")


def _workdir_with(tmp_path: Path, text: str) -> Path:
    """A working folder whose config/config.yaml is the repository's plus ``text``."""
    wd = tmp_path / "wd"
    (wd / "config").mkdir(parents=True)
    (wd / "config" / "config.yaml").write_text(bconfig.DEFAULT_CONFIG.read_text() + text)
    return wd


@pytest.mark.parametrize("text,fragment", [
    ("contact:\n  friction_deg: 30\n", "config/config.yaml, line "),
    ("sample: [1,\n", "invalid configuration file config/config.yaml, line "),
    ("\tscale: quick\n", "invalid configuration file config/config.yaml, line "),
], ids=["duplicate_key", "syntax_error", "tab"])
def test_the_configuration_files_yaml_error_names_the_file_and_line(text, fragment, tmp_path):
    wd = _workdir_with(tmp_path, text)
    p = subprocess.run([SNAKEMAKE, "-s", str(REPO / "Snakefile"), "-d", str(wd), "-n", "--cores", "1",
                        "--config", f"results_root={tmp_path / 'results'}"], capture_output=True, text=True,
                       timeout=300)
    line = _one_line(p, fragment)
    assert re.search(r"line \d+, column \d+", line), line


def test_numbers_as_users_write_them_are_numbers():
    for text in ("2e8", "2.0e+8", "2E8", "200000000"):
        cfg = bconfig.load(overrides={"set": f"contact.effective_modulus_Pa={text}"}, checks=())
        assert cfg["contact"]["effective_modulus_Pa"] == 2e8
    # in the YAML form of --config (Snakemake reads 2e8 there as a string), and in a list
    cfg = bconfig.load(overrides={"contact": {"effective_modulus_Pa": "2e8"}, "set": "calibration.measured.sigma3_kPa=[1e2,2e2]"},
                       checks=())
    assert cfg["contact"]["effective_modulus_Pa"] == 2e8
    assert cfg["calibration"]["measured"]["sigma3_kPa"] == [100.0, 200.0]
    cfg = bconfig.load(overrides={"set": "output.force_interval_s=5e-3 sample.particles=2.0e+3"}, checks=())
    assert cfg["output"]["force_interval_s"] == 0.005
    assert cfg["sample"]["particles"] == 2000 and isinstance(cfg["sample"]["particles"], int)
    # and a folder named 2024 is a folder name, not a number refused
    assert bconfig.load(overrides={"results_root": 2024}, checks=())["results_root"] == "2024"


def test_yaml_reads_1e_minus_3_as_a_number_in_a_file(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("a: 1e-3\nb: 2e8\nc: 2.0e+8\nd: '2e8'\n")
    assert bconfig.read_yaml(f) == {"a": 1e-3, "b": 2e8, "c": 2e8, "d": "2e8"}


def test_results_root_that_is_a_file_or_read_only_gives_one_line(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    _one_line(snakemake(f, "-n", "sample"), f"invalid setting results_root: {f} is a file, not a folder")
    _one_line(snakemake(f / "below", "-n", "sample"), f"invalid setting results_root: {f}/below lies under {f}, a file")
    # /proc takes no new files, even from root (os.access alone would say yes to root)
    _one_line(snakemake("/proc/burrow_results", "-n", "sample"),
              "invalid setting results_root: /proc/burrow_results cannot be made: /proc is read-only")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        if not preflight._writable(ro):  # root writes into a mode-555 folder (covered by /proc above)
            _one_line(snakemake(ro, "-n", "sample"), f"invalid setting results_root: {ro} is read-only")
    finally:
        ro.chmod(0o755)


# ------------------------------------------------ nothing deleted for a refused job
_BED = ("bed.restart", "bed.data", "bed.dump", "contacts.dump", "sample_report.json", "psd.png")


@pytest.mark.parametrize("setting,fragment", [
    ("sample.particles=500 sample.seed=5 engine.mpi_ranks=4", "invalid setting engine.mpi_ranks: 4 exceeds the 1 cores"),
    ("sample.particles=200", "invalid setting sample.particles: 200 particles make a bed"),
    ("contact.friction_deg=.nan", "invalid setting contact.friction_deg: nan"),
])
def test_a_refused_setting_deletes_no_finished_output(setting, fragment, tmp_path):
    """A real run (not -n) on a results root with a finished bed: refused at load, the bed untouched."""
    bed = tmp_path / "quick" / "sample"
    bed.mkdir(parents=True)
    for f in _BED:
        (bed / f).write_text(f"finished {f}\n")
    before = {f: (bed / f).stat().st_mtime_ns for f in _BED}
    _one_line(snakemake(tmp_path, "sample", "--config", f"set={setting}", cores=1), fragment)
    assert {f: (bed / f).stat().st_mtime_ns for f in _BED if (bed / f).exists()} == before
    assert all((bed / f).read_text() == f"finished {f}\n" for f in _BED)


# ------------------------------------------------------------------ precedence
def test_precedence_is_shown_one_line_per_key(tmp_path):
    p = snakemake(tmp_path, "-n", "sample", "--config", "set=sample.seed=5", "set=contact.friction_deg=30")
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    lines = [ln for ln in out.splitlines() if ln.startswith("setting ")]
    assert "setting sample.particles = 2000 from scales.quick (overrides 343125 in config/config.yaml)" in lines, lines
    assert "setting penetration.duration_s = 1.0 from scales.quick (overrides 1.5 in config/config.yaml)" in lines
    # two set= entries: both kept (Snakemake alone keeps the last), each shown
    assert "setting sample.seed = 5 from the command line (overrides 20261214 in config/config.yaml)" in lines
    assert "setting contact.friction_deg = 30 from the command line (overrides 27 in config/config.yaml)" in lines
    assert len(lines) == len(set(ln.split(" = ")[0] for ln in lines))
    # a command-line value over the preset names both
    notes = bconfig.precedence(bconfig.read_yaml(bconfig.DEFAULT_CONFIG), {"set": "sample.particles=3000"}, "quick")
    assert "setting sample.particles = 3000 from the command line (overrides 343125 in config/config.yaml, " \
           "scales.quick 2000)" in notes, notes


def test_two_set_entries_are_merged():
    assert bconfig.merge_set_entries(["a.b=1", "c.d=2", "a.b=1"]) == "a.b=1 c.d=2 a.b=1"
    with pytest.raises(bconfig.ConfigError, match=r"invalid setting a\.b: set twice, to 1 in set='a.b=1' and to 2"):
        bconfig.merge_set_entries(["a.b=1", "a.b=2"])


# ------------------------------------------------------------------ the results root's lock
def test_a_second_snakemake_on_a_locked_results_root_is_refused(tmp_path):
    tmp_path.mkdir(exist_ok=True)
    lock = tmp_path / preflight.LOCK_NAME
    with open(lock, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fh.write("the Snakemake of pid 1 in /some/other/clone\n")
        fh.flush()
        # a real run (a dry run plans only and takes no lock); refused before any job
        line = _one_line(snakemake(tmp_path, "meshes", cores=1), "is in use by the Snakemake of pid 1 in /some/other/clone")
        assert "results_root" in line
        assert snakemake(tmp_path, "-n", "meshes", cores=1).returncode == 0
    assert not (tmp_path / "quick").exists()


def test_a_running_snakemake_holds_its_results_roots_lock(tmp_path):
    """A real run (the meshes, seconds) holds the lock; a second Snakemake on the same root, as
    from another clone, is refused at load; the first finishes; the lock is free after it."""
    import time

    env = {k: v for k, v in os.environ.items() if k != preflight.LOCK_ENV}
    first = subprocess.Popen([SNAKEMAKE, "--cores", "1", "meshes", "--config", f"results_root={tmp_path}"], cwd=REPO,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    lock = tmp_path / preflight.LOCK_NAME
    try:
        for _ in range(600):
            if lock.exists() and lock.read_text().strip() or first.poll() is not None:
                break
            time.sleep(0.1)
        assert first.poll() is None, "the meshes finished before the second Snakemake started"
        _one_line(snakemake(tmp_path, "meshes", cores=1), f"is in use by the Snakemake of pid {first.pid}")
        out, _ = first.communicate(timeout=600)
        assert first.returncode == 0, out[-3000:]
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
    assert (tmp_path / "quick" / "meshes" / "mesh_report.csv").exists()
    p = snakemake(tmp_path, "meshes", cores=1)
    assert p.returncode == 0 and "Nothing to be done" in p.stdout + p.stderr, (p.stdout + p.stderr)[-2000:]


def test_the_lock_is_held_while_snakemake_runs_and_freed_after(tmp_path):
    env = {**os.environ}
    env.pop(preflight.LOCK_ENV, None)
    code = ("import sys, time\nfrom burrow import preflight\n"
            f"preflight.lock_results_root({{'results_root': {str(tmp_path)!r}}})\n"
            "print('locked', flush=True)\ntime.sleep(30)\n")
    holder = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(bconfig.ConfigError, match=r"is in use by the Snakemake of pid \d+"):
            preflight.lock_results_root({"results_root": str(tmp_path)})
    finally:
        holder.kill()
        holder.wait()
    # a killed holder frees it (flock): the next one takes it
    saved = os.environ.pop(preflight.LOCK_ENV, None)
    try:
        assert preflight.lock_results_root({"results_root": str(tmp_path)}) == tmp_path / preflight.LOCK_NAME
    finally:
        os.close(preflight._LOCK_FD)
        preflight._LOCK_FD = None
        os.environ.pop(preflight.LOCK_ENV, None)
        if saved is not None:
            os.environ[preflight.LOCK_ENV] = saved


# ------------------------------------------------------------------ interrupted runs
def test_an_interrupted_engine_run_is_not_a_result(tmp_path):
    """LIGGGHTS catches SIGINT/SIGTERM, writes restart_forced_liggghts_<step>.data and quits with 0:
    the run fails loudly, and the forced restart is removed."""
    fake = tmp_path / "fake_liggghts"
    fake.write_text("#!/bin/sh\necho 'Step Atoms'\necho '\nSIGINT/SIGTERM caught - Writing restart on next occasion "
                    "and quitting after that.'\necho x > restart_forced_liggghts_1200.data\nexit 0\n")
    fake.chmod(0o755)
    deck = tmp_path / "in.x.liggghts"
    deck.write_text("# nothing\n")
    run = tmp_path / "run"
    with pytest.raises(liggghts.LiggghtsError, match=r"interrupted \(SIGINT/SIGTERM\)"):
        liggghts.run(deck, run, binary=fake, echo=False)
    assert not list(run.glob("restart_forced_*"))
    # one left by an earlier interrupted run is removed before the next run starts
    (run / "restart_forced_liggghts_5.data").write_text("x")
    fake.write_text("#!/bin/sh\necho 'Loop time of 1 on 1 procs for 10 steps with 5 atoms'\nexit 0\n")
    liggghts.run(deck, run, binary=fake, echo=False)
    assert not list(run.glob("restart_forced_*"))


SIGINT_DECK = """\
atom_style sphere
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 1 reg
neighbor 0.002 bin
neigh_modify delay 0
pair_style gran model hertz tangential history
pair_coeff * *
fix m1 all property/global youngsModulus peratomtype 5e6
fix m2 all property/global poissonsRatio peratomtype 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.3
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
create_atoms 1 single 0 0 0 units box
set atom 1 diameter 0.01 density 2500
fix integr all nve/sphere
timestep 1e-6
thermo 1000000
run 200000000
"""


@pytest.mark.engine
def test_ctrl_c_to_the_real_engine_is_not_a_result(engine, tmp_path, monkeypatch):
    """The engine itself: SIGINT makes LIGGGHTS write restart_forced_liggghts_<step>.data and end
    its run loop normally ("Loop time ... for <all> steps", exit 0); the runner refuses the run."""
    import signal
    import threading
    import time

    procs = []
    real_popen = subprocess.Popen

    def popen(*a, **k):
        procs.append(real_popen(*a, **k))
        return procs[-1]

    monkeypatch.setattr(liggghts.subprocess, "Popen", popen)
    deck = tmp_path / "in.sigint.liggghts"
    deck.write_text(SIGINT_DECK)

    def interrupt():
        time.sleep(3)
        procs[0].send_signal(signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(liggghts.LiggghtsError, match=r"interrupted \(SIGINT/SIGTERM\)"):
        liggghts.run(deck, tmp_path / "run", binary=engine, echo=False, timeout=120)
    screen = (tmp_path / "run" / "screen.log").read_text()
    assert liggghts.INTERRUPT_MARK in screen and procs[0].returncode == 0, screen[-2000:]
    assert "Forced restart written" in screen, screen[-2000:]  # ... and removed:
    assert not list((tmp_path / "run").glob("restart_forced_*"))


def test_a_killed_runs_hidden_cache_folder_is_cleaned(tmp_path):
    root = tmp_path / "cache"
    root.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    import socket

    stale = root / ".abc123-xyz"
    stale.mkdir()
    (stale / tcache.OWNER).write_text(f"{socket.gethostname()}:{dead.pid}")
    (stale / "log.liggghts").write_text("half a run")
    live = root / ".def456-uvw"
    live.mkdir()
    (live / tcache.OWNER).write_text(f"{socket.gethostname()}:{os.getpid()}")
    foreign = root / ".ghi789-rst"
    foreign.mkdir()
    (foreign / tcache.OWNER).write_text(f"another-host:{dead.pid}")
    final = tcache.fill(root, "abc123", lambda tmp: (tmp / "curve.csv").write_text("a\n1\n"))
    assert not stale.exists() and live.exists() and foreign.exists()
    assert (final / "curve.csv").exists() and not (final / tcache.OWNER).exists()
    assert sorted(p.name for p in root.iterdir()) == [".def456-uvw", ".ghi789-rst", "abc123"]

"""Every command in the README works as typed (issue 17).

Each command of the README's code blocks (fenced ```bash blocks and indented
blocks) is checked: a `snakemake` call runs as typed with `-n` added, under a
temporary results root and with a small measured file for `PATH.csv`, and must
plan at least one job there; any other command is checked for the files and
options it names. A command this file does not know fails the test, so a new
README command gets a check. The README's examples of error messages are
compared with what the code prints.
"""
from __future__ import annotations

import re
import shlex
import subprocess
import tomllib
from pathlib import Path

import pytest
import yaml

from burrow import REPO, liggghts
from burrow import config as bconfig
from conftest import SNAKEMAKE

README = (REPO / "README.md").read_text()


def readme_commands(text: str = README) -> list[str]:
    """The command lines of the README's code blocks (comments and blank lines dropped)."""
    lines = []
    for block in re.findall(r"^```(?:bash|sh|console)\n(.*?)^```", text, re.MULTILINE | re.DOTALL):
        lines += block.splitlines()
    # indented blocks (4 spaces after a blank line) that hold commands
    lines += [m.group(1) for m in re.finditer(r"(?<=\n\n)    ((?:snakemake|bash|\.venv|cd) .*)$", text, re.MULTILINE)]
    out = []
    for line in lines:
        words = shlex.split(line, comments=True)
        if words:
            out.append(shlex.join(words))
    return out


COMMANDS = readme_commands()
SNAKEMAKE_COMMANDS = [c for c in COMMANDS if c.startswith("snakemake ")]
OTHER_COMMANDS = [c for c in COMMANDS if not c.startswith("snakemake ")]


def test_the_readme_has_the_commands_this_file_checks():
    assert len(SNAKEMAKE_COMMANDS) >= 10 and "bash setup.sh" in COMMANDS
    assert any("--profile profiles/slurm" in c for c in SNAKEMAKE_COMMANDS)
    assert any("PATH.csv" in c for c in SNAKEMAKE_COMMANDS)
    assert "snakemake --cores 2" in SNAKEMAKE_COMMANDS  # the default target


@pytest.fixture(scope="module")
def measured_csv(tmp_path_factory) -> Path:
    """A small measured file in the tidy form: three LEAP-2015 TC tests."""
    from burrow import measured

    out = tmp_path_factory.mktemp("measured") / "leap_tc_e724.csv"
    measured.leap_to_tidy(None, out, modes=("TC",), e0=0.724, sigma3_kPa=[100, 200, 300])
    return out


def _as_dry_run(command: str, root: Path, measured_csv: Path) -> list[str]:
    words = shlex.split(command.replace("PATH.csv", str(measured_csv)))
    assert words[0] == "snakemake"
    words[0] = SNAKEMAKE
    # the temporary results root wins over one the command sets: it is the last --config value
    tail = [f"results_root={root}"] if "--config" in words else ["--config", f"results_root={root}"]
    return [*words, *tail, "-n"]


@pytest.mark.parametrize("command", SNAKEMAKE_COMMANDS)
def test_readme_snakemake_command_plans_jobs(command, tmp_path, measured_csv):
    root = tmp_path / "results"
    p = subprocess.run(_as_dry_run(command, root, measured_csv), cwd=REPO, capture_output=True, text=True,
                       timeout=300)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    assert "Traceback" not in out, out[-3000:]
    assert "Nothing to be done" not in out and "Job stats:" in out, f"{command} plans nothing:\n{out[-2000:]}"
    if "--profile profiles/slurm" in command:
        assert "slurm" in yaml.safe_load((REPO / "profiles/slurm/config.yaml").read_text())["executor"]
    # nothing is planned under the repository's own results/ (except the engine, outside the results root)
    planned = re.findall(r"^    output: (.*)$", p.stdout, re.MULTILINE)
    for line in planned:
        for f in line.split(", "):
            assert Path(f).is_relative_to(root) or "engine" in f, f"{command} would write {f}"


def test_every_other_command_is_checked():
    known = {"bash setup.sh", ".venv/bin/python -m pytest", "source .venv/bin/activate"}
    rerun = [c for c in OTHER_COMMANDS if c.startswith("cd ")]
    checked = set(rerun) | set(STATES_COMMANDS)
    assert set(OTHER_COMMANDS) - checked <= known, set(OTHER_COMMANDS) - checked - known
    assert len(rerun) == 1, rerun


STATES_COMMANDS = [c for c in OTHER_COMMANDS if c.startswith("python -m stage_states ")]


def test_states_commands_parse():
    """The README's pack/restore lines are the CLI's own arguments (parsed, not run)."""
    from burrow import states

    assert {shlex.split(c)[3] for c in STATES_COMMANDS} == {"pack", "restore"}
    for c in STATES_COMMANDS:
        a = states.parser().parse_args(shlex.split(c)[3:])
        assert a.scale == "paper"


def test_setup_command():
    setup = (REPO / "setup.sh").read_text()
    assert "--no-run) run_main=0" in setup  # the README's `bash setup.sh --no-run`
    assert "--bench) bench=1" in setup and "lammps linux-perf" in setup  # the engine benchmarks' tools
    assert "python3 -m venv .venv" in setup  # `source .venv/bin/activate`
    assert "-m pip install -q -e ." in setup
    assert ".venv/bin/snakemake --cores \"$cores\" engine" in setup
    # the quick study: Snakemake's default target, no target named
    last = [ln.strip() for ln in setup.splitlines() if "snakemake --cores" in ln][-1]
    assert last == '.venv/bin/snakemake --cores "$cores"', last


def test_pytest_command():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert any(d.startswith("pytest==") for d in project["project"]["dependencies"])
    paths = project["tool"]["pytest"]["ini_options"]["testpaths"]
    assert all((REPO / p).is_dir() for p in paths)


def test_deck_rerun_command_names_real_paths():
    (line,) = [c for c in OTHER_COMMANDS if c.startswith("cd ")]
    words = shlex.split(line)
    folder = Path(words[1])
    assert words[2] == "&&"
    exe, deck = words[3], words[words.index("-in") + 1]
    root, scale, case, stage = folder.parts
    cfg = bconfig.load()
    assert root == cfg["results_root"] and scale in cfg["scales"] and case in cfg["cases"]
    from study.stages import STAGES

    assert stage in STAGES and deck == f"in.{stage}.liggghts" and (REPO / "liggghts_inputs" / deck).exists()
    # the engine path, taken from the run folder, is engine.binary
    assert (folder / exe).as_posix().count("..") == 3
    assert Path(*(folder / exe).parts[4 + 3:]) == Path(cfg["engine"]["binary"]).relative_to(cfg["results_root"])
    # the options are the ones the pipeline itself passes to the engine
    cmd = liggghts.command(deck, {"x": 1}, Path(exe))
    assert {"-in", "-var"} <= set(cmd) and {"-in", "-var"} <= set(words)


def test_readme_configuration_error_is_what_snakemake_prints(tmp_path):
    m = re.search(r"`(snakemake -n --config [^`]+)` prints\n\n((?:    .*\n)+)", README)
    assert m, "the README's configuration-error example is gone"
    command, expected = m.group(1), [ln.strip() for ln in m.group(2).splitlines()]
    words = shlex.split(command)
    p = subprocess.run([SNAKEMAKE, *words[1:], f"results_root={tmp_path}"], cwd=REPO, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode != 0
    got = [ln.strip() for ln in (p.stdout + p.stderr).splitlines()]
    assert all(e in got for e in expected), (expected, got[-5:])


def test_readme_typo_example_is_what_the_code_says():
    m = re.search(r"`(invalid setting contact\.frction_deg: unknown setting \(allowed keys: )\.\.\., friction_deg, \.\.\.; "
                  r"(did you mean friction_deg\?\))`", README)
    assert m, "the README's typo example is gone"
    with pytest.raises(bconfig.ConfigError) as err:
        bconfig.load(overrides={"set": "contact.frction_deg=30"})
    assert str(err.value).startswith(m.group(1)) and str(err.value).endswith(m.group(2))


def test_readme_mpi_error_example_is_what_the_runner_says():
    m = re.search(r"`(invalid setting engine\.mpi_ranks: 4 exceeds the 2 cores available to this job) \.\.\.`", README)
    assert m, "the README's MPI example is gone"
    with pytest.raises(liggghts.LiggghtsError) as err:
        liggghts.command("in.x", {}, Path("/e"), ranks=4, cores=2)
    assert str(err.value).startswith(m.group(1))

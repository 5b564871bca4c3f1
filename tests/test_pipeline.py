"""The pipeline as users drive it (issues 6, 12, 17): every target plans its jobs
in an empty results root, the default target is `all`, every simulation job
honours engine.binary and engine.mpi_ranks and declares the decks it runs,
bad configurations stop before any job with a one-line message naming the key
(never a traceback), the linter is clean. Dry runs only: seconds each."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from burrow import REPO
from burrow import config as bconfig
from burrow import liggghts
from conftest import ENGINE, SNAKEMAKE, snakemake

# every target, and the rules it must plan in an empty results root
TARGETS = {
    "all": {"mesh_penetrators", "prepare_sample", "penetration", "burial", "opening", "uplift", "summary", "fig4",
            "fig5", "fig6", "fig7", "vtk_stage", "timing"},
    "engine": {"engine"},
    "meshes": {"mesh_penetrators"},
    "sample": {"prepare_sample"},
    "paper": {"paper", "mesh_penetrators", "prepare_sample", "penetration", "burial", "opening", "uplift", "summary",
              "fig4", "fig5", "fig6", "fig7", "vtk_stage", "timing"},
    "calibrate": {"calibration_fit", "calibration_report"},
    "discrepancy": {"discrepancy_leap", "discrepancy_state", "discrepancy_design", "discrepancy_fit",
                    "discrepancy_verify", "discrepancy_report"},
    "bench": {"bench_engine", "bench_dump_reader", "bench_pipeline", "summary"},
    "report": {"report", "summary", "fig4"},
    "cycle": {"cycle_run", "cycle_summary", "cycle_figure", "burial"},
    "sweep": {"sweep_meshes", "sweep_shape_check", "sweep_burial", "sweep_opening", "sweep_uplift", "sweep_summary",
              "sweep_figure"},
}
# the rules that start LIGGGHTS, and the decks each runs
SIMULATION_DECKS = {
    "prepare_sample": {"in.sample_expand.liggghts", "in.sample_deposit.liggghts", "in.sample_equilibrate.liggghts"},
    "penetration": {"in.penetration.liggghts"},
    "burial": {"in.burial.liggghts"},
    "opening": {"in.opening.liggghts"},
    "uplift": {"in.uplift.liggghts"},
    "calibration_fit": {"in.triaxial.liggghts", "in.triaxial_periodic.liggghts"},
    "discrepancy_state": {"in.triaxial.liggghts", "in.triaxial_periodic.liggghts"},
    "discrepancy_design": {"in.triaxial.liggghts", "in.triaxial_periodic.liggghts"},
    "discrepancy_verify": {"in.triaxial.liggghts", "in.triaxial_periodic.liggghts"},
    # on `cannot tell` the report escalates to larger specimens (discrepancy.escalate)
    "discrepancy_report": {"in.triaxial.liggghts", "in.triaxial_periodic.liggghts"},
    "bench_engine": {"in.bench_bed.liggghts", "in.bench_run.liggghts"},
    "bench_study_step": {"in.bench_study_bed.liggghts", "in.bench_study_step.liggghts"},
    "cycle_run": {"in.cycle.liggghts"},
    "sweep_penetration": {"in.penetration.liggghts"},
    "sweep_burial": {"in.burial.liggghts"},
    "sweep_opening": {"in.opening.liggghts"},
    "sweep_uplift": {"in.uplift.liggghts"},
}
STUDY_RULES = TARGETS["all"] | {"all"}


def plan(out: str) -> list[dict]:
    """The jobs of a `snakemake -n -p` output: rule, input, output, threads, shell command."""
    jobs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:\n)", out):
        m = re.match(r"(?:local)?rule (\w+):\n", block)
        if not m:
            continue
        job = {"rule": m.group(1), "input": [], "output": [], "threads": 1, "shell": ""}
        for key in ("input", "output"):
            f = re.search(rf"^    {key}: (.*)$", block, re.MULTILINE)
            job[key] = f.group(1).split(", ") if f else []
        t = re.search(r"^    threads: (\d+)$", block, re.MULTILINE)
        job["threads"] = int(t.group(1)) if t else 1
        s = re.search(r"^Shell command: (.*)$", block, re.MULTILINE)
        job["shell"] = s.group(1) if s else ""
        jobs.append(job)
    return jobs


def dry(root, *args, cores=2):
    p = snakemake(root, "-n", "-p", *args, cores=cores)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return plan(p.stdout + p.stderr)


@pytest.mark.parametrize("target", TARGETS)
def test_every_target_plans_jobs_in_an_empty_results_root(target, tmp_path):
    # the engine lives outside the results root: a fresh engine.binary makes `engine` plan its build
    jobs = dry(tmp_path / "results", target, "--config", f"set=engine.binary={tmp_path}/engine/liggghts")
    rules = {j["rule"] for j in jobs}
    assert TARGETS[target] | ({"engine"} if target not in ("meshes", "paper") else set()) <= rules, rules
    for j in jobs:
        for f in j["output"]:
            assert Path(f).is_relative_to(tmp_path), f"{j['rule']} writes {f} outside the results root"


def test_default_target_is_all(tmp_path):
    default = dry(tmp_path, cores=2)
    named = dry(tmp_path, "all", cores=2)
    assert STUDY_RULES <= {j["rule"] for j in default}, {j["rule"] for j in default}
    assert sorted(j["rule"] for j in default) == sorted(j["rule"] for j in named)
    assert f"{tmp_path}/quick/summary.csv" in next(j for j in default if j["rule"] == "summary")["output"]


def test_scale_switch_dry_runs(tmp_path):
    jobs = dry(tmp_path, "sample", "--config", "scale=medium")
    assert f"{tmp_path}/medium/sample/bed.restart" in next(j for j in jobs if j["rule"] == "prepare_sample")["output"]


def test_paper_target_runs_all_at_the_paper_scale(tmp_path):
    # `paper` is `all` at the paper scale in one DAG: the dry run lists every job it runs
    jobs = dry(tmp_path, "paper", "--config", "set=engine.mpi_ranks=2")
    assert TARGETS["all"] | {"paper"} <= {j["rule"] for j in jobs}, {j["rule"] for j in jobs}
    assert len(jobs) > 20, [j["rule"] for j in jobs]
    assert f"{tmp_path}/paper/sample/bed.restart" in next(j for j in jobs if j["rule"] == "prepare_sample")["output"]
    assert all(j["threads"] <= 2 for j in jobs)
    # the same jobs as `all` at scale=paper
    inner = dry(tmp_path, "all", "--config", "scale=paper", "set=engine.mpi_ranks=2")
    assert sorted(j["rule"] for j in inner if j["rule"] != "all") == sorted(j["rule"] for j in jobs if j["rule"] != "paper")
    # and another scale with the target paper is refused at load
    p = snakemake(tmp_path, "-n", "paper", "--config", "scale=quick")
    assert p.returncode != 0 and "invalid setting scale: quick with the target paper" in p.stdout + p.stderr


@pytest.fixture(scope="module")
def simulation_jobs(tmp_path_factory):
    """The jobs of every simulation target, with engine.binary elsewhere and 2 ranks on 4 cores."""
    tmp = tmp_path_factory.mktemp("sim")
    engine = tmp / "my_engine" / "liggghts"
    jobs = []
    for target in ("all", "calibrate", "discrepancy", "bench_engine", "bench_study_step", "sweep", "cycle"):
        jobs += dry(tmp / "results", target, "--config", f"set=engine.binary={engine} engine.mpi_ranks=2", cores=4)
    return engine, jobs


def test_simulation_jobs_honour_engine_settings_and_declare_their_decks(simulation_jobs):
    engine, jobs = simulation_jobs
    seen = set()
    for j in jobs:
        if j["rule"] not in SIMULATION_DECKS:
            continue
        seen.add(j["rule"])
        assert str(engine) in j["input"], f"{j['rule']} does not run engine.binary: {j['input']}"
        decks = {Path(f).name for f in j["input"] if f.endswith(".liggghts")}
        assert SIMULATION_DECKS[j["rule"]] <= decks, f"{j['rule']} does not declare its decks: {j['input']}"
        for f in j["input"]:
            if f.endswith(".liggghts"):
                assert (REPO / f).exists(), f
        if j["rule"] in ("prepare_sample", "penetration", "burial", "opening", "uplift", "discrepancy_design"):
            assert j["threads"] == 2, f"{j['rule']}: threads {j['threads']} != engine.mpi_ranks 2"
        if j["rule"] == "discrepancy_verify":
            # 4 cores: 2 triaxial runs at a time of 2 ranks each (discrepancy/jobs.py, tested below)
            assert j["threads"] == 4, j["threads"]
    # discrepancy_verify waits on the fit's output, and the dry run of `discrepancy` shows it too
    assert seen == set(SIMULATION_DECKS), f"not planned: {set(SIMULATION_DECKS) - seen}"
    assert any(j["rule"] == "engine" and str(engine) in j["output"] for j in jobs)


def test_every_deck_is_an_input_of_some_rule(simulation_jobs):
    _, jobs = simulation_jobs
    declared = {Path(f).name for j in jobs for f in j["input"] if f.endswith(".liggghts")}
    decks = {p.name for p in (REPO / "liggghts_inputs").glob("*.liggghts")}
    decks |= {p.name for p in (REPO / "benchmarks").glob("*.liggghts")}
    assert decks <= declared, f"decks no rule declares: {decks - declared}"


def test_discrepancy_and_calibration_runs_use_the_pipelines_engine_settings():
    from types import SimpleNamespace

    from burrow import triaxial
    from burrow.triaxial import settings as triaxial_settings
    from calibration import jobs as cal_jobs
    from discrepancy import jobs as dq_jobs
    from discrepancy.__main__ import _set_engine

    saved = triaxial_settings._CFG
    try:
        _set_engine(json.dumps({"binary": "/elsewhere/liggghts", "mpi_ranks": 3}))
        assert triaxial.load_cfg()["engine"] == {"binary": "/elsewhere/liggghts", "mpi_ranks": 3}
    finally:
        triaxial_settings._CFG = saved
    # a calibration fit of 8 threads at 3 ranks a run: 2 runs at a time
    assert cal_jobs._workers(8, {"engine": {"mpi_ranks": 3}}) == 2
    assert cal_jobs._workers(2, {"engine": {"mpi_ranks": 3}}) == 1
    # the discrepancy jobs hand the engine settings to `python -m discrepancy`: one run at a
    # time in a design job, threads // mpi_ranks at a time in the verification
    engine = json.dumps({"binary": "/elsewhere/liggghts", "mpi_ranks": 2})
    calls = []
    saved_cli, dq_jobs._cli = dq_jobs._cli, calls.append
    try:
        params = SimpleNamespace(dcfg="{}", engine=engine)
        dq_jobs.discrepancy_design(input=SimpleNamespace(measured="m.csv", state="state.json"),
                                   output=["runs/baseline.csv"], params=params,
                                   wildcards=SimpleNamespace(group="baseline"), threads=2, log="x")
        dq_jobs.discrepancy_verify(input=SimpleNamespace(fit="fit.json", state="state.json"), output=["verify.csv"],
                                   params=params, wildcards=SimpleNamespace(), threads=4, log="x")
        dq_jobs.discrepancy_state(input=SimpleNamespace(measured="m.csv"), output=["state.json"], params=params,
                                  wildcards=SimpleNamespace(), threads=4, log="x")
    finally:
        dq_jobs._cli = saved_cli
    design, verify, state = ([str(a) for a in argv] for argv in calls)
    for argv in (design, verify, state):
        assert argv[argv.index("--engine") + 1] == engine, argv
    # every step after the state step reads the specimen state it wrote
    for argv in (design, verify):
        assert argv[argv.index("--state") + 1] == "state.json", argv
    assert state[0] == "state" and state[state.index("--workers") + 1] == "2", state
    assert design[0] == "design" and design[design.index("--workers") + 1] == "1", design
    assert verify[0] == "verify" and verify[verify.index("--workers") + 1] == "2", verify
    assert dq_jobs.verify_workers(1, engine) == 1


# ------------------------------------------------------------- the engine's command line
def test_one_rank_runs_the_engine_alone():
    assert liggghts.command("in.x", {"a": 1}, Path("/e"), ranks=1, cores=1) == ["/e", "-in", "in.x", "-log",
                                                                               "log.liggghts", "-var", "a", "1"]


def test_ranks_within_the_cores_run_under_mpirun_without_oversubscribing():
    cmd = liggghts.command("in.x", {}, Path("/e"), ranks=4, cores=4)
    assert cmd[0] == "mpirun" and cmd[cmd.index("-np") + 1] == "4"
    assert "--oversubscribe" not in cmd and cmd[-5:] == ["/e", "-in", "in.x", "-log", "log.liggghts"]


@pytest.mark.parametrize("ranks", [3, 0, 1.5])
def test_ranks_beyond_the_cores_are_refused_naming_the_setting(ranks):
    with pytest.raises(liggghts.LiggghtsError, match=r"engine\.mpi_ranks") as err:
        liggghts.command("in.x", {}, Path("/e"), ranks=ranks, cores=2)
    assert len(str(err.value).splitlines()) == 1
    if ranks == 3:
        assert "range [1, 2]" in str(err.value)


def test_run_refuses_before_starting_the_engine(tmp_path):
    deck = tmp_path / "in.x.liggghts"
    deck.write_text("print hello\n")
    exe = tmp_path / "never_run.sh"
    exe.write_text(f"#!/bin/sh\ntouch {tmp_path}/ran\n")
    exe.chmod(0o755)
    with pytest.raises(liggghts.LiggghtsError, match="engine.mpi_ranks"):
        liggghts.run(deck, tmp_path / "run", binary=exe, ranks=liggghts.available_cores() + 1, echo=False)
    assert not (tmp_path / "ran").exists()


# ------------------------------------------------------------------- configuration
# (override, the key the message must name, a fragment of the allowed range)
BAD = [
    ({"scale": "huge"}, "scale", "one of coarse, medium, paper, quick"),
    ({"contact": {"friction_deg": 95}}, "contact.friction_deg", "range [0, 89]"),
    ({"contact": {"effective_modulus_Pa": -1}}, "contact.effective_modulus_Pa", "range (0"),
    ({"contact": {"stiffness_ratio_reading": "sideways"}}, "contact.stiffness_ratio_reading", "one of ks_over_kn, kn_over_ks"),
    ({"contact": {"rolling_friction": "a lot"}}, "contact.rolling_friction", "type number"),
    ({"engine": {"mpi_ranks": 0}}, "engine.mpi_ranks", "range [1, 4096]"),
    ({"contact": {"timestep_fraction": 0.9}}, "contact.timestep_fraction", "range (0, 0.5]"),
    ({"contact": {"no_such_key": 1}}, "contact.no_such_key", "allowed keys"),
    ({"sample": {"porosity": 0.7}}, "sample.porosity", "0.6"),
    ({"sample": {"psd_scale_factor": 0}}, "sample.psd_scale_factor", "0"),
    ({"cases": {"case1": {"w1_mm": -1}}}, "cases.case1.w1_mm", "0"),
    ({"cases": {"case1": {"lc_mm": 0}}}, "cases.case1.lc_mm", "0"),
    ({"results_root": ""}, "results_root", ""),
    ({"set": "contact.friction_deg=95"}, "contact.friction_deg", "range [0, 89]"),
    ({"set": "engine.mpi_ranks"}, "set", "KEY.PATH=VALUE"),
]


@pytest.mark.parametrize("override,key,allowed", BAD, ids=[b[1] + ":" + str(b[0])[:30] for b in BAD])
def test_schema_rejects_bad_configuration(override, key, allowed):
    with pytest.raises(bconfig.ConfigError) as err:
        bconfig.load(overrides=override)
    msg = str(err.value)
    assert f"invalid setting {key}:" in msg, msg
    assert allowed in msg, msg


def test_set_sets_nested_keys_with_typed_values():
    cfg = bconfig.load(overrides={"set": "engine.mpi_ranks=16 contact.friction_deg=30.5 sample.chamber_diameter_m=null"})
    assert cfg["engine"]["mpi_ranks"] == 16 and cfg["contact"]["friction_deg"] == 30.5
    assert cfg["sample"]["chamber_diameter_m"] is None
    # untouched keys keep their values, the YAML form still works, and set= wins over it
    assert cfg["contact"]["rolling_friction"] == 0.7
    both = bconfig.load(overrides={"engine": {"mpi_ranks": 4, "binary": "x"}, "set": "engine.mpi_ranks=8"})
    assert both["engine"] == {"mpi_ranks": 8, "binary": "x"}
    # and wins over the scale preset, like every command-line value
    quick = bconfig.load(overrides={"set": "sample.particles=3000"})
    assert quick["scale"] == "quick" and quick["sample"]["particles"] == 3000


def test_set_is_a_command_line_entry_only():
    raw = yaml.safe_load(bconfig.DEFAULT_CONFIG.read_text())
    raw["set"] = "engine.mpi_ranks=2"
    with pytest.raises(bconfig.ConfigError, match="invalid setting set: a command-line entry"):
        bconfig.resolve(raw)


# a typo a user makes on the command line, the key the message must name, what it must offer
TYPOS = [
    (["contcat={friction_deg: 30}"], "contcat", "did you mean contact?"),
    (["set=contact.frction_deg=30"], "contact.frction_deg", "did you mean friction_deg?"),
    (["set=cases.case1.w1mm=30"], "cases.case1.w1mm", "did you mean w1_mm?"),
    (["cases={case1: {shape: cylinder, lc_mm: 21.65, w1mm: 25}}"], "cases.case1.w1mm", "allowed keys: interpolation"),
    (["set=engine.mpi_ranks=four"], "engine.mpi_ranks", "type integer"),
    (["engine={mpi_ranks: two}"], "engine.mpi_ranks", "type integer"),
    (["set=contact.friction_deg=[1,2]"], "contact.friction_deg", "type number"),
    (["scale=huge"], "scale", "one of coarse, medium, paper, quick"),
    (["set=engine.mpi_ranks=0"], "engine.mpi_ranks", "range [1, 4096]"),
    (["set=engine.mpi_ranks"], "set", "KEY.PATH=VALUE"),
]


@pytest.mark.parametrize("args,key,allowed", TYPOS, ids=[t[0][0] for t in TYPOS])
def test_typo_stops_snakemake_with_one_line_and_no_traceback(args, key, allowed, tmp_path):
    p = snakemake(tmp_path, "-n", "--config", *args)
    out = p.stdout + p.stderr
    assert p.returncode != 0
    assert "Traceback" not in out and 'File "' not in out, out[-3000:]
    assert "Configuration error (nothing was run)" in out, out[-2000:]
    lines = [ln for ln in out.splitlines() if ln.startswith(f"invalid setting {key}:")]
    assert len(lines) == 1 and allowed in lines[0], out[-2000:]
    assert not (tmp_path / "quick").exists()


def test_defaults_are_filled_and_documented():
    schema = bconfig.load_schema()

    def walk(node, path=""):
        if not isinstance(node, dict):
            return
        for name, sub in node.get("properties", {}).items():
            assert "description" in sub or sub.get("type") == "object" or "$ref" in sub, f"{path}{name} has no description"
            walk(sub, f"{path}{name}.")

    walk(schema)
    # keys the configuration file does not set get the schema's default
    raw = yaml.safe_load(bconfig.DEFAULT_CONFIG.read_text())
    del raw["contact"]["rolling_friction"], raw["results_root"]
    assert "normal_damping_ratio" not in raw["contact"]
    cfg = bconfig.resolve(raw)
    contact = schema["properties"]["contact"]["properties"]
    assert cfg["contact"]["rolling_friction"] == contact["rolling_friction"]["default"] == 0.7
    assert cfg["contact"]["normal_damping_ratio"] == contact["normal_damping_ratio"]["default"] == 0.0
    assert cfg["results_root"] == "results"


def test_loading_the_configuration_imports_no_stage_code_nor_scipy():
    code = (
        "import sys\n"
        "from burrow import config\n"
        "import yaml\n"
        "cfg = config.resolve(yaml.safe_load(config.DEFAULT_CONFIG.read_text()))\n"
        "assert not {'meshes', 'sample', 'study', 'discrepancy', 'sweep', 'cycle', 'calibration',\n"
        "            'postprocess', 'stage_checks'} & set(sys.modules), sorted(sys.modules)\n"
        "assert 'scipy' not in sys.modules, sorted(m for m in sys.modules if m.startswith('scipy'))\n"
        "import stage_checks  # every stage's checks, collected above the stages\n"
        "assert len(stage_checks.ALL) >= 6 and config.all_checks() == stage_checks.ALL\n"
        "print('ok', cfg['scale'])\n"
    )
    p = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "ok quick" in p.stdout, p.stdout + p.stderr


STAGE_PACKAGES = {"meshes", "discrepancy", "sample", "study", "sweep", "cycle", "calibration",
                  "postprocess"}


def test_the_ground_imports_no_stage():
    """No file under burrow/ imports a stage package, not even late, inside a function."""
    import ast

    found = []
    for f in sorted((REPO / "burrow").rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            found += [f"{f.relative_to(REPO)}: {n}" for n in names if n.split(".")[0] in STAGE_PACKAGES | {"stage_checks"}]
    assert not found, found


# ------------------------------------------------------------- how rules call Python
RULE_FILES = sorted((REPO / "rules").glob("*.smk"))
# `shell:` runs programs that are not the project's Python: the engine build (make), the nested Snakemake
SHELL_RULES = {"engine", "paper", "report"}


def _rules(path: Path) -> dict[str, dict[str, str]]:
    """{rule: {directive: its text}} of one rule file."""
    rules = {}
    for m in re.finditer(r"^rule (\w+):\n((?:(?:    .*)?\n)*)", path.read_text(), re.MULTILINE):
        directives = {}
        for d in re.finditer(r"^    (\w+):(.*)\n((?:        .*\n|\n)*)", m.group(2), re.MULTILINE):
            directives[d.group(1)] = (d.group(2) + "\n" + d.group(3)).strip()
        rules[m.group(1)] = directives
    return rules


def _load(path: Path):
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"_jobs_{path.parent.name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_python_rule_runs_through_its_packages_jobs_module():
    """One way to call Python from a rule (rules/common.smk, burrow/snakejob.py): `script:`
    naming ../<package>/jobs.py, which has a function named after the rule; never `run:`,
    never `shell:` running python; every such rule keeps its log."""
    seen = set()
    for path in RULE_FILES:
        for rule, d in _rules(path).items():
            assert "run" not in d, f"{path.name}: rule {rule} has a run: block"
            if "shell" in d:
                assert rule in SHELL_RULES, f"{path.name}: rule {rule} uses shell: (Python goes through script:)"
                assert not re.search(r"python|-m |\.py\b", d["shell"], re.IGNORECASE), (rule, d["shell"])
                continue
            if "script" not in d:
                continue  # a target: inputs only
            m = re.fullmatch(r'"\.\./(\w+)/jobs\.py"', d["script"])
            assert m, f"{path.name}: rule {rule} has script: {d['script']} (not ../<package>/jobs.py)"
            assert "log" in d, f"{path.name}: rule {rule} has no log:"
            jobs = REPO / m.group(1) / "jobs.py"
            text = jobs.read_text()
            assert not re.search(r"^from __future__", text, re.MULTILINE)  # Snakemake prepends its preamble
            assert 'if __name__ == "__main__" and "snakemake" in globals():\n    snakejob.main(snakemake, globals())' in text
            assert callable(getattr(_load(jobs), rule, None)), f"{jobs.relative_to(REPO)} has no function {rule}"
            seen.add(rule)
    # the rules that run Python, all of them seen
    assert {"mesh_penetrators", "prepare_sample", "penetration", "summary", "calibration_fit",
            "discrepancy_design", "bench_engine", "cycle_run", "sweep_uplift"} <= seen, seen


def test_rule_files_share_names_only_through_common_smk():
    """A name a rule file defines at top level is used by no other rule file (shared ones live
    in rules/common.smk, included first)."""
    files = {p.name: p.read_text() for p in RULE_FILES}
    snakefile = (REPO / "Snakefile").read_text()
    assert snakefile.index('include: "rules/common.smk"') < min(
        snakefile.index(f'include: "rules/{n}"') for n in files if n != "common.smk")
    for name, text in files.items():
        if name == "common.smk":
            continue
        defined = set(re.findall(r"^([A-Za-z_]\w*)\s*=", text, re.MULTILINE))
        defined |= set(re.findall(r"^(?:def|from \S+ import \w+ as|import \w+ as) (\w+)", text, re.MULTILINE))
        for other, other_text in files.items():
            if other != name:
                used = defined & set(re.findall(r"\b[A-Za-z_]\w*\b", other_text))
                assert not used, f"{other} uses {sorted(used)} of {name} (move them to rules/common.smk)"


def test_a_failing_job_fails_with_its_traceback_in_the_log(tmp_path):
    """What every Python rule's job does with an error (burrow/snakejob.py): the traceback in
    the log, the exception raised again; stdout, stderr and child processes' output in the log."""
    from types import SimpleNamespace

    from burrow import snakejob

    def ok(output, log, **_):
        print("to stdout")
        subprocess.run([sys.executable, "-c", "import sys; print('child out'); print('child err', file=sys.stderr)"],
                       check=True)
        Path(output[0]).write_text("done")

    def broken(**_):
        raise RuntimeError("LIGGGHTS failed in somewhere: ERROR: Lost atoms")

    def job(rule, log):
        return SimpleNamespace(rule=rule, input=[], output=[str(tmp_path / "out.txt")], params=SimpleNamespace(),
                               wildcards=SimpleNamespace(), threads=1, log=[str(log)])

    snakejob.main(job("ok", tmp_path / "logs" / "ok.log"), {"ok": ok})
    text = (tmp_path / "logs" / "ok.log").read_text()
    assert "to stdout" in text and "child out" in text and "child err" in text and "rule ok: done in" in text, text
    with pytest.raises(RuntimeError, match="Lost atoms"):
        snakejob.main(job("broken", tmp_path / "broken.log"), {"broken": broken})
    text = (tmp_path / "broken.log").read_text()
    assert "Traceback" in text and "RuntimeError: LIGGGHTS failed in somewhere: ERROR: Lost atoms" in text, text
    with pytest.raises(LookupError, match="no function for rule 'missing'"):
        snakejob.main(job("missing", tmp_path / "missing.log"), {})


def test_lint_is_clean(tmp_path):
    p = snakemake(tmp_path, "--lint")
    assert p.returncode == 0, p.stdout[-4000:]


# ------------------------------------------------------------------- a fresh clone
def _copy_of_the_repository(dest: Path) -> Path:
    """The files a clone has (tracked, plus new ones git does not ignore): no results/, .venv, shared/."""
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=REPO,
                           capture_output=True, text=True, check=True).stdout.split("\0")
    for f in filter(None, files):
        src = REPO / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)
    return dest


def test_a_copy_without_shared_loads_its_config_and_plans_the_study(tmp_path):
    clone = _copy_of_the_repository(tmp_path / "clone")
    assert not (tmp_path / "shared").exists() and not (clone / "results").exists()
    env = {k: v for k, v in os.environ.items() if not k.startswith("BURROW_")}
    env["PYTHONPATH"] = str(clone)  # the copy's own code, not this checkout's
    code = ("from burrow import REPO, DATA, config, psd\n"
            "cfg = config.load()\n"
            "print(REPO, DATA, psd.d50(psd.Psd.ottawa_f65()))\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=clone, env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    repo, data, _ = p.stdout.split()
    assert Path(repo) == clone and Path(data) == clone / "data"
    engine = f"set=engine.binary={ENGINE}"
    for target in ([], ["discrepancy"]):  # the default target, and the one that reads the LEAP files
        r = subprocess.run([SNAKEMAKE, "-n", "-p", "--cores", "2", *target, "--config", engine], cwd=clone, env=env,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
        jobs = plan(r.stdout + r.stderr)
        if not target:
            assert STUDY_RULES <= {j["rule"] for j in jobs}
        else:
            (leap,) = [j for j in jobs if j["rule"] == "discrepancy_leap"]
            assert len(leap["input"]) == 16 and all(f.startswith(str(clone / "data")) for f in leap["input"])
    assert not (tmp_path / "shared").exists()

"""The progress lines and progress.json of a running stage (burrow/progress.py), fed
LIGGGHTS screen output with a clock that the test moves."""
import json

import pytest

from burrow import progress


class Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


def feed(watch, clock, rows, every_s):
    """Thermo rows (step, ...) one every ``every_s`` of wall time; the lines returned."""
    out = [watch("Step Atoms c_touch\n")]
    for step in rows:
        out.append(watch(f"  {step} 4294 12\n"))
        clock.t += every_s
    return [o for o in out if o]


def test_rate_time_left_and_file(tmp_path):
    clock = Clock()
    w = progress.Progress(tmp_path / "case1" / "penetration" / "progress.json", stage="penetration", case="case1",
                          dt_s=1e-6, target_steps=100_000, later_steps=50_000, interval_s=60, clock=clock)
    (tmp_path / "case1" / "penetration").mkdir(parents=True)
    # 1,000 steps every 10 s of wall: 100 steps/s; a line once 60 s have passed
    lines = feed(w, clock, range(0, 20_001, 1000), 10.0)
    assert len(lines) == 3                      # at 60, 120 and 180 s of wall time
    rec = json.loads((tmp_path / "case1" / "penetration" / "progress.json").read_text())
    assert rec["steps_per_s"] == pytest.approx(100.0)
    assert rec["step"] == 18_000
    assert rec["simulated_s"] == pytest.approx(0.018)
    assert rec["target_s"] == pytest.approx(0.1)
    assert rec["stage_left_s"] == pytest.approx((100_000 - 18_000) / 100.0)
    assert rec["case_left_s"] == pytest.approx((100_000 - 18_000 + 50_000) / 100.0)
    assert "penetration case1: 0.018 / 0.1 s simulated (step 18,000 / 100,000), 100 steps/s" in lines[-1]
    assert "stage left 13 min 40 s" in lines[-1]


def test_non_thermo_lines_ignored(tmp_path):
    clock = Clock()
    w = progress.Progress(tmp_path / "p.json", stage="s", dt_s=1e-6, target_steps=None, interval_s=0, clock=clock)
    for line in ("LIGGGHTS (Version 3.8.0)\n", "Loop time of 1.0 on 1 procs for 10 steps with 5 atoms\n",
                 "  12 34\n", "Memory usage per processor = 5 Mbytes\n"):
        assert w(line) is None
        clock.t += 100
    assert not (tmp_path / "p.json").exists()
    # a thermo block: the first row starts the rate, the second reports; an unknown target gives no estimate
    assert w("Step Atoms\n") is None
    assert w("100 5\n") is None
    clock.t += 10
    line = w("600 5\n")
    assert "50 steps/s" in line and "stage left unknown" in line
    assert w("WARNING: something\n") is None     # ends the block
    clock.t += 10
    assert w("700 5\n") is None


def test_study_summary_longest_case(tmp_path):
    clock = Clock()
    study = tmp_path
    for c in ("case1", "case2"):
        (study / c / "penetration").mkdir(parents=True)
    w1 = progress.Progress(study / "case1" / "penetration" / "progress.json", stage="penetration", case="case1",
                           dt_s=1e-6, target_steps=10_000, later_steps=10_000, study_dir=study,
                           cases_steps={"case1": 20_000, "case2": 20_000, "case3": 20_000},
                           interval_s=1, clock=clock)
    feed(w1, clock, (0, 1000, 2000), 10.0)        # 100 steps/s, at step 2,000
    s = json.loads((study / "progress.json").read_text())
    assert s["cases_left_s"]["case1"] == pytest.approx((8_000 + 10_000) / 100)
    # cases not started: their whole length at the current rate
    assert s["cases_left_s"]["case2"] == pytest.approx(200.0)
    assert s["study_left_s"] == pytest.approx(200.0)
    assert [r["case"] for r in s["stages"]] == ["case1"]


def test_poll_reads_the_last_whole_row(tmp_path):
    clock = Clock()
    f = tmp_path / "forces_raw.0.txt"
    f.write_text("# Time-averaged data for fix forces\n# TimeStep v_time v_fsx\n")
    w = progress.Progress(tmp_path / "progress.json", stage="opening", dt_s=1e-6, target_steps=10_000,
                          interval_s=60, clock=clock, step_file=f)
    assert w.poll() is None                          # no row yet
    assert w("Step Atoms\n") is None and w("5000 3\n") is None   # the screen is not read
    with open(f, "a") as fh:
        fh.write("1000 0.001 0.5\n")
    assert w.poll() is None                          # the first row starts the rate
    clock.t += 60
    with open(f, "a") as fh:
        fh.write("4000 0.004 0.5\n7000 0.0")         # a row being written is not read
    line = w.poll()
    assert "(step 4,000 / 10,000), 50 steps/s, stage left 2 min 00 s" in line
    assert progress.last_step(tmp_path / "missing.txt") is None


DECK = """units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary f f f
region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
set atom 1 diameter 0.1 density 1000
fix i all nve/sphere
timestep 1e-3
neighbor 0.05 bin
communicate single vel yes
variable t equal time
fix out all ave/time 100 1 100 v_t file steps.txt
thermo 100000
variable k loop 6
label l
run 100
shell sleep 0.25
next k
jump SELF l
"""


@pytest.mark.engine
def test_engine_run_polls_the_step_file(engine, tmp_path):
    """The real engine writes a row every 100 steps and sleeps between runs; the run's
    screen log gets progress lines from the file, every interval, though no thermo row comes."""
    from burrow import liggghts

    (tmp_path / "in.poll").write_text(DECK)
    run = tmp_path / "run"
    w = progress.Progress(run / "progress.json", stage="test", dt_s=1e-3, target_steps=600,
                          interval_s=0.3, step_file=run / "steps.txt")
    liggghts.run(tmp_path / "in.poll", run, {}, binary=engine, progress=w, echo=False)
    notes = [ln for ln in (run / "screen.log").read_text().splitlines() if ln.startswith("[progress")]
    assert len(notes) >= 2, notes
    assert json.loads((run / "progress.json").read_text())["target_step"] == 600

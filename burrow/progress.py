"""Progress of a running LIGGGHTS stage, for people: a line in the job's log about
once a minute, and ``progress.json`` beside it (issue 31).

A :class:`Progress` watches the engine's screen output line by line (the thermo
rows: their first column is the step) and, at most every ``interval_s`` of wall
time, writes:

* ``progress.json`` in the stage's folder: the stage, the simulated and target
  time, the step and target step, steps per second over the last interval, and
  the estimated time left for the stage and for the rest of its case;
* the study's summary, ``progress.json`` in the scale's results folder (when
  ``study_dir`` is given): every stage's latest record and the study's time left,
  the longest of its cases' (``snakemake --cores 2`` runs the cases side by side);
  a case not yet started counts with its whole length at the current rate.

The estimates are the remaining steps at the rate measured over the last
interval: a stage whose cost per step changes (the penetrator going deeper) is
estimated low early on.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from burrow.atomic import atomic_write_text

PROGRESS_FILE = "progress.json"
STUDY_ORDER = ("penetration", "burial", "opening", "uplift")


def fmt_duration(seconds: float | None) -> str:
    if seconds is None:
        return "unknown"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h} h {m:02d} min" if h else (f"{m} min {s:02d} s" if m else f"{s} s")


def study_steps(cfg: dict, dt_s: float) -> dict[str, int]:
    """Timesteps of each Set 1 and Set 2 stage of one case at the timestep ``dt_s``
    (the stages' own durations, as study.stages plans them)."""
    dur = {"penetration": float(cfg["penetration"]["duration_s"]),
           "burial": float(cfg["burial"]["settle_s"]) + float(cfg["burial"]["relax_s"]),
           "opening": float(cfg["opening"]["duration_s"]),
           "uplift": float(cfg["uplift"]["duration_s"])}
    return {k: int(round(v / dt_s)) for k, v in dur.items()}


def last_step(path: Path) -> int | None:
    """The step (first column) of the last whole row of an output file the engine flushes
    row by row (a ``fix ave/time`` file: ``#`` comment lines, then ``step value ...``)."""
    try:
        with open(path, "rb") as f:
            f.seek(0, 2)
            size = f.tell()
            f.seek(max(0, size - 4096))
            tail = f.read().decode(errors="replace")
    except OSError:
        return None
    rows = [r for r in tail.split("\n")[:-1] if r.strip() and not r.startswith("#")]  # the last may be partial
    for r in reversed(rows):
        try:
            return int(float(r.split()[0]))
        except ValueError:
            continue
    return None


class Progress:
    """Callable on each screen line of the engine; returns the progress line when it is time for one.

    With ``step_file`` (an output the engine flushes row by row, such as a stage's
    ``forces_raw.<part>.txt``), :meth:`poll` reads the step from it instead, so that
    a caller polling every ``interval_s`` gets a line that often, whatever the thermo
    interval (burrow.liggghts.run does, in a thread); the screen lines are then ignored."""

    def __init__(self, path: str | Path, *, stage: str, dt_s: float, target_steps: int | None,
                 case: str | None = None, later_steps: int = 0, cases_steps: dict[str, int] | None = None,
                 study_dir: str | Path | None = None, interval_s: float = 60.0, clock=time.time, emit=None,
                 step_file: str | Path | None = None):
        self.step_file = Path(step_file) if step_file else None
        self.path = Path(path)
        self.stage, self.case = stage, case
        self.dt, self.target = float(dt_s), target_steps
        self.later_steps = int(later_steps)
        self.cases_steps = cases_steps or {}
        self.study_dir = Path(study_dir) if study_dir else None
        self.interval, self.clock = float(interval_s), clock
        self.emit = emit   # also hands each line to it (a job's logger), without the newline
        self._in_thermo = False
        self._last: tuple[float, int] | None = None   # (wall time, step) of the last record
        self.record: dict | None = None

    def __call__(self, line: str) -> str | None:
        if self.step_file is not None:
            return None
        toks = line.split()
        if not toks:
            self._in_thermo = False
            return None
        if toks[0] == "Step":
            self._in_thermo = True
            return None
        if not self._in_thermo:
            return None
        try:
            step = int(float(toks[0]))
        except ValueError:
            self._in_thermo = False
            return None
        return self.observe(step)

    def poll(self) -> str | None:
        """The progress line from ``step_file``'s last row, when it is time for one."""
        step = last_step(self.step_file) if self.step_file is not None else None
        return None if step is None else self.observe(step)

    def observe(self, step: int) -> str | None:
        """The engine is at ``step`` now: the line (and the files) once ``interval_s`` has passed."""
        now = self.clock()
        if self._last is None:
            self._last = (now, step)   # the rate needs two rows
            return None
        t0, s0 = self._last
        if now - t0 < self.interval or step <= s0:
            return None
        self._last = (now, step)
        return self.write(step, (step - s0) / (now - t0))

    def write(self, step: int, steps_per_s: float) -> str:
        left = None if self.target is None else max(self.target - step, 0) / steps_per_s
        case_left = None if left is None else left + self.later_steps / steps_per_s
        self.record = {
            "stage": self.stage, "case": self.case, "step": step, "target_step": self.target,
            "simulated_s": step * self.dt, "target_s": None if self.target is None else self.target * self.dt,
            "steps_per_s": steps_per_s, "stage_left_s": left, "case_left_s": case_left,
            "updated": time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.clock())),
            "updated_epoch": self.clock(),
        }
        atomic_write_text(self.path, json.dumps(self.record, indent=1) + "\n")
        study_left = self.write_study() if self.study_dir else None
        who = f"{self.stage}" + (f" {self.case}" if self.case else "")
        target = "" if self.target is None else f" / {self.target * self.dt:.4g}"
        line = (f"[progress {self.record['updated']}] {who}: {step * self.dt:.4g}{target} s simulated "
                f"(step {step:,}" + ("" if self.target is None else f" / {self.target:,}") + f"), "
                f"{steps_per_s:.0f} steps/s, stage left {fmt_duration(left)}"
                + ("" if case_left is None or not self.later_steps else f", case left {fmt_duration(case_left)}")
                + ("" if study_left is None else f", study left {fmt_duration(study_left)}") + "\n")
        if self.emit:
            self.emit(line.rstrip("\n"))
        return line

    def write_study(self) -> float | None:
        """The scale's summary of every stage's latest record; the study's time left."""
        records = []
        for p in sorted(self.study_dir.glob(f"*/*/{PROGRESS_FILE}")):
            try:
                records.append(json.loads(p.read_text()))
            except (OSError, ValueError):
                continue   # another job is replacing it
        rate = self.record["steps_per_s"]
        left: dict[str, float] = {}
        for r in records:
            c = r.get("case")
            if c is None or r.get("case_left_s") is None:
                continue
            done = (r.get("target_step") is not None and r["step"] >= r["target_step"])
            # the newest record of a case is its running stage
            if c not in left or r.get("updated_epoch", 0) > left[c][1]:
                left[c] = (0.0 if done and r["stage"] == STUDY_ORDER[-1] else r["case_left_s"],
                           r.get("updated_epoch", 0))
        study = {c: v[0] for c, v in left.items()}
        for c, steps in self.cases_steps.items():
            study.setdefault(c, steps / rate)   # not started: its whole length at this rate
        total = max(study.values()) if study else None
        atomic_write_text(self.study_dir / PROGRESS_FILE, json.dumps(
            {"stages": records, "cases_left_s": study, "study_left_s": total,
             "note": "cases side by side (snakemake --cores 2); estimates at the latest measured rates"},
            indent=1) + "\n")
        return total

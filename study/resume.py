"""Resume of a deck's run from its restart files, shared by the study stages and the burrowing cycle.

A run is known by its fingerprint (:func:`fingerprint`: the deck, the blocks it includes, its variables
but the run-control ones, and its input files); a rerun with the same fingerprint resumes from the
latest whole restart file (:func:`latest_restart`).
"""
from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

from burrow import liggghts
from burrow.states import sha256

from . import forces as F

#: variables that say how a run is split into attempts, not what it computes
_CONTROL = ("resume", "resume_file", "part", "t_stop")


def fingerprint(deck: Path, variables: dict, extra_files: dict) -> str:
    """The run's fingerprint: its deck and the blocks it includes, its variables but the run-control ones
    (``_CONTROL``) and the name and content of each input file."""
    h = hashlib.sha256()
    h.update(deck.read_bytes())
    for block in liggghts.deck_blocks(deck):
        h.update(block.read_bytes())
    h.update(json.dumps({k: v for k, v in variables.items() if k not in _CONTROL}, sort_keys=True,
                        default=str).encode())
    for name in sorted(extra_files):
        h.update(name.encode())
        h.update(sha256(Path(extra_files[name])).encode())
    return h.hexdigest()


def attempt_wall_s(attempt: dict) -> float | None:
    """One attempt's wall time in attempts.json: ``wall_s`` when it ended by itself,
    ``interrupted_wall_s`` when it was killed (both count in a stage's cost); None if neither."""
    wall = attempt.get("wall_s", attempt.get("interrupted_wall_s"))
    return None if wall is None else float(wall)


_RESTART_RE = re.compile(r"\.(\d+)\.restart$")


def last_force_step(rundir: Path) -> int:
    """The last step of any attempt's force output (-1 if none). The ave/time file is
    flushed row by row, so a killed attempt leaves every row it computed."""
    last = -1
    for f in rundir.glob("forces_raw.*.txt"):
        for line in f.read_text(errors="replace").splitlines():
            tok = line.split()
            if len(tok) == 1 + len(F.RAW_COLUMNS) and not line.startswith("#"):
                last = max(last, int(float(tok[0])))
    return last


def latest_restart(rundir: Path, stage: str) -> tuple[int, Path] | None:
    """The latest restart file a resume can take: (step, path), or None.

    LIGGGHTS writes a periodic restart in place, so a run killed while writing one
    leaves it partial. A restart at step s is known whole when the run went on past
    it (a force row after s: LIGGGHTS computes a later step only after it closed
    the restart of step s) or when every attempt ended by itself (its wall time is
    in attempts.json; an interrupted or failed attempt has none).
    """
    state_file = rundir / "restart" / "attempts.json"
    attempts = json.loads(state_file.read_text())["attempts"] if state_file.exists() else []
    all_ended = bool(attempts) and all("wall_s" in a for a in attempts)
    reached = last_force_step(rundir)
    found = []
    for f in (rundir / "restart").glob(f"{stage}.*.restart"):
        m = _RESTART_RE.search(f.name)
        if m:
            found.append((int(m.group(1)), f))
    whole = [(s, f) for s, f in found if all_ended or s < reached]
    return max(whole, key=lambda sf: sf[0]) if whole else None

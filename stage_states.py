"""The command line of the committed stage-boundary states (issue 31), above the stages.

``burrow/states.py`` packs and restores them; deciding whether a committed part
still fits needs the fingerprint the current code and settings give it, which
the stages make (``sample.prepare.fingerprint`` for the bed, the stage plan's for
a finished Set 1). The ground imports no stage, so that decision is made here::

    python -m stage_states pack --scale paper        # after a stage boundary
    python -m stage_states restore --scale paper     # on a new machine, after setup.sh

A stale part is not restored: its stage runs again.
"""
from __future__ import annotations

import sys
from pathlib import Path

import stage_checks
from burrow import states
from sample import prepare
from study import stages


def current_fingerprints(cfg: dict, results: Path) -> states.Current:
    """part -> the fingerprint the current code and settings give it (None for one without)."""
    def current(part: str) -> str | None:
        if part == "sample":
            return prepare.fingerprint(cfg)
        case, _, stage = part.partition("/")
        if stage in stages.STAGES and case in cfg["cases"]:
            # the plan reads the restored bed and meshes, as the stage would
            return stages.plan_fingerprint(stages.plan(cfg, stage, case, results=results))
        return None
    return current


def main(argv=None) -> int:
    def current_for(scale: str, results: Path) -> states.Current:
        cfg = stage_checks.load(overrides={"scale": scale})
        return current_fingerprints(cfg, results)
    return states.main(argv, current_for=current_for)


if __name__ == "__main__":
    sys.exit(main())

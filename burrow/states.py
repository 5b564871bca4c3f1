"""Stage-boundary states of a long study, packed into the repository and restored on
a new machine (issue 31).

A paper-scale study runs over several sittings. On the same machine each stage
resumes from its own restarts; when the machine is replaced, the run goes on from
the last state committed to the repository. What is committed is what a stage
hands on, never an intermediate restart:

* ``sample``: the prepared bed (its restart, data, dumps, report, figure and log);
* ``meshes``: the penetrator meshes the stages were run with;
* ``{case}/penetration``: the end of Set 1 of a case (its forces, final restart,
  end dumps and meshes, report and log), from which Set 2's burial by push starts.

Each part is one ``tar.xz`` of the regular files at the top of its folder (links,
sub-folders such as ``restart/`` and ``frames/``, and partial ``*.part`` files are
left out) under ``states/{scale}/``, with ``manifest.json`` (every file's size and
SHA-256, the bed's or the stage's fingerprint, the commit that made it).

``restore`` unpacks the parts whose files are missing, checks them against the
manifest, and gives them the current time, in the stages' order, so that
Snakemake takes them as up to date (it has no metadata of them to rerun by).
Because Snakemake then never asks whether a restored part still fits the code,
``restore`` asks first: a part whose packed fingerprint is not the one the
current code and settings make (``current``) is stale and is not restored, and
neither is any stage part after a stale bed or meshes; those stages run again.
The current fingerprints come from the stages, which the ground does not import,
so the command line lives above them, in the top-level ``stage_states``:

    python -m stage_states pack --scale paper             # after a stage boundary
    python -m stage_states restore --scale paper          # on a new machine, after setup.sh
    snakemake --cores 2 paper --config scale=paper         # goes on from there
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tarfile
import time
from pathlib import Path
from typing import Callable

from . import REPO
from .atomic import atomic_write_text

STATES_DIR = REPO / "states"
MANIFEST = "manifest.json"
# the order a study hands its states on (a later part's files get a later time)
ORDER = ("sample", "meshes")
SKIPPED_SUFFIXES = (".part",)
# the file each part writes last, whole: without it the part is not finished
DONE = {"sample": "sample_report.json", "meshes": "mesh_report.csv"}
STAGE_DONE = "forces.csv"


class StateError(RuntimeError):
    pass


def archive_name(part: str) -> str:
    return part.strip("/").replace("/", "__") + ".tar.xz"


def handed_on(folder: Path) -> list[Path]:
    """The regular files at the top of a stage's folder (no links, sub-folders or partial files)."""
    return sorted(p for p in folder.iterdir()
                  if p.is_file() and not p.is_symlink() and not p.name.endswith(SKIPPED_SUFFIXES))


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fingerprint(folder: Path) -> str | None:
    """The bed's (work/fingerprint.txt) or the stage's (restart/attempts.json) fingerprint."""
    bed = folder / "work" / "fingerprint.txt"
    if bed.exists():
        return bed.read_text().strip()
    attempts = folder / "restart" / "attempts.json"
    if attempts.exists():
        return json.loads(attempts.read_text()).get("fingerprint")
    return None


def _commit() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def read_manifest(states: Path) -> dict:
    path = states / MANIFEST
    return json.loads(path.read_text()) if path.exists() else {"parts": {}}


def pack(results: Path, part: str, states: Path) -> dict:
    """Pack one part (a folder under ``results``) into ``states``; its manifest entry."""
    folder = results / part
    done = folder / DONE.get(part, STAGE_DONE)
    if not done.exists():
        raise StateError(f"{folder} is not finished ({done.name} missing): only a stage boundary is packed")
    files = handed_on(folder)
    states.mkdir(parents=True, exist_ok=True)
    out = states / archive_name(part)
    tmp = out.with_name(out.name + ".part")
    with tarfile.open(tmp, "w:xz", preset=6) as tar:
        for f in files:
            info = tar.gettarinfo(str(f), arcname=f.name)
            info.uid = info.gid = 0
            info.uname = info.gname = ""
            with open(f, "rb") as fh:
                tar.addfile(info, fh)
    os.replace(tmp, out)
    entry = {"archive": out.name, "bytes": out.stat().st_size,
             "files": {f.name: {"bytes": f.stat().st_size, "sha256": sha256(f)} for f in files},
             "fingerprint": _fingerprint(folder), "commit": _commit(),
             "packed": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    manifest = read_manifest(states)
    manifest["parts"][part] = entry
    atomic_write_text(states / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return entry


def _order(parts) -> list[str]:
    return sorted(parts, key=lambda p: (ORDER.index(p) if p in ORDER else len(ORDER), p))


#: part -> the fingerprint the current code and settings give it (None: it has none to check)
Current = Callable[[str], "str | None"]


def stale(part: str, entry: dict, current: Current) -> str | None:
    """Why a packed part does not fit the current code and settings, or None if it does."""
    packed = entry.get("fingerprint")
    if packed is None:
        return None
    try:
        now = current(part)
    except (OSError, RuntimeError, ValueError, KeyError) as err:   # ConfigError is a ValueError
        return f"its current fingerprint cannot be made ({err})"
    if now is not None and now != packed:
        return (f"packed at fingerprint {packed} (commit {entry.get('commit')}), the current code and "
                f"settings make {now}")
    return None


def restore(results: Path, states: Path, force: bool = False, log=print,
            current: Current | None = None) -> list[str]:
    """Unpack every part whose files are missing under ``results``; the parts restored.

    A part whose files are all there is kept; one with some files there and some
    missing, or with a file that differs from the manifest, is refused unless
    ``force`` (the folder holds another run's state). With ``current``, a stale
    part (:func:`stale`) is left out, and so is every stage part after a stale bed
    or meshes: those stages run again."""
    manifest = read_manifest(states)
    done = []
    base_stale = False
    for part in _order(manifest["parts"]):
        entry = manifest["parts"][part]
        folder = results / part
        present = [n for n in entry["files"] if (folder / n).exists()]
        if len(present) == len(entry["files"]) and not force:
            log(f"[states] {part}: present, kept")
            continue
        if base_stale and part not in ORDER:
            log(f"[states] {part}: not restored, it was run on a stale bed or meshes; it runs again")
            continue
        why = stale(part, entry, current) if current is not None else None
        if why:
            log(f"[states] {part}: stale, not restored: {why}; it runs again")
            base_stale = base_stale or part in ORDER
            continue
        if present and not force:
            raise StateError(f"{folder} holds {len(present)} of the {len(entry['files'])} files of the "
                             f"committed state: another run's? Remove it or pass --force")
        folder.mkdir(parents=True, exist_ok=True)
        with tarfile.open(states / entry["archive"], "r:xz") as tar:
            for member in tar.getmembers():
                if member.name not in entry["files"] or not member.isfile():
                    raise StateError(f"{entry['archive']}: unexpected member {member.name!r}")
                data = tar.extractfile(member).read()
                if hashlib.sha256(data).hexdigest() != entry["files"][member.name]["sha256"]:
                    raise StateError(f"{entry['archive']}: {member.name} does not match the manifest")
                tmp = folder / (member.name + ".part")
                tmp.write_bytes(data)
                os.replace(tmp, folder / member.name)
        now = time.time()
        for name in entry["files"]:   # now, in the stages' order: Snakemake takes them as up to date
            os.utime(folder / name, (now, now))
        time.sleep(0.01)
        log(f"[states] {part}: restored ({len(entry['files'])} files, commit {entry.get('commit')})")
        done.append(part)
    return done


def parser(prog: str = "python -m stage_states") -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    for name in ("pack", "restore"):
        p = sub.add_parser(name)
        p.add_argument("--scale", required=True)
        p.add_argument("--results-root", default=str(REPO / "results"))
        p.add_argument("--states", default=None, help="default states/{scale} in the repository")
        if name == "pack":
            p.add_argument("--part", action="append", default=None,
                           help="a folder under results/{scale} (default: sample, meshes and every case's "
                                "finished penetration)")
        else:
            p.add_argument("--force", action="store_true")
    return ap


def main(argv=None, current_for: Callable[[str, Path], Current] | None = None) -> int:
    """The command line. ``current_for(scale, results)`` gives restore the current fingerprints
    (``stage_states`` passes it); without it, restore refuses, since it could not tell a stale part."""
    a = parser().parse_args(argv)
    results = Path(a.results_root) / a.scale
    states = Path(a.states) if a.states else STATES_DIR / a.scale
    if a.command == "restore" and current_for is None:
        print("error: restore needs the current code's fingerprints, which the stages make: run "
              "`python -m stage_states restore` instead", file=sys.stderr)
        return 2
    try:
        if a.command == "pack":
            parts = a.part or [p for p in ("sample", "meshes") if (results / p).is_dir()] + sorted(
                str(f.parent.relative_to(results)) for f in results.glob("*/penetration/forces.csv"))
            for part in parts:
                e = pack(results, part, states)
                print(f"[states] {part}: {len(e['files'])} files, {e['bytes'] / 1e6:.2f} MB -> {states / e['archive']}")
        else:
            restore(results, states, force=a.force, current=current_for(a.scale, results))
    except StateError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

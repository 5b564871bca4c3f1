"""The triaxial cache: one folder per run, keyed by everything that decides its
result, filled atomically (a run is done in a temporary folder and renamed into
place, so concurrent callers never see or corrupt a partial run)."""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import socket
import tempfile
from pathlib import Path
from typing import Callable

from burrow import contact

from burrow.liggghts import deck_blocks

from .settings import deck_of

#: Bump when the run or post-processing logic changes (the deck and the
#: engine are hashed by content).
CACHE_VERSION = 2

_HASHES: dict[tuple, str] = {}


def _file_hash(path: Path) -> str:
    st = path.stat()
    k = (str(path), st.st_mtime_ns, st.st_size)
    if k not in _HASHES:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
        _HASHES[k] = h.hexdigest()
    return _HASHES[k]


def _deck_hash(deck: Path) -> str:
    """The hash of the deck and of the shared blocks it includes."""
    return hashlib.sha256("".join(_file_hash(p) for p in [deck, *deck_blocks(deck)]).encode()).hexdigest()


def run_key(params: dict, sigma3_kPa: float, preset: dict, seed: int, binary: Path, cfg: dict) -> str:
    blob = {
        "params": params,
        "sigma3_kPa": float(f"{float(sigma3_kPa):.10g}"),
        # the calibration's design sizes do not change a run (a larger design reuses every run)
        "preset": {k: v for k, v in preset.items() if k not in ("name", "seeds", "design_points", "noise_seeds",
                                                                  "refine_points",
                                                                  "optimiser_evaluations", "optimiser_batch")},
        "seed": int(seed),
        "density": cfg["contact"]["density_kg_m3"],
        "timestep_fraction": cfg["contact"]["timestep_fraction"],
        "rolling": contact.rolling_model(cfg["contact"]),
        "deck": _deck_hash(deck_of(preset)),
        "engine": _file_hash(binary),
        "code": CACHE_VERSION,
    }
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:20]


#: the file in a run's hidden work folder that names its process (host:pid)
OWNER = ".owner"


def _owner() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(root: Path) -> list[Path]:
    """Remove the hidden work folders (``.<key>-XXXX``) of runs whose process is gone (a
    killed job: SIGKILL or SIGTERM runs no cleanup), on this host. Returns those removed."""
    host = socket.gethostname()
    gone = []
    for d in Path(root).glob(".*-*"):
        if not d.is_dir() or d.name.startswith(".failed-"):
            continue
        try:
            who, _, pid = (d / OWNER).read_text().strip().rpartition(":")
            stale = who == host and not _alive(int(pid))
        except (OSError, ValueError):
            stale = False  # no owner yet (being made) or a foreign one: leave it
        if stale:
            shutil.rmtree(d, ignore_errors=True)
            gone.append(d)
    return gone


def fill(root: Path, key: str, run_into: Callable[[Path], object]) -> Path:
    """The cached run folder ``root/key``, made by ``run_into(tmp)`` unless it holds a curve.

    A failed run's folder is kept as ``root/.failed-<key>`` for inspection."""
    final = root / key
    if (final / "curve.csv").exists():
        return final
    root.mkdir(parents=True, exist_ok=True)
    clean_stale(root)
    tmp = Path(tempfile.mkdtemp(prefix=f".{key}-", dir=root))
    (tmp / OWNER).write_text(_owner())
    try:
        run_into(tmp)
        (tmp / OWNER).unlink(missing_ok=True)
        try:
            os.rename(tmp, final)
        except OSError:
            # someone else finished the same run first: theirs is as good
            if not (final / "curve.csv").exists():
                raise
            shutil.rmtree(tmp, ignore_errors=True)
    except BaseException:
        failed = root / f".failed-{key}"
        shutil.rmtree(failed, ignore_errors=True)
        if tmp.exists():
            os.rename(tmp, failed)  # keep the logs of a failed run for inspection
        raise
    return final

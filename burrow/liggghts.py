"""Run LIGGGHTS decks: ``-var`` overrides, MPI ranks, logs, loud failures.

A deck template is a plain LIGGGHTS input with its parameters as ``index``
variables on top; :func:`run` copies the deck and the shared blocks it
``include``s into the run folder (so the folder keeps the exact deck that ran), starts the engine there, streams the
screen output to a log (LIGGGHTS thermo is the progress display), and raises
:class:`LiggghtsError` with LIGGGHTS' own message when the run fails: a non-zero
exit, an ``ERROR`` line, lost atoms, or a NaN in the thermo output.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path
from typing import Mapping

from . import REPO
from .progress import PROGRESS_FILE, Progress
from .atomic import atomic_write_text  # noqa: F401  (the one writer of whole files; callers use liggghts.atomic_write_text)

ENGINE = REPO / "results" / "engine" / "liggghts"
STOCK_ENGINE = Path("/usr/bin/liggghts")


class LiggghtsError(RuntimeError):
    """A LIGGGHTS run failed; the message carries LIGGGHTS' own error lines."""


_ERROR_RE = re.compile(r"^(ERROR.*|.*Lost atoms.*|.*Out of range atoms.*)$", re.MULTILINE)
_NAN_RE = re.compile(r"^\s*\d+(\s+\S+)*\s+(-?nan|-?inf)(\s|$)", re.IGNORECASE | re.MULTILINE)


def engine_path(binary: str | os.PathLike | None = None) -> Path:
    p = Path(binary) if binary else Path(os.environ.get("BURROW_LIGGGHTS", ENGINE))
    if not p.is_absolute():
        p = (REPO / p).resolve()
    if not (p.exists() and os.access(p, os.X_OK)):
        raise LiggghtsError(
            f"LIGGGHTS engine not found at {p}: build it first with 'snakemake --cores 2 engine'"
        )
    return p


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, e.g. a cluster job's share)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def command(deck: str, variables: Mapping[str, object], binary: Path, ranks: int = 1,
            log: str = "log.liggghts", cores: int | None = None) -> list[str]:
    """The engine's command line; ``ranks > 1`` starts it under mpirun.

    More ranks than ``cores`` (default: :func:`available_cores`) is refused:
    oversubscribed ranks wait on each other at every step, so the run would be
    slower than with fewer ranks, and mpirun is never asked to allow it.
    """
    if not isinstance(ranks, int) or isinstance(ranks, bool) or ranks < 1:
        raise LiggghtsError(f"invalid setting engine.mpi_ranks: {ranks!r} (allowed: an integer >= 1)")
    cores = available_cores() if cores is None else cores
    if ranks > cores:
        raise LiggghtsError(
            f"invalid setting engine.mpi_ranks: {ranks} exceeds the {cores} cores available to this job "
            f"(allowed: range [1, {cores}]; give the job more cores, e.g. snakemake --cores {ranks})"
        )
    cmd: list[str] = []
    if ranks > 1:
        # slots = the hardware threads counted above (Open MPI's default counts physical cores)
        cmd = ["mpirun", "--use-hwthread-cpus", "-np", str(ranks)]
        if os.geteuid() == 0:
            cmd.insert(1, "--allow-run-as-root")
    cmd += [str(binary), "-in", deck, "-log", log]
    for k, v in variables.items():
        cmd += ["-var", k, _fmt(v)]
    return cmd


def check_log(text: str, where: str = "") -> None:
    """Raise LiggghtsError if a LIGGGHTS screen/log text shows a failure."""
    errs = _ERROR_RE.findall(text)
    if errs:
        lines = [e if isinstance(e, str) else e[0] for e in errs]
        raise LiggghtsError(f"LIGGGHTS failed{where}:\n" + "\n".join(dict.fromkeys(lines)))
    m = _NAN_RE.search(text)
    if m:
        raise LiggghtsError(f"LIGGGHTS thermo output went NaN/inf{where} (exploding energy?):\n{m.group(0)}")


#: a deck line `include FILE` (a literal file name, not a variable)
INCLUDE_RE = re.compile(r"^\s*include\s+([^\s$#]+)\s*(?:#.*)?$", re.MULTILINE)


def deck_blocks(deck: str | os.PathLike) -> list[Path]:
    """The shared blocks a deck reads with ``include FILE`` (recursively), as
    files beside the deck; includes of a variable (``include ${file}``) are the
    caller's files and are not followed."""
    deck = Path(deck)
    found: list[Path] = []
    todo = [deck]
    while todo:
        for name in INCLUDE_RE.findall(todo.pop().read_text()):
            block = deck.parent / name
            if not block.exists():
                raise LiggghtsError(f"{deck}: included block {name} not found beside the deck")
            if block not in found:
                found.append(block)
                todo.append(block)
    return found


#: what LIGGGHTS prints when SIGINT/SIGTERM reaches it (it then writes a forced restart and quits)
INTERRUPT_MARK = "SIGINT/SIGTERM caught"
FORCED_RESTART_GLOB = "restart_forced_liggghts_*.data"


def remove_forced_restarts(rundir: str | os.PathLike) -> list[Path]:
    """Remove the restart files LIGGGHTS writes when interrupted (``restart_forced_*.data``):
    a state at an arbitrary step, never a result. Returns the files removed."""
    found = sorted(Path(rundir).glob(FORCED_RESTART_GLOB))
    for f in found:
        f.unlink(missing_ok=True)
    return found


def run(deck: str | os.PathLike, rundir: str | os.PathLike, variables: Mapping[str, object] | None = None,
        *, binary: str | os.PathLike | None = None, ranks: int = 1, screen_log: str | os.PathLike | None = None,
        echo: bool = True, extra_files: Mapping[str, str | os.PathLike] | None = None,
        timeout: float | None = None, progress=None) -> Path:
    """Run ``deck`` inside ``rundir``; return the path of the LIGGGHTS log.

    ``progress`` (a :class:`burrow.progress.Progress`, or any callable of one screen
    line returning a line or None): its lines go to the screen log.

    ``extra_files`` maps names inside ``rundir`` to files that the deck reads
    (meshes, restarts); they are linked or copied there so the deck uses
    relative paths only.
    """
    rundir = Path(rundir)
    rundir.mkdir(parents=True, exist_ok=True)
    deck = Path(deck)
    local_deck = rundir / deck.name
    if deck.resolve() != local_deck.resolve():
        shutil.copyfile(deck, local_deck)
        # the shared blocks it includes travel with it, so the folder reruns by hand
        for block in deck_blocks(deck):
            shutil.copyfile(block, rundir / block.name)
    for name, src in (extra_files or {}).items():
        dst = rundir / name
        dst.parent.mkdir(parents=True, exist_ok=True)
        if dst.exists() or dst.is_symlink():
            dst.unlink()
        os.symlink(Path(src).resolve(), dst)
    exe = engine_path(binary)
    cmd = command(local_deck.name, variables or {}, exe, ranks=ranks)
    if shutil.which("stdbuf"):
        # the engine's stdout is a pipe: line-buffered, so each thermo row (the progress) comes as it is written
        at = cmd.index(str(exe))
        cmd[at:at] = ["stdbuf", "-oL"]
    if progress is None:
        progress = default_progress(rundir, variables or {})
    screen_path = Path(screen_log) if screen_log else rundir / "screen.log"
    screen_path.parent.mkdir(parents=True, exist_ok=True)
    remove_forced_restarts(rundir)  # an earlier interrupted run's
    with open(screen_path, "w") as screen:
        screen.write("# " + " ".join(cmd) + "\n")
        screen.flush()
        proc = subprocess.Popen(cmd, cwd=rundir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", bufsize=1)
        assert proc.stdout is not None
        chunks = []
        lock = threading.Lock()

        def note(text: str | None) -> None:
            if text:
                with lock:
                    screen.write(text)
                    screen.flush()

        stop = threading.Event()
        poller = None
        def poll_until_stopped() -> None:
            while not stop.wait(progress.interval):
                note(progress.poll())

        if progress is not None and getattr(progress, "step_file", None) is not None:
            # the progress from an output file, every interval, whatever the thermo interval
            poller = threading.Thread(target=poll_until_stopped, daemon=True)
            poller.start()
        try:
            for line in proc.stdout:
                with lock:
                    screen.write(line)
                chunks.append(line)
                if echo:
                    sys.stderr.write(line)
                note(progress(line) if progress else None)
            rc = proc.wait(timeout=timeout)
        except BaseException:
            # Ctrl-C reaches the engine too: it writes restart_forced_*.data and quits;
            # wait for it, so that file is removed here and never taken as a result
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            remove_forced_restarts(rundir)
            raise
        finally:
            stop.set()
            if poller is not None:
                poller.join()
    text = "".join(chunks)
    where = f" in {rundir} ({local_deck.name})"
    if remove_forced_restarts(rundir) or INTERRUPT_MARK in text:
        raise LiggghtsError(f"LIGGGHTS was interrupted (SIGINT/SIGTERM){where}: the run is not a result "
                            "(its forced restart file was removed); rerun the job")
    check_log(text, where)
    if rc != 0:
        tail = "\n".join(text.strip().splitlines()[-15:])
        raise LiggghtsError(f"LIGGGHTS exited with code {rc}{where}:\n{tail}")
    return rundir / "log.liggghts"


def default_progress(rundir: Path, variables: Mapping[str, object]):
    """Progress of a run whose caller gives none (the bed's phases, the triaxial runs):
    ``progress.json`` in its folder and the lines on stderr (a job's log); the target is
    the deck's ``t_max`` when it has one (the longest time of a phase that may stop
    earlier). None without a ``dt`` variable."""
    if "dt" not in variables:
        return None
    dt = float(variables["dt"])
    t_max = variables.get("t_max")
    return Progress(rundir / PROGRESS_FILE, stage=rundir.name, dt_s=dt,
                             target_steps=None if t_max is None else int(round(float(t_max) / dt)),
                             interval_s=50.0, emit=lambda m: print(m, file=sys.stderr, flush=True))


def read_thermo(log: str | os.PathLike) -> list[dict]:
    """Parse every thermo block of a LIGGGHTS log into a list of row dicts."""
    rows: list[dict] = []
    header: list[str] | None = None
    for line in Path(log).read_text().splitlines():
        toks = line.split()
        if toks and toks[0] == "Step":
            header = toks
            continue
        if header:
            if len(toks) == len(header):
                try:
                    rows.append(dict(zip(header, map(float, toks))))
                    continue
                except ValueError:
                    pass
            header = None
    return rows


_LOOP_RE = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def loop_runs(log: str | os.PathLike) -> list[tuple[float, int, int, int]]:
    """(seconds, MPI ranks, timesteps, atoms) of every ``run`` of one LIGGGHTS log,
    from its ``Loop time of ...`` lines."""
    return [(float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4)))
            for m in _LOOP_RE.finditer(Path(log).read_text(errors="replace"))]


def loop_stats(log: str | os.PathLike) -> tuple[float, int, float]:
    """(seconds in run loops, timesteps, particle-steps) of one LIGGGHTS log."""
    runs = loop_runs(log)
    return (sum(r[0] for r in runs), sum(r[2] for r in runs), float(sum(r[2] * r[3] for r in runs)))

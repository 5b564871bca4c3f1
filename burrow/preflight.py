"""What the Snakefile checks when the workflow loads, beside the settings themselves.

Everything here runs before Snakemake plans a job, so a refused input never costs
an output (Snakemake deletes the outputs of a job it is about to rerun):

* :func:`command_line`: the targets, the ``--config`` entries and the cores of
  this Snakemake call (several ``set=`` entries merged, or refused naming both;
  ``--config`` given twice refused, Snakemake would keep only the last);
* :func:`check_ranks`: ``engine.mpi_ranks`` against the cores given (``--cores``)
  and the cores of the machine;
* :func:`check_results_root`: the results root is a folder (or can be made) and
  is writable;
* :func:`measured_inputs`: every measured CSV a target reads (``measured=``,
  ``calibration.measured.file``), read and checked as the jobs read it, and keyed
  by its content, so an edited file reruns and two files never share a folder;
* :func:`lock_results_root`: a lock on the results root, not only Snakemake's lock
  in the clone, so two clones sharing a results root cannot take over each
  other's running job.

Each raises :class:`burrow.config.ConfigError` with one line.
"""
from __future__ import annotations

import fcntl
import os
import socket
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import REPO
from . import liggghts
from . import measured as measured_io
from .config import SET_KEY, ConfigError, merge_set_entries

#: the environment variable a locked Snakemake hands to its children (the nested
#: Snakemake of `report`, the jobs), naming the lock file they run under
LOCK_ENV = "BURROW_RESULTS_LOCK"
LOCK_NAME = ".burrow.lock"

#: options after which Snakemake runs no job (only plans, lists or draws)
_NO_JOB_FLAGS = ("dryrun", "lint", "list_rules", "list_target_rules", "summary", "detailed_summary", "dag",
                 "rulegraph", "filegraph", "unlock", "cleanup_metadata", "list_changes", "list_input_changes",
                 "list_params_changes", "list_code_changes", "print_compilation", "delete_all_output",
                 "delete_temp_output", "archive", "generate_unit_tests", "containerize", "export_cwl")


def refusal(err) -> str:
    """What the Snakefile exits with when an input is refused (no traceback)."""
    return f"Configuration error (nothing was run):\n{err}"


@dataclass
class CommandLine:
    """This Snakemake call, as far as the workflow needs it."""
    targets: list[str] = field(default_factory=list)
    #: the --config entries with several set= merged into one
    overrides: dict = field(default_factory=dict)
    cores: int | None = None
    runs_jobs: bool = True
    nolock: bool = False
    #: the jobs run on this machine (no cluster executor, from --executor or a --profile)
    local: bool = True


def command_line(workflow_config: dict, cores: int | None, argv: list[str] | None = None) -> CommandLine:
    """The targets and overrides of this call, read from Snakemake's own argument parser
    (its ``--config`` dictionary keeps only the last of two ``set=`` entries)."""
    argv = sys.argv if argv is None else argv
    over = dict(workflow_config or {})
    out = CommandLine(overrides=over, cores=cores)
    if not argv or not (Path(argv[0]).name == "snakemake" or Path(argv[0]).parts[-2:] == ("snakemake", "__main__.py")):
        return out  # Snakemake run from Python (its API): no command line to read
    from snakemake.cli import get_argument_parser

    try:
        args, _ = get_argument_parser().parse_known_args(argv[1:])
    except SystemExit:  # Snakemake has parsed this line already; a parser of another version may not
        return out
    out.targets = list(args.targets or [])
    out.runs_jobs = not any(getattr(args, f, False) for f in _NO_JOB_FLAGS)
    out.nolock = bool(getattr(args, "nolock", False))
    executor = getattr(args, "executor", None)
    profiles = getattr(args, "profile", None) or []
    for profile in [profiles] if isinstance(profiles, str) else profiles:
        if executor is None:
            try:
                import yaml

                executor = (yaml.safe_load((Path(profile) / "config.yaml").read_text()) or {}).get("executor")
            except (OSError, AttributeError, ValueError, TypeError):
                executor = None
    out.local = executor in (None, "local", "dryrun", "touch")
    given = [a for a in argv[1:] if a in ("--config", "-C") or a.startswith("--config=")]
    if len(given) > 1:
        raise ConfigError("invalid setting --config: given twice; Snakemake keeps only the last "
                          "(allowed: one --config followed by every KEY=VALUE)")
    entries = [c[len(SET_KEY) + 1:] for c in (args.config or []) if c.startswith(f"{SET_KEY}=")]
    if len(entries) > 1:
        over[SET_KEY] = merge_set_entries(entries)
    return out


def check_ranks(cfg: dict, cores: int | None, local: bool = True) -> None:
    """``engine.mpi_ranks`` within the cores given to Snakemake and those of the machine
    (a job would refuse it only after Snakemake deleted its outputs). ``local`` False (a
    cluster executor): each job gets an allocation of its own, nothing to check here."""
    if not local:
        return
    ranks = int(cfg["engine"]["mpi_ranks"])
    if cores is not None and ranks > int(cores):
        raise ConfigError(
            f"invalid setting engine.mpi_ranks: {ranks} exceeds the {cores} cores given to Snakemake "
            f"(--cores {cores}) (allowed: range [1, {cores}]; or give more cores, e.g. --cores {ranks})")
    machine = liggghts.available_cores()
    if ranks > machine:
        raise ConfigError(
            f"invalid setting engine.mpi_ranks: {ranks} exceeds the {machine} cores of this machine "
            f"(allowed: range [1, {machine}]; mpirun is never asked to oversubscribe)")


def results_root(cfg: dict) -> Path:
    root = Path(cfg["results_root"])
    return root if root.is_absolute() else Path.cwd() / root


def check_results_root(cfg: dict) -> None:
    """The results root is a folder, or can be made, and is writable."""
    root = results_root(cfg)
    if root.exists() and not root.is_dir():
        raise ConfigError(f"invalid setting results_root: {cfg['results_root']} is a file, not a folder "
                          "(allowed: a folder, or a path where one can be made)")
    probe = root
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"invalid setting results_root: {cfg['results_root']} lies under {probe}, a file "
                          "(allowed: a folder, or a path where one can be made)")
    if not _writable(probe):
        what = "is read-only" if probe == root else f"cannot be made: {probe} is read-only"
        raise ConfigError(f"invalid setting results_root: {cfg['results_root']} {what} "
                          "(allowed: a folder this user can write)")


def _writable(folder: Path) -> bool:
    """Can this process make a file in ``folder``? Tried, not asked (os.access says yes to
    root on a read-only mount)."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        fd, name = tempfile.mkstemp(prefix=".burrow-write-probe-", dir=folder)
    except OSError:
        return False
    os.close(fd)
    os.unlink(name)
    return True


def _measured_file(path: str, base: Path) -> Path:
    p = Path(path)
    return p if p.is_absolute() else base / p


def measured_inputs(cfg: dict, discrepancy_reader=None) -> dict:
    """Every measured file the targets read, checked now and keyed by content.

    ``discrepancy_reader(path)``: how the missing-effect workflow reads its file (the
    Snakefile passes discrepancy.measured.load_measured; this module imports no
    stage); default :func:`burrow.measured.read_compression`, its reader.
    Returns ``{"discrepancy": (path, key) | None, "calibration": (path, key) | None}``:
    None for the LEAP-2015 data of the repository (made by a rule), else the file and
    the first digits of its SHA-256, which the output folder is named after.
    """
    out: dict = {"discrepancy": None, "calibration": None}
    m = cfg.get("measured", "leap")
    if m != "leap":
        path = _measured_file(str(m), Path.cwd())
        _read(path, "measured", lambda: (discrepancy_reader or measured_io.read_compression)(path))
        out["discrepancy"] = (str(path), measured_io.content_key(path))
    cm = (cfg.get("calibration") or {}).get("measured") or {}
    if cm.get("file"):
        path = _measured_file(str(cm["file"]), REPO)  # as calibration.fit reads it
        _read(path, "calibration.measured.file", lambda: _calibration_read(path, cm))
        out["calibration"] = (str(path), measured_io.content_key(path))
    return out


def _read(path: Path, key: str, fn) -> None:
    try:
        fn()
    except measured_io.MeasuredDataError as err:
        raise ConfigError(f"invalid setting {key}: {err}") from None
    except OSError as err:
        raise ConfigError(f"invalid setting {key}: {path}: {err.strerror or err}") from None


def _calibration_read(path: Path, cm: dict) -> None:
    """As calibration.fit.load_targets reads it: a measured test at each sigma3_kPa."""
    df = measured_io.read_compression(path)
    tests = df.groupby("test", sort=False)["sigma3_kPa"].first()
    for s in cm.get("sigma3_kPa") or []:
        if not ((tests - s).abs() <= 0.02 * s).any():
            raise measured_io.MeasuredDataError(
                f"{path}: no measured test at {s:g} kPa for calibration.measured.sigma3_kPa "
                f"(available: {', '.join(f'{v:g}' for v in sorted(tests))})")


_LOCK_FD: int | None = None


def lock_results_root(cfg: dict) -> Path | None:
    """Hold a lock on the results root until this process ends.

    Snakemake's own lock lives in the clone (``.snakemake/locks``), so a second clone
    with the same results root would run the same jobs at once. This lock lives in
    the results root (``.burrow.lock``; ``flock``, so a killed Snakemake frees it).
    A child of a locked Snakemake (the nested one of ``report``) runs under its lock.
    """
    global _LOCK_FD
    root = results_root(cfg)
    lock = root / LOCK_NAME
    if os.environ.get(LOCK_ENV) == str(lock) or _LOCK_FD is not None:
        return None
    root.mkdir(parents=True, exist_ok=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.pread(fd, 4096, 0).decode(errors="replace").strip() or "another Snakemake"
        os.close(fd)
        raise ConfigError(
            f"invalid setting results_root: {cfg['results_root']} is in use by {holder}; two Snakemakes must not "
            "share a results root (allowed: wait for it to finish, or give another results_root)") from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, (f"the Snakemake of pid {os.getpid()} on {socket.gethostname()} in {Path.cwd()}, started "
                   f"{time.strftime('%Y-%m-%d %H:%M:%S')}\n").encode(), 0)
    _LOCK_FD = fd
    os.environ[LOCK_ENV] = str(lock)
    return lock

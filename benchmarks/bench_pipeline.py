"""The pipeline's own overhead (Snakemake plus Python) as a share of the study's wall time.

Reads a Snakemake log of a study run (per-job start and finish times) and the
LIGGGHTS logs that run wrote ("Total wall time" of every engine run), and prints
a table: total wall time, the time inside the engine, the rest (Snakemake's DAG
and scheduling, the Python drivers, meshing, post-processing) and its share,
with a per-rule breakdown.

    python benchmarks/bench_pipeline.py --run               # rerun the quick study (--forceall, 2 cores), then measure
    python benchmarks/bench_pipeline.py --run --cores 1     # the same on 1 core: job times add up to the wall time
    python benchmarks/bench_pipeline.py [--log FILE]        # measure an earlier run (default: the latest log with 'all')

The headline is the wall time of `snakemake --cores N` (the README's command is N = 2),
from its first job to its last. Under parallel jobs the shares are per job-second.
Run it on a quiet machine: other jobs on the cores lengthen every stage.
"""
from __future__ import annotations

import argparse
import re
import subprocess
import sys
from collections import defaultdict
from datetime import datetime
from pathlib import Path

from burrow import REPO

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
RULE = re.compile(r"^(?:local)?rule (\S+):$")
JOBID = re.compile(r"^\s+jobid: (\d+)$")
FINISHED = re.compile(r"^Finished jobid: (\d+) \(Rule: (\S+)\)$")
WALL = re.compile(r"^Total wall time: (\d+):(\d\d):(\d\d)\s*$", re.M)
LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on", re.M)


def parse_log(path: Path) -> tuple[datetime, datetime, dict[int, tuple[str, datetime, datetime]]]:
    start: dict[int, tuple[str, datetime]] = {}
    jobs: dict[int, tuple[str, datetime, datetime]] = {}
    stamp = first = last = None
    rule = None
    for line in path.read_text().splitlines():
        m = STAMP.match(line)
        if m:
            stamp = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            first = first or stamp
            last = stamp
            continue
        m = RULE.match(line)
        if m:
            rule = m.group(1)
            continue
        m = JOBID.match(line)
        if m and rule and stamp:
            start[int(m.group(1))] = (rule, stamp)
            rule = None
            continue
        m = FINISHED.match(line)
        if m and stamp:
            jid = int(m.group(1))
            if jid in start:
                jobs[jid] = (start[jid][0], start[jid][1], stamp)
    if not first:
        sys.exit(f"{path}: not a Snakemake log with job timestamps")
    return first, last, jobs


def engine_seconds(results: Path, t0: datetime, t1: datetime) -> float:
    total = 0.0
    seen: set[int] = set()
    for log in results.rglob("log*.liggghts"):
        mtime = datetime.fromtimestamp(log.stat().st_mtime)
        if t0.timestamp() - 1 <= mtime.timestamp() <= t1.timestamp() + 1:
            text = log.read_text(errors="replace")
            if hash(text) in seen:  # a copy of a log already counted (log.liggghts = log.0.liggghts)
                continue
            seen.add(hash(text))
            walls = WALL.findall(text)
            if walls:
                total += sum(int(h) * 3600 + int(m) * 60 + int(s) for h, m, s in walls)
            else:  # the log file lacks the final wall time: add up its run loops
                total += sum(float(t) for t in LOOP.findall(text))
    return total


def latest_log(min_jobs: int = 5) -> Path:
    """The newest Snakemake log of a run that did real work (at least min_jobs finished jobs)."""
    logs = sorted((REPO / ".snakemake" / "log").glob("*.snakemake.log"))
    for log in reversed(logs):
        try:
            _, _, jobs = parse_log(log)
        except SystemExit:
            continue
        if len(jobs) >= min_jobs and any(r in ("penetration", "opening", "uplift") for r, _, _ in jobs.values()):
            return log
    sys.exit("no Snakemake log of a study run found: run the study first, or use --run")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", action="store_true", help="rerun the quick study first (snakemake --forceall --cores N all)")
    ap.add_argument("--cores", type=int, default=2, help="with --run: snakemake's --cores (default 2, the README's)")
    ap.add_argument("--log", type=Path, default=None)
    ap.add_argument("--scale", default="quick")
    ap.add_argument("--results-root", type=Path, default=REPO / "results", help="the pipeline's results_root")
    args = ap.parse_args(argv)
    if args.run:
        before = set((REPO / ".snakemake" / "log").glob("*.snakemake.log"))
        subprocess.run([str(Path(sys.executable).with_name("snakemake")), "--cores", str(args.cores), "--forceall",
                        "--config", f"scale={args.scale}", f"results_root={args.results_root}", "--", "all"],
                       cwd=REPO, check=True)
        new = sorted(set((REPO / ".snakemake" / "log").glob("*.snakemake.log")) - before)
        args.log = new[-1]
    log = (args.log or latest_log()).resolve()
    t0, t1, jobs = parse_log(log)
    wall = (t1 - t0).total_seconds()
    engine = engine_seconds(args.results_root / args.scale, t0, t1)
    per_rule: dict[str, float] = defaultdict(float)
    for rule, a, b in jobs.values():
        per_rule[rule] += (b - a).total_seconds()
    job_sum = sum(per_rule.values())
    print(f"Snakemake log: {log.relative_to(REPO)}  ({len(jobs)} jobs)")
    print()
    # jobs may run in parallel: shares are of the job-seconds (= wall time on 1 core)
    busy = max(job_sum, wall)
    rest = max(busy - engine, 0.0)
    print(f"wall time {wall:.0f} s; job-seconds {job_sum:.0f} s")
    print()
    print("| part | seconds | share of job-seconds |")
    print("|---|---|---|")
    print(f"| all jobs | {busy:.0f} | 100 % |")
    print(f"| inside LIGGGHTS (run loops of the engine logs) | {engine:.0f} | {100 * engine / max(busy, 1):.1f} % |")
    print(f"| Snakemake + Python (the rest) | {rest:.0f} | {100 * rest / max(busy, 1):.1f} % |")
    print()
    print("| rule | job seconds |")
    print("|---|---|")
    for rule, sec in sorted(per_rule.items(), key=lambda kv: -kv[1]):
        print(f"| {rule} | {sec:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

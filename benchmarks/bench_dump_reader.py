"""Throughput of the dump reader (burrow.dump) against numpy.loadtxt and pandas.read_csv.

    python benchmarks/bench_dump_reader.py                 # a generated paper-size frame
    python benchmarks/bench_dump_reader.py --atoms 50000   # smaller
    python benchmarks/bench_dump_reader.py --dump results/quick/case1/penetration/particles_end.dump

The generated file is a LIGGGHTS ``dump custom`` frame with the study's 15
columns (id type x y z vx vy vz fx fy fz radius c_disp[1..3]), written with %g
like LIGGGHTS; by default 343,125 atoms, the paper's particle count (about 40 MB).
Every method parses the same single-frame file into a float array; the time of
``burrow.dump`` includes indexing the file (finding the frame, checking its row
count). The table gives the median of ``--repeats`` runs, MB/s = file size / time,
and checks that every method returns the same numbers.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from burrow.dump import DumpFile, write_dump

COLUMNS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "radius",
           "c_disp[1]", "c_disp[2]", "c_disp[3]"]


def make_dump(path: Path, n: int, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    d = np.empty((n, len(COLUMNS)))
    d[:, 0] = rng.permutation(n) + 1
    d[:, 1] = 1
    d[:, 2:4] = rng.uniform(-0.2, 0.2, (n, 2))
    d[:, 4] = rng.uniform(0, 0.6, n)
    d[:, 5:8] = rng.normal(0, 1e-3, (n, 3))
    d[:, 8:11] = rng.normal(0, 1e-2, (n, 3))
    d[:, 11] = rng.uniform(2e-3, 3.5e-3, n)
    d[:, 12:15] = rng.normal(0, 1e-4, (n, 3))
    write_dump(path, [(150000, d, COLUMNS)], box=np.array([[-0.2, 0.2], [-0.2, 0.2], [0.0, 0.6]]))


def header_lines(path: Path) -> int:
    """Lines before the first frame's data (for the baselines, which cannot read the header)."""
    with open(path) as fh:
        for k, line in enumerate(fh, 1):
            if line.startswith("ITEM: ATOMS") or line.startswith("ITEM: ENTRIES"):
                return k
    raise SystemExit(f"{path}: no ITEM: ATOMS / ENTRIES line")


def methods(path: Path, skip: int, ncol: int):
    return {
        "burrow.dump (index + parse)": lambda: DumpFile(path).read_frame(0).data,
        "numpy.loadtxt": lambda: np.loadtxt(path, skiprows=skip, ndmin=2),
        "pandas.read_csv sep=r'\\s+'": lambda: pd.read_csv(path, sep=r"\s+", skiprows=skip,
                                                         header=None).to_numpy(dtype=float),
        "pandas.read_csv sep=' '": lambda: pd.read_csv(path, sep=" ", skiprows=skip, header=None,
                                                     usecols=range(ncol)).to_numpy(dtype=float),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dump", type=Path, help="an existing single-frame LIGGGHTS text dump (default: generate one)")
    ap.add_argument("--atoms", type=int, default=343_125, help="atoms of the generated frame (default: paper's count)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per method; the median is reported")
    args = ap.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        if args.dump:
            path = args.dump
        else:
            path = Path(tmp) / "bench.dump"
            t0 = time.perf_counter()
            make_dump(path, args.atoms)
            print(f"generated {path.name}: {args.atoms} atoms in {time.perf_counter() - t0:.1f} s")
        dump = DumpFile(path)
        if len(dump) != 1:
            print(f"note: {path} has {len(dump)} frames; all methods read the first", file=sys.stderr)
        info = dump.frames[0]
        mb = path.stat().st_size / 1e6 if len(dump) == 1 else (info.end_offset) / 1e6
        skip = header_lines(path)
        print(f"file: {mb:.1f} MB, {info.count} rows x {len(info.columns)} columns, "
              f"median of {args.repeats} runs")
        ref = None
        rows = []
        for name, fn in methods(path, skip, len(info.columns)).items():
            if len(dump) > 1 and name != "burrow.dump (index + parse)":
                fn = _first_frame_only(fn, path, info.count, skip, len(info.columns), name)
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                out = fn()
                times.append(time.perf_counter() - t0)
            if ref is None:
                ref = out
            same = out.shape == ref.shape and np.allclose(out, ref, rtol=1e-12, atol=0, equal_nan=True)
            rows.append((name, mb / statistics.median(times), statistics.median(times), same))
        base = dict((r[0], r[2]) for r in rows)["numpy.loadtxt"]
        w = max(len(r[0]) for r in rows)
        print(f"\n{'reader':<{w}}  {'MB/s':>8}  {'time (s)':>9}  {'vs loadtxt':>10}  same result")
        print(f"{'-' * w}  {'-' * 8}  {'-' * 9}  {'-' * 10}  -----------")
        for name, rate, t, same in rows:
            print(f"{name:<{w}}  {rate:8.1f}  {t:9.3f}  {base / t:9.2f}x  {'yes' if same else 'NO'}")
        if not all(r[3] for r in rows):
            print("ERROR: the readers disagree", file=sys.stderr)
            return 1
    return 0


def _first_frame_only(fn, path, count, skip, ncol, name):
    if name == "numpy.loadtxt":
        return lambda: np.loadtxt(path, skiprows=skip, max_rows=count, ndmin=2)
    sep = r"\s+" if "\\s+" in name else " "
    kw = {} if sep == r"\s+" else {"usecols": range(ncol)}
    return lambda: pd.read_csv(path, sep=sep, skiprows=skip, nrows=count, header=None, **kw).to_numpy(dtype=float)


if __name__ == "__main__":
    sys.exit(main())

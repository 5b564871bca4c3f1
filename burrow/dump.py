"""Reader of LIGGGHTS text dumps: ``dump custom`` (atoms) and ``dump local`` (entries).

A dump file is a sequence of frames, each a header followed by a block of rows::

    ITEM: TIMESTEP              ITEM: TIMESTEP
    1000                        1000
    ITEM: NUMBER OF ATOMS       ITEM: NUMBER OF ENTRIES
    3                           2
    ITEM: BOX BOUNDS ff ff ff   ITEM: BOX BOUNDS ff ff ff
    -0.1 0.1                    ... (3 lines)
    -0.1 0.1
    0 0.3
    ITEM: ATOMS id type x ...   ITEM: ENTRIES c_pc[1] c_pc[2] ...
    1 1 0.01 ...                ... (one row per entry)

(``dump_custom.cpp:header_item`` and ``dump_local.cpp:write_header``; an optional
``ITEM: LABEL`` after the timestep, triclinic boxes with three numbers a line.)

:class:`DumpFile` scans the file once and keeps only each frame's offsets and
header (:class:`FrameInfo`), checking that every block holds exactly the number
of rows its header announces, so a truncated or malformed file fails when it is
opened, with the file, the frame and the timestep in the message. A frame is
parsed on demand (:meth:`DumpFile.read_frame`) in one vectorised call on its
block of bytes; :meth:`DumpFile.iter_frames` streams the frames one at a time, so
memory does not grow with the number of frames. The row count and the columns
may change from frame to frame.
"""
from __future__ import annotations

import io
import mmap
import os
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np
import pandas as pd

_FRAME_TAG = b"ITEM: TIMESTEP"
# Newline counting works on bounded chunks so that indexing a huge frame never
# copies more than this many bytes at once.
_CHUNK = 16 * 1024 * 1024


class DumpFormatError(ValueError):
    """A dump file is truncated or malformed; the message names file, frame and timestep."""


@dataclass(frozen=True)
class FrameInfo:
    """Where one frame lies in the file and what its header says (no data)."""

    index: int
    offset: int          # byte offset of "ITEM: TIMESTEP"
    data_offset: int     # first byte of the data block
    end_offset: int      # one past the last byte of the data block
    timestep: int
    count: int           # rows announced by "ITEM: NUMBER OF ..."
    label: str           # ATOMS (dump custom) or ENTRIES (dump local), or a dump_modify label
    columns: tuple[str, ...]
    box: np.ndarray = field(repr=False)  # (3, 2) lo/hi, or (3, 3) lo/hi/tilt if triclinic
    boundary: str = ""

    @property
    def nbytes(self) -> int:
        return self.end_offset - self.data_offset


@dataclass
class Frame:
    """One parsed frame: ``data`` is a (count, ncolumns) float64 array."""

    timestep: int
    box: np.ndarray
    columns: tuple[str, ...]
    data: np.ndarray
    label: str = "ATOMS"

    def __len__(self) -> int:
        return self.data.shape[0]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def __getitem__(self, name: str) -> np.ndarray:
        """One column by its dump name (a view into ``data``)."""
        try:
            j = self.columns.index(name)
        except ValueError:
            raise KeyError(f"column {name!r} not in this frame (columns: {' '.join(self.columns)})") from None
        return self.data[:, j]

    def stack(self, *names: str) -> np.ndarray:
        """Several columns as an (n, len(names)) array, e.g. ``frame.stack('x', 'y', 'z')``."""
        return np.column_stack([self[n] for n in names]) if names else np.empty((len(self), 0))

    def to_dict(self) -> dict[str, np.ndarray]:
        return {c: self.data[:, j] for j, c in enumerate(self.columns)}


def _count_byte(buf, value: int, start: int, end: int) -> int:
    """Occurrences of one byte in buf[start:end], by numpy on views (no copy of the block)."""
    n = 0
    for a in range(start, end, _CHUNK):
        view = np.frombuffer(buf, dtype=np.uint8, count=min(end, a + _CHUNK) - a, offset=a)
        n += int(np.count_nonzero(view == value))
        del view  # an mmap cannot close while a view of it is alive
    return n


def _nth_newline_end(buf, start: int, n: int, size: int) -> int | None:
    """Offset one past the n-th newline at or after ``start``; None if the file holds fewer."""
    if n == 0:
        return start
    pos, left = start, n
    while pos < size:
        stop = min(size, pos + _CHUNK)
        view = np.frombuffer(buf, dtype=np.uint8, count=stop - pos, offset=pos)
        is_nl = view == 10
        del view
        k = int(np.count_nonzero(is_nl))
        if k >= left:
            return pos + int(np.flatnonzero(is_nl)[left - 1]) + 1
        left -= k
        pos = stop
    return None


class DumpFile:
    """Index of a LIGGGHTS text dump; frames are parsed only when asked for.

    ``allow_truncated_last=True`` drops (with a warning) an incomplete last frame,
    e.g. of a dump still being written; every other defect raises DumpFormatError.
    """

    def __init__(self, path: str | os.PathLike, *, allow_truncated_last: bool = False):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"dump file {self.path} does not exist")
        self.frames: list[FrameInfo] = self._index(allow_truncated_last)

    # ------------------------------------------------------------------ index
    def _fail(self, msg: str, index: int | None = None, timestep: int | None = None) -> DumpFormatError:
        where = f"{self.path}"
        if index is not None:
            where += f", frame {index}"
            if timestep is not None:
                where += f" (timestep {timestep})"
        return DumpFormatError(f"{where}: {msg}")

    def _index(self, allow_truncated_last: bool) -> list[FrameInfo]:
        size = self.path.stat().st_size
        if size == 0:
            raise self._fail("empty file, no frames")
        frames: list[FrameInfo] = []
        with open(self.path, "rb") as fh, mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            if not mm[: len(_FRAME_TAG)] == _FRAME_TAG:
                head = mm[:80].split(b"\n", 1)[0].decode(errors="replace")
                raise self._fail(f"not a LIGGGHTS text dump: first line is {head!r}, expected 'ITEM: TIMESTEP'")
            pos = 0
            while pos < size:
                try:
                    info = self._read_header(mm, pos, size, len(frames))
                    end = self._block_end(mm, info, size)
                    # frames usually share one column list: keep one copy, the index stays small
                    cols = frames[-1].columns if frames and frames[-1].columns == info.columns else info.columns
                    info = replace(info, end_offset=end, columns=cols)
                except DumpFormatError as err:
                    if allow_truncated_last and frames and _is_last_frame(mm, pos, size):
                        warnings.warn(f"dropping incomplete last frame: {err}", stacklevel=3)
                        break
                    raise
                frames.append(info)
                pos = end
        return frames

    def _read_header(self, mm, pos: int, size: int, index: int) -> FrameInfo:
        timestep = None
        count = None
        box = None
        boundary = ""

        def line() -> str:
            nonlocal pos
            nl = mm.find(b"\n", pos)
            if nl < 0:
                raise self._fail("truncated header (file ends inside the frame header)", index, timestep)
            text = mm[pos:nl].decode("ascii", errors="replace").strip()
            pos = nl + 1
            return text

        offset = pos
        label_of_count = None
        while True:
            item = line()
            if not item.startswith("ITEM:"):
                raise self._fail(f"malformed header: expected an 'ITEM:' line, found {item[:60]!r}", index, timestep)
            key = item[5:].strip()
            if key == "TIMESTEP":
                try:
                    timestep = int(line())
                except ValueError as e:
                    raise self._fail(f"malformed header: bad timestep ({e})", index) from None
            elif key == "LABEL":
                line()
            elif key.startswith("NUMBER OF "):
                label_of_count = key[len("NUMBER OF "):].strip()
                txt = line()
                try:
                    count = int(txt)
                except ValueError:
                    raise self._fail(f"malformed header: bad row count {txt!r} after 'ITEM: {key}'",
                                     index, timestep) from None
                if count < 0:
                    raise self._fail(f"malformed header: negative row count {count}", index, timestep)
            elif key.startswith("BOX BOUNDS"):
                boundary = key[len("BOX BOUNDS"):].strip()
                triclinic = boundary.startswith("xy xz yz")
                rows = []
                for _ in range(3):
                    txt = line()
                    try:
                        vals = [float(v) for v in txt.split()]
                    except ValueError:
                        vals = []
                    if len(vals) != (3 if triclinic else 2):
                        raise self._fail(f"malformed header: bad box bounds line {txt!r}", index, timestep)
                    rows.append(vals)
                box = np.array(rows)
            elif label_of_count is not None and key.split(None, 1)[0] == label_of_count.split(None, 1)[0]:
                parts = key.split()
                ntag = len(label_of_count.split())
                columns = tuple(parts[ntag:])
                if not columns:
                    raise self._fail(f"malformed header: no column names after 'ITEM: {label_of_count}'",
                                     index, timestep)
                if len(set(columns)) != len(columns):
                    raise self._fail(f"malformed header: repeated column names in {' '.join(columns)}",
                                     index, timestep)
                break
            else:
                raise self._fail(f"malformed header: unexpected line {item[:60]!r}", index, timestep)
        if timestep is None or count is None:
            raise self._fail("malformed header: TIMESTEP or NUMBER OF ... missing", index, timestep)
        if box is None:
            box = np.full((3, 2), np.nan)
        return FrameInfo(index=index, offset=offset, data_offset=pos, end_offset=pos, timestep=timestep,
                         count=count, label=label_of_count, columns=columns, box=box, boundary=boundary)

    def _block_end(self, mm, info: FrameInfo, size: int) -> int:
        """End of the data block: after exactly `count` rows, where the next frame (or the file end) must be.

        LIGGGHTS ends every row with a newline, so the block ends after the
        count-th newline; a file cut inside its last row (even inside its last
        number) is caught here rather than parsed into a wrong value.
        """
        end = _nth_newline_end(mm, info.data_offset, info.count, size)
        if end is not None and (end == size or mm[end:end + len(_FRAME_TAG)] == _FRAME_TAG):
            return end
        # diagnose: how many lines does the block really hold?
        nxt = mm.find(b"\n" + _FRAME_TAG, info.data_offset - 1)
        stop = size if nxt < 0 else nxt + 1
        lines = _count_byte(mm, 10, info.data_offset, stop)
        what = "truncated" if (nxt < 0 and lines < info.count) else "malformed"
        raise self._fail(f"{what} frame: header announces {info.count} rows of {len(info.columns)} columns, "
                         f"the block holds {lines} lines", info.index, info.timestep)

    # ------------------------------------------------------------------ access
    def __repr__(self) -> str:
        return f"DumpFile({str(self.path)!r}, {len(self.frames)} frames)"

    def __len__(self) -> int:
        return len(self.frames)

    @property
    def timesteps(self) -> np.ndarray:
        return np.array([f.timestep for f in self.frames], dtype=np.int64)

    def read_frame(self, i: int) -> Frame:
        info = self.frames[i]
        return Frame(timestep=info.timestep, box=info.box.copy(), columns=info.columns,
                     data=self._parse(info), label=info.label)

    def iter_frames(self) -> Iterator[Frame]:
        """Stream the frames in file order; only one frame's data is alive at a time."""
        for i in range(len(self.frames)):
            yield self.read_frame(i)

    def last_frame(self) -> Frame:
        return self.read_frame(-1)

    def _parse(self, info: FrameInfo) -> np.ndarray:
        ncol = len(info.columns)
        if info.count == 0:
            return np.empty((0, ncol))
        with open(self.path, "rb") as fh:
            data = _parse_fast(fh, info)
            if data is None:
                fh.seek(info.data_offset)
                data = self._parse_general(fh.read(info.nbytes), info)
        return data

    def _parse_general(self, block: bytes, info: FrameInfo) -> np.ndarray:
        """Any whitespace layout; on a bad block, say which row is wrong."""
        ncol = len(info.columns)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                flat = np.fromstring(block, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            flat = None
        if flat is not None and flat.size == info.count * ncol:
            return flat.reshape(info.count, ncol)
        for k, row in enumerate(block.split(b"\n")[: info.count]):
            toks = row.split()
            bad = len(toks) != ncol
            if not bad:
                try:
                    [float(t) for t in toks]
                except ValueError:
                    bad = True
            if bad:
                raise self._fail(f"malformed row {k + 1} of the block: {row[:80].decode(errors='replace')!r} "
                                 f"(expected {ncol} numbers: {' '.join(info.columns)})", info.index, info.timestep)
        raise self._fail("malformed block (could not parse)", info.index, info.timestep)


def _parse_fast(fh, info: FrameInfo) -> np.ndarray | None:
    """LIGGGHTS' own layout (single spaces, optional trailing space), parsed by pandas'
    C reader straight from the file; None if the block is not in that layout.

    The block holds exactly `count` rows (checked by the index), so reading `count`
    rows from its start never runs into the next frame. The number of spaces must
    be count * ncol (trailing space) or count * (ncol - 1): that, with every column
    numeric, rules out rows with missing or extra fields.
    """
    nrow, ncol = info.count, len(info.columns)
    with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
        spaces = _count_byte(mm, 32, info.data_offset, info.end_offset)
    if spaces not in (nrow * ncol, nrow * (ncol - 1)):
        return None
    fh.seek(info.data_offset)
    try:
        df = pd.read_csv(fh, sep=" ", header=None, usecols=range(ncol), nrows=nrow,
                         na_filter=False, engine="c")
    except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
        return None
    if df.shape != (nrow, ncol) or not all(pd.api.types.is_numeric_dtype(t) for t in df.dtypes):
        return None
    return df.to_numpy(dtype=np.float64)


def _is_last_frame(mm, pos: int, size: int) -> bool:
    return mm.find(b"\n" + _FRAME_TAG, pos) < 0


def read_last_frame(path: str | os.PathLike) -> Frame:
    """The last frame of a dump (the usual ``*_end.dump`` files hold one)."""
    return DumpFile(path).last_frame()


def write_dump(path: str | os.PathLike, frames: Sequence[tuple[int, np.ndarray, Sequence[str]]], *,
               kind: str = "atoms", box: np.ndarray | None = None, float_fmt: str = "%g") -> None:
    """Write frames (timestep, data, columns) in LIGGGHTS' text layout (tests and benchmarks).

    ``kind`` is ``atoms`` (dump custom) or ``entries`` (dump local). Integer-valued
    columns named id/type are written as integers, like LIGGGHTS does; the others
    with ``float_fmt`` (LIGGGHTS: ``%g``; ``%.17g`` round-trips exactly).
    """
    label = {"atoms": "ATOMS", "entries": "ENTRIES"}[kind]
    box = np.array([[-1.0, 1.0], [-1.0, 1.0], [0.0, 1.0]]) if box is None else np.asarray(box)
    path = Path(path)
    part = path.with_name(path.name + ".part")
    with open(part, "w") as fh:
        for ts, data, cols in frames:
            data = np.atleast_2d(np.asarray(data, dtype=float)) if len(data) else np.empty((0, len(cols)))
            fh.write(f"ITEM: TIMESTEP\n{ts}\nITEM: NUMBER OF {label}\n{len(data)}\n")
            fh.write("ITEM: BOX BOUNDS ff ff ff\n")
            for lo, hi in box[:, :2]:
                fh.write(f"{lo:g} {hi:g}\n")
            fh.write(f"ITEM: {label} {' '.join(cols)}\n")
            if len(data):
                fmt = " ".join("%d" if c in ("id", "type") else float_fmt for c in cols) + " "
                np.savetxt(fh, data, fmt=fmt)
    os.replace(part, path)

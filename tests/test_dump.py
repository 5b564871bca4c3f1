"""The LIGGGHTS text-dump reader (burrow/dump.py) and the forces.csv validator (burrow/forces.py).

Synthetic dumps in LIGGGHTS' own layout (dump_custom.cpp:header_item, dump_local.cpp:
write_header): the reader must return exactly the numbers written (written with
%.17g, so the comparison is exact), follow a changing row count, and fail loudly,
naming the file, the frame and the timestep, on a truncated or malformed file.
All tests are small (well under a second each).
"""
from __future__ import annotations

import gc
from pathlib import Path
import tracemalloc
import weakref

import numpy as np
import pandas as pd
import pytest

from burrow.dump import DumpFile, DumpFormatError, read_last_frame, write_dump
from burrow.forces import REQUIRED, ForcesFileError, read_forces

COLS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz", "radius",
        "c_disp[1]", "c_disp[2]", "c_disp[3]"]


def atoms(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, len(COLS)))
    d[:, 0] = rng.permutation(np.arange(1, n + 1))
    d[:, 1] = rng.integers(1, 3, n)
    d[:, 11] = rng.uniform(2e-3, 3e-3, n)
    return d


@pytest.fixture
def changing(tmp_path):
    """Four frames with 7, 12, 0 and 3 atoms (the count changes; an empty frame)."""
    frames = [(ts, atoms(n, ts), COLS) for ts, n in ((0, 7), (500, 12), (1000, 0), (1500, 3))]
    path = tmp_path / "changing.dump"
    write_dump(path, frames, float_fmt="%.17g")
    return path, frames


def test_multi_frame_changing_count(changing):
    path, frames = changing
    dump = DumpFile(path)
    assert len(dump) == 4
    assert list(dump.timesteps) == [0, 500, 1000, 1500]
    assert [f.count for f in dump.frames] == [7, 12, 0, 3]
    for got, (ts, data, cols) in zip(dump.iter_frames(), frames):
        assert got.timestep == ts
        assert got.columns == tuple(cols)
        assert got.data.shape == (len(data), len(cols))
        np.testing.assert_array_equal(got.data, data)  # exact: written with %.17g
    last = dump.last_frame()
    np.testing.assert_array_equal(last["c_disp[3]"], frames[-1][1][:, 14])
    np.testing.assert_array_equal(last.stack("x", "y", "z"), frames[-1][1][:, 2:5])
    np.testing.assert_array_equal(read_last_frame(path)["id"], frames[-1][1][:, 0])
    np.testing.assert_array_equal(dump.read_frame(1).box, [[-1, 1], [-1, 1], [0, 1]])
    with pytest.raises(KeyError, match="not in this frame"):
        last["nope"]


def test_liggghts_default_g_format_and_no_trailing_space(tmp_path):
    """%g numbers (LIGGGHTS' default) and a dump_modify format without the trailing space."""
    d = np.round(atoms(20, 3), 4)
    p1 = tmp_path / "g.dump"
    write_dump(p1, [(10, d, COLS)])
    np.testing.assert_allclose(DumpFile(p1).last_frame().data, d, rtol=1e-6)  # %g keeps 6 digits
    p2 = tmp_path / "notrail.dump"
    text = p1.read_text().replace(" \n", "\n")
    p2.write_text(text)
    np.testing.assert_allclose(DumpFile(p2).last_frame().data, d, rtol=1e-6)


def test_padded_columns_use_the_general_parser(tmp_path):
    """A fixed-width dump_modify format (several spaces) still parses, by the slower path."""
    d = atoms(9, 4)
    p = tmp_path / "padded.dump"
    write_dump(p, [(0, d, COLS)], float_fmt="%24.17g")
    np.testing.assert_array_equal(DumpFile(p).last_frame().data, d)


def test_nan_and_inf_are_read_as_such(tmp_path):
    """LIGGGHTS prints a blown-up value as nan, -nan or inf: the reader returns it (callers decide)."""
    p = tmp_path / "nan.dump"
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y\n1 nan 0.5 \n2 -nan inf \n")
    d = DumpFile(p).last_frame().data
    assert d[0, 0] == 1 and np.isnan(d[0, 1]) and d[0, 2] == 0.5 and np.isnan(d[1, 1]) and d[1, 2] == np.inf


def test_dump_local_entries_label_and_triclinic(tmp_path):
    cols = [f"c_pc[{k}]" for k in range(1, 13)]
    rng = np.random.default_rng(5)
    e1, e2 = rng.normal(size=(4, 12)), rng.normal(size=(6, 12))
    p = tmp_path / "contacts.dump"
    write_dump(p, [(100, e1, cols), (200, e2, cols)], kind="entries", float_fmt="%.17g")
    dump = DumpFile(p)
    assert [f.label for f in dump.frames] == ["ENTRIES", "ENTRIES"]
    np.testing.assert_array_equal(dump.read_frame(1).data, e2)
    np.testing.assert_array_equal(dump.read_frame(1)["c_pc[12]"], e2[:, 11])
    # ITEM: LABEL and a triclinic box (dump_custom.cpp:header_item(_triclinic))
    q = tmp_path / "tri.dump"
    q.write_text("ITEM: TIMESTEP\n7\nITEM: LABEL\nmylabel\nITEM: NUMBER OF ATOMS\n2\n"
                 "ITEM: BOX BOUNDS xy xz yz pp pp ff\n0 1 0.1\n0 2 0\n0 3 0\n"
                 "ITEM: ATOMS id x\n1 0.5 \n2 0.25 \n")
    f = DumpFile(q).last_frame()
    assert f.timestep == 7 and f.box.shape == (3, 3)
    np.testing.assert_array_equal(f["x"], [0.5, 0.25])


def test_truncated_block_names_file_and_frame(changing, tmp_path):
    path, _ = changing
    raw = path.read_bytes()
    cut = tmp_path / "cut.dump"
    cut.write_bytes(raw[: len(raw) - 40])  # inside the last frame's data
    with pytest.raises(DumpFormatError, match=r"cut\.dump, frame 3 \(timestep 1500\): truncated frame: "
                                              r"header announces 3 rows"):
        DumpFile(cut)
    # a caller following a running simulation may drop the incomplete last frame, with a warning
    with pytest.warns(UserWarning, match="dropping incomplete last frame"):
        assert len(DumpFile(cut, allow_truncated_last=True)) == 3


def test_truncated_header(changing, tmp_path):
    path, _ = changing
    raw = path.read_bytes()
    start = raw.rindex(b"ITEM: TIMESTEP")
    cut = tmp_path / "cuthead.dump"
    cut.write_bytes(raw[: start + len(b"ITEM: TIMESTEP\n1500\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX")])
    with pytest.raises(DumpFormatError, match=r"cuthead\.dump, frame 3 \(timestep 1500\): truncated header"):
        DumpFile(cut)


def test_missing_rows_in_a_middle_frame(changing, tmp_path):
    path, _ = changing
    lines = path.read_text().splitlines(keepends=True)
    k = lines.index("ITEM: ATOMS " + " ".join(COLS) + "\n", 20)  # frame 1's column line
    bad = tmp_path / "gap.dump"
    bad.write_text("".join(lines[: k + 1] + lines[k + 3:]))  # two rows of frame 1 removed
    with pytest.raises(DumpFormatError, match=r"gap\.dump, frame 1 \(timestep 500\): malformed frame: "
                                              r"header announces 12 rows .* holds 10 lines"):
        DumpFile(bad)


@pytest.mark.parametrize("old,new,msg", [
    ("ITEM: NUMBER OF ATOMS\n12\n", "ITEM: NUMBER OF ATOMS\ntwelve\n", r"bad row count 'twelve'"),
    ("ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 1\nITEM: ATOMS id",
     "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1\n0 1\nITEM: ATOMS id", r"bad box bounds line '-1'"),
    ("ITEM: ATOMS id type", "ITEM: ATOM id type", r"unexpected line 'ITEM: ATOM id type"),
    ("ITEM: ATOMS id type x", "ITEM: ATOMS id id x", r"repeated column names"),
])
def test_malformed_header(changing, tmp_path, old, new, msg):
    path, _ = changing
    text = path.read_text()
    k = text.index("ITEM: TIMESTEP\n500\n")
    bad = tmp_path / "badhead.dump"
    bad.write_text(text[:k] + text[k:].replace(old, new, 1))
    with pytest.raises(DumpFormatError, match=r"badhead\.dump, frame 1 \(timestep 500\): malformed header: " + msg):
        DumpFile(bad)


def test_malformed_row_is_reported_when_parsed(changing, tmp_path):
    path, _ = changing
    lines = path.read_text().splitlines(keepends=True)
    k = lines.index("ITEM: ATOMS " + " ".join(COLS) + "\n")
    lines[k + 3] = lines[k + 3].replace(" ", " oops ", 1).replace(" oops", "", 0)
    bad = tmp_path / "badrow.dump"
    bad.write_text("".join(lines))
    dump = DumpFile(bad)  # the row count is right, so the index is fine ...
    with pytest.raises(DumpFormatError, match=r"badrow\.dump, frame 0 \(timestep 0\): malformed row 3"):
        dump.read_frame(0)  # ... and the block fails when parsed, naming the row
    (tmp_path / "empty.dump").write_text("")
    with pytest.raises(DumpFormatError, match="empty file"):
        DumpFile(tmp_path / "empty.dump")
    (tmp_path / "other.dump").write_text("id x y z\n1 2 3 4\n")
    with pytest.raises(DumpFormatError, match="not a LIGGGHTS text dump"):
        DumpFile(tmp_path / "other.dump")


def test_streaming_holds_one_frame_at_a_time(tmp_path):
    """Iterating keeps only offsets: earlier frames are freed, peak memory does not grow with frames."""
    n, nframes = 400, 120
    path = tmp_path / "many.dump"
    write_dump(path, [(k, atoms(n, 0), COLS) for k in range(nframes)])
    dump = DumpFile(path)
    assert len(dump) == nframes
    # the index holds no frame data
    assert all(not hasattr(f, "data") for f in dump.frames)

    def peak(frames: int) -> int:
        gc.collect()
        tracemalloc.start()
        refs = []
        for k, fr in zip(range(frames), dump.iter_frames()):
            refs.append(weakref.ref(fr.data))
            del fr
        cur, pk = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        gc.collect()
        # no earlier frame's array is still alive once the loop moved on
        assert sum(r() is not None for r in refs[:-1]) == 0
        return pk

    frame_bytes = n * len(COLS) * 8
    p_few, p_all = peak(10), peak(nframes)
    # reading 12x more frames must not need more memory (a few frames' worth of slack for parser buffers)
    assert p_all < p_few + 2 * frame_bytes, (p_few, p_all, frame_bytes)


# --------------------------------------------------------------------------- forces.csv
def forces_frame(n: int = 5) -> pd.DataFrame:
    t = np.linspace(0, 1, n)
    df = pd.DataFrame({c: t * (k + 1) for k, c in enumerate(REQUIRED)})
    df["tip_depth_m"] = t
    return df


def test_forces_reader_accepts_and_rejects(tmp_path):
    good = tmp_path / "forces.csv"
    forces_frame().to_csv(good, index=False)
    df = read_forces(good, "penetration")
    assert len(df) == 5 and df["time_s"].iloc[-1] == 1.0

    missing = tmp_path / "missing.csv"
    forces_frame().drop(columns=["shell_force_N", "tip_depth_m"]).to_csv(missing, index=False)
    with pytest.raises(ForcesFileError, match=r"missing\.csv: missing column\(s\) shell_force_N, tip_depth_m"):
        read_forces(missing, "penetration")
    # the penetration-only column is not required of the other stages
    no_depth = tmp_path / "opening.csv"
    forces_frame().drop(columns=["tip_depth_m"]).to_csv(no_depth, index=False)
    assert len(read_forces(no_depth, "opening")) == 5

    empty = tmp_path / "empty.csv"
    empty.write_text(",".join(REQUIRED) + "\n")
    with pytest.raises(ForcesFileError, match="no rows"):
        read_forces(empty)

    nan = tmp_path / "nan.csv"
    bad = forces_frame()
    bad.loc[3, "expansion_force_N"] = np.nan
    bad.to_csv(nan, index=False)
    with pytest.raises(ForcesFileError, match=r"column expansion_force_N has 1 non-finite .* data row 4"):
        read_forces(nan)

    back = tmp_path / "back.csv"
    bad = forces_frame()
    bad.loc[2, "time_s"] = 0.0
    bad.to_csv(back, index=False)
    with pytest.raises(ForcesFileError, match="time_s runs backwards"):
        read_forces(back)
    with pytest.raises(ForcesFileError, match="does not exist"):
        read_forces(tmp_path / "nowhere.csv")


# --------------------------------------------------------------------------- real LIGGGHTS output
ENGINE = Path(__file__).resolve().parent.parent / "results" / "engine" / "liggghts"

PACK_DECK = """\
atom_style      granular
atom_modify     map array sort 0 0
boundary        f f f
newton          off
communicate     single vel yes
units           si
region          box block -0.02 0.02 -0.02 0.02 -0.02 0.02 units box
create_box      1 box
neighbor        0.001 bin
neigh_modify    delay 0
fix m1 all property/global effectiveModulus peratomtypepair 1 2e8
fix m2 all property/global stiffnessRatio peratomtypepair 1 5
fix m3 all property/global coefficientFriction peratomtypepair 1 0.5
fix m4 all property/global coefficientRollingFriction peratomtypepair 1 0.7
pair_style      gran model pfc/linear tangential history rolling_friction rrlinear
pair_coeff      * *
timestep        1e-7
lattice         sc 0.004
region          inner block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_atoms    1 region inner
displace_atoms  all random 0.0002 0.0002 0.0002 15485863 units box
set             group all diameter 0.00415 density 2650
compute disp all displace/atom
compute pc all pair/gran/local pos id force
dump pend all custom 1 particles_end.dump id type x y z vx vy vz fx fy fz radius c_disp[1] c_disp[2] c_disp[3]
dump cend all local 1 contacts_end.dump c_pc[1] c_pc[2] c_pc[3] c_pc[4] c_pc[5] c_pc[6] &
    c_pc[7] c_pc[8] c_pc[9] c_pc[10] c_pc[11] c_pc[12]
run 0
"""


@pytest.mark.engine
@pytest.mark.skipif(not ENGINE.exists(), reason="engine not built (snakemake --cores 2 engine)")
@pytest.mark.parametrize("ranks", [1, 2])
def test_real_dumps_balance_forces(tmp_path, ranks):
    """The study decks' two end dumps, written by LIGGGHTS itself (125 overlapping grains, run 0).

    Without gravity or walls, each particle's force (dump custom fx fy fz) is the sum
    of its pair contacts (dump local of pair/gran/local pos id force: force on id1
    from id2, so +F on id1 and -F on id2). This checks the reader on LIGGGHTS' own
    layout, the contact column order the post-processing assumes, and a two-rank
    dump. Tolerance: both files print 6 significant digits (%g), so 1e-5 of the
    largest force. Under a second per run.
    """
    import os
    import subprocess

    from postprocess.section import pair_contacts

    (tmp_path / "in.pack").write_text(PACK_DECK)
    cmd = [str(ENGINE), "-in", "in.pack", "-log", "log.pack"]
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + (
            ["--allow-run-as-root"] if os.geteuid() == 0 else []) + cmd
    p = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "ERROR" not in p.stdout, p.stdout[-2000:] + p.stderr[-2000:]
    atoms = DumpFile(tmp_path / "particles_end.dump").last_frame()
    pairs = pair_contacts(DumpFile(tmp_path / "contacts_end.dump").last_frame())
    assert len(atoms) == 125 and sorted(atoms["id"]) == list(range(1, 126))
    assert len(pairs["fx"]) > 100  # about two contacts a grain with these overlaps
    assert len(set(zip(pairs["id1"], pairs["id2"]))) == len(pairs["fx"])  # each pair once, on any rank count
    total = np.zeros((126, 3))
    f = np.column_stack([pairs["fx"], pairs["fy"], pairs["fz"]])
    np.add.at(total, pairs["id1"].astype(int), f)
    np.add.at(total, pairs["id2"].astype(int), -f)
    ref = atoms.stack("fx", "fy", "fz")
    np.testing.assert_allclose(total[atoms["id"].astype(int)], ref, rtol=0, atol=1e-5 * np.abs(ref).max())
    # the reader and numpy.loadtxt agree on LIGGGHTS' own file
    np.testing.assert_array_equal(atoms.data, np.loadtxt(tmp_path / "particles_end.dump", skiprows=9))

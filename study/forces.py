"""Force output of the study runs: the raw `fix ave/time` files and the
wall-contact dumps a deck writes, merged over attempts (resume) and turned into
forces.csv.

Sign conventions (SPEC §6, the paper's):
- vertical components are positive UPWARD; the forces are those of the soil ON
  the penetrator (`fix mesh/surface/stress` reports the force on the mesh), so
  soil resisting penetration gives a positive foot force and shell force, and an
  anchor resisting uplift a negative shell force;
- foot_force_N = net vertical force on the foot (cone), summed over its contacts;
  tip_resistance_kPa = q_c = foot_force_N / (pi (w3/2)^2) / 1000;
- shell_force_N = F_s = sum of the vertical components of all contact forces on
  the shell;
- expansion_force_N = F_exp = sum over the shell's contacts of the normal contact
  force (the part of the contact force along the contact normal, as the contact
  model computes it), signed + when it pushes the shell inward (the particle is
  on the outer side of the face, i.e. the soil pushes back on the opening shell)
  and - for a particle inside the shell. The side is read from the outward
  normal of the contact's triangle (original STL; uniform radial growth and
  translation keep each face's orientation).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from burrow import forces as forces_format

# columns of forces_raw.<part>.txt after the step (see the decks)
RAW_COLUMNS = ["time", "shell_fx", "shell_fy", "shell_fz", "foot_fx", "foot_fy", "foot_fz",
               "shell_ref_z", "foot_ref_z"]
# columns of the wall-contact dumps (compute wall/gran/local pos id force force_normal)
WALL_COLUMNS = ["cx", "cy", "cz", "px", "py", "pz", "mesh", "tri", "atom",
                "fx", "fy", "fz", "fnx", "fny", "fnz"]
SHELL, FOOT = 0, 1   # mesh index in the wall/gran `meshes` list

# the forces.csv columns are defined once, with their reader (burrow/forces.py)
CSV_COLUMNS = list(forces_format.REQUIRED)
# bookkeeping columns after them: the step and the number of shell contacts
BOOKKEEPING = ["step", "shell_contacts"]
# a cut domain's raw sums on the part-penetrator (after BOOKKEEPING; forces_table)
RAW_SUM_COLUMNS = ["foot_force_part_N", "shell_force_part_N", "expansion_force_part_N"]


def read_raw(path: str | Path) -> np.ndarray:
    """Rows of one ave/time file: step + RAW_COLUMNS (empty array if no rows)."""
    text = Path(path).read_text()
    lines = text.splitlines()
    if lines and not text.endswith("\n"):
        lines = lines[:-1]  # a killed attempt's partial last row (the resume redoes that step)
    rows = [line.split() for line in lines if line.strip() and not line.startswith("#")]
    if not rows:
        return np.zeros((0, 1 + len(RAW_COLUMNS)))
    a = np.asarray(rows, dtype=float)
    if a.shape[1] != 1 + len(RAW_COLUMNS):
        raise ValueError(f"{path}: {a.shape[1]} columns, expected {1 + len(RAW_COLUMNS)}")
    return a


def read_local_dump(path: str | Path) -> dict[int, np.ndarray]:
    """Snapshots of a LIGGGHTS `dump local` file: {timestep: array (n, columns)}."""
    out: dict[int, np.ndarray] = {}
    lines = Path(path).read_text().splitlines()
    i, n = 0, len(lines)
    while i < n:
        if lines[i].startswith("ITEM: TIMESTEP"):
            step = int(lines[i + 1])
            count = int(lines[i + 3])
            # ITEM: TIMESTEP, step, ITEM: NUMBER, n, ITEM: BOX, 3 bounds, ITEM: ENTRIES
            start = i + 9
            block = lines[start:start + count]
            if len(block) < count or (block and len(block[-1].split()) != len(block[0].split())):
                break  # a killed attempt's last, partial snapshot (the resume redoes it)
            if count:
                data = np.array([ln.split() for ln in block], dtype=float)
            else:
                ncol = len(lines[i + 8].split()) - 2
                data = np.zeros((0, ncol))
            out[step] = data
            i = start + count
        else:
            i += 1
    return out


def merge_parts(parts: list[tuple[int, np.ndarray]]) -> np.ndarray:
    """Merge the raw rows of consecutive attempts; parts = [(start_step, rows)].

    An attempt that resumed at step s replaces everything the earlier attempts
    wrote after s (those steps were redone); its own row at s (the restart's
    set-up) is dropped in favour of the row the earlier attempt wrote there.
    """
    merged = np.zeros((0, parts[0][1].shape[1])) if parts else np.zeros((0, 1 + len(RAW_COLUMNS)))
    for k, (start, rows) in enumerate(parts):
        if k > 0:
            merged = merged[merged[:, 0] <= start]
            rows = rows[rows[:, 0] > start] if merged.size else rows
        merged = np.vstack([merged, rows]) if rows.size else merged
    return merged


def merge_dumps(parts: list[tuple[int, dict[int, np.ndarray]]]) -> dict[int, np.ndarray]:
    merged: dict[int, np.ndarray] = {}
    for k, (start, snaps) in enumerate(parts):
        if k > 0:
            merged = {s: v for s, v in merged.items() if s <= start}
        for s, v in snaps.items():
            if k > 0 and s <= start and s in merged:
                continue
            merged[s] = v
    return merged


def expansion_force(contacts: np.ndarray, shell_normals: np.ndarray) -> float:
    """F_exp of one snapshot of wall contacts (see the module docstring)."""
    if contacts.size == 0:
        return 0.0
    c = contacts[contacts[:, 6] == SHELL]
    if c.size == 0:
        return 0.0
    fn = c[:, 12:15]
    mag = np.linalg.norm(fn, axis=1)
    tri = c[:, 7].astype(int)
    if tri.max() >= len(shell_normals) or tri.min() < 0:
        raise ValueError(f"wall contact on shell triangle {tri.max()}, the shell has {len(shell_normals)}")
    side = np.sign(np.einsum("ij,ij->i", fn, shell_normals[tri]))
    return float(np.sum(mag * side))


def vertical_on_mesh(contacts: np.ndarray, mesh: int) -> float:
    """Sum of the vertical contact forces ON a mesh (shell or foot) from one dump
    snapshot: minus the sum of the forces on the particles, z up."""
    if contacts.size == 0:
        return 0.0
    c = contacts[contacts[:, 6] == mesh]
    return float(-np.sum(c[:, 11])) if c.size else 0.0


def tangential_sum(contacts: np.ndarray, mesh: int) -> float:
    """Sum over a mesh's contacts of |tangential force| (force minus its normal part)
    in one dump snapshot: what bounds the dump's spin-rotation offset (forces_table)."""
    if contacts.size == 0:
        return 0.0
    c = contacts[contacts[:, 6] == mesh]
    return float(np.sum(np.linalg.norm(c[:, 9:12] - c[:, 12:15], axis=1))) if c.size else 0.0


@dataclass
class Kinematics:
    """What the stage prescribes, to turn time into displacement and opening."""
    stage: str
    w3_m: float                  # bottom diameter of the shell (the cone's base)
    speed_m_s: float = 0.0       # along the stage's motion (down in penetration, up in uplift)
    opening_rate_m_s: float = 0.0   # radius growth rate during this stage
    opened_dr_m: float = 0.0     # radius increment already made before this stage
    tip_depth0_m: float | None = None   # penetration: tip depth below the surface at time 0
    symmetry_factor: int = 1     # a cut domain's (burrow/symmetry.py): the part's sums x this = the whole's


def forces_table(raw: np.ndarray, walls: dict[int, np.ndarray], shell_normals: np.ndarray,
                 kin: Kinematics) -> tuple[list[str], np.ndarray]:
    """The forces.csv columns and rows.

    In a cut domain (``kin.symmetry_factor`` k > 1) the foot, shell and expansion
    forces (and q_c) are the part-penetrator's sums x k, in the same columns; the
    raw sums follow the bookkeeping columns (RAW_SUM_COLUMNS). Lateral forces and
    moments cancel by the mirror symmetry and are not in forces.csv."""
    area = math.pi * (0.5 * kin.w3_m) ** 2
    steps = raw[:, 0].astype(int)
    t = raw[:, 1]
    disp = kin.speed_m_s * t
    dr = kin.opened_dr_m + kin.opening_rate_m_s * t
    dinc = 2.0 * dr / kin.w3_m
    # vertical forces from the same contact dump as F_exp (full precision, and
    # right at a run's set-up step, where fix mesh/surface/stress reports 0);
    # away from set-up steps they equal the ave/time columns to within the
    # file's 6 digits plus sum|Ft| x |dphi|: compute wall/gran/local re-evaluates
    # each contact at output time from its stored shear, which rrlinear
    # (spinRotation on) has already turned by this step's dphi = 1/2 omega.n dt
    # (the state the next step starts from), while the fix sums the force that
    # acted; F_exp (normal parts) is not affected (tests check both)
    foot = np.array([vertical_on_mesh(walls[s], FOOT) if s in walls else np.nan for s in steps])
    shell = np.array([vertical_on_mesh(walls[s], SHELL) if s in walls else np.nan for s in steps])
    fexp = np.array([expansion_force(walls[s], shell_normals) if s in walls else np.nan for s in steps])
    k = int(kin.symmetry_factor)
    raw_sums = [foot, shell, fexp]
    foot, shell, fexp = k * foot, k * shell, k * fexp
    qc = foot / area / 1000.0
    ncont = np.array([int(np.sum(walls[s][:, 6] == SHELL)) if s in walls and walls[s].size else 0 for s in steps])
    by_name = {"time_s": t, "displacement_m": disp, "diameter_increment": dinc, "foot_force_N": foot,
               "tip_resistance_kPa": qc, "shell_force_N": shell, "expansion_force_N": fexp}
    if kin.stage == "penetration":
        by_name["tip_depth_m"] = (kin.tip_depth0_m or 0.0) + disp
    cols = list(forces_format.required_columns(kin.stage if kin.stage in forces_format.STAGES else None))
    data = [by_name[c] for c in cols]
    cols += BOOKKEEPING
    data += [steps.astype(float), ncont.astype(float)]
    if k > 1:
        cols += RAW_SUM_COLUMNS
        data += raw_sums
    return cols, np.column_stack(data)


def format_csv(cols: list[str], rows: np.ndarray) -> str:
    out = [",".join(cols)]
    for r in rows:
        vals = []
        for c, v in zip(cols, r):
            vals.append(str(int(v)) if c in BOOKKEEPING else f"{v:.10g}")
        out.append(",".join(vals))
    return "\n".join(out) + "\n"


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """forces.csv as {column: array}."""
    lines = Path(path).read_text().strip().splitlines()
    cols = lines[0].split(",")
    data = np.array([ln.split(",") for ln in lines[1:]], dtype=float).reshape(-1, len(cols))
    return {c: data[:, i] for i, c in enumerate(cols)}

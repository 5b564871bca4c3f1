"""The burrowing cycle's forces: the rows of forces.csv from a phase's engine output (the force on each body
and the stem, the radial push of each dilating surface, the actuators' power), the slip of the grains along
a held anchor, and forces.csv written and read back. ``p`` is a phase of :func:`cycle.driver.phases`.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from burrow import liggghts
from study import forces as F

STEM = 2                      # mesh index of the foot's stem in the deck's wall/gran list
CSV_COLUMNS = ["time_s", "step", "cycle", "phase", "shell_z_m", "foot_z_m", "shell_dr_m", "foot_dr_m",
               "shell_vz_m_s", "foot_vz_m_s", "shell_vr_m_s", "foot_vr_m_s",
               "shell_force_N", "foot_force_N", "stem_force_N",
               "shell_radial_force_N", "foot_radial_force_N", "shell_power_W", "foot_power_W",
               "shell_contacts", "foot_contacts"]


# the sums over a body's contacts that a cut domain multiplies by its factor
_SUMS = ("shell_fz", "foot_fz", "stem_fz", "shell_fr", "foot_fr", "stem_fr")


def _body_sums(c: np.ndarray) -> dict:
    """Forces of one contact snapshot: vertical force ON each mesh (z up) and the
    radial push of each dilating surface on the soil (sum of the particle forces
    along the outward radial direction at the contact point)."""
    out = {}
    for name, mesh in (("shell", F.SHELL), ("foot", F.FOOT), ("stem", STEM)):
        m = c[c[:, 6] == mesh] if c.size else np.zeros((0, 15))
        out[f"{name}_fz"] = float(-m[:, 11].sum()) if m.size else 0.0
        if m.size:
            rxy = np.hypot(m[:, 0], m[:, 1])
            er = np.where(rxy[:, None] > 1e-12, m[:, 0:2] / np.maximum(rxy, 1e-12)[:, None], 0.0)
            out[f"{name}_fr"] = float(np.einsum("ij,ij->i", m[:, 9:11], er).sum())
        else:
            out[f"{name}_fr"] = 0.0
        out[f"{name}_n"] = int(m.shape[0])
    return out


def raw_forces(d: Path) -> np.ndarray:
    """The raw force rows of every attempt of a phase, merged (a redone step once)."""
    state = json.loads((d / "attempts.json").read_text())
    return F.merge_parts([(a["start_step"], F.read_raw(d / f"forces_raw.{a['part']}.txt"))
                          for a in state["attempts"]])


def phase_rows(d: Path, p, dt: float, dr0: tuple[float, float], z0: tuple[float, float],
               factor: int = 1) -> list[dict]:
    """The forces.csv rows of one finished phase (from its raw and contact outputs).

    ``factor`` > 1: a cut domain's (burrow/symmetry.py); the forces and powers are
    the part-penetrator's sums x factor (the raw sums in the *_part columns that
    write_forces adds).

    Positions: z0 = (shell, foot) = (tip z at the cycle's start, minus the
    engine's reference-point z of each mesh there): the engine's reference
    point (fix mesh/surface/stress, carried by the movers and the restarts)
    plus z0 is the height of each body's tip as assembled (the foot's tip; for
    the shell, where the tip is when the foot is home)."""
    state = json.loads((d / "attempts.json").read_text())
    raw = raw_forces(d)
    walls = F.merge_dumps([(a["start_step"], F.read_local_dump(d / f"wall_contacts.{a['part']}.dump"))
                           for a in state["attempts"]])
    rows = []
    for r in raw:
        s = int(r[0])
        if s < p.step_start or s > p.step_end:
            continue
        c = walls.get(s)
        if c is None:
            raise liggghts.LiggghtsError(f"{d}: no contact snapshot at step {s}")
        b = _body_sums(c)
        part = {f"{n}_part": b[n] for n in _SUMS}
        b.update({n: factor * b[n] for n in _SUMS})
        tau = (s - p.step_start) * dt
        shell_dr = dr0[0] + p.vr_shell * tau
        foot_dr = dr0[1] + p.vr_foot * tau
        foot_fz = b["foot_fz"] + b["stem_fz"]
        rows.append({
            "time_s": s * dt, "step": s, "cycle": p.cycle, "phase": p.name,
            "shell_z_m": z0[0] + r[8], "foot_z_m": z0[1] + r[9], "shell_dr_m": shell_dr, "foot_dr_m": foot_dr,
            "shell_vz_m_s": p.vz_shell, "foot_vz_m_s": p.vz_foot, "shell_vr_m_s": p.vr_shell,
            "foot_vr_m_s": p.vr_foot,
            "shell_force_N": b["shell_fz"], "foot_force_N": foot_fz, "stem_force_N": b["stem_fz"],
            "shell_radial_force_N": b["shell_fr"], "foot_radial_force_N": b["foot_fr"],
            # actuator power: it pushes against the soil's force on the body, F.v
            "shell_power_W": -b["shell_fz"] * p.vz_shell + b["shell_fr"] * p.vr_shell,
            "foot_power_W": -foot_fz * p.vz_foot + b["foot_fr"] * p.vr_foot,
            "shell_contacts": b["shell_n"], "foot_contacts": b["foot_n"] + b["stem_n"],
        } | (part if factor > 1 else {}))
    if not rows or rows[-1]["step"] != p.step_end or rows[0]["step"] != p.step_start:
        raise liggghts.LiggghtsError(f"{d}: the force output does not span steps {p.step_start}-{p.step_end}")
    return rows


def _particles_end(d: Path) -> dict[int, np.ndarray]:
    """id -> (x, y, z, dx, dy, dz since the phase began) from particles_end.dump."""
    lines = (d / "particles_end.dump").read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    a = np.array([ln.split() for ln in lines[i + 1:] if ln.strip()], dtype=float)
    return {int(row[0]): row[[2, 3, 4, 12, 13, 14]] for row in a}


def anchor_slip(d: Path, p, anchor: str) -> dict:
    """How much the grains touching the held anchor at the phase's start moved
    along it (vertically) during the phase, relative to the anchor (which does
    not move): mean and largest. Positive = the grains moved up past the anchor."""
    walls = F.read_local_dump(d / "wall_contacts.0.dump")
    first = walls.get(p.step_start, np.zeros((0, 15)))
    meshes = (F.SHELL,) if anchor == "shell" else (F.FOOT, STEM)
    ids = sorted({int(x) for x in first[np.isin(first[:, 6], meshes), 8]}) if first.size else []
    end = _particles_end(d)
    dz = np.array([end[i][5] for i in ids if i in end])
    return {"anchor": anchor, "grains": int(dz.size),
            "slip_mean_m": float(dz.mean()) if dz.size else float("nan"),
            "slip_max_m": float(np.abs(dz).max()) if dz.size else float("nan")}



def write_forces(path: Path, rows: list[dict]) -> None:
    """forces.csv of the cycle: one row a force output step of every phase (a cut
    domain's raw sums on the part-penetrator after CSV_COLUMNS)."""
    cols = CSV_COLUMNS + ([f"{n}_part" for n in _SUMS] if rows and f"{_SUMS[0]}_part" in rows[0] else [])
    lines = [",".join(cols)]
    for r in rows:
        lines.append(",".join(str(r[c]) if c in ("step", "cycle", "phase", "shell_contacts", "foot_contacts")
                              else f"{r[c]:.10g}" for c in cols))
    liggghts.atomic_write_text(path, "\n".join(lines) + "\n")


def read_forces(path: str | Path) -> dict[str, np.ndarray]:
    """cycle forces.csv as {column: array} (phase as strings)."""
    lines = Path(path).read_text().strip().splitlines()
    cols = lines[0].split(",")
    vals = [ln.split(",") for ln in lines[1:]]
    out = {}
    for i, c in enumerate(cols):
        col = [v[i] for v in vals]
        out[c] = np.array(col) if c == "phase" else np.array(col, dtype=float)
    return out

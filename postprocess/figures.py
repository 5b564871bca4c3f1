"""Figures 4-7 of the paper, from the study stages' files.

- Figure 4: (a) tip resistance q_c against tip depth, raw and its polynomial fit with
  R^2, every case; (b) shell resistive force F_s against tip depth.
- Figure 5: (a) expansion force F_exp against the diameter increment ratio (opening);
  (b) F_s against the uplift displacement (uplift).
- Figure 6: binary displacement field in the vertical section through the axis
  (up black, down grey), rows = cases, columns = end of penetration / end of opening.
- Figure 7: force chains in that section: contacts above the mean force, width
  proportional to the force, above mean + k std in black (k = ``force_chain_sigma``).

Particles are drawn as circles of their radius in data units (one
EllipseCollection per panel), chains as one LineCollection: fast at paper scale.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402

from burrow.dump import DumpFile  # noqa: E402
from burrow.forces import read_forces  # noqa: E402

from . import layout, section  # noqa: E402
from .summary import qc_fit  # noqa: E402

STAGE_TITLES = {"penetration": "end of penetration", "opening": "end of opening"}
UP_COLOUR, DOWN_COLOUR = "black", "0.65"


def save(fig, out: str | Path, dpi: int) -> None:
    """Save without ever leaving a partial PNG under the final name."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    fig.savefig(part, dpi=dpi, format="png", bbox_inches="tight")
    plt.close(fig)
    os.replace(part, out)


def _label(case: str, labels: Mapping[str, str]) -> str:
    return labels.get(case, case)


def fig4(forces: Mapping[str, str | Path], out, settings: Mapping, labels: Mapping[str, str] = {}) -> None:
    """``forces[case]`` = the penetration forces.csv of that case."""
    fig, (ax_q, ax_s) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, (case, path) in enumerate(forces.items()):
        df = read_forces(path, "penetration")
        col = f"C{k}"
        depth_mm = df["tip_depth_m"].to_numpy() * 1e3
        ax_q.plot(depth_mm, df["tip_resistance_kPa"], color=col, lw=0.8, alpha=0.6,
                  label=f"{_label(case, labels)} (raw)")
        fit = qc_fit(df, settings["poly_order"])
        inside = df["tip_depth_m"].to_numpy() > 0
        dd = np.linspace(df["tip_depth_m"][inside].min() if inside.any() else 0.0, df["tip_depth_m"].max(), 200)
        ax_q.plot(dd * 1e3, fit(dd), color=col, lw=1.8, ls="--",
                  label=f"{_label(case, labels)} fit (order {fit.order}), $R^2$ = {fit.r2:.3f}")
        ax_s.plot(depth_mm, df["shell_force_N"], color=col, lw=1.0, label=_label(case, labels))
    ax_q.set_xlabel("tip depth (mm)")
    ax_q.set_ylabel("tip resistance $q_c$ (kPa)")
    ax_q.set_title("(a) tip resistance")
    ax_s.set_xlabel("tip depth (mm)")
    ax_s.set_ylabel("shell resistive force $F_s$ (N)")
    ax_s.set_title("(b) shell resistive force")
    for ax in (ax_q, ax_s):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Figure 4: direct penetration")
    save(fig, out, settings["dpi"])


def fig5(opening: Mapping[str, str | Path], uplift: Mapping[str, str | Path], out, settings: Mapping,
         labels: Mapping[str, str] = {}) -> None:
    fig, (ax_e, ax_u) = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, (case, path) in enumerate(opening.items()):
        df = read_forces(path, "opening")
        ax_e.plot(df["diameter_increment"] * 100.0, df["expansion_force_N"], color=f"C{k}", lw=1.0,
                  label=_label(case, labels))
    for p in settings["expansion_marks_pct"]:
        ax_e.axvline(p, color="0.5", ls=":", lw=0.8)
    for k, (case, path) in enumerate(uplift.items()):
        df = read_forces(path, "uplift")
        ax_u.plot(df["displacement_m"] * 1e3, df["shell_force_N"], color=f"C{k}", lw=1.0,
                  label=_label(case, labels))
    ax_u.axhline(0.0, color="0.5", lw=0.8)
    ax_e.set_xlabel("diameter increment ratio (%)")
    ax_e.set_ylabel("expansion resistive force $F_{exp}$ (N)")
    ax_e.set_title("(a) shell opening")
    ax_u.set_xlabel("uplift displacement (mm)")
    ax_u.set_ylabel("shell resistive force $F_s$ (N)")
    ax_u.set_title("(b) shell uplift")
    for ax in (ax_e, ax_u):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Figure 5: opening and uplift")
    save(fig, out, settings["dpi"])


def _grid(ncase: int, stages: Sequence[str]):
    fig, axes = plt.subplots(ncase, len(stages), figsize=(4.5 * len(stages), 5.0 * ncase), squeeze=False,
                             layout="constrained")
    return fig, axes


def _draw_meshes(ax, mesh_files: Sequence[str | Path], mode: str = "full") -> None:
    for f in mesh_files:
        pts, tri = section.read_stl(f)
        if mode == "full":
            seg = section.mesh_section(pts, tri)
        else:  # a cut mesh ends on the plane y = 0: cut just inside the wedge
            seg = section.mesh_section(pts, tri, y0=1e-6)
            if section.mirrored(mode):
                seg = np.concatenate([seg, seg * np.array([-1.0, 1.0])])
        ax.add_collection(LineCollection(seg, colors="tab:red", linewidths=1.0, zorder=5))


def _frame_axes(ax, x, z, title, pad=0.0):
    if x.size:
        ax.set_xlim(x.min() - pad, x.max() + pad)
        ax.set_ylim(z.min() - pad, z.max() + pad)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")


def fig6(particles: Mapping[str, Mapping[str, str | Path]], out, settings: Mapping,
         labels: Mapping[str, str] = {}, meshes: Mapping[str, Mapping[str, Sequence]] = {}) -> None:
    """``particles[case][stage]`` = particles_end.dump; ``meshes[case][stage]`` = placed STL files."""
    stages = [s for s in layout.FIELD_STAGES if any(s in v for v in particles.values())]
    fig, axes = _grid(len(particles), stages)
    for i, (case, by_stage) in enumerate(particles.items()):
        for j, stage in enumerate(stages):
            ax = axes[i, j]
            if stage not in by_stage:
                ax.set_axis_off()
                continue
            frame = DumpFile(by_stage[stage]).last_frame()
            t = section.slice_thickness(frame, settings["slice_thickness_m"])
            mode = section.domain(frame)
            sec = section.displacement_section(frame, t, mode)
            colours = np.where(sec.up, UP_COLOUR, DOWN_COLOUR)
            d = 2.0 * sec.radius
            ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy",
                                                offsets=np.column_stack([sec.x, sec.z]),
                                                offset_transform=ax.transData, facecolors=colours,
                                                edgecolors="none"))
            _draw_meshes(ax, meshes.get(case, {}).get(stage, []), mode)
            _frame_axes(ax, sec.x, sec.z,
                        f"{_label(case, labels)}, {STAGE_TITLES[stage]}\n"
                        f"{int(sec.up.sum())} up (black), {int((~sec.up).sum())} down (grey)\n"
                        f"{section.caption(t, mode)}", pad=float(sec.radius.max(initial=0.0)))
    fig.suptitle("Figure 6: vertical displacement in the section through the axis")
    save(fig, out, settings["dpi"])


def fig7(contacts: Mapping[str, Mapping[str, str | Path]], particles: Mapping[str, Mapping[str, str | Path]],
         out, settings: Mapping, labels: Mapping[str, str] = {},
         meshes: Mapping[str, Mapping[str, Sequence]] = {}) -> None:
    """``contacts[case][stage]`` = contacts_end.dump; particles give the slice thickness and the frame."""
    stages = [s for s in layout.FIELD_STAGES if any(s in v for v in contacts.values())]
    fig, axes = _grid(len(contacts), stages)
    wmax = settings["force_chain_max_width_pt"]
    for i, (case, by_stage) in enumerate(contacts.items()):
        for j, stage in enumerate(stages):
            ax = axes[i, j]
            if stage not in by_stage:
                ax.set_axis_off()
                continue
            pframe = DumpFile(particles[case][stage]).last_frame()
            t = section.slice_thickness(pframe, settings["slice_thickness_m"])
            mode = section.domain(pframe)
            ch = section.force_chains(DumpFile(by_stage[stage]).last_frame(), t,
                                      sigma=settings["force_chain_sigma"],
                                      statistics=settings["force_chain_statistics"], mode=mode)
            if ch.force.size:
                widths = wmax * ch.force / ch.force.max()
                order = np.argsort(ch.strong, kind="stable")  # strong chains drawn on top
                ax.add_collection(LineCollection(ch.segments[order], linewidths=widths[order],
                                                 colors=np.where(ch.strong[order], "black", "0.6"),
                                                 capstyle="round"))
            _draw_meshes(ax, meshes.get(case, {}).get(stage, []), mode)
            insec = section.in_section(pframe["y"], t, mode)
            xs = pframe["x"][insec]
            xs = np.concatenate([xs, -xs]) if section.mirrored(mode) else xs
            zs = np.tile(pframe["z"][insec], 2 if section.mirrored(mode) else 1)
            _frame_axes(ax, xs, zs,
                        f"{_label(case, labels)}, {STAGE_TITLES[stage]}\n"
                        f"{ch.force.size} of {ch.n_section} contacts > mean ({ch.mean:.3g} N)\n"
                        f"{int(ch.strong.sum())} > mean + {settings['force_chain_sigma']:g} sd "
                        f"({ch.threshold_strong:.3g} N, black)"
                        + ("" if mode == "full" else f"\n{section.caption(t, mode)}"),
                        pad=float(pframe["radius"].max(initial=0.0)))
    fig.suptitle("Figure 7: force chains in the section through the axis")
    save(fig, out, settings["dpi"])

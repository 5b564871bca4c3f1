"""Write the penetrator meshes of every case, their report and the profile figure.

Outputs (in the output folder, ``results/{scale}/meshes`` in the pipeline):

* ``{case}_shell.stl``, ``{case}_foot.stl`` -- closed, outward ASCII STL, metres,
  axis x = y = 0, z up, tip at ``meshes.tip_z_m``;
* ``{case}_profile.csv`` -- the exact profile r(z) (columns z_m, radius_m, part);
* ``mesh_report.csv`` -- one row per case and part: volume, area, triangles,
  minimum angle, largest deviation from the analytic surface;
* ``profiles.png`` -- the profiles side by side, with dimensions.

In a cut domain (``study.symmetry`` half or quarter, burrow/symmetry.py) the STL
files hold the part in the wedge only, open along the mirror planes; the
report's volume and area are the part's times the factor (checked against the
whole's exact values as before), with the part's own values, the symmetry and
its factor in extra columns.

Every case is checked before anything is meshed, and nothing is written
under its final name until every file is ready (``.part`` files, then renamed),
so bad input or a failed mesh leaves no file behind.

Run: ``python -m meshes.build [--config config/config.yaml] [--outdir results/quick/meshes]``
(the pipeline runs ``build`` from meshes/jobs.py, rules ``mesh_penetrators`` and ``sweep_meshes``).
"""
import argparse
import csv
import io
import math
import os
import sys
from pathlib import Path

import numpy as np

from burrow import symmetry as sym
from meshes import generate
from meshes.profile import MM, Penetrator, penetrators

REPORT_COLUMNS = [
    "case", "part", "label", "shape", "volume_cm3", "exact_volume_cm3", "volume_error_pct",
    "area_cm2", "exact_area_cm2", "triangles", "nodes", "min_angle_deg", "min_edge_mm",
    "mean_edge_mm", "max_edge_mm", "max_deviation_mm", "deviation_limit_mm", "cone_half_angle_deg",
]


def output_names(cases) -> list[str]:
    """File names written for these cases (relative to the output folder)."""
    names = []
    for c in cases:
        names += [f"{c}_shell.stl", f"{c}_foot.stl", f"{c}_profile.csv"]
    return names + ["mesh_report.csv", "profiles.png"]


def profile_table(p: Penetrator, n_shell: int = 1501, n_foot: int = 201) -> str:
    """The exact profile, densely sampled, foot then shell, z increasing."""
    zf = np.linspace(p.tip_z, p.z_joint, n_foot)
    rf = p.foot_radius(zf - p.tip_z)
    zl = p.shell_samples(p.ls / (n_shell - 1))
    rs = p.shell_radius(zl)
    out = io.StringIO()
    out.write("z_m,radius_m,part\n")
    for z, r in zip(zf, rf):
        out.write(f"{z:.9e},{r:.9e},foot\n")
    for z, r in zip(zl + p.z_joint, rs):
        out.write(f"{z:.9e},{r:.9e},shell\n")
    return out.getvalue()


SYMMETRY_COLUMNS = ["symmetry", "symmetry_factor", "part_volume_cm3", "part_area_cm2"]


def report_rows(p: Penetrator, surfaces: dict, symmetry: str = "full") -> list[dict]:
    k = sym.factor(symmetry)
    rows = []
    for part in generate.PARTS:
        s = surfaces[part]
        ang = generate.triangle_angles_deg(s.nodes, s.triangles)
        edges = generate.edge_lengths(s.nodes, s.triangles)
        part_vol = generate.signed_volume(s.nodes, s.triangles)
        part_area = generate.area(s.nodes, s.triangles)
        vol = k * part_vol
        exact_v = p.shell_volume() if part == "shell" else p.foot_volume()
        exact_a = p.shell_area() if part == "shell" else p.foot_area()
        rows.append({
            "case": p.name, "part": part, "label": p.label, "shape": p.shape if part == "shell" else "cone",
            "volume_cm3": f"{vol * 1e6:.4f}", "exact_volume_cm3": f"{exact_v * 1e6:.4f}",
            "volume_error_pct": f"{100 * (vol - exact_v) / exact_v:.4f}",
            "area_cm2": f"{k * part_area * 1e4:.4f}",
            "exact_area_cm2": f"{exact_a * 1e4:.4f}",
            "triangles": len(s.triangles), "nodes": len(s.nodes),
            "min_angle_deg": f"{ang.min():.2f}",
            "min_edge_mm": f"{edges.min() / MM:.4f}", "mean_edge_mm": f"{edges.mean() / MM:.4f}",
            "max_edge_mm": f"{edges.max() / MM:.4f}",
            "max_deviation_mm": f"{s.max_deviation / MM:.5f}",
            "deviation_limit_mm": f"{s.deviation_limit / MM:.5f}",
            "cone_half_angle_deg": f"{p.cone_half_angle_deg:.4f}" if part == "foot" else "",
        })
        if k > 1:
            rows[-1].update({"symmetry": symmetry, "symmetry_factor": k,
                             "part_volume_cm3": f"{part_vol * 1e6:.4f}", "part_area_cm2": f"{part_area * 1e4:.4f}"})
    return rows


def report_table(rows: list[dict]) -> str:
    out = io.StringIO()
    cols = REPORT_COLUMNS + (SYMMETRY_COLUMNS if rows and "symmetry" in rows[0] else [])
    w = csv.DictWriter(out, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return out.getvalue()


def profiles_figure(pens: dict[str, Penetrator], path: Path) -> None:
    """The profiles side by side with their dimensions (like the paper's Fig. 3c)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(pens)
    ncol = min(n, 4)
    nrow = math.ceil(n / ncol)
    height = max(p.lc + p.ls for p in pens.values()) / MM
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.0 * ncol, 0.032 * height * nrow + 0.8),
                             squeeze=False, sharey=True)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    rmax = max(p.r_max for p in pens.values()) / MM
    for ax, p in zip(axes.ravel(), pens.values()):
        zf = np.linspace(0, p.lc, 50)
        rf = p.foot_radius(zf) / MM
        zl = p.shell_samples(p.ls / 400)
        rs = p.shell_radius(zl) / MM
        zs = (zl + p.lc) / MM
        zf = zf / MM
        ax.fill(np.concatenate([rf, -rf[::-1]]), np.concatenate([zf, zf[::-1]]),
                color="0.45", lw=1, ec="k", label="foot")
        ax.fill(np.concatenate([rs, -rs[::-1]]), np.concatenate([zs, zs[::-1]]),
                color="0.82", lw=1, ec="k", label="shell")
        ax.axvline(0, color="k", lw=0.5, ls="-.")
        d = p.dims_mm()
        top, joint = (p.lc + p.ls) / MM, p.lc / MM
        arrow = dict(arrowstyle="<->", lw=0.7, shrinkA=0, shrinkB=0)
        label_box = dict(fc="white", ec="none", pad=0.5)
        # diameters: top (w1), widest (w2), bottom (w3)
        ax.annotate("", (-d["w1_mm"] / 2, top + 6), (d["w1_mm"] / 2, top + 6), arrowprops=arrow)
        ax.text(0, top + 9, f"w1 = {d['w1_mm']:.4g}", ha="center", va="bottom", fontsize=8, bbox=label_box)
        # w2 where it is measured: the widest section, mid-length for a cylinder or a waist
        zw = float(zl[np.argmax(rs)] + p.lc) / MM if p.shape not in ("cylinder", "waisted") else (joint + top) / 2
        ax.annotate("", (-d["w2_mm"] / 2, zw), (d["w2_mm"] / 2, zw), arrowprops=arrow)
        ax.text(0, zw + 3, f"w2 = {d['w2_mm']:.4g}", ha="center", va="bottom", fontsize=8, bbox=label_box)
        ax.annotate("", (-d["w3_mm"] / 2, joint + 4), (d["w3_mm"] / 2, joint + 4), arrowprops=arrow)
        ax.text(0, joint + 7, f"w3 = {d['w3_mm']:.4g}", ha="center", va="bottom", fontsize=8, bbox=label_box)
        # lengths: shell (ls) and foot (lc) on the right
        xr = rmax + 4
        ax.annotate("", (xr, joint), (xr, top), arrowprops=arrow)
        ax.text(xr + 1.5, (joint + top) / 2, f"ls = {d['ls_mm']:.4g}", rotation=90, va="center", fontsize=8)
        ax.annotate("", (xr, 0), (xr, joint), arrowprops=arrow)
        ax.text(xr + 1.5, joint / 2, f"lc = {d['lc_mm']:.4g}", rotation=90, va="center", fontsize=8)
        # the cone angle, as an arc between the foot's two generators
        half = p.cone_half_angle_deg
        rad = 0.6 * math.hypot(p.r_bottom, p.lc) / MM
        th = np.radians(np.linspace(90 - half, 90 + half, 30))
        ax.plot(rad * np.cos(th), rad * np.sin(th), color="k", lw=0.7)
        ax.text(-rmax - 1, 0.5 * joint, f"{d['cone_angle_deg']:.1f}°", ha="right", va="center", fontsize=8)
        ax.set_title(p.label, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-rmax - 14, rmax + 14)
        ax.set_ylim(-5, height + 18)
        ax.set_xlabel("r (mm)")
    for ax in axes[:, 0]:
        ax.set_ylabel("height above the tip (mm)")
    fig.suptitle("Penetrator profiles (dimensions in mm)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=150, format="png", metadata={"Software": None})
    plt.close(fig)


def build(cfg: dict, outdir: str | os.PathLike, log=None) -> list[Path]:
    """Mesh every case of ``cfg`` (``cases``, ``meshes`` and, for grain-sized meshes,
    ``sample`` sections; ``study.symmetry`` for a cut domain) into ``outdir``."""
    log = log or (lambda msg: print(msg, file=sys.stderr))
    # checked first: nothing written on error; sizes left null follow the scale's grains
    m = generate.settings(cfg.get("meshes"), cfg.get("sample"))
    pens = penetrators({"cases": cfg.get("cases"), "meshes": m})
    symmetry = sym.mode_of(cfg)
    outdir = Path(outdir)
    texts: dict[str, str] = {}
    rows = []
    for name, p in pens.items():
        surfaces = {}
        for part in generate.PARTS:
            s = generate.mesh_part(p, part, m, symmetry)
            surfaces[part] = s
            texts[f"{name}_{part}.stl"] = generate.stl_text(s)
            log(f"{name} {part}: {len(s.triangles)} triangles, max deviation "
                f"{s.max_deviation / MM:.4f} mm (limit {s.deviation_limit / MM:.4f} mm)")
        texts[f"{name}_profile.csv"] = profile_table(p)
        rows += report_rows(p, surfaces, symmetry)
    texts["mesh_report.csv"] = report_table(rows)
    outdir.mkdir(parents=True, exist_ok=True)
    parts = []
    try:
        for fname, text in texts.items():
            tmp = outdir / (fname + ".part")
            tmp.write_text(text)
            parts.append(tmp)
        fig_tmp = outdir / "profiles.png.part"
        parts.append(fig_tmp)
        with open(fig_tmp, "wb") as fh:
            profiles_figure(pens, fh)
        done = []
        for tmp in parts:
            final = tmp.with_name(tmp.name[: -len(".part")])
            os.replace(tmp, final)
            done.append(final)
    finally:
        for tmp in parts:
            if tmp.exists():
                tmp.unlink()
    log(f"wrote {len(done)} files to {outdir}")
    return done


def main(argv=None) -> int:
    from burrow import config as burrow_config

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=str(burrow_config.DEFAULT_CONFIG))
    ap.add_argument("--outdir", default=None, help="default results/{scale}/meshes")
    args = ap.parse_args(argv)
    try:
        cfg = burrow_config.load(args.config)
        build(cfg, args.outdir or f"results/{cfg['scale']}/meshes")
    except burrow_config.ConfigError as err:
        print(f"Configuration error (nothing was written):\n{err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())

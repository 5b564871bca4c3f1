"""Snakemake script of rule `sweep_summary`: sweep_summary.csv, one row per shape
(postprocess/sweep.py), from every shape's opening and uplift forces."""
from meshes import generate
from postprocess import sweep as pp_sweep
from postprocess.smk import logged
from sweep import shapes

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    cfg = smk.params.cfg
    m = generate.settings(cfg["meshes"], cfg["sample"])
    pens = shapes.shapes(cfg["sweep"], m["tip_z_m"])
    angles = cfg["sweep"].get("foot_half_angles_deg") or [None]
    names = list(pens)
    half = {shapes.shape_name(w2, a): a for w2 in cfg["sweep"]["w2_mm"] for a in angles}
    rows = [pp_sweep.shape_row(pens[n], o, u, cfg["postprocess"], paper_case=shapes.paper_case(cfg, pens[n]),
                               burial_method=shapes.burial_method(cfg), half_angle_deg=half[n])
            for n, o, u in zip(names, smk.input.opening, smk.input.uplift)]
    table = pp_sweep.paper_columns(rows, cfg["postprocess"].get("paper_values") or {})
    print(table.to_string(index=False))
    pp_sweep.write_table(table, smk.output[0])

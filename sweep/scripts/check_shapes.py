"""Snakemake `script:` of rule sweep_shape_check: every shape's STL files measured
against its exact profile (sweep/check.py); a bad shape fails the rule, so no run starts."""
import csv
import sys

from meshes import generate
from sweep import check, shapes

sm = snakemake  # noqa: F821 (injected by Snakemake)
with open(sm.log[0], "w") as log:
    try:
        m = generate.settings(sm.params.meshes, sm.params.sample)
        pens = shapes.shapes(sm.params.sweep, m["tip_z_m"])
        rows = []
        for name, p in pens.items():
            stl = {part: f"{sm.params.mesh_dir}/{name}_{part}.stl" for part in check.PARTS}
            rows += check.check_shape(p, stl, generate.deviation_limit(m), sm.params.sweep["max_volume_error_pct"])
            print(f"{name}: " + "; ".join(f"{r['part']} volume {r['volume_error_pct']:+.3f} %, deviation "
                                          f"{r['max_deviation_mm']:.4f} mm" for r in rows[-2:]), file=log)
    except Exception as err:
        print(err, file=log)
        print(err, file=sys.stderr)
        raise
with open(sm.output[0], "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=check.COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})

"""Snakemake `script:` of rule sweep_shape_check: one shape's STL files measured
against its exact profile (sweep/check.py); a bad shape fails the rule, so none of its runs starts."""
from meshes import generate
from meshes.profile import penetrator
from postprocess.smk import logged
from sweep import check

sm = snakemake  # noqa: F821 (injected by Snakemake)
with logged(sm):
    m = generate.settings(sm.params.meshes, sm.params.sample)
    p = penetrator(sm.params.shape, sm.wildcards.case, m["tip_z_m"])
    rows = check.check_shape(p, {"shell": sm.input.shell, "foot": sm.input.foot}, generate.deviation_limit(m),
                             sm.params.max_volume_error_pct)
    for r in rows:
        print(f"{r['shape']} {r['part']}: volume {r['volume_error_pct']:+.3f} % (limit {r['volume_error_limit_pct']:.3g} %), "
              f"deviation {r['max_deviation_mm']:.4f} mm (limit {r['deviation_limit_mm']:.4f} mm)")
    check.write_rows(rows, sm.output[0])

"""Snakemake jobs of the sweep's mesh checks and stage runs (rules/sweep.smk); its meshes
are made by meshes/jobs.py, its table and figure by postprocess/jobs.py. One function per
rule, named after it; the convention and the log: burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
from pathlib import Path

from burrow import snakejob
from meshes import generate
from meshes.profile import penetrator
from study import stages
from sweep import check


def sweep_shape_check(input, output, params, wildcards, **_):
    """One shape's STL files measured against its exact profile (sweep/check.py);
    a bad shape fails the job, so none of its runs starts."""
    m = generate.settings(params.meshes, params.sample)
    p = penetrator(params.shape, wildcards.case, m["tip_z_m"])
    rows = check.check_shape(p, {"shell": input.shell, "foot": input.foot}, generate.deviation_limit(m),
                             params.max_volume_error_pct)
    for r in rows:
        print(f"{r['shape']} {r['part']}: volume {r['volume_error_pct']:+.3f} % "
              f"(limit {r['volume_error_limit_pct']:.3g} %), "
              f"deviation {r['max_deviation_mm']:.4f} mm (limit {r['deviation_limit_mm']:.4f} mm)")
    check.write_rows(rows, output[0])


def _stage(input, output, params, wildcards, threads, log, **_):
    """One study stage of one shape, with the study's own driver, in
    results/{scale}/sweep/{method}/{shape}/{stage}."""
    # the folders, from the rule's files: {runs}/{shape}/{stage}/forces.csv, the bed's report, the meshes
    stages.run(params.cfg, params.stage, wildcards.case, ranks=threads, log=log,
               results=Path(output.forces_csv).parents[2], sample_dir=Path(input.report).parent,
               mesh_dir=Path(input.shell).parent)


sweep_penetration = sweep_burial = sweep_opening = sweep_uplift = _stage


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

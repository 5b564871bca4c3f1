"""Snakemake `script:` of rule sweep_shape_check: every shape's STL files measured
against its exact profile (sweep/check.py); a bad shape fails the rule, so no run starts."""
from pathlib import Path

from postprocess.smk import logged
from sweep import check

sm = snakemake  # noqa: F821 (injected by Snakemake)
with logged(sm):
    rows = check.check_all(sm.params.sweep, sm.params.meshes, sm.params.sample, Path(sm.input.report).parent,
                           log=print)
    check.write_rows(rows, sm.output[0])

"""Snakemake script of rule `sweep_summary`: sweep_summary.csv, one row per shape
(postprocess/sweep.py), from every shape's opening and uplift forces."""
from postprocess import sweep as pp_sweep
from postprocess.smk import logged

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    table = pp_sweep.build_table(smk.params.cfg, smk.input.opening, smk.input.uplift)
    print(table.to_string(index=False))
    pp_sweep.write_table(table, smk.output[0])

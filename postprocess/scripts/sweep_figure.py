"""Snakemake script of rule `sweep_figure`: the sweep's quantities against w2 (postprocess/sweep.py)."""
from postprocess import sweep as pp_sweep
from postprocess.smk import logged

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    pp_sweep.figure(pp_sweep.read_table(smk.input[0]), smk.output[0], labels=smk.params.labels,
                    dpi=smk.params.dpi, title=smk.params.title)

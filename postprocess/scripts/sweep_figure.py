"""Snakemake script of rule `sweep_figure`: the sweep's quantities against w2 (postprocess/sweep.py)."""
import pandas as pd

from postprocess import sweep as pp_sweep
from postprocess.smk import logged

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    table = pd.read_csv(smk.input[0], keep_default_na=False, na_values=[""])
    table["paper_case"] = table["paper_case"].fillna("").astype(str)
    pp_sweep.figure(table, smk.output[0], labels=smk.params.labels, dpi=smk.params.dpi,
                    title=smk.params.title)

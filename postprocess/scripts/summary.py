"""Snakemake script of rule `summary`: summary.csv from every case's forces.csv and stage_report.json."""
from postprocess import layout
from postprocess.smk import by_case_stage, logged
from postprocess.summary import build_summary, write_summary

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    paths = by_case_stage(smk.input.forces, smk.params.cases, layout.STAGES)
    reports = by_case_stage(smk.input.reports, smk.params.cases, layout.STAGES)
    table = build_summary(paths, smk.params.settings, reports)
    print(table.to_string(index=False))
    write_summary(table, smk.output[0])

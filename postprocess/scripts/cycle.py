"""Snakemake script of rules cycle_summary and cycle_figure (rules/cycle.smk)."""
from postprocess import cycle
from postprocess.smk import logged

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    if smk.params.what == "summary":
        rows = cycle.write_summary(smk.input.forces, smk.input.report, smk.output[0], smk.input.penetration)
        for r in rows:
            print({k: r[k] for k in ("cycle", "shell_advance_m", "foot_advance_m", "work_J", "cost_of_transport")})
    else:
        cycle.figure(smk.input.forces, smk.output[0], title=smk.params.labels[smk.wildcards.case],
                     dpi=smk.params.dpi)

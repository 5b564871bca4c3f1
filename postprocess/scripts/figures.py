"""Snakemake script of rules fig4-fig7 (params.figure says which)."""
from postprocess import figures, layout
from postprocess.smk import by_case_stage, logged

smk = snakemake  # noqa: F821 (injected by Snakemake)
p = smk.params
with logged(smk):
    cases, settings, labels = p.cases, p.settings, p.labels
    if p.figure == "fig4":
        figures.fig4(dict(zip(cases, smk.input.forces)), smk.output[0], settings, labels)
    elif p.figure == "fig5":
        figures.fig5(dict(zip(cases, smk.input.opening)), dict(zip(cases, smk.input.uplift)),
                     smk.output[0], settings, labels)
    else:
        stages = layout.FIELD_STAGES
        particles = by_case_stage(smk.input.particles, cases, stages)
        # outlines of the placed meshes (shell_end.stl, foot_end.stl of each stage)
        nm = len(layout.MESH_FILES)
        flat = by_case_stage([smk.input.meshes[k:k + nm] for k in range(0, len(smk.input.meshes), nm)],
                             cases, stages)
        meshes = {c: {s: list(v) for s, v in by.items()} for c, by in flat.items()}
        if p.figure == "fig6":
            figures.fig6(particles, smk.output[0], settings, labels, meshes)
        else:
            contacts = by_case_stage(smk.input.contacts, cases, stages)
            figures.fig7(contacts, particles, smk.output[0], settings, labels, meshes)

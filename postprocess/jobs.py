"""Snakemake jobs of the post-processing rules (rules/postprocess.smk, rules/figures.smk,
and the summaries and figures of rules/cycle.smk and rules/sweep.smk): one function per
rule, named after it. The convention, and how the log is kept: burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
from pathlib import Path

from burrow import snakejob
from postprocess import cycle as pp_cycle
from postprocess import figures, layout
from postprocess import sweep as pp_sweep
from postprocess import timing as pp_timing
from postprocess.summary import build_summary, write_summary
from postprocess.vtk import export_stage


def by_case_stage(paths, cases, stages):
    """Regroup a flat, case-major list of paths as {case: {stage: path}}."""
    paths = list(paths)
    if len(paths) != len(cases) * len(stages):
        raise ValueError(f"expected {len(cases) * len(stages)} paths ({len(cases)} cases x {len(stages)} stages), "
                         f"got {len(paths)}")
    it = iter(paths)
    return {c: {s: next(it) for s in stages} for c in cases}


def summary(input, output, params, **_):
    """summary.csv from every case's forces.csv and stage_report.json."""
    paths = by_case_stage(input.forces, params.cases, layout.STAGES)
    reports = by_case_stage(input.reports, params.cases, layout.STAGES)
    table = build_summary(paths, params.settings, reports)
    print(table.to_string(index=False))
    write_summary(table, output[0])


def timing(input, output, **_):
    """timing.csv: the cost of the bed and of every study stage (postprocess/timing.py)."""
    rows = pp_timing.build(input.sample, list(input.reports))
    pp_timing.write(rows, output[0])
    for r in rows:
        print(r)


def vtk_stage(input, output, **_):
    """One stage's particles, contacts and meshes as VTK."""
    # intermediate frames are side files of the stage's run folder (not rule outputs)
    frames = layout.frames_in(Path(input.particles).parent)
    files = export_stage(output[0], frames + [input.particles],
                         contacts=input.get("contacts") or None,
                         wall_contacts=input.get("wall_contacts") or None, meshes=list(input.meshes))
    print("\n".join(map(str, files)))


def _figure(input, output, params, **_):
    """Figures 4-7 (params.figure says which)."""
    cases, settings, labels = params.cases, params.settings, params.labels
    if params.figure == "fig4":
        figures.fig4(dict(zip(cases, input.forces)), output[0], settings, labels)
    elif params.figure == "fig5":
        figures.fig5(dict(zip(cases, input.opening)), dict(zip(cases, input.uplift)), output[0], settings, labels)
    else:
        stages = layout.FIELD_STAGES
        particles = by_case_stage(input.particles, cases, stages)
        # outlines of the placed meshes (shell_end.stl, foot_end.stl of each stage)
        nm = len(layout.MESH_FILES)
        flat = by_case_stage([input.meshes[k:k + nm] for k in range(0, len(input.meshes), nm)], cases, stages)
        meshes = {c: {s: list(v) for s, v in by.items()} for c, by in flat.items()}
        if params.figure == "fig6":
            figures.fig6(particles, output[0], settings, labels, meshes)
        else:
            contacts = by_case_stage(input.contacts, cases, stages)
            figures.fig7(contacts, particles, output[0], settings, labels, meshes)


fig4 = fig5 = fig6 = fig7 = _figure


def cycle_summary(input, output, **_):
    """cycle_summary.csv of one case's burrowing cycle."""
    rows = pp_cycle.write_summary(input.forces, input.report, output[0], input.penetration)
    for r in rows:
        print({k: r[k] for k in ("cycle", "shell_advance_m", "foot_advance_m", "work_J", "cost_of_transport")})


def cycle_figure(input, output, params, wildcards, **_):
    """cycle.png of one case's burrowing cycle."""
    pp_cycle.figure(input.forces, output[0], title=params.labels[wildcards.case], dpi=params.dpi)


def sweep_summary(input, output, params, **_):
    """sweep_summary.csv, one row per shape, from every shape's opening and uplift forces."""
    table = pp_sweep.build_table(params.cfg, input.opening, input.uplift)
    print(table.to_string(index=False))
    pp_sweep.write_table(table, output[0])


def sweep_figure(input, output, params, **_):
    """sweep.png: the sweep's quantities against w2."""
    pp_sweep.figure(pp_sweep.read_table(input[0]), output[0], labels=params.labels, dpi=params.dpi,
                    title=params.title)


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

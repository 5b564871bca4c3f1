"""Snakemake script of rule `vtk_stage`: one stage's particles, contacts and meshes as VTK."""
from pathlib import Path

from postprocess import layout
from postprocess.smk import logged
from postprocess.vtk import export_stage

smk = snakemake  # noqa: F821 (injected by Snakemake)
with logged(smk):
    # intermediate frames are side files of the stage's run folder (not rule outputs)
    frames = layout.frames_in(Path(smk.input.particles).parent)
    files = export_stage(smk.output[0], frames + [smk.input.particles],
                         contacts=smk.input.get("contacts") or None,
                         wall_contacts=smk.input.get("wall_contacts") or None, meshes=list(smk.input.meshes))
    print("\n".join(map(str, files)))

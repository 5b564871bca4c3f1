"""Snakemake jobs of the mesh rules (mesh_penetrators in rules/meshes.smk, sweep_meshes
in rules/sweep.smk): every case's meshes, report and profile figure (meshes/build.py).
One function per rule, named after it; the convention and the log: burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
from pathlib import Path

from burrow import snakejob
from meshes.build import build


def mesh_penetrators(output, params, **_):
    cfg = {"cases": params.cases, "meshes": params.meshes, "sample": params.sample,
           "study": {"symmetry": getattr(params, "symmetry", "full")}}
    # build() reports on stderr, which is the rule's log
    written = build(cfg, Path(output.report).parent)
    missing = {Path(f) for f in output} - set(written)
    if missing:
        raise RuntimeError(f"meshes: expected outputs not written: {sorted(map(str, missing))}")


sweep_meshes = mesh_penetrators


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

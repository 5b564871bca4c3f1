"""Where the study stages leave their files (one place, used by the rules and the scripts)."""
from __future__ import annotations

from pathlib import Path

STAGES = ("penetration", "opening", "uplift")
# the stages whose end state is drawn in Figures 6 and 7 (the paper's "end of
# penetration" and "end of opening")
FIELD_STAGES = ("penetration", "opening")


def stage_dir(results: str | Path, case: str, stage: str) -> Path:
    return Path(results) / case / stage


def forces(results, case, stage) -> Path:
    return stage_dir(results, case, stage) / "forces.csv"


def particles(results, case, stage) -> Path:
    return stage_dir(results, case, stage) / "particles_end.dump"


def contacts(results, case, stage) -> Path:
    return stage_dir(results, case, stage) / "contacts_end.dump"


def wall_contacts(results, case, stage) -> Path:
    return stage_dir(results, case, stage) / "wall_contacts_end.dump"


# the placed penetrator meshes at the end of a stage (written by the study-run driver)
MESH_FILES = ("shell_end.stl", "foot_end.stl")


def meshes(results, case, stage) -> list[Path]:
    return [stage_dir(results, case, stage) / m for m in MESH_FILES]


def meshes_in(run_dir: str | Path) -> list[Path]:
    """The placed/moved meshes at the end of a stage's run (``shell_end.stl``, ``foot_end.stl``,
    written by the study-run driver; or ``mesh_end*.stl`` of ``dump mesh/stl``), if any."""
    d = Path(run_dir)
    return sorted(set(d.glob("*_end.stl")) | set(d.glob("mesh_end*.stl")))


def frames_in(run_dir: str | Path) -> list[Path]:
    """Intermediate particle frames of a stage's run (``frames/particles.<step>.dump``), in step order."""
    def step(p: Path) -> tuple[int, str]:
        tail = p.name[len("particles."):-len(".dump")]
        return (int(tail), p.name) if tail.isdigit() else (-1, p.name)

    return sorted(Path(run_dir).glob("frames/particles.*.dump"), key=step)


def stage_meshes(results, case, stage) -> list[Path]:
    return meshes_in(stage_dir(results, case, stage))


def stage_frames(results, case, stage) -> list[Path]:
    return frames_in(stage_dir(results, case, stage))


def figures_dir(results) -> Path:
    return Path(results) / "figures"


def vtk_dir(results) -> Path:
    return Path(results) / "vtk"


FIGURES = {
    "fig4": "fig4_tip_resistance.png",
    "fig5": "fig5_opening_uplift.png",
    "fig6": "fig6_displacement_field.png",
    "fig7": "fig7_force_chains.png",
}

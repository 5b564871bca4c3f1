"""Path helpers of the study-run rules (rules/penetration.smk, rules/opening.smk)."""
from __future__ import annotations

from pathlib import Path

from burrow import measured

#: the study's stages, in order (Set 1, then Set 2's burial, opening, uplift)
STAGES = ("penetration", "burial", "opening", "uplift")
# files every stage run leaves in its folder (forces.csv is written last)
STAGE_FILES = ("forces.csv", "final.restart", "particles_end.dump", "contacts_end.dump",
               "wall_contacts_end.dump", "shell_end.stl", "foot_end.stl", "stage_report.json")
# the settings a study run reads (a change of another stage's settings does not rerun it)
CFG_KEYS = ("scale", "engine", "contact", "cases", "study", "penetration", "burial", "opening", "uplift", "output")


def outputs(results: str, stage: str) -> dict:
    """Named outputs of a stage rule ({case} left as a wildcard)."""
    d = f"{results}/{{case}}/{stage}"
    return {name.replace(".", "_"): f"{d}/{name}" for name in STAGE_FILES}


def calibration_input(cfg: dict) -> list[str]:
    """The calibration.json a study run reads when ``study.contact`` is calibrated (else none)."""
    if cfg["study"].get("contact", "table1") != "calibrated":
        return []
    # the folder of the calibration's own rules (keyed by calibration.measured.file's content)
    return [f"{measured.calibration_folder(cfg)}/{cfg['calibration']['preset']}/calibration.json"]


def inputs(results: str, engine: str, meshes: str, cfg: dict | None = None) -> dict:
    """Inputs every stage rule has: engine, sample report, meshes, the driver's code, and
    (``cfg`` given, ``study.contact: calibrated``) the calibration it takes its contact from."""
    return {
        "calibration": calibration_input(cfg) if cfg is not None else [],
        "engine": engine,
        "report": f"{results}/sample/sample_report.json",
        "shell": f"{meshes}/{{case}}_shell.stl",
        "foot": f"{meshes}/{{case}}_foot.stl",
        "profile": f"{meshes}/{{case}}_profile.csv",
        "code": sorted(str(p) for p in Path(__file__).parent.glob("*.py")),
        # the shared deck blocks (liggghts_inputs/inc.*): an edit reruns every stage
        "blocks": sorted(f"liggghts_inputs/{p.name}" for p in (Path(__file__).parent.parent / "liggghts_inputs").glob("inc.*.liggghts")),
    }


def settings(cfg: dict) -> dict:
    return {k: cfg[k] for k in CFG_KEYS}

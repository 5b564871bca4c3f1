# Shared helpers of the rule files (paths, the engine target, MPI ranks, the
# study's cases and settings, the default target's files). Included first (after
# the Snakefile has resolved CFG and SCALE); every name a rule file uses from
# outside itself is defined here, none in another stage's file.
#
# Python in a rule: one convention (burrow/snakejob.py), in every rule file
#     script: "../<package>/jobs.py"
# the entry module of the package whose code the job runs. It has one plain
# function per rule, named after the rule, called with Snakemake's names as keyword
# arguments (input, output, params, wildcards, threads, log). The job's stdout,
# stderr and any traceback go to the log the rule declares (every Python rule has
# one), and an error fails the job. No `run` blocks, no `shell` calling python;
# `shell` is kept for programs that are not the project's Python: the engine build
# (make) and the nested Snakemake of the target report.
import json
import shlex
import sys
from pathlib import Path

from postprocess import layout as pp_layout
from study import smk as study_smk

# every output lives under the results root (setting results_root); the engine
# lives where engine.binary says (tests share one built engine)
ROOT = CFG["results_root"]
ENGINE = CFG["engine"]["binary"]
RANKS = CFG["engine"]["mpi_ranks"]
# study.symmetry (burrow/symmetry.py): a half or quarter domain's study lives beside the
# whole chamber's, under {scale}-{symmetry}
SYMMETRY = CFG["study"]["symmetry"]
RESULTS = f"{ROOT}/{SCALE}" + ("" if SYMMETRY == "full" else f"-{SYMMETRY}")
# the Snakemake of this environment (.venv need not be on PATH)
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# the user's --config values (CLI_OVERRIDES, the Snakefile: several set= merged), for the
# rule that starts Snakemake again (report)
CLI_CONFIG = " ".join(
    shlex.quote(f"{k}={v if isinstance(v, str) else json.dumps(v)}")
    for k, v in CLI_OVERRIDES.items()
)

# the triaxial cells' decks (calibrate.smk, discrepancy.smk): the preset's `cell` picks one
TRIAXIAL_DECKS = [
    "liggghts_inputs/in.triaxial.liggghts",
    "liggghts_inputs/in.triaxial_periodic.liggghts",
    "liggghts_inputs/inc.triaxial_periodic_run.liggghts",
]

# the scale's penetrator meshes (meshes.smk), read by the study, cycle and sweep rules
MESH_DIR = f"{RESULTS}/meshes"
# the study runs' cases and settings (penetration.smk, opening.smk, cycle.smk, sweep.smk)
STUDY_CASES = sorted(CFG["cases"])
STUDY_CFG = study_smk.settings(CFG)
# the post-processing settings, cases and labels (postprocess.smk, figures.smk)
PP = CFG["postprocess"]
PP_CASES = list(CFG.get("cases") or {})
PP_LABELS = {c: str((CFG["cases"][c] or {}).get("label", c)) for c in PP_CASES}

# what `all` (the default target, in the Snakefile) makes: the study's summary,
# Figures 4-7 and the VTK files; `report` and `bench_pipeline` wait on it too
ALL_TARGETS = [
    f"{RESULTS}/summary.csv",
    f"{RESULTS}/timing.csv",
    f"{RESULTS}/figures/fig4_tip_resistance.png",
    f"{RESULTS}/figures/fig5_opening_uplift.png",
    f"{RESULTS}/figures/fig6_displacement_field.png",
    f"{RESULTS}/figures/fig7_force_chains.png",
    lambda wildcards: rules.vtk.input,  # rule vtk is defined later (postprocess.smk)
]


def _fig_params(figure):
    """Params of a figure rule (figures.smk)."""
    return dict(figure=figure, cases=PP_CASES, labels=PP_LABELS, settings=PP)

import sys
from pathlib import Path

# Shared helpers of the rule files (paths, the engine target, MPI ranks).

ENGINE = "results/engine/liggghts"
RANKS = CFG["engine"]["mpi_ranks"]
RESULTS = f"results/{SCALE}"
# the interpreter and Snakemake of this environment (.venv need not be on PATH)
PYTHON = sys.executable
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def _fig_params(figure):
    """Params of a figure rule (PP_* come from postprocess.smk, read at call time)."""
    return dict(figure=figure, cases=PP_CASES, labels=PP_LABELS, settings=PP)

import json
import shlex
import sys
from pathlib import Path

# Shared helpers of the rule files (paths, the engine target, MPI ranks).

# every output lives under the results root (setting results_root); the engine
# lives where engine.binary says (tests share one built engine)
ROOT = CFG["results_root"]
ENGINE = CFG["engine"]["binary"]
RANKS = CFG["engine"]["mpi_ranks"]
RESULTS = f"{ROOT}/{SCALE}"
# the interpreter and Snakemake of this environment (.venv need not be on PATH)
PYTHON = sys.executable
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# the user's --config values, for the rules that start Snakemake again (paper, report)
CLI_CONFIG = " ".join(
    shlex.quote(f"{k}={v if isinstance(v, str) else json.dumps(v)}")
    for k, v in workflow.config_settings.config.items()
)


def _fig_params(figure):
    """Params of a figure rule (PP_* come from postprocess.smk, read at call time)."""
    return dict(figure=figure, cases=PP_CASES, labels=PP_LABELS, settings=PP)

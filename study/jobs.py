"""Snakemake jobs of the study-run rules (rules/penetration.smk, rules/opening.smk):
run (or resume) one stage of one case with the validated configuration. One function
per rule, named after it; the convention and the log: burrow/snakejob.py."""
# (no "from __future__" import: Snakemake prepends its preamble to this script)
import json
from pathlib import Path

from burrow import contact, snakejob
from study import stages


def _stage(input, output, params, wildcards, log, **_):
    # the folders come from the rule's own paths, so the results root is the rule's
    stage_dir = Path(output.forces_csv).parent
    cfg = params.cfg
    if cfg["study"].get("contact", "table1") == "calibrated":   # the calibration's most probable values
        cfg = dict(cfg, contact=contact.calibrated(cfg["contact"], json.loads(Path(input.calibration[0]).read_text())))
    # engine.mpi_ranks itself, not the thread count (Snakemake caps that at --cores silently);
    # the stage's LIGGGHTS screen output is the rule's log
    stages.run(cfg, params.stage, wildcards.case, ranks=cfg["engine"]["mpi_ranks"], log=log,
               results=stage_dir.parent.parent, mesh_dir=Path(input.shell).parent)


penetration = burial = opening = uplift = _stage


if __name__ == "__main__" and "snakemake" in globals():
    snakejob.main(snakemake, globals())  # noqa: F821 (injected by Snakemake)

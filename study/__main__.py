"""Command line: ``python -m study STAGE CASE [--scale quick] [--ranks N]``.

Runs (or resumes) one stage of one case with config/config.yaml, like the
Snakemake rules do; prints the path of the forces.csv it wrote.
"""
from __future__ import annotations

import argparse
import sys

from burrow import config
from burrow.liggghts import LiggghtsError

from . import stages


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m study", description=__doc__.splitlines()[0])
    ap.add_argument("stage", choices=stages.STAGES)
    ap.add_argument("case")
    ap.add_argument("--scale", default=None, help="quick | medium | paper (default: config.yaml)")
    ap.add_argument("--config", default=str(config.DEFAULT_CONFIG))
    ap.add_argument("--ranks", type=int, default=None, help="MPI ranks (default: engine.mpi_ranks)")
    ap.add_argument("--echo", action="store_true", help="show the LIGGGHTS output")
    a = ap.parse_args(argv)
    try:
        import stage_checks  # every stage's checks, as the Snakefile runs them (collected above the stages)

        cfg = stage_checks.load(a.config, {"scale": a.scale} if a.scale else None)
        out = stages.run(cfg, a.stage, a.case, ranks=a.ranks or cfg["engine"]["mpi_ranks"], echo=a.echo)
    except (config.ConfigError, LiggghtsError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

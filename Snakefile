# Burrowing-DEM study: a razor-clam-inspired penetrator in DEM sand.
# Thin on purpose: load and validate the configuration, then one rule file per stage.
import sys

import stage_checks
from burrow import config as burrow_config


configfile: "config/config.yaml"



try:
    # command-line --config values (and set="a.b=1 ...") win over the scale preset (burrow/config.py)
    CFG = burrow_config.resolve(config, workflow.config_settings.config, checks=stage_checks.ALL)
except burrow_config.ConfigError as err:
    sys.exit(f"Configuration error (nothing was run):\n{err}")

SCALE = CFG["scale"]


include: "rules/common.smk"
include: "rules/targets.smk"
include: "rules/engine.smk"
include: "rules/meshes.smk"
include: "rules/sample.smk"
include: "rules/penetration.smk"
include: "rules/opening.smk"
include: "rules/cycle.smk"
include: "rules/sweep.smk"
include: "rules/postprocess.smk"
include: "rules/figures.smk"
include: "rules/report.smk"
include: "rules/calibrate.smk"
include: "rules/discrepancy.smk"
include: "rules/bench.smk"


# The default target: `snakemake --cores N` runs it. Defined here, not in a rule
# file, because Snakemake never takes the default target from an included file.
rule all:
    default_target: True
    input:
        ALL_TARGETS,

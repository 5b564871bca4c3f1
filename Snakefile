# Burrowing-DEM study: a razor-clam-inspired penetrator in DEM sand.
# Thin on purpose: load and validate the configuration, then one rule file per stage.
#
# Every input is checked here, when the workflow loads, before Snakemake plans a job
# (so a refused input never costs an output): the configuration files (strict YAML),
# the settings (schema, every scale preset, cross-field checks of every stage),
# engine.mpi_ranks against the cores, the results root, every measured CSV a target
# reads. Each problem is one line; then a lock is taken on the results root.
import sys

import stage_checks
from burrow import config as burrow_config
from burrow import preflight as burrow_preflight
from discrepancy.measured import load_measured as _dq_load_measured


CONFIG_FILE = "config/config.yaml"
try:
    # strictly, before Snakemake reads them: a key given twice, a YAML error (file and line)
    FILE_CFG = burrow_config.read_yaml(CONFIG_FILE)
    for _f in workflow.config_settings.configfiles or []:
        FILE_CFG = burrow_config.deep_merge(FILE_CFG, burrow_config.read_yaml(_f))
    CLI = burrow_preflight.command_line(workflow.config_settings.config, workflow.cores)
except burrow_config.ConfigError as err:
    sys.exit(burrow_preflight.refusal(err))


configfile: CONFIG_FILE


# `paper` is the whole study at the paper scale: the same rules with scale=paper, so
# that `snakemake -n paper` plans (and shows) every job it runs
if "paper" in CLI.targets:
    if str(CLI.overrides.get("scale", "paper")) != "paper":
        sys.exit(burrow_preflight.refusal(
            f"invalid setting scale: {CLI.overrides['scale']} with the target paper, which runs the paper "
            "scale (allowed: scale=paper, or the target all)"))
    CLI.overrides["scale"] = "paper"
# the user's --config values (several set= entries merged), for the nested Snakemake of `report`
CLI_OVERRIDES = CLI.overrides

try:
    # command-line --config values (and set="a.b=1 ...") win over the scale preset (burrow/config.py)
    CFG = burrow_config.resolve(config, CLI_OVERRIDES, checks=stage_checks.ALL)
    burrow_preflight.check_ranks(CFG, workflow.cores, local=CLI.local)
    burrow_preflight.check_results_root(CFG)
    # measured files: read as the jobs read them, keyed by their content (folder names)
    MEASURED = burrow_preflight.measured_inputs(
        CFG, discrepancy_reader=lambda path: _dq_load_measured(path, CFG["discrepancy"]))
    # what the scale preset or the command line changed of the configuration file: one line a key
    for _line in burrow_config.precedence(FILE_CFG, CLI_OVERRIDES, CFG["scale"], CONFIG_FILE):
        print(_line, file=sys.stderr)
    if CLI.runs_jobs and not CLI.nolock:  # --nolock: neither Snakemake's lock nor this one
        burrow_preflight.lock_results_root(CFG)
except burrow_config.ConfigError as err:
    sys.exit(burrow_preflight.refusal(err))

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

# Stage: discrepancy, the missing-effect workflow (SPEC section 9, discrepancy/).
#   snakemake --cores 2 discrepancy --config measured=PATH
# -> {results_root}/discrepancy/<stem of PATH>-<its content's SHA-256, 10 digits>/report.json, report.md,
#    curves.png, features.png (the LEAP default: discrepancy/ottawa_f65_TC_e<e0>/)
# One job per design group (the baseline, each candidate, the extra seeds), so
# Snakemake runs the groups' DEM runs in parallel; every run is cached by its
# parameters under discrepancy.cache_root (null: {results_root}/discrepancy/cache)
# and shared by all datasets. Every DEM run is one triaxial test on engine.mpi_ranks
# ranks (engine.binary), so a job of N threads runs N // mpi_ranks tests at a time.
import json as _dq_json

from burrow import DATA as _DQ_DATA

DQ = dict(CFG["discrepancy"])
DQ["cache_root"] = DQ["cache_root"] or f"{ROOT}/discrepancy/cache"
DQ_LEAP_DIR = _DQ_DATA / "ottawa_f65_leap2015" / "raw"
DQ_LEAP = f"{ROOT}/discrepancy/ottawa_f65_TC_e{round(DQ['leap']['e0'] * 1000)}.csv"
# a user's file (checked when the workflow loaded, the Snakefile) is an input of every
# rule that reads it, and its folder is keyed by its content: <stem>-<SHA-256 digits>,
# so an edited file reruns in a fresh folder and two files named alike never share one
if MEASURED["discrepancy"] is None:
    DQ_MEASURED = DQ_LEAP
    DQ_OUT = f"{ROOT}/discrepancy/{Path(DQ_LEAP).stem}"
else:
    DQ_MEASURED, _dq_key = MEASURED["discrepancy"]
    DQ_OUT = f"{ROOT}/discrepancy/{Path(DQ_MEASURED).stem}-{_dq_key}"
# "limits": each candidate's levels at discrepancy.detection.seeds (its detection limit)
DQ_GROUPS = ["baseline", *DQ["candidates"], "seeds", *(["limits"] if DQ["detection"]["seeds"] else [])]
DQ_JSON = _dq_json.dumps(DQ, sort_keys=True)
DQ_ENGINE = _dq_json.dumps(CFG["engine"], sort_keys=True)


rule discrepancy:
    input:
        f"{DQ_OUT}/report.json",


rule discrepancy_leap:
    conda:
        "../envs/burrow.yaml"
    input:
        sorted(str(p) for p in DQ_LEAP_DIR.glob("*.csv")),
    output:
        DQ_LEAP,
    log:
        DQ_LEAP.replace(".csv", ".log"),
    params:
        e0=DQ["leap"]["e0"],
        sigma3=DQ["leap"]["sigma3_kPa"],
    script:
        "../discrepancy/jobs.py"


# The specimen's packing state (discrepancy.state): the configured void ratio, or the
# sand's relative density on the model's own e_min/e_max from a few packing runs.
rule discrepancy_state:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        engine=ENGINE,
        deck=TRIAXIAL_DECKS,
    output:
        f"{DQ_OUT}/state.json",
    log:
        f"{DQ_OUT}/logs/state.log",
    params:
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    threads: workflow.cores
    script:
        "../discrepancy/jobs.py"


rule discrepancy_design:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        state=f"{DQ_OUT}/state.json",
        engine=ENGINE,
        deck=TRIAXIAL_DECKS,
    output:
        f"{DQ_OUT}/runs/{{group}}.csv",
    log:
        f"{DQ_OUT}/logs/design_{{group}}.log",
    wildcard_constraints:
        group="|".join(DQ_GROUPS),
    params:
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    # one triaxial test at a time, each on RANKS MPI ranks
    threads: RANKS
    script:
        "../discrepancy/jobs.py"


# The fit is adaptive (discrepancy.adaptive_rounds): it runs the DEM runs its rounds add
# (levels beyond a non-physical bound, the leader at every E*, levels at the fit) and
# writes them to runs/adaptive.csv, which the report reads with the design's runs.
rule discrepancy_fit:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        runs=expand(f"{DQ_OUT}/runs/{{group}}.csv", group=DQ_GROUPS),
        state=f"{DQ_OUT}/state.json",
        engine=ENGINE,
        deck=TRIAXIAL_DECKS,
    output:
        fit=f"{DQ_OUT}/fit.json",
        added=f"{DQ_OUT}/runs/adaptive.csv",
    log:
        f"{DQ_OUT}/logs/fit.log",
    params:
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    # tests at a time: threads // RANKS (each takes RANKS of the job's threads)
    threads: workflow.cores
    script:
        "../discrepancy/jobs.py"


rule discrepancy_verify:
    conda:
        "../envs/burrow.yaml"
    input:
        fit=f"{DQ_OUT}/fit.json",
        state=f"{DQ_OUT}/state.json",
        engine=ENGINE,
        deck=TRIAXIAL_DECKS,
    output:
        f"{DQ_OUT}/verify.csv",
    log:
        f"{DQ_OUT}/logs/verify.log",
    params:
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    # tests at a time: threads // RANKS (each takes RANKS of the job's threads)
    threads: workflow.cores
    script:
        "../discrepancy/jobs.py"


rule discrepancy_report:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        runs=expand(f"{DQ_OUT}/runs/{{group}}.csv", group=[*DQ_GROUPS, "adaptive"]),
        fit=f"{DQ_OUT}/fit.json",
        verify=f"{DQ_OUT}/verify.csv",
        state=f"{DQ_OUT}/state.json",
        # on `cannot tell` the report escalates (discrepancy.escalate): DEM runs on larger specimens
        engine=ENGINE,
        deck=TRIAXIAL_DECKS,
    output:
        json=f"{DQ_OUT}/report.json",
        md=f"{DQ_OUT}/report.md",
        curves=f"{DQ_OUT}/curves.png",
        features=f"{DQ_OUT}/features.png",
    log:
        f"{DQ_OUT}/logs/report.log",
    params:
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    threads: workflow.cores
    script:
        "../discrepancy/jobs.py"

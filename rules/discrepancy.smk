# Stage: discrepancy, the missing-effect workflow (SPEC section 9, discrepancy/).
#   snakemake --cores 2 discrepancy --config measured=PATH
# -> {results_root}/discrepancy/<stem of PATH>/report.json, report.md, curves.png, features.png
# One job per design group (the baseline, each candidate, the extra seeds), so
# Snakemake runs the groups' DEM runs in parallel; every run is cached by its
# parameters under discrepancy.cache_root (null: {results_root}/discrepancy/cache)
# and shared by all datasets. Every DEM run is one triaxial test on engine.mpi_ranks
# ranks (engine.binary), so a job of N threads runs N // mpi_ranks tests at a time.
import json as _dq_json
import sys as _dq_sys

from burrow import DATA as _DQ_DATA

DQ = dict(CFG["discrepancy"])
DQ["cache_root"] = DQ["cache_root"] or f"{ROOT}/discrepancy/cache"
DQ_PY = _dq_sys.executable
DQ_LEAP_DIR = _DQ_DATA / "ottawa_f65_leap2015" / "raw"
DQ_LEAP = f"{ROOT}/discrepancy/ottawa_f65_TC_e{round(DQ['leap']['e0'] * 1000)}.csv"
DQ_MEASURED = DQ_LEAP if CFG["measured"] == "leap" else CFG["measured"]
DQ_OUT = f"{ROOT}/discrepancy/{Path(DQ_MEASURED).stem}"
DQ_GROUPS = ["baseline", *DQ["candidates"], "seeds"]
DQ_JSON = _dq_json.dumps(DQ, sort_keys=True)
DQ_ENGINE = _dq_json.dumps(CFG["engine"], sort_keys=True)
DQ_DECK = "liggghts_inputs/in.triaxial.liggghts"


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
        py=DQ_PY,
        leap_dir=lambda wildcards, input: Path(input[0]).parent,
        e0=DQ["leap"]["e0"],
        sigma3=" ".join(str(s) for s in DQ["leap"]["sigma3_kPa"]),
    shell:
        "{params.py} -m discrepancy leap --dir {params.leap_dir:q} --out {output:q} --e0 {params.e0} "
        "--sigma3 {params.sigma3} > {log:q} 2>&1"


rule discrepancy_design:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        engine=ENGINE,
        deck=DQ_DECK,
    output:
        f"{DQ_OUT}/runs/{{group}}.csv",
    log:
        f"{DQ_OUT}/logs/design_{{group}}.log",
    wildcard_constraints:
        group="|".join(DQ_GROUPS),
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
    # one triaxial test at a time (--workers 1), each on RANKS MPI ranks
    threads: RANKS
    shell:
        "{params.py} -m discrepancy design --measured {input.measured:q} --group {wildcards.group} "
        "--dcfg {params.dcfg:q} --engine {params.engine:q} --workers 1 --out {output:q} > {log:q} 2>&1"


rule discrepancy_fit:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        runs=expand(f"{DQ_OUT}/runs/{{group}}.csv", group=DQ_GROUPS),
    output:
        f"{DQ_OUT}/fit.json",
    log:
        f"{DQ_OUT}/logs/fit.log",
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
    shell:
        "{params.py} -m discrepancy fit --measured {input.measured:q} --runs {input.runs:q} "
        "--dcfg {params.dcfg:q} --out {output:q} > {log:q} 2>&1"


rule discrepancy_verify:
    conda:
        "../envs/burrow.yaml"
    input:
        fit=f"{DQ_OUT}/fit.json",
        engine=ENGINE,
        deck=DQ_DECK,
    output:
        f"{DQ_OUT}/verify.csv",
    log:
        f"{DQ_OUT}/logs/verify.log",
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
        engine=DQ_ENGINE,
        # tests at a time: each takes RANKS of the job's threads
        workers=lambda wildcards, threads: max(1, threads // RANKS),
    threads: workflow.cores
    shell:
        "{params.py} -m discrepancy verify --fit {input.fit:q} --dcfg {params.dcfg:q} --engine {params.engine:q} "
        "--workers {params.workers} --out {output:q} > {log:q} 2>&1"


rule discrepancy_report:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        runs=expand(f"{DQ_OUT}/runs/{{group}}.csv", group=DQ_GROUPS),
        fit=f"{DQ_OUT}/fit.json",
        verify=f"{DQ_OUT}/verify.csv",
    output:
        json=f"{DQ_OUT}/report.json",
        md=f"{DQ_OUT}/report.md",
        curves=f"{DQ_OUT}/curves.png",
        features=f"{DQ_OUT}/features.png",
    log:
        f"{DQ_OUT}/logs/report.log",
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
    shell:
        "{params.py} -m discrepancy report --measured {input.measured:q} --runs {input.runs:q} "
        "--fit {input.fit:q} --verify {input.verify:q} --dcfg {params.dcfg:q} "
        "--out-dir $(dirname {output.json:q}) > {log:q} 2>&1"

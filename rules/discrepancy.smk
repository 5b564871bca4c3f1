# Stage: discrepancy, the missing-effect workflow (SPEC section 9, discrepancy/).
#   snakemake --cores 2 discrepancy --config measured=PATH
# -> results/discrepancy/<stem of PATH>/report.json, report.md, curves.png, features.png
# One job per design group (the baseline, each candidate, the extra seeds), so
# Snakemake runs the groups' DEM runs in parallel; every run is cached by its
# parameters under discrepancy.cache_root and shared by all datasets.
import json as _dq_json
import sys as _dq_sys

DQ = CFG["discrepancy"]
DQ_PY = _dq_sys.executable
DQ_LEAP = f"results/discrepancy/ottawa_f65_TC_e{round(DQ['leap']['e0'] * 1000)}.csv"
DQ_MEASURED = DQ_LEAP if CFG["measured"] == "leap" else CFG["measured"]
DQ_OUT = f"results/discrepancy/{Path(DQ_MEASURED).stem}"
DQ_GROUPS = ["baseline", *DQ["candidates"], "seeds"]
DQ_JSON = _dq_json.dumps(DQ, sort_keys=True)


rule discrepancy:
    input:
        f"{DQ_OUT}/report.json",


rule discrepancy_leap:
    conda:
        "../envs/burrow.yaml"
    input:
        sorted(str(p) for p in Path("../shared/data/ottawa_f65_leap2015/raw").glob("*.csv")),
    output:
        DQ_LEAP,
    log:
        DQ_LEAP.replace(".csv", ".log"),
    params:
        py=DQ_PY,
        e0=DQ["leap"]["e0"],
        sigma3=" ".join(str(s) for s in DQ["leap"]["sigma3_kPa"]),
    shell:
        "{params.py} -m discrepancy leap --dir ../shared/data/ottawa_f65_leap2015/raw --out {output:q} --e0 {params.e0} "
        "--sigma3 {params.sigma3} > {log:q} 2>&1"


rule discrepancy_design:
    conda:
        "../envs/burrow.yaml"
    input:
        measured=DQ_MEASURED,
        engine=ENGINE,
    output:
        f"{DQ_OUT}/runs/{{group}}.csv",
    log:
        f"{DQ_OUT}/logs/design_{{group}}.log",
    wildcard_constraints:
        group="|".join(DQ_GROUPS),
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
    threads: RANKS
    shell:
        "{params.py} -m discrepancy design --measured {input.measured:q} --group {wildcards.group} "
        "--dcfg {params.dcfg:q} --workers 1 --out {output:q} > {log:q} 2>&1"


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
    output:
        f"{DQ_OUT}/verify.csv",
    log:
        f"{DQ_OUT}/logs/verify.log",
    params:
        py=DQ_PY,
        dcfg=DQ_JSON,
    threads: workflow.cores
    shell:
        "{params.py} -m discrepancy verify --fit {input.fit:q} --dcfg {params.dcfg:q} "
        "--workers {threads} --out {output:q} > {log:q} 2>&1"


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

# Stage: the HTML report (every figure and the summary table), written by
# `snakemake --report`; this target just runs it after the study.


rule report:
    input:
        rules.all.input,
    output:
        f"{RESULTS}/report.html",
    log:
        f"{RESULTS}/logs/report.log",
    shell:
        "snakemake --nolock --config scale={SCALE} --report {output} > {log} 2>&1"

# Stage: the HTML report (every figure and the summary table), written by
# `snakemake --report`; this target just runs it after the study.


rule report:
    conda:
        "../envs/burrow.yaml"
    input:
        ALL_TARGETS,
    output:
        f"{RESULTS}/report.html",
    log:
        f"{RESULTS}/logs/report.log",
    params:
        scale=SCALE,
        snakemake=SNAKEMAKE,
        config=CLI_CONFIG,
    shell:
        "{params.snakemake} --cores 1 --nolock --config {params.config} scale={params.scale} --report {output} -- all "
        "> {log} 2>&1"

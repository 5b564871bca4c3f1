# Stage: the LIGGGHTS engine, built from Debian's source package with our models.
# The build script caches the binary outside the clone, keyed by the content of
# custom_models/ and the build flags, so this rule is cheap unless a model changed.


rule engine:
    conda:
        "../envs/burrow.yaml"
    input:
        script="custom_models/build_engine.sh",
        sources=sorted(str(p) for p in Path("custom_models/src").iterdir()),
        patches=sorted(str(p) for p in Path("custom_models/patches").iterdir()),
        whitelist="custom_models/style_contact_model_user.whitelist",
    output:
        ENGINE,
    log:
        f"{Path(ENGINE).parent}/build.log",
    threads: workflow.cores
    shell:
        "BURROW_BUILD_JOBS={threads} bash {input.script} {output} > {log} 2>&1"

# Stage: calibrate. Drained triaxial tests of the unscaled Ottawa F65 sand fitted to the
# LEAP-2015 measured curves (calibration/ package, liggghts_inputs/in.triaxial*.liggghts).
#
#   snakemake --cores 2 calibrate              # calibration.preset (quick by default)
#   snakemake --cores 2 calibrate --config calibration='{preset: paper}'
#
# One posterior per reading of the paper's stiffness ratio is its own job (calibration/fit.py:
# a Latin-hypercube design + Table 1 at repeated packings for the noise, a scikit-learn GP
# surrogate, emcee); inside it, the design's runs go in parallel (threads = cores); every
# triaxial run is cached by its parameters in {results_root}/calibration/cache/ (shared by
# the fits and the report), so an interrupted calibration resumes where it stopped. Every triaxial run
# uses engine.mpi_ranks ranks, so a fit runs threads // mpi_ranks of them at a time.
# `triaxial_run` runs one test from a params.json, for workflows that want Snakemake to
# schedule single runs: {results_root}/calibration/runs/{key}/params.json ->
# {"params": {...}, "sigma3_kPa": 100, "preset": "quick", "seed": 1}.

from burrow import measured as _cal_measured

CAL_PRESET = CFG["calibration"]["preset"]
CAL_READINGS = CFG["calibration"]["kratio_readings"]
CAL_DIR = f"{ROOT}/calibration"
CAL_CACHE = f"{CAL_DIR}/cache"
# the fits' folder: calibration/{preset}/ for the LEAP-2015 tests; a user's file
# (calibration.measured.file, checked when the workflow loaded) is an input of the fits
# and keys the folder by its content, calibration/<stem>-<SHA-256 digits>/{preset}/
# (burrow.measured.calibration_folder: the study's calibrated contact reads it there too)
CAL_MEASURED = [] if MEASURED["calibration"] is None else [MEASURED["calibration"][0]]
CAL_OUT = _cal_measured.calibration_folder(CFG)


wildcard_constraints:
    cal_preset="quick|paper",
    reading="ks_over_kn|kn_over_ks",


rule calibrate:
    input:
        f"{CAL_OUT}/{CAL_PRESET}/calibration.json",
        f"{CAL_OUT}/{CAL_PRESET}/calibration.png",
        f"{CAL_OUT}/{CAL_PRESET}/corner.png",
        f"{CAL_OUT}/{CAL_PRESET}/predictive.png",


rule calibration_fit:
    conda:
        "../envs/burrow.yaml"
    input:
        deck=TRIAXIAL_DECKS,
        engine=ENGINE,
        measured=CAL_MEASURED,
    output:
        f"{CAL_OUT}/{{cal_preset}}/fit_{{reading}}.json",
    params:
        cfg=CFG,
        cache=CAL_CACHE,
    log:
        f"{CAL_OUT}/{{cal_preset}}/logs/fit_{{reading}}.log",
    # the design's triaxial runs go in parallel inside the job (a process
    # pool of `threads` workers); with few cores the readings then run one after the other
    threads: workflow.cores
    script:
        "../calibration/jobs.py"


rule calibration_report:
    conda:
        "../envs/burrow.yaml"
    input:
        fits=expand(f"{CAL_OUT}/{{{{cal_preset}}}}/fit_{{reading}}.json", reading=CAL_READINGS),
    output:
        json=f"{CAL_OUT}/{{cal_preset}}/calibration.json",
        png=f"{CAL_OUT}/{{cal_preset}}/calibration.png",
        corner=f"{CAL_OUT}/{{cal_preset}}/corner.png",
        predictive=f"{CAL_OUT}/{{cal_preset}}/predictive.png",
    params:
        cfg=CFG,
        cache=CAL_CACHE,
    log:
        f"{CAL_OUT}/{{cal_preset}}/logs/report.log",
    script:
        "../calibration/jobs.py"


rule triaxial_run:
    conda:
        "../envs/burrow.yaml"
    input:
        params=f"{CAL_DIR}/runs/{{key}}/params.json",
        deck=TRIAXIAL_DECKS,
        engine=ENGINE,
    output:
        curve=f"{CAL_DIR}/runs/{{key}}/curve.csv",
        meta=f"{CAL_DIR}/runs/{{key}}/meta.json",
    params:
        cfg=CFG,
        cache=CAL_CACHE,
    log:
        f"{CAL_DIR}/runs/{{key}}/run.log",
    threads: RANKS
    script:
        "../calibration/jobs.py"

# Named targets users and scripts rely on: all (default), paper, and the stage
# targets defined in the stage rule files (engine, meshes, sample, calibrate,
# discrepancy, bench, report).


rule all:
    input:
        f"{RESULTS}/summary.csv",

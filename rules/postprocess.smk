# Stage: post-processing. summary.csv (the default target) and VTK files for
# ParaView from the study stages' outputs; the figures are in figures.smk.
# Paths of the study stages' files come from postprocess/layout.py (one place,
# pp_layout); PP, PP_CASES and PP_LABELS: rules/common.smk.


rule summary:
    conda:
        "../envs/burrow.yaml"
    input:
        forces=[str(pp_layout.forces(RESULTS, c, s)) for c in PP_CASES for s in pp_layout.STAGES],
        reports=[f"{RESULTS}/{c}/{s}/stage_report.json" for c in PP_CASES for s in pp_layout.STAGES],
    output:
        report(f"{RESULTS}/summary.csv", category="Summary", caption="../docs/captions/summary.rst"),
    log:
        f"{RESULTS}/logs/summary.log",
    params:
        cases=PP_CASES,
        settings=PP,
    script:
        "../postprocess/jobs.py"


rule timing:
    conda:
        "../envs/burrow.yaml"
    input:
        sample=f"{RESULTS}/sample/sample_report.json",
        # every stage that ran, Set 2's burial included
        reports=[f"{RESULTS}/{c}/{s}/stage_report.json" for c in PP_CASES for s in study_smk.STAGES],
    output:
        f"{RESULTS}/timing.csv",
    log:
        f"{RESULTS}/logs/timing.log",
    script:
        "../postprocess/jobs.py"


rule vtk_stage:
    conda:
        "../envs/burrow.yaml"
    input:
        particles=f"{RESULTS}/{{case}}/{{stage}}/particles_end.dump",
        contacts=f"{RESULTS}/{{case}}/{{stage}}/contacts_end.dump" if PP["vtk_contacts"] else [],
        wall_contacts=f"{RESULTS}/{{case}}/{{stage}}/wall_contacts_end.dump" if PP["vtk_contacts"] else [],
        meshes=[f"{RESULTS}/{{case}}/{{stage}}/{m}" for m in pp_layout.MESH_FILES],
    output:
        directory(f"{RESULTS}/vtk/{{case}}/{{stage}}"),
    log:
        f"{RESULTS}/logs/vtk_{{case}}_{{stage}}.log",
    wildcard_constraints:
        stage="|".join(pp_layout.STAGES),
    script:
        "../postprocess/jobs.py"


rule vtk:
    input:
        [f"{RESULTS}/vtk/{c}/{s}" for c in PP_CASES for s in pp_layout.STAGES],


# Stage: meshes. The penetrator of every case (config `cases:`) as closed STL
# surfaces, shell and foot apart, made with gmsh; a report and a profile figure.
# Sized to each scale's grains (meshes.smallest_particle_radius_mm and
# max_element_size_mm null = from the scale's sample PSD), so the files live in
# {results_root}/{scale}/meshes/: a coarse-grained scale gets a coarse mesh.

MESH_CASES = sorted(CFG["cases"])


rule mesh_penetrators:
    conda:
        "../envs/burrow.yaml"
    input:
        # the generator's code: a change remakes the meshes
        code=["meshes/profile.py", "meshes/generate.py"],
    output:
        shells=expand(f"{MESH_DIR}/{{case}}_shell.stl", case=MESH_CASES),
        feet=expand(f"{MESH_DIR}/{{case}}_foot.stl", case=MESH_CASES),
        profiles=expand(f"{MESH_DIR}/{{case}}_profile.csv", case=MESH_CASES),
        report=f"{MESH_DIR}/mesh_report.csv",
        figure=f"{MESH_DIR}/profiles.png",
    params:
        cases=CFG["cases"],
        meshes=CFG["meshes"],
        sample=CFG["sample"],
        symmetry=SYMMETRY,
    log:
        f"{MESH_DIR}/mesh_penetrators.log",
    script:
        "../meshes/jobs.py"


rule meshes:
    input:
        rules.mesh_penetrators.output,

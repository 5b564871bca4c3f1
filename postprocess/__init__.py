"""Stage package: post-processing of the study runs.

- ``summary``: summary.csv (case, quantity, value, unit, paper_value);
- ``figures``: Figures 4-7 of the paper;
- ``vtk``: VTU/PVD files of particles, contacts and meshes for ParaView;
- ``fit``: least-squares polynomial with R^2; ``section``: the vertical section
  through the axis (displacement field, force chains, mesh outlines);
- ``layout``: where the study stages leave their files; ``scripts/``: the thin
  Snakemake scripts of rules/postprocess.smk and rules/figures.smk.

The readers of the stage files are shared code: ``burrow.dump`` (LIGGGHTS text
dumps) and ``burrow.forces`` (forces.csv).
"""

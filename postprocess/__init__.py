"""Stage package: post-processing of the study runs.

- ``summary``: summary.csv (case, quantity, value, unit, paper_value, held);
- ``trends``: the held verdicts and trend rows of summary.csv (SPEC.md section 7);
- ``figures``: Figures 4-7 of the paper;
- ``vtk``: VTU/PVD files of particles, contacts and meshes for ParaView;
- ``fit``: least-squares polynomial with R^2; ``section``: the vertical section
  through the axis (displacement field, force chains, mesh outlines);
- ``layout``: where the study stages leave their files; ``jobs``: the Snakemake
  jobs of rules/postprocess.smk, rules/figures.smk and of the cycle's and the
  sweep's summaries and figures (one function per rule, burrow/snakejob.py).

The readers of the stage files are shared code: ``burrow.dump`` (LIGGGHTS text
dumps) and ``burrow.forces`` (forces.csv).
"""

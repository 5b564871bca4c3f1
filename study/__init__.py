"""Stage package: the study runs (SPEC §5-§7).

Set 1, direct penetration (`penetration`), and Set 2: burial of the penetrator on
the chamber axis (`burial`), shell opening (`opening`), shell uplift (`uplift`),
each a LIGGGHTS deck in liggghts_inputs/ run from the previous state's restart.

- :mod:`study.stages`: derive the deck variables from the configuration and
  the sample report, run or resume a stage, write forces.csv;
- :mod:`study.resume`: a run's fingerprint and its latest whole restart file
  (the resume of the stages and of the burrowing cycle);
- :mod:`study.forces`: force files (ave/time, wall-contact dumps), F_exp,
  sign conventions;
- :mod:`study.geometry`: STL meshes, outward normals, moved meshes, the
  particle-overlap test of the burial;
- ``python -m study STAGE CASE`` runs one stage from the command line.
"""

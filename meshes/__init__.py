"""Stage package: meshes -- the penetrator (shell + conical foot) as STL surfaces.

* :mod:`meshes.profile` -- a case entry (``cases.<name>`` of the configuration,
  lengths in mm) checked and turned into its exact shape in metres:
  ``penetrator(case, name, tip_z_m)``, ``shell_radius(case, z)``,
  ``foot_radius(case, z)``, ``radius(case, z, tip_z_m)``;
* :mod:`meshes.generate` -- the gmsh mesher (chord-deviation sizing, nodes on the
  exact surface, closed and outward-oriented, deviation measured);
* :mod:`meshes.build` -- writes ``results/{scale}/meshes/{case}_shell.stl``,
  ``{case}_foot.stl``, ``{case}_profile.csv``, ``mesh_report.csv``, ``profiles.png``
  (the script of rule ``mesh_penetrators``; ``python -m meshes.build`` by hand);
* :mod:`meshes.checks` -- the configuration's cross-field checks;
* ``in.mesh_check.liggghts`` -- a deck that imports a shell and foot into LIGGGHTS
  (its mesh quality checks run at the first ``run``).

Stages should read the files; the Python API is for code that needs r(z).
"""

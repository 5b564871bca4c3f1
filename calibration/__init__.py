"""Stage package: calibration of the contact law by drained triaxial tests.

- the triaxial model is shared code, :mod:`burrow.triaxial`: ``simulate(params, sigma3_kPa, preset, seed)`` runs one
  drained triaxial compression test (liggghts_inputs/in.triaxial.liggghts) of the
  unscaled Ottawa F65 grading, cached on disk by its parameters; ``simulate_many`` runs
  a list of them in parallel processes.
- :mod:`calibration.misfit`: the weighted normalised RMSE on q/sigma3 and eps_v.
- :mod:`calibration.optimise`: a batch Bayesian optimiser (GP + lower confidence bound).
- :mod:`calibration.fit`: fits E*, friction and rolling resistance per reading of the
  stiffness ratio to the LEAP-2015 measured tests; Table 1 is the first design point.
- :mod:`calibration.report`: calibration.json and the Figure-2-style calibration.png.
- :mod:`calibration.smk`: the thin script of rules/calibrate.smk.

Run: ``snakemake --cores 2 calibrate`` (preset ``calibration.preset``, quick by default)
-> ``results/calibration/{preset}/calibration.json`` and ``calibration.png``.
"""

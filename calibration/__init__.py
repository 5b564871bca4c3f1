"""Stage package: calibration of the contact law by drained triaxial tests, as a posterior.

- the triaxial model is shared code, :mod:`burrow.triaxial`: ``simulate(params, sigma3_kPa, preset, seed)`` runs one
  drained triaxial compression test (liggghts_inputs/in.triaxial.liggghts) of the
  unscaled Ottawa F65 grading, cached on disk by its parameters; ``simulate_many`` runs
  a list of them in parallel processes.
- :mod:`calibration.posterior`: features of a curve, the scikit-learn GP surrogate with the
  measured packing noise, the Student-t likelihood, the emcee sampler, the evidence.
- :mod:`calibration.fit`: the design and noise runs for one reading of the stiffness ratio,
  and the posterior of E*, friction and rolling resistance given the LEAP-2015 tests.
- :mod:`calibration.misfit`: the weighted normalised RMSE on q/sigma3 and eps_v (reported
  beside the posterior, for the most probable point and Table 1).
- :mod:`calibration.report`: calibration.json, calibration.png, corner.png, predictive.png.
- :mod:`calibration.jobs`: the thin script of rules/calibrate.smk.

Run: ``snakemake --cores 2 calibrate`` (preset ``calibration.preset``, quick by default)
-> ``results/calibration/{preset}/calibration.json`` and the figures. Why scikit-learn and
emcee, not GrainLearning: calibration/posterior.py and docs/calibration/README.md.
"""

"""Sample preparation: the bed every study run starts from (stage `sample`).

* :mod:`sample.plan`: settings -> PSD draw, chamber, generation lattice,
  timestep; every bad setting raises ConfigError before LIGGGHTS starts.
* :mod:`sample.prepare`: runs the three decks (expand, deposit with the
  friction tuning, equilibrate) and writes ``bed.restart``, ``bed.data`` and
  ``sample_report.json`` (entry point: ``python -m sample.prepare``).
* :mod:`sample.report`: ``sample_report.json``: the bed's measurements, how it
  was made, its cost and what the study decks need; the PSD figure.
* :mod:`sample.measure`: porosity (core and bulk), surface, coordination,
  unbalanced-force ratio from the dumps.
* :mod:`sample.checks`: the config-time check (collected with the other stages' in stage_checks).

The PSD itself is :mod:`burrow.psd` (shared with the calibration).
"""

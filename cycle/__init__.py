"""The full burrowing cycle with shell contraction (issue 15): driver
(driver.py), its force output (forces.py), settings checks (checks.py), Snakemake job (jobs.py).
Its own package, so a change to it does not rerun the study stages (their
rules depend on study/*.py)."""

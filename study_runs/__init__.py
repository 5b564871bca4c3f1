"""Stage package: study_runs."""

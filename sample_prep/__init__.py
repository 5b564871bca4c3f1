"""Stage package: sample_prep."""

"""Stage package: calibration."""

"""Stage package: postprocess."""

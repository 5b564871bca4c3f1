"""Stage package: discrepancy."""

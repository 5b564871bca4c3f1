"""Stage package: meshes."""

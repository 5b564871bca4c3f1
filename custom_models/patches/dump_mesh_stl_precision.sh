#!/bin/sh
# dump mesh/stl prints vertices with %g (6 significant digits, ~10 nm at 1 cm):
# too coarse to check the shell opening of a mesh mover; print 15 digits.
# The format buffer (150 chars) must grow with the longer format string.
set -e
f="$1/dump_mesh_stl.cpp"
sed -i 's/vertex %g %g %g/vertex %.15g %.15g %.15g/g; s/facet normal %g %g %g/facet normal %.15g %.15g %.15g/; s/format = new char\[150\];/format = new char[400];/' "$f"
grep -q 'vertex %.15g' "$f"
grep -q 'format = new char\[400\];' "$f"

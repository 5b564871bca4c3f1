#!/bin/sh
# Give non-rigid mesh movers a public way to recompute edge vectors, normals
# and areas after moving nodes (the routines are protected in 3.8.0).
set -e
f="$1/surface_mesh.h"
grep -q refreshSurfaceProperties "$f" && exit 0
sed -i '0,/^      public:$/s//      public:\n\n        \/\/ burrow-dem: recompute surface data of owned and ghost elements\n        \/\/ after a non-rigid move of their nodes (used by move\/mesh radial)\n        void refreshSurfaceProperties()\n        { recalcLocalSurfProperties(); recalcGhostSurfProperties(); }\n/' "$f"
grep -q refreshSurfaceProperties "$f"

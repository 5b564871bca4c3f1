#!/bin/sh
# A sphere that cannot reach a triangle's bounding sphere cannot touch the
# triangle: skip the exact distance computation for it. Exact (the skipped
# pairs are the ones whose overlap test fails anyway, and they have no side
# effect), so the forces are bit-for-bit those without it. The triangle-sphere
# pairs of a mesh wall's neighbour list are mostly such pairs: a grain near
# the shell is listed for every triangle within one radius plus the skin, and
# touches one to three of them (docs/engine/profile.md).
set -e
python3 - "$1" <<'PY'
import sys
src = sys.argv[1]

p = f"{src}/multi_node_mesh.h"
s = open(p).read()
if "sphereBeyondBound" not in s:
    anchor = "        inline void center(int i,double *center)\n        { vectorCopy3D(center_(i),center);}\n"
    assert anchor in s, "multi_node_mesh.h: center() not as expected"
    s = s.replace(anchor, anchor + (
        "\n"
        "        // burrow-dem: true when a sphere (centre c, radius r) lies beyond element i's\n"
        "        // bounding sphere, so that it cannot touch the element (1e-10 relative margin\n"
        "        // for the rounding of centres carried along by incremental moves)\n"
        "        inline bool sphereBeyondBound(int i, double r, const double *c)\n"
        "        {\n"
        "            const double dx = c[0] - center_(i)[0], dy = c[1] - center_(i)[1], dz = c[2] - center_(i)[2];\n"
        "            const double reach = (r + rBound_(i)) * (1. + 1e-10);\n"
        "            return dx*dx + dy*dy + dz*dz > reach*reach;\n"
        "        }\n"))
    open(p, "w").write(s)

p = f"{src}/fix_wall_gran.cpp"
s = open(p).read()
if "sphereBeyondBound" not in s:
    call = "deltan = mesh->resolveTriSphereContactBary(iPart, iTri, sidata.radi, x_[iPart], delta, bary, barysign, atom->shapetype_flag ? false : true);"
    n = s.count(call)
    assert n == 2, f"fix_wall_gran.cpp: {n} mesh contact calls, expected 2"
    guard = ("if (mesh->sphereBeyondBound(iTri, sidata.radi*neighbor->contactDistanceFactor, x_[iPart])) continue;  // burrow-dem\n"
             "                ")
    s = s.replace(call, guard + call)
    open(p, "w").write(s)
PY
grep -q sphereBeyondBound "$1/fix_wall_gran.cpp"

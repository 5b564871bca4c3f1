/* ----------------------------------------------------------------------
    burrow-dem: an addition to LIGGGHTS(R) 3.8.0, the DEM simulation engine
    released by DCS Computing GmbH, Linz, Austria
    (http://www.dcs-computing.com; LIGGGHTS(R) is part of CFDEM(R)project:
    http://www.liggghts.com | http://www.cfdem.com).

    This file is derived from LIGGGHTS, which is open-source, distributed
    under the terms of the GNU Public License, version 2 or later, and is
    distributed under the same terms: you can redistribute it and/or modify
    it under the terms of the GNU General Public License as published by the
    Free Software Foundation, either version 2 of the License, or (at your
    option) any later version. It is distributed in the hope that it will be
    useful, but WITHOUT ANY WARRANTY; without even the implied warranty of
    MERCHANTABILITY or FITNESS FOR A PARTICULAR PURPOSE. You should have
    received a copy of the GNU General Public License along with LIGGGHTS.
    If not, see http://www.gnu.org/licenses . See also the top-level README
    and LICENSE files of LIGGGHTS.

    LIGGGHTS(R) and CFDEM(R) are registered trade marks of DCS Computing
    GmbH, the producer of the LIGGGHTS(R) software and the CFDEM(R)coupling
    software. See http://www.cfdem.com/terms-trademark-policy for details.

-------------------------------------------------------------------------
    Derived from: mesh_mover_linear.h (LIGGGHTS)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: radial mesh mover, for the opening of the penetrator shell.

   Every node moves away from an axis (through 'origin', along 'axis') at the
   radial rate vr:   x <- x + vr dt e_r,   e_r = unit radial direction of x,
   so that every circular cross-section's radius grows by vr*t (uniform
   opening; vr < 0 closes the shell). The nodes' velocities get +vr e_r, so
   wall contacts see the true wall velocity. Stackable with the stock movers
   (the origin is a reference point carried by movers defined before it).

   Syntax: fix ID group move/mesh mesh MESHID radial origin x y z axis ax ay az rate vr
           vr is a number or v_name (an equal-style variable, evaluated each step)
------------------------------------------------------------------------- */

#ifdef MESHMOVER_CLASS

MeshMoverStyle(radial,MeshMoverRadial)

#else

#ifndef LMP_MESH_MOVER_RADIAL_H
#define LMP_MESH_MOVER_RADIAL_H

#include "tri_mesh.h"
#include "fix_move_mesh.h"
#include "mesh_mover.h"

namespace LAMMPS_NS
{

class MeshMoverRadial : public MeshMover {

public:

    MeshMoverRadial(LAMMPS *lmp, AbstractMesh *_mesh, FixMoveMesh *_fix_move_mesh,
                    const char * const * const arg, const int narg);
    virtual ~MeshMoverRadial();

    void post_create();
    void pre_delete();
    void setup();
    void initial_integrate(double dTAbs, double dTSetup, double dt);
    void final_integrate(double, double, double) {}

private:

    double current_rate();

    double axis_[3];
    double rate_;
    char *rate_var_;
    int rate_ivar_;
};

}

#endif
#endif

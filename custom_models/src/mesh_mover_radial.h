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

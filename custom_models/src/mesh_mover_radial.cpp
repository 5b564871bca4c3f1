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
    Derived from: mesh_mover_linear.cpp (LIGGGHTS)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: radial mesh mover. See the header for the equations.
------------------------------------------------------------------------- */

#include <cmath>
#include <cstring>
#include <cstdio>
#include "mesh_mover_radial.h"
#include "vector_liggghts.h"
#include "input.h"
#include "modify.h"
#include "variable.h"
#include "fix_mesh.h"
#include "force.h"
#include "error.h"
#include "update.h"

using namespace LAMMPS_NS;

MeshMoverRadial::MeshMoverRadial(LAMMPS *lmp, AbstractMesh *_mesh, FixMoveMesh *_fix_move_mesh,
                                 const char * const * const arg, const int narg) :
    MeshMover(lmp, _mesh, _fix_move_mesh),
    rate_(0.),
    rate_var_(NULL),
    rate_ivar_(-1)
{
    // arg[0] = "radial"
    if (narg != 11)
        error->all(FLERR, "Illegal move/mesh radial: expected 'radial origin x y z axis ax ay az rate vr'");
    if (strcmp(arg[1], "origin"))
        error->all(FLERR, "Illegal move/mesh radial: expected keyword 'origin'");
    if (strcmp(arg[5], "axis"))
        error->all(FLERR, "Illegal move/mesh radial: expected keyword 'axis'");
    if (strcmp(arg[9], "rate"))
        error->all(FLERR, "Illegal move/mesh radial: expected keyword 'rate'");

    double origin[3];
    for (int k = 0; k < 3; k++) {
        origin[k] = force->numeric(FLERR, arg[2+k]);
        axis_[k] = force->numeric(FLERR, arg[6+k]);
    }
    const double len = vectorMag3D(axis_);
    if (!(len > 0.))
        error->all(FLERR, "Illegal move/mesh radial: axis must be a non-zero vector");
    vectorScalarDiv3D(axis_, len);
    add_reference_point(origin);

    if (strncmp(arg[10], "v_", 2) == 0) {
        rate_var_ = new char[strlen(arg[10])];
        strcpy(rate_var_, &arg[10][2]);
        rate_ivar_ = input->variable->find(rate_var_);
        if (rate_ivar_ < 0)
            error->all(FLERR, "Illegal move/mesh radial: variable for 'rate' does not exist");
        if (!input->variable->equalstyle(rate_ivar_))
            error->all(FLERR, "Illegal move/mesh radial: variable for 'rate' must be equal-style");
    } else {
        rate_ = force->numeric(FLERR, arg[10]);
        if (!std::isfinite(rate_))
            error->all(FLERR, "Illegal move/mesh radial: rate must be a finite number");
    }
}

MeshMoverRadial::~MeshMoverRadial()
{
    delete [] rate_var_;
}

void MeshMoverRadial::post_create()
{
    isFirst_ = mesh_->registerMove(false, true, false);
}

void MeshMoverRadial::pre_delete()
{
    mesh_->unregisterMove(false, true, false);
}

void MeshMoverRadial::setup()
{
    if (rate_var_) {
        rate_ivar_ = input->variable->find(rate_var_);
        if (rate_ivar_ < 0)
            error->all(FLERR, "Illegal move/mesh radial: variable for 'rate' does not exist");
    }
}

double MeshMoverRadial::current_rate()
{
    if (!rate_var_) return rate_;
    modify->clearstep_compute();
    const double r = input->variable->compute_equal(rate_ivar_);
    modify->addstep_compute(update->ntimestep + 1);
    return r;
}

void MeshMoverRadial::initial_integrate(double, double, double dt)
{
    const double vr = current_rate();
    const double dr = vr * dt;

    double origin[3];
    get_reference_point(origin);

    // owned and ghost elements alike: node positions are never communicated,
    // so every rank moves every copy it holds, deterministically
    const int size = mesh_->size();
    const int numNodes = mesh_->numNodes();
    double ***nodes = get_nodes();
    double ***v_node = get_v();

    for (int i = 0; i < size; i++) {
        for (int j = 0; j < numNodes; j++) {
            double d[3];
            vectorSubtract3D(nodes[i][j], origin, d);
            const double along = vectorDot3D(d, axis_);
            double er[3];
            for (int k = 0; k < 3; k++) er[k] = d[k] - along * axis_[k];
            const double r = vectorMag3D(er);
            if (r < 1e-12) continue;  // a node on the axis does not move
            vectorScalarDiv3D(er, r);
            for (int k = 0; k < 3; k++) {
                nodes[i][j][k] += dr * er[k];
                v_node[i][j][k] += vr * er[k];
            }
        }
    }

    // a non-rigid move: centres, bounding radii (ghost selection, mesh
    // neighbour lists) and the surface data used by the contact detection
    MultiNodeMesh<3> *mnm = dynamic_cast<MultiNodeMesh<3>*>(mesh_);
    TriMesh *tri = dynamic_cast<TriMesh*>(mesh_);
    if (!mnm || !tri)
        error->one(FLERR, "move/mesh radial: works on triangle surface meshes only");
    mnm->updateCenterRbound(0, size);
    tri->refreshSurfaceProperties();
}

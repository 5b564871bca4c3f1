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
    Derived from: fix_viscous.cpp (LAMMPS/LIGGGHTS: a per-particle force fix)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: local non-viscous damping (Cundall 1987). See the header.
------------------------------------------------------------------------- */

#include <cmath>
#include <cstring>
#include <cstdio>
#include "fix_damping_local.h"
#include "atom.h"
#include "update.h"
#include "modify.h"
#include "force.h"
#include "error.h"
#include "comm.h"

using namespace LAMMPS_NS;
using namespace FixConst;

static inline double sgn(double x) { return (x > 0.) - (x < 0.); }

FixDampingLocal::FixDampingLocal(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  alpha_(0.),
  damp_torque_(true)
{
  if (narg < 4)
    error->all(FLERR, "Illegal fix damping/local command: expected 'fix ID group damping/local alpha [torque yes|no]'");

  alpha_ = force->numeric(FLERR, arg[3]);
  if (!(alpha_ >= 0. && alpha_ < 1.))
    error->all(FLERR, "Illegal fix damping/local command: alpha must be in [0, 1)");

  int iarg = 4;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "torque") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "Illegal fix damping/local command: keyword torque needs yes or no");
      if (strcmp(arg[iarg+1], "yes") == 0) damp_torque_ = true;
      else if (strcmp(arg[iarg+1], "no") == 0) damp_torque_ = false;
      else error->all(FLERR, "Illegal fix damping/local command: keyword torque must be yes or no");
      iarg += 2;
    } else {
      char msg[256];
      snprintf(msg, sizeof(msg), "Illegal fix damping/local command: unknown keyword '%s' (allowed: torque)", arg[iarg]);
      error->all(FLERR, msg);
    }
  }

  if (damp_torque_ && !atom->torque_flag)
    damp_torque_ = false;

  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
}

int FixDampingLocal::setmask()
{
  int mask = 0;
  mask |= POST_FORCE;
  return mask;
}

void FixDampingLocal::init()
{
  // every force must be in place before the damping reads |F|
  int me = -1;
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] == this) me = i;
  for (int i = me + 1; i < modify->nfix; i++) {
    if ((modify->fmask[i] & POST_FORCE) && comm->me == 0) {
      char msg[256];
      snprintf(msg, sizeof(msg),
               "fix damping/local: fix %s (style %s) is defined after it and adds force in post_force; "
               "its force is not damped. Define fix damping/local last.",
               modify->fix[i]->id, modify->fix[i]->style);
      error->warning(FLERR, msg);
    }
  }
}

void FixDampingLocal::setup(int vflag)
{
  post_force(vflag);
}

void FixDampingLocal::post_force(int)
{
  double **f = atom->f;
  double **v = atom->v;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    for (int k = 0; k < 3; k++)
      f[i][k] -= alpha_ * fabs(f[i][k]) * sgn(v[i][k]);
  }

  if (damp_torque_) {
    double **torque = atom->torque;
    double **omega = atom->omega;
    for (int i = 0; i < nlocal; i++) {
      if (!(mask[i] & groupbit)) continue;
      for (int k = 0; k < 3; k++)
        torque[i][k] -= alpha_ * fabs(torque[i][k]) * sgn(omega[i][k]);
    }
  }
}

double FixDampingLocal::compute_scalar()
{
  return alpha_;
}

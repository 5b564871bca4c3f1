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
    Derived from: fix_viscous.h (LAMMPS/LIGGGHTS: a per-particle force fix)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: local non-viscous damping (Cundall 1987, as PFC's "damp").

   For each owned particle of the group and each Cartesian component k:
       F_k  <-  F_k - alpha |F_k| sign(v_k)
       M_k  <-  M_k - alpha |M_k| sign(omega_k)
   applied in post_force, so it must be defined after every other fix that
   adds force (gravity, wall/gran); init() warns if one comes later.

   Syntax: fix ID group damping/local alpha [torque yes|no]
           0 <= alpha < 1; torque yes by default. Remove with unfix ID.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(damping/local,FixDampingLocal)

#else

#ifndef LMP_FIX_DAMPING_LOCAL_H
#define LMP_FIX_DAMPING_LOCAL_H

#include "fix.h"

namespace LAMMPS_NS {

class FixDampingLocal : public Fix {
 public:
  FixDampingLocal(class LAMMPS *, int, char **);
  int setmask();
  void init();
  void setup(int);
  void post_force(int);
  double compute_scalar();

 private:
  double alpha_;
  bool damp_torque_;
};

}

#endif
#endif

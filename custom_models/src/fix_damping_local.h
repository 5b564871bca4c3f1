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

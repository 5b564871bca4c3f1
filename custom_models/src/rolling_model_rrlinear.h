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
    Derived from: rolling_model_epsd2.h (LIGGGHTS)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: PFC "rrlinear" rolling resistance.

   LIGGGHTS' epsd2 with the changes that make it PFC's model:
   - the stored rolling moment is rotated into the current contact plane
     every step (its size kept), so no twisting moment builds up as the
     contact normal turns;
   - then turned about the normal by the pair's mean spin (PFC3D), as is the
     tangential model's stored shear displacement (spinRotation on|off);
   - on walls the particle's own spin is the relative rotation (not
     LIGGGHTS' lever-scaled sidata.wr);
   - the cap uses the linear normal force kn * delta_n (no dashpot part).

       kr = ks Rbar^2,   Rbar = R1 R2 / (R1 + R2)  (wall: R1)
       M  <- R_n(dphi) proj(M) - kr * dtheta_b   (dtheta_b: relative rotation
                                 increment, twisting part removed;
                                 dphi = 0.5 (w1 + w2).n dt, wall: 0.5 w1.n dt)
       |M| <= mu_r Rbar kn delta_n

   ks = sidata.kt comes from the normal model (pfc/linear: kn / kratio).
   Property: coefficientRollingFriction (mu_r). Settings: torsionTorque (off),
   spinRotation (on). Requires tangential history (its shear displacement is
   the three history values added just before this model's).
   See custom_models/README.md for the equations.
------------------------------------------------------------------------- */

#ifdef ROLLING_MODEL

ROLLING_MODEL(ROLLING_RRLINEAR,rrlinear,20)

#else

#ifndef ROLLING_MODEL_RRLINEAR_H_
#define ROLLING_MODEL_RRLINEAR_H_

#include "contact_models.h"
#include "rolling_model_base.h"
#include <algorithm>
#include <cmath>
#include "domain.h"
#include "math_extra_liggghts.h"

namespace LIGGGHTS {
namespace ContactModels
{
  using namespace LAMMPS_NS;

  template<>
  class RollingModel<ROLLING_RRLINEAR> : public RollingModelBase
  {
  public:
    RollingModel(class LAMMPS * lmp, IContactHistorySetup * hsetup,class ContactModelBase * c) :
        RollingModelBase(lmp, hsetup, c), coeffRollFrict(NULL), torsion_torque(false), spin_rotation(true)
    {
      history_offset = hsetup->add_history_value("rr_momentx", "1");
      hsetup->add_history_value("rr_momenty", "1");
      hsetup->add_history_value("rr_momentz", "1");
      // tangential history's shear displacement (shearx..z) is the last
      // history added before ours: the models are constructed in the order
      // surface, normal, cohesion, tangential, rolling (contact_models.h)
      shear_offset = history_offset - 3;
    }

    void registerSettings(Settings& settings)
    {
       settings.registerOnOff("torsionTorque", torsion_torque, false);
       settings.registerOnOff("spinRotation", spin_rotation, true);
    }

    inline void postSettings(IContactHistorySetup * hsetup, ContactModelBase *cmb)
    {}

    void connectToProperties(PropertyRegistry & registry) {
      // without tangential history there is no shear displacement before ours
      if (spin_rotation && shear_offset < 0)
        error->all(FLERR, "rolling_friction rrlinear with spinRotation on requires 'tangential history'");
      registry.registerProperty("coeffRollFrict", &MODEL_PARAMS::createCoeffRollFrict);
      registry.connect("coeffRollFrict", coeffRollFrict,"rolling_model rrlinear");

      // error checks on coarsegraining
      if(force->cg_active())
        error->cg(FLERR,"rolling model rrlinear");
    }

    void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces) 
    {
      double r_torque[3];
      vectorZeroize3D(r_torque);

      if(sidata.contact_flags) *sidata.contact_flags |= CONTACT_ROLLING_MODEL;

      const double radi = sidata.radi;
      const double radj = sidata.radj;
      double reff=sidata.is_wall ? radi : (radi*radj/(radi+radj));

#ifdef SUPERQUADRIC_ACTIVE_FLAG
      if(sidata.is_non_spherical && atom->superquadric_flag)
        reff = sidata.reff;
#endif

      const double * const * const omega = atom->omega;
      const double * const omega_i = omega[sidata.i];
      // relative spin, and the contact frame's spin about the normal (the
      // pair's mean spin; a wall does not spin)
      double wr_roll[3];
      double spin_n;
      if(sidata.is_wall) {
        // the particle's own spin: sidata.wr1..3 is LIGGGHTS' lever-scaled
        // rate (R - delta/2)/(R - delta) * omega, too stiff by delta/(2(R-delta))
        vectorCopy3D(omega_i,wr_roll);
        spin_n = 0.5*vectorDot3D(omega_i,sidata.en);
      } else {
        const double * const omega_j = omega[sidata.j];
        vectorSubtract3D(omega_i,omega_j,wr_roll);
        spin_n = 0.5*(vectorDot3D(omega_i,sidata.en) + vectorDot3D(omega_j,sidata.en));
      }
      const double dphi = spin_rotation ? spin_n*update->dt : 0.0;
      // the frame's turn this step, once for both rotations below (sin and cos
      // were each pair's largest single cost: docs/engine/profile.md)
      const Turn turn(dphi);

      calcRollTorque(r_torque,sidata,reff,wr_roll[0],wr_roll[1],wr_roll[2],turn);

      // PFC3D: the stored shear displacement turns with the contact frame too.
      // The tangential model has used it this step; turning it now applies
      // this step's spin before the next increment (first order in dt, as PFC).
      if(spin_rotation && sidata.computeflag && sidata.shearupdate)
        rotateAboutNormal(&sidata.contact_history[shear_offset], sidata.en, turn);

      i_forces.delta_torque[0] -= r_torque[0];
      i_forces.delta_torque[1] -= r_torque[1];
      i_forces.delta_torque[2] -= r_torque[2];
      j_forces.delta_torque[0] += r_torque[0];
      j_forces.delta_torque[1] += r_torque[1];
      j_forces.delta_torque[2] += r_torque[2];
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
      if(scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_ROLLING_MODEL;
      double * const c_history = &scdata.contact_history[history_offset];
      c_history[0] = 0.0; // this is the r_torque_old
      c_history[1] = 0.0; // this is the r_torque_old
      c_history[2] = 0.0; // this is the r_torque_old
    }

    void beginPass(SurfacesIntersectData&, ForceData&, ForceData&){}
    void endPass(SurfacesIntersectData&, ForceData&, ForceData&){}

  private:
    double ** coeffRollFrict;
    int history_offset;
    int shear_offset;
    bool torsion_torque;
    bool spin_rotation;

    // a turn by the angle phi: its cosine and sine, computed once
    struct Turn {
      bool none;
      double c, s;
      explicit Turn(const double phi) : none(phi == 0.0), c(none ? 1.0 : cos(phi)), s(none ? 0.0 : sin(phi)) {}
    };

    // v <- v turned by the angle phi about the unit vector n (Rodrigues)
    static inline void rotateAboutNormal(double * const v, const double * const n, const Turn & turn)
    {
      if (turn.none) return;
      const double c = turn.c, s = turn.s;
      const double ndotv = n[0]*v[0] + n[1]*v[1] + n[2]*v[2];
      const double nxv[3] = { n[1]*v[2] - n[2]*v[1], n[2]*v[0] - n[0]*v[2], n[0]*v[1] - n[1]*v[0] };
      for (int k = 0; k < 3; k++)
        v[k] = v[k]*c + nxv[k]*s + n[k]*ndotv*(1.0 - c);
    }

    inline void calcRollTorque(double (&r_torque)[3],const SurfacesIntersectData & sidata,double reff,double wr1,double wr2,double wr3,const Turn & turn) {

      double wr_tot[3], dr_torque[3];

      const double enx = sidata.en[0];
      const double eny = sidata.en[1];
      const double enz = sidata.en[2];

      const double dt = update->dt; 

      double * const c_history = &sidata.contact_history[history_offset]; // requires Style::TANGENTIAL == TANGENTIAL_HISTORY
      const double rmu= coeffRollFrict[sidata.itype][sidata.jtype];

      if(torsion_torque) {
        // use full relative rotation for rolling torque
        wr_tot[0] = wr1;
        wr_tot[1] = wr2;
        wr_tot[2] = wr3;
      } else {
        // remove normal (torsion) part of relative rotation
        // use only tangential parts for rolling torque
        double wr_n[3];
        const double wr_dot_delta = wr1*enx+ wr2*eny + wr3*enz;
        wr_n[0] = enx * wr_dot_delta;
        wr_n[1] = eny * wr_dot_delta;
        wr_n[2] = enz * wr_dot_delta;
        wr_tot[0] = wr1 - wr_n[0]; // wr_t[0];
        wr_tot[1] = wr2 - wr_n[1]; // wr_t[1];
        wr_tot[2] = wr3 - wr_n[2]; // wr_t[2];
      }

      // spring (reff depends on wall-particle or particle-particle contact)
      const double kr = sidata.kt*reff*reff; 

      vectorScalarMult3D(wr_tot,dt*kr,dr_torque);

      // PFC rrlinear: the stored moment is kept in the current contact plane.
      // Without this, as the contact normal turns, the stored moment gains a
      // component along the normal: a twisting torque that nothing dissipates
      // (it spins grains up). Rotate it back into the plane, keeping its size.
      double m_old[3] = {c_history[0], c_history[1], c_history[2]};
      const double m_old_mag = vectorMag3D(m_old);
      const double m_dot_n = m_old[0]*enx + m_old[1]*eny + m_old[2]*enz;
      m_old[0] -= m_dot_n*enx;
      m_old[1] -= m_dot_n*eny;
      m_old[2] -= m_dot_n*enz;
      const double m_plane_mag = vectorMag3D(m_old);
      if (m_plane_mag > 0.0) {
        const double keep = m_old_mag / m_plane_mag;
        m_old[0] *= keep;
        m_old[1] *= keep;
        m_old[2] *= keep;
      }
      // PFC3D: then turn it with the contact frame's spin about the normal
      rotateAboutNormal(m_old, sidata.en, turn);
      r_torque[0] = m_old[0] + dr_torque[0];
      r_torque[1] = m_old[1] + dr_torque[1];
      r_torque[2] = m_old[2] + dr_torque[2];

      // limit max. torque
      const double r_torque_mag = vectorMag3D(r_torque);
      // cap with the linear (spring) part of the normal force, as PFC does:
      // a contact dashpot (criticalDamping on) does not raise the cap
      const double r_torque_max = fabs(sidata.kn*sidata.deltan)*reff*rmu;
      if(r_torque_mag > r_torque_max)
      {
        //printf("[%d] %e > %e\n", update->ntimestep, r_torque_mag, r_torque_max);
        const double factor = r_torque_max / r_torque_mag;

        r_torque[0] *= factor;
        r_torque[1] *= factor;
        r_torque[2] *= factor;

      } else {
        // nothing to do
      }

      const bool update_history = sidata.computeflag && sidata.shearupdate;
      if (update_history)
      {
          // save rolling torque due to spring
          c_history[0] = r_torque[0];
          c_history[1] = r_torque[1];
          c_history[2] = r_torque[2];
      }

      // dashpot only for the original epsd model

    }
  };
}
}
#endif // ROLLING_MODEL_RRLINEAR_H_
#endif

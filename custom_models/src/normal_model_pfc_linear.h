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
    Derived from: normal_model_hooke_stiffness.h (LIGGGHTS)
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
    Modifications and new code: the burrow-dem authors
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   burrow-dem: PFC-style linear contact with deformability stiffness.

   kn = pi * rbar^2 * E* / L
        particle-particle: rbar = min(R1,R2), L = R1 + R2
        particle-wall:     rbar = R1,         L = R1
   ks = kn / kratio          (PFC's kratio = kn/ks, handed to the tangential
                              model through sidata.kt)
   Fn = kn * deltan  [ - gamma_n * vn  when criticalDamping on ]
   gamma_n = 2 beta_n sqrt(m_eff kn),  gamma_t = 2 beta_s sqrt(m_eff ks)
   Friction cap (sidata.Fn, read by the tangential and rolling models):
        Fn_cap = kn * deltan  if Fn >= 0,  0 if Fn < 0 (dashpot pulling)

   Properties (fix property/global ... peratomtypepair):
     effectiveModulus   E*     (pressure units, > 0)
     stiffnessRatio     kratio (kn/ks, > 0)
     normalDampingRatio, shearDampingRatio  beta_n, beta_s in [0,1]
                        (only with 'criticalDamping on'; off by default as in PFC)
   Settings: criticalDamping on|off, limitForce on|off
   See custom_models/README.md for the equations and references.
------------------------------------------------------------------------- */

#ifdef NORMAL_MODEL
NORMAL_MODEL(PFC_LINEAR,pfc/linear,20)
#else
#ifndef NORMAL_MODEL_PFC_LINEAR_H_
#define NORMAL_MODEL_PFC_LINEAR_H_
#include <algorithm>
#include <cmath>
#include "contact_models.h"
#include "normal_model_base.h"
#include "global_properties.h"

namespace LIGGGHTS {
namespace ContactModels
{
  // property creators with range checks, so that a wrong value stops the run
  // with a message naming the property
  namespace PfcLinearProperties {
    inline MatrixProperty* createEffectiveModulus(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    { return MODEL_PARAMS::createPerTypePairProperty(registry, "effectiveModulus", caller, sanity_checks, 1e-300, 1e300); }
    inline MatrixProperty* createStiffnessRatio(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    { return MODEL_PARAMS::createPerTypePairProperty(registry, "stiffnessRatio", caller, sanity_checks, 1e-6, 1e6); }
    inline MatrixProperty* createNormalDampingRatio(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    { return MODEL_PARAMS::createPerTypePairProperty(registry, "normalDampingRatio", caller, sanity_checks, 0., 1.); }
    inline MatrixProperty* createShearDampingRatio(PropertyRegistry & registry, const char * caller, bool sanity_checks)
    { return MODEL_PARAMS::createPerTypePairProperty(registry, "shearDampingRatio", caller, sanity_checks, 0., 1.); }
  }

  template<>
  class NormalModel<PFC_LINEAR> : public NormalModelBase
  {
  public:
    NormalModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
      NormalModelBase(lmp, hsetup, c),
      emod(NULL),
      kratio(NULL),
      beta_n(NULL),
      beta_s(NULL),
      critical_damping(false),
      limitForce(false)
    {
    }

    void registerSettings(Settings & settings)
    {
      settings.registerOnOff("criticalDamping", critical_damping, false);
      settings.registerOnOff("limitForce", limitForce, false);
    }

    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    void connectToProperties(PropertyRegistry & registry)
    {
      registry.registerProperty("effectiveModulus", &PfcLinearProperties::createEffectiveModulus);
      registry.registerProperty("stiffnessRatio", &PfcLinearProperties::createStiffnessRatio);
      registry.connect("effectiveModulus", emod, "model pfc/linear");
      registry.connect("stiffnessRatio", kratio, "model pfc/linear");
      if (critical_damping) {
        registry.registerProperty("normalDampingRatio", &PfcLinearProperties::createNormalDampingRatio);
        registry.registerProperty("shearDampingRatio", &PfcLinearProperties::createShearDampingRatio);
        registry.connect("normalDampingRatio", beta_n, "model pfc/linear");
        registry.connect("shearDampingRatio", beta_s, "model pfc/linear");
      }
      if (force->cg_active())
        error->cg(FLERR, "model pfc/linear");
    }

    inline double stressStrainExponent() { return 1.; }

    inline void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      if (sidata.contact_flags)
        *sidata.contact_flags |= CONTACT_NORMAL_MODEL;
      const int itype = sidata.itype;
      const int jtype = sidata.jtype;
      const double R1 = sidata.radi;

      // deformability method: A = pi rbar^2, k = A E*/L
      double rbar, L;
      if (sidata.is_wall) {
        rbar = R1;
        L = R1;
      } else {
        const double R2 = sidata.radj;
        rbar = std::min(R1, R2);
        L = R1 + R2;
      }
      const double kn = M_PI * rbar * rbar * emod[itype][jtype] / (L * force->nktv2p);
      const double kt = kn / kratio[itype][jtype];

      double gamman = 0., gammat = 0.;
      if (critical_damping) {
        const double meff = sidata.meff;
        gamman = 2. * beta_n[itype][jtype] * sqrt(meff * kn);
        gammat = 2. * beta_s[itype][jtype] * sqrt(meff * kt);
      }

      const double Fn_linear = kn * sidata.deltan;
      double Fn = Fn_linear - gamman * sidata.vn;
      // the normal force the tangential and rolling caps see (sidata.Fn is
      // read only by them): PFC caps on the linear force, so the dashpot does
      // not raise the cap; a contact pulled apart by its dashpot (net tensile)
      // carries no friction
      const double Fn_cap = (Fn >= 0.0) ? Fn_linear : 0.0;
      if (limitForce && Fn < 0.0)
        Fn = 0.0;

      sidata.Fn = Fn_cap;
      sidata.kn = kn;
      sidata.kt = kt;
      sidata.gamman = gamman;
      sidata.gammat = gammat;

      if (sidata.is_wall) {
        const double Fn_ = Fn * sidata.area_ratio;
        i_forces.delta_F[0] += Fn_ * sidata.en[0];
        i_forces.delta_F[1] += Fn_ * sidata.en[1];
        i_forces.delta_F[2] += Fn_ * sidata.en[2];
      } else {
        i_forces.delta_F[0] += Fn * sidata.en[0];
        i_forces.delta_F[1] += Fn * sidata.en[1];
        i_forces.delta_F[2] += Fn * sidata.en[2];
        j_forces.delta_F[0] -= Fn * sidata.en[0];
        j_forces.delta_F[1] -= Fn * sidata.en[1];
        j_forces.delta_F[2] -= Fn * sidata.en[2];
      }
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
      if (scdata.contact_flags)
        *scdata.contact_flags |= CONTACT_NORMAL_MODEL;
    }

    void beginPass(SurfacesIntersectData&, ForceData&, ForceData&) {}
    void endPass(SurfacesIntersectData&, ForceData&, ForceData&) {}

  protected:
    double ** emod;
    double ** kratio;
    double ** beta_n;
    double ** beta_s;
    bool critical_damping;
    bool limitForce;
  };
}
}
#endif // NORMAL_MODEL_PFC_LINEAR_H_
#endif

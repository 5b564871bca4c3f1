/* ----------------------------------------------------------------------
   burrow-dem: PFC-style linear contact with deformability stiffness.

   kn = pi * rbar^2 * E* / L
        particle-particle: rbar = min(R1,R2), L = R1 + R2
        particle-wall:     rbar = R1,         L = R1
   ks = kn / kratio          (PFC's kratio = kn/ks, handed to the tangential
                              model through sidata.kt)
   Fn = kn * deltan  [ - gamma_n * vn  when criticalDamping on ]
   gamma_n = 2 beta_n sqrt(m_eff kn),  gamma_t = 2 beta_s sqrt(m_eff ks)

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

      double Fn = kn * sidata.deltan - gamman * sidata.vn;
      if (limitForce && Fn < 0.0)
        Fn = 0.0;

      sidata.Fn = Fn;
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

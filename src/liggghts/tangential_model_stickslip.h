/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   LIGGGHTS 3.8 tangential sub-model "stickslip":
     pair_style gran model hooke/stiffness tangential stickslip ...

   PLACEHOLDER.  This file only proves that a new tangential sub-model is
   registered, compiled into LIGGGHTS and selectable from an input script
   (tools/liggghts.sh, tests/liggghts/in.smoke).  Its tangential force is
   ZERO on every contact (what the no_history model gives a head-on contact);
   the Mouraille & Luding law (src/contact_law.h, eqs. 2-8) replaces the body
   of surfacesIntersect() later.  The four history values it declares (the
   spring xi and the stick/slip state) are carried by LIGGGHTS but stay zero.

   Registration: LIGGGHTS' Make.sh greps the line below (it must start the
   line) into style_tangential_model.h; the identifier 3 is free in 3.8.0
   (1 no_history, 2 history, 4 tan_luding; 0 is TANGENTIAL_OFF; ids < 64).
   See src/liggghts/NOTES.md.
------------------------------------------------------------------------- */

#ifdef TANGENTIAL_MODEL
TANGENTIAL_MODEL(TANGENTIAL_STICKSLIP,stickslip,3)
#else
#ifndef GRANWAVE_TANGENTIAL_MODEL_STICKSLIP_H_
#define GRANWAVE_TANGENTIAL_MODEL_STICKSLIP_H_
#include "contact_models.h"
#include "tangential_model_base.h"
#include "global_properties.h"

namespace LIGGGHTS {
namespace ContactModels
{
  template<>
  class TangentialModel<TANGENTIAL_STICKSLIP> : public TangentialModelBase
  {
  public:
    static const int MASK = CM_CONNECT_TO_PROPERTIES | CM_SURFACES_INTERSECT | CM_SURFACES_CLOSE;

    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * cmb) :
      TangentialModelBase(lmp, hsetup, cmb),
      coeffFrict(NULL)
    {
      // newtonflag "1": the value changes sign when the pair is seen from j
      // (a vector along the contact), "0": it does not (a state)
      history_offset = hsetup->add_history_value("stickslip_xi_x", "1");
      hsetup->add_history_value("stickslip_xi_y", "1");
      hsetup->add_history_value("stickslip_xi_z", "1");
      hsetup->add_history_value("stickslip_sliding", "0");
    }

    inline void registerSettings(Settings &) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
      // read now so that an input script needs what the real law will need:
      // fix property/global coefficientFriction peratomtypepair ...
      registry.registerProperty("coeffFrict", &MODEL_PARAMS::createCoeffFrict);
      registry.connect("coeffFrict", coeffFrict, "tangential_model stickslip");
    }

    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData &, ForceData &)
    {
      // keeps the contact (and its history) alive across neighbour-list builds
      if (sidata.contact_flags)
        *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;
      // PLACEHOLDER: no tangential force, no torque, history untouched.
    }

    inline void surfacesClose(SurfacesCloseData & scdata, ForceData &, ForceData &)
    {
      if (scdata.contact_flags)
        *scdata.contact_flags &= ~CONTACT_TANGENTIAL_MODEL;
      if (!scdata.contact_history)
        return;
      double * const h = &scdata.contact_history[history_offset];
      h[0] = h[1] = h[2] = h[3] = 0.0;
    }

    inline void beginPass(SurfacesIntersectData &, ForceData &, ForceData &) {}
    inline void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  private:
    double ** coeffFrict;
    int history_offset;
  };
}
}
#endif // GRANWAVE_TANGENTIAL_MODEL_STICKSLIP_H_
#endif

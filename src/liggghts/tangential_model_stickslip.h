/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   LIGGGHTS 3.8 tangential sub-model "stickslip": the tangential law of
   Mouraille & Luding, J. Stat. Mech. (2006) P07023, eqs. 2-8, with static
   and dynamic friction and a persistent stick/slip state per contact.

     pair_style gran model hooke/stiffness tangential stickslip absolute_damping on
     pair_style gran model hertz tangential stickslip
     fix ID all property/global coefficientFriction peratomtypepair N mus_11 ...
     fix ID all property/global coefficientFrictionDynamic peratomtypepair N mud_11 ...

   The law is src/contact_law.h (granwave::tangential_step, eqs. 2-8, the
   code contact_step of the LAMMPS pair style gran/hooke/stickslip runs), from
   LIGGGHTS' own n, overlap and f_n; this file only maps LIGGGHTS' contact
   data in and out.  kn, kt, gamman, gammat come from the normal model
   (sidata), as for LIGGGHTS' own tangential models: with hertz, per contact,
   kt = 8 G* a (Mindlin's k_t a of gran/hertz/stickslip) and its gammat
   (doc/liggghts.md, "Hertz-Mindlin").  History: the spring xi
   (3 values, negated for the partner) and the state (1 value), the layout of
   contact_law.h.  Differences from LIGGGHTS' tangential history model, all
   from the paper: the spring is incremented (eq. 6), then rotated keeping its
   length (eq. 2); mud sets the sliding force (eqs. 7-8) and re-sticking;
   the lever arms are the radii a_i (eq. 4), not a_i - delta/2; the Coulomb
   limit uses the normal model's |f_n| (eq. 1 with its dashpot when
   limitForce is off; the clipped f_n when it is on).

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
#include "atom.h"
#include "error.h"
#include "update.h"
#include "contact_law.h"
#include "granwave_liggghts.h"

#include <cmath>
#include <vector>

namespace LIGGGHTS {
namespace ContactModels
{
  // mu_d of the paper, per type pair: fix property/global coefficientFrictionDynamic
  inline MatrixProperty *granwaveCreateCoeffFrictDynamic(PropertyRegistry &registry,
                                                                        const char *caller, bool)
  {
    return MODEL_PARAMS::createPerTypePairProperty(registry, "coefficientFrictionDynamic", caller);
  }

  template<>
  class TangentialModel<TANGENTIAL_STICKSLIP> : public TangentialModelBase
  {
  public:
    static const int MASK = CM_CONNECT_TO_PROPERTIES | CM_SURFACES_INTERSECT | CM_SURFACES_CLOSE;

    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * cmb) :
      TangentialModelBase(lmp, hsetup, cmb),
      coeffFrict(NULL),
      coeffFrictDyn(NULL),
      cmb_(cmb)
    {
      // granwave::history_size(SPRING_FRICTION) = 4: xi in 0..2 ("1": negated
      // for the partner, as granwave::partner_history), the state in 3 ("0")
      history_offset = hsetup->add_history_value("stickslip_xi_x", "1");
      hsetup->add_history_value("stickslip_xi_y", "1");
      hsetup->add_history_value("stickslip_xi_z", "1");
      hsetup->add_history_value("stickslip_sliding", "0");
    }

    inline void registerSettings(Settings &) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
      if (cmb_->is_wall())
        error->all(FLERR, "tangential stickslip: wall contacts are not supported "
                          "(hold a layer of particles instead, as examples/ of granwave do)");
      registry.registerProperty("coeffFrict", &MODEL_PARAMS::createCoeffFrict);
      registry.connect("coeffFrict", coeffFrict, "tangential_model stickslip");
      registry.registerProperty("coeffFrictDynamicGranwave", &granwaveCreateCoeffFrictDynamic);
      registry.connect("coeffFrictDynamicGranwave", coeffFrictDyn, "tangential_model stickslip");
      const int n = atom->ntypes;
      for (int i = 1; i <= n; i++)
        for (int j = 1; j <= n; j++) {
          granwave::ContactParams p = {};
          p.mus = coeffFrict[i][j];
          p.mud = coeffFrictDyn[i][j];
          check_coefficients(p, i, j, true);
        }
      checked_.assign((n + 1) * (n + 1), 0);
    }

    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      // keeps the contact (and its history) alive across neighbour-list builds
      if (sidata.contact_flags)
        *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;
      const double mus = coeffFrict[sidata.itype][sidata.jtype];
      if (mus == 0.0) return;    // mud <= mus = 0: no tangential force, nothing to keep
      double * const h = &sidata.contact_history[history_offset];
      const bool update_history = sidata.computeflag && sidata.shearupdate;
      const double *vi = sidata.v_i, *vj = sidata.v_j, *wi = sidata.omega_i, *wj = sidata.omega_j;
      // the law's coefficients, by name: the normal model's (hertz: per contact) and the frictions
      granwave::ContactParams p;
      p.kn = sidata.kn;
      p.gamman = sidata.gamman;
      p.kt = sidata.kt;
      p.gammat = sidata.gammat;
      p.mus = mus;
      p.mud = coeffFrictDyn[sidata.itype][sidata.jtype];
      char &checked = checked_[sidata.itype * (atom->ntypes + 1) + sidata.jtype];
      if (!checked) {    // the first contact of this type pair on this rank
        check_coefficients(p, sidata.itype, sidata.jtype, false);
        checked = 1;
      }
      // eqs. 1, 3, 4 from what LIGGGHTS computed: n = en (from j to i), f_n of
      // the normal model (hooke/stiffness, absolute_damping on: eq. 1), and
      // the tangential velocity with the lever arms a_i (not LIGGGHTS' vtr,
      // whose arms are a_i - delta/2)
      const granwave::Vec3 n = {sidata.en[0], sidata.en[1], sidata.en[2]};
      const granwave::Vec3 vrel = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      const granwave::Vec3 w = granwave::lever_sum(sidata.radi * granwave::Vec3{wi[0], wi[1], wi[2]}, sidata.radj,
                                                   {wj[0], wj[1], wj[2]});
      const granwave::Vec3 vt = granwave::surface_tangential_velocity(vrel, sidata.vn, n, w);
      const granwave::Kinematics k = {n.x, n.y, n.z, sidata.deltan, sidata.Fn, vt.x, vt.y, vt.z};
      // not updating (setup, run 0): the force of the stored spring, no increment
      const double dt = update_history ? update->dt : 0.0;
      granwave::ContactStep c;
      if (p.kt > 0.0) {
        granwave::tangential_step<granwave::SPRING_FRICTION>(p, k, granwave::load_history<granwave::SPRING_FRICTION>(h), dt, c);
        if (update_history) granwave::store_history<granwave::SPRING_FRICTION>(h, c.next);
      } else {
        // kt = 0: the dashpot law, no spring (as the LAMMPS style's model choice)
        // (the 4 slots keep the spring layout: the spring stays 0)
        const granwave::TangentialState stored = granwave::load_history<granwave::SPRING_FRICTION>(h);
        granwave::tangential_step<granwave::DASHPOT_FRICTION>(p, k, stored, dt, c);
        if (update_history) granwave::store_history<granwave::SPRING_FRICTION>(h, c.next);
      }
      // f_t on i, -f_t on j; torques -a_i n x f_t and -a_j n x f_t (eq. 4)
      i_forces.delta_F[0] += c.ft.x;
      i_forces.delta_F[1] += c.ft.y;
      i_forces.delta_F[2] += c.ft.z;
      i_forces.delta_torque[0] += -sidata.radi * c.nxf.x;
      i_forces.delta_torque[1] += -sidata.radi * c.nxf.y;
      i_forces.delta_torque[2] += -sidata.radi * c.nxf.z;
      j_forces.delta_F[0] -= c.ft.x;
      j_forces.delta_F[1] -= c.ft.y;
      j_forces.delta_F[2] -= c.ft.z;
      j_forces.delta_torque[0] += -sidata.radj * c.nxf.x;
      j_forces.delta_torque[1] += -sidata.radj * c.nxf.y;
      j_forces.delta_torque[2] += -sidata.radj * c.nxf.z;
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
    // Where LIGGGHTS takes a coefficient of the law's table (MOURAILLE_LUDING_LAW)
    // from: the frictions are fix property/global values, the rest the normal model's.
    static const char *property_of(double granwave::ContactParams::*field)
    {
      if (field == &granwave::ContactParams::mus) return "coefficientFriction";
      if (field == &granwave::ContactParams::mud) return "coefficientFrictionDynamic";
      return nullptr;
    }

    // The table's rule for every coefficient (finite, >= 0) and mud <= mus; at
    // setup (frictions: error->all) or at a type pair's first contact (what
    // the normal model computed, on the rank that has the contact: fail_one).
    void check_coefficients(const granwave::ContactParams &p, int i, int j, bool frictions)
    {
      const granwave::LawDescriptor &law = granwave::MOURAILLE_LUDING_LAW;
      for (int c = 0; c < law.count; c++) {
        const double v = p.*law.coefficients[c].field;
        const char *property = property_of(law.coefficients[c].field);
        if ((property != nullptr) != frictions || (std::isfinite(v) && v >= 0.0)) continue;
        if (frictions)
          granwave_liggghts::fail(error, FLERR, "tangential stickslip: {} {} {} = {} must be finite and >= 0",
                                  property, i, j, v);
        granwave_liggghts::fail_one(lmp, FLERR,
                                    "tangential stickslip: the normal model gives {} = {} {} for types {} {}, "
                                    "which must be finite and >= 0 (model hertz: kn = 4/3 Y* a, kt = 8 G* a from "
                                    "youngsModulus and poissonsRatio)",
                                    law.coefficients[c].name, v, law.coefficients[c].unit, i, j);
      }
      if (frictions && !granwave::coefficients_consistent(p))
        granwave_liggghts::fail(error, FLERR,
                                "tangential stickslip: coefficientFrictionDynamic {} {} = {} must be <= "
                                "coefficientFriction ({})",
                                i, j, p.mud, p.mus);
    }

    std::vector<char> checked_;    // per type pair: coefficients checked (flat, (ntypes+1)^2)
    double ** coeffFrict;
    double ** coeffFrictDyn;
    int history_offset;
    class ContactModelBase * cmb_;
  };
}
}
#endif // GRANWAVE_TANGENTIAL_MODEL_STICKSLIP_H_
#endif

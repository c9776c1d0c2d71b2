/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hertz/stickslip: Hertz-Mindlin stiffnesses, Tsuji damping
   and the stick/slip law of Mouraille & Luding 2006, eqs. 2-8.
------------------------------------------------------------------------- */

#include "pair_gran_hertz_stickslip.h"


using namespace LAMMPS_NS;
using granwave::HertzParams;

PairGranwaveHertzStickslip::PairGranwaveHertzStickslip(LAMMPS *lmp) :
    PairGranwaveLaw<granwave::HertzLaw>(lmp, "pair_style gran/hertz/stickslip", "pair_coeff gran/hertz/stickslip")
{
}

/* ----------------------------------------------------------------------
   The setup report: a Hertz contact has no single duration, and the
   stability estimate linearises it at the current overlaps
   (HertzLaw::linearised: (3/2) kn a, kt a, eta, xgammat eta).
------------------------------------------------------------------------- */

std::string PairGranwaveHertzStickslip::type_pair_report(int i, int j, double mij)
{
  const HertzParams &p = at(i, j);
  return fmt::format("  types {} {}: m_ij = {:.6g}, restitution e = {:.6g} (Tsuji alpha = {:.17g}); "
                     "the contact duration depends on the impact speed v: 2.9432 delta_max/v, "
                     "delta_max = (5 m_ij v^2/(4 kn sqrt(R_ij)))^(2/5) without damping\n",
                     i, j, mij, p.restitution, p.alpha);
}

const char *PairGranwaveHertzStickslip::stiffness_note() const
{
  return " (Hertz: tangent stiffnesses (3/2) kn a and kt a at the current overlaps)";
}


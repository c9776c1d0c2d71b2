/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hertz/stickslip: the Hertz-Mindlin normal and tangential
   stiffnesses with Tsuji's damping, and the stick/slip tangential law of
   Mouraille & Luding 2006, eqs. 2-8.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_PAIR_GRAN_HERTZ_STICKSLIP_H
#define GRANWAVE_PAIR_GRAN_HERTZ_STICKSLIP_H

#include "pair_granwave_law.h"

namespace LAMMPS_NS {

// granwave::HertzLaw in the machinery and force loops of gran/hooke/stickslip;
// its own: the setup report's lines
class PairGranwaveHertzStickslip : public PairGranwaveLaw<granwave::HertzLaw> {
 public:
  PairGranwaveHertzStickslip(class LAMMPS *);

 protected:
  std::string type_pair_report(int itype, int jtype, double mij) override;
  const char *stiffness_note() const override;
};

}    // namespace LAMMPS_NS

#endif

/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hertz/stickslip: the Hertz-Mindlin normal and tangential
   stiffnesses with Tsuji's damping, and the stick/slip tangential law of
   Mouraille & Luding 2006, eqs. 2-8.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_PAIR_GRAN_HERTZ_STICKSLIP_H
#define GRANWAVE_PAIR_GRAN_HERTZ_STICKSLIP_H

#include "pair_gran_hooke_stickslip.h"

namespace LAMMPS_NS {

// The machinery and force loops of gran/hooke/stickslip (cutoffs, history,
// restart, reports; scalar and batched loops) with the law granwave::HertzLaw.
class PairGranwaveHertzStickslip : public PairGranwaveHookeStickslip {
 public:
  PairGranwaveHertzStickslip(class LAMMPS *);
  void compute(int, int) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;
  double single(int, int, int, int, double, double, double, double &) override;

 protected:
  std::vector<granwave::HertzParams> hertz;    // (ntypes+1)^2, symmetric after init_one
  granwave::HertzParams &hertz_law(int itype, int jtype) { return hertz[itype * (atom_ntypes + 1) + jtype]; }
  void allocate() override;
  void derive_linear_table();

  granwave::ContactParams stability_coefficients(int i, int j, double rsq) override;
  std::string type_pair_report(int itype, int jtype, double mij) override;
  const char *stiffness_note() const override;
};

}    // namespace LAMMPS_NS

#endif

/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   A pair style of a contact law other than the paper's: the machinery and
   force loops of gran/hooke/stickslip with the law's policy LAW
   (contact_law.h: its coefficients, descriptor, terms and energy).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_PAIR_GRANWAVE_LAW_H
#define GRANWAVE_PAIR_GRANWAVE_LAW_H

#include "pair_gran_hooke_stickslip.h"

namespace LAMMPS_NS {

template <class LAW> class PairGranwaveLaw : public PairGranwaveHookeStickslip {
  using Base = PairGranwaveHookeStickslip;

 public:
  using Params = typename LAW::Params;
  PairGranwaveLaw(class LAMMPS *lmp, const char *style, const char *coeff_command) : Base(lmp)
  {
    style_name = style;
    coeff_name = coeff_command;
  }
  void compute(int eflag, int vflag) override
  {
    begin_force_pass(eflag, vflag);
    force_loops<LAW>(table.data());
    end_force_pass();
  }
  void coeff(int narg, char **arg) override
  {
    coeff_of<LAW>(table, narg, arg);
    derive_linear_table();
  }
  void init_style() override
  {
    mix_of<LAW>(table);
    derive_linear_table();
    Base::init_style();
  }
  double init_one(int i, int j) override
  {
    const double cut = Base::init_one(i, j);
    at(i, j) = at(j, i) = LAW::prepared(at(i, j));
    return cut;
  }
  void write_restart(FILE *fp) override { write_law_restart(fp, LAW::descriptor(), table); }
  void read_restart(FILE *fp) override
  {
    read_law_restart(fp, LAW::descriptor(), table);
    for (auto &p : table) p = LAW::prepared(p);
    derive_linear_table();
  }
  void write_data(FILE *fp) override { write_law_data(fp, LAW::descriptor(), table); }
  void write_data_all(FILE *fp) override { write_law_data_all(fp, LAW::descriptor(), table); }
  double single(int i, int j, int itype, int jtype, double rsq, double, double, double &fforce) override
  {
    return single_of<LAW>(table, i, j, itype, jtype, rsq, fforce);
  }
  double memory_usage() override { return Base::memory_usage() + (double) table.capacity() * sizeof(Params); }

 protected:
  std::vector<Params> table;    // (ntypes+1)^2, symmetric after init_one
  Params &at(int itype, int jtype) { return table[itype * (atom_ntypes + 1) + jtype]; }
  void allocate() override
  {
    Base::allocate();
    table.assign((atom_ntypes + 1) * (atom_ntypes + 1), Params{});
  }
  // the table the shared machinery reads: the model choice and the friction warnings
  void derive_linear_table()
  {
    for (int i = 0; i <= atom_ntypes; i++)
      for (int j = 0; j <= atom_ntypes; j++) law(i, j) = LAW::linear_view(at(i, j));
  }
  granwave::ContactParams stability_coefficients(int i, int j, double rsq) override
  {
    return stability_of<LAW>(table, i, j, rsq);
  }
};

}    // namespace LAMMPS_NS

#endif

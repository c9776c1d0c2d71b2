/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hertz/stickslip: Hertz-Mindlin stiffnesses, Tsuji damping
   and the stick/slip law of Mouraille & Luding 2006, eqs. 2-8.
------------------------------------------------------------------------- */

#include "pair_gran_hertz_stickslip.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using granwave::ContactParams;
using granwave::HertzParams;
using granwave::TangentialState;
using granwave::Vec3;

static const granwave::LawDescriptorOf<HertzParams> &HERTZ = granwave::HERTZ_MINDLIN_LAW;

PairGranwaveHertzStickslip::PairGranwaveHertzStickslip(LAMMPS *lmp) : PairGranwaveHookeStickslip(lmp)
{
  style_name = "pair_style gran/hertz/stickslip";
  coeff_name = "pair_coeff gran/hertz/stickslip";
}

void PairGranwaveHertzStickslip::allocate()
{
  PairGranwaveHookeStickslip::allocate();
  hertz.assign((atom_ntypes + 1) * (atom_ntypes + 1), HertzParams{});
}

// the table the shared machinery reads: model choice (kt, xgammat, mus) and the
// friction warnings, with xgammat in gammat's place
void PairGranwaveHertzStickslip::derive_linear_table()
{
  for (int i = 0; i <= atom_ntypes; i++)
    for (int j = 0; j <= atom_ntypes; j++) {
      const HertzParams &h = hertz_law(i, j);
      law(i, j) = ContactParams{h.kn, 0.0, h.kt, h.xgammat, h.mus, h.mud};
    }
}

/* ----------------------------------------------------------------------
   pair_coeff I J kn e kt xgammat mus mud [cutoff C]
   pair_coeff I J kn K e E [kt K] [xgammat X] [mu M | mus M mud M] [cutoff C]
------------------------------------------------------------------------- */

void PairGranwaveHertzStickslip::coeff(int narg, char **arg)
{
  int ilo, ihi, jlo, jhi;
  coeff_pairs(narg, arg, ilo, ihi, jlo, jhi);
  HertzParams p;
  double cutoff;
  parse_law(HERTZ, narg - 2, &arg[2], p, cutoff);
  p = granwave::hertz_prepared(p);
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      hertz_law(i, j) = p;
      cut_type[i * (atom_ntypes + 1) + j] = cutoff;
      setflag[i][j] = 1;
    }
  derive_linear_table();
}

void PairGranwaveHertzStickslip::init_style()
{
  // mixed pairs: geometric means of I,I and J,J (as LAMMPS granular's hertz)
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = i + 1; j <= atom_ntypes; j++)
      if (!setflag[i][j] && setflag[i][i] && setflag[j][j])
        hertz_law(i, j) = granwave::hertz_prepared(granwave::mixed(HERTZ, hertz_law(i, i), hertz_law(j, j)));
  derive_linear_table();
  PairGranwaveHookeStickslip::init_style();
}

double PairGranwaveHertzStickslip::init_one(int i, int j)
{
  const double cut = PairGranwaveHookeStickslip::init_one(i, j);
  hertz_law(i, j) = granwave::hertz_prepared(hertz_law(i, j));
  hertz_law(j, i) = hertz_law(i, j);
  return cut;
}

/* ---------------------------------------------------------------------- */

void PairGranwaveHertzStickslip::write_restart(FILE *fp)
{
  write_law_restart(fp, HERTZ, hertz);
}

void PairGranwaveHertzStickslip::read_restart(FILE *fp)
{
  read_law_restart(fp, HERTZ, hertz);
  for (auto &h : hertz) h = granwave::hertz_prepared(h);
  derive_linear_table();
}

void PairGranwaveHertzStickslip::write_data(FILE *fp)
{
  write_law_data(fp, HERTZ, hertz);
}

void PairGranwaveHertzStickslip::write_data_all(FILE *fp)
{
  write_law_data_all(fp, HERTZ, hertz);
}

/* ----------------------------------------------------------------------
   Stability estimate of report_timescales(): a Hertz contact linearised at
   its current overlap, tangent stiffness (3/2) kn a normal and kt a
   tangential, dashpots eta and xgammat eta (Tsuji's prefactor).
------------------------------------------------------------------------- */

ContactParams PairGranwaveHertzStickslip::stability_coefficients(int i, int j, double rsq)
{
  const HertzParams &p = hertz_law(atom->type[i], atom->type[j]);
  const double radi = atom->radius[i], radj = atom->radius[j];
  const double overlap = radi + radj - sqrt(rsq);
  const double a = granwave::contact_radius(granwave::effective_radius(radi, radj), overlap);
  const double mij = atom->rmass[i] * atom->rmass[j] / (atom->rmass[i] + atom->rmass[j]);
  const double eta =
      granwave::tsuji_prefactor(p.alpha, mij, p.kn, a);
  return {granwave::hertz_tangent_stiffness(p.kn, a), eta, p.kt * a, p.xgammat * eta, p.mus, p.mud};
}

std::string PairGranwaveHertzStickslip::type_pair_report(int i, int j, double mij)
{
  const HertzParams &p = hertz_law(i, j);
  return fmt::format("  types {} {}: m_ij = {:.6g}, restitution e = {:.6g} (Tsuji alpha = {:.17g}); "
                     "the contact duration depends on the impact speed v: 2.9432 delta_max/v, "
                     "delta_max = (5 m_ij v^2/(4 kn sqrt(R_ij)))^(2/5) without damping\n",
                     i, j, mij, p.restitution, p.alpha);
}

const char *PairGranwaveHertzStickslip::stiffness_note() const
{
  return " (Hertz: tangent stiffnesses (3/2) kn a and kt a at the current overlaps)";
}

/* ---------------------------------------------------------------------- */

void PairGranwaveHertzStickslip::compute(int eflag, int vflag)
{
  begin_force_pass(eflag, vflag);
  force_loops<granwave::HertzLaw>(hertz.data());
  end_force_pass();
}

/* ----------------------------------------------------------------------
   The law at the current positions, velocities and stored state, not
   changed (dt = 0: the stored spring).  svector as gran/hooke/stickslip:
   fn, overlap, ft (3), |ft|, sliding.  Returns the elastic energy.
------------------------------------------------------------------------- */

double PairGranwaveHertzStickslip::single(int i, int j, int itype, int jtype, double rsq, double, double,
                                          double &fforce)
{
  for (int m = 0; m < single_extra; m++) svector[m] = 0.0;
  fforce = 0.0;
  const double radi = atom->radius[i], radj = atom->radius[j];
  const double radsum = radi + radj;
  if (rsq >= radsum * radsum || rsq == 0.0) return 0.0;
  const double *rmass = atom->rmass;
  const HertzParams &p = hertz_law(itype, jtype);
  const double *h = single_history(i, j);
  const Vec3 zero = {0.0, 0.0, 0.0};
  const granwave::ContactInput in = single_input(i, j, rsq);
  const double reff = granwave::effective_radius(radi, radj);
  const double mij = rmass[i] * rmass[j] / (rmass[i] + rmass[j]);
  TangentialState stored = {zero, 0.0};
  granwave::HertzContactStep hc;
  if (model == SPRING_FRICTION) {
    if (h) stored = granwave::load_history<SPRING_FRICTION>(h);
    hc = granwave::hertz_contact_step<SPRING_FRICTION>(p, in, reff, mij, stored, 0.0);
  } else if (model == DASHPOT_FRICTION) {
    if (h) stored = granwave::load_history<DASHPOT_FRICTION>(h);
    hc = granwave::hertz_contact_step<DASHPOT_FRICTION>(p, in, reff, mij, stored, 0.0);
  } else {
    hc = granwave::hertz_contact_step<FRICTIONLESS>(p, in, reff, mij, stored, 0.0);
  }
  const granwave::ContactStep &c = hc.step;
  fforce = c.k.fn / sqrt(rsq);
  svector[0] = c.k.fn;
  svector[1] = c.k.overlap;
  if (model != FRICTIONLESS) {
    svector[2] = c.ft.x;
    svector[3] = c.ft.y;
    svector[4] = c.ft.z;
    svector[5] = sqrt(granwave::norm2(c.ft));
    svector[6] = stored.sliding;
  }
  return granwave::hertz_energy(p, hc.a, c.k.overlap, c.spring);
}

/* -*- c++ -*- ----------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hooke/stickslip: Mouraille & Luding 2006, eqs. 1-8.
------------------------------------------------------------------------- */

#ifndef GRANWAVE_PAIR_GRAN_HOOKE_STICKSLIP_H
#define GRANWAVE_PAIR_GRAN_HOOKE_STICKSLIP_H

#include "contact_law.h"
#include "pair.h"

#include "granwave_lammps_compat.h"

#include <string>
#include <vector>

// A second force loop for CPUs with AVX2 and FMA (GCC on x86-64), chosen at run time.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(GRANWAVE_NO_DISPATCH)
#define GRANWAVE_X86_64_V3 1
#define GRANWAVE_TARGET_AVX2 __attribute__((target("avx2,fma")))
// and a third batched loop for CPUs with AVX-512 (eight doubles per instruction)
#define GRANWAVE_TARGET_AVX512 \
  __attribute__((target("avx512f,avx512dq,avx512vl,avx512bw,avx512cd,avx2,fma,prefer-vector-width=512")))
#else
#define GRANWAVE_X86_64_V3 0
#define GRANWAVE_TARGET_AVX2
#define GRANWAVE_TARGET_AVX512
#endif

namespace LAMMPS_NS {

class PairGranwaveHookeStickslip : public Pair {
 public:
  PairGranwaveHookeStickslip(class LAMMPS *);
  ~PairGranwaveHookeStickslip() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override {}
  void read_restart_settings(FILE *) override {}
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;
  void reset_dt() override;
  double single(int, int, int, int, double, double, double, double &) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
#if LAMMPS_VERSION_NUMBER >= 20220324
  void transfer_history(double *, double *, int, int) override;
#else
  void transfer_history(double *, double *) override;
#endif
  double memory_usage() override;
  void *extract(const char *, int &) override;
#if GRANWAVE_PAIR_HAS_RADII2CUT
  double atom2cut(int) override;
  double radii2cut(double, double) override;
#endif

  // Model chosen from the coefficients: what the scene needs, no more.
  enum Model {
    FRICTIONLESS = granwave::FRICTIONLESS,
    DASHPOT_FRICTION = granwave::DASHPOT_FRICTION,
    SPRING_FRICTION = granwave::SPRING_FRICTION
  };
  // pair_style ... loop: which force loop runs (auto: batched for one atom type)
  enum Loop { LOOP_AUTO, LOOP_BATCHED, LOOP_SCALAR };
  // What a force pass tallies besides forces and torques.
  enum Tally { EV_NONE = 0, EV_GENERIC = 1, EV_VATOM = 2, EV_GLOBAL = 3 };

 protected:
  // the style's names in messages (gran/hertz/stickslip sets its own)
  const char *style_name = "pair_style gran/hooke/stickslip";
  const char *coeff_name = "pair_coeff gran/hooke/stickslip";

  // (ntypes+1)^2, symmetric after init_one; gran/hertz/stickslip: what the
  // model choice and the friction warnings read (kn, 0, kt, xgammat, mus, mud)
  std::vector<granwave::ContactParams> coeffs;
  granwave::ContactParams &law(int itype, int jtype) { return coeffs[itype * (atom_ntypes + 1) + jtype]; }

  int atom_ntypes;
  double dt;
  int model;           // Model
  int loop_request = LOOP_AUTO;    // Loop
  // every type pair has the coefficients of type pair 1,1 (found at each setup): the
  // batched loop, which holds one set of coefficients, applies
  bool one_law = false;
  int size_history;    // 0, 1 (state) or 4 (spring + state)

  // Cutoffs, as the stock granular styles: the sum of the largest radii of the
  // two types (atoms present, and what fix pour / fix deposit will insert),
  // unless set by pair_style (global) or pair_coeff ... cutoff (per type pair).
  double cutoff_global;           // -1: automatic
  std::vector<double> cut_type;    // (ntypes+1)^2, -1: automatic
  std::vector<double> cut_pair;    // (ntypes+1)^2, cutoff init_one returned, -1: not ours
  double cut_pair_min = -1.0;      // the smallest of them (init_one), -1: none yet
  std::vector<double> maxrad;     // per type, 0: no radius known
  bool radii_may_change = false;          // fix adapt: check the radii every step
  std::vector<double> radius_scratch;    // 2 (ntypes+1): largest local, local+ghost radius
  void check_radii_fit_cutoffs();

  double reported_dt;    // dt at which timescales were last reported
  std::vector<double> stiffness_sum;    // per atom, 24 values: see report_timescales()

  class FixDummy *fix_dummy;
  class FixGranwaveNeighHistory *fix_history;

  virtual void allocate();
  int choose_model() const;
  // the force loops of a normal law LAW (granwave::LinearLaw, granwave::HertzLaw)
  // over its coefficient table: the scalar loop and the batched one (one type)
  template <class LAW> void force_loops(const typename LAW::Params *table);
  template <class LAW> bool table_is_one_law(const typename LAW::Params *table) const;
  template <class LAW, int MODEL, int NEWTON, int EVFLAG, int ONETYPE> void eval(const typename LAW::Params *);
  template <class LAW, int MODEL, int NEWTON, int EVFLAG, int ONETYPE>
  GRANWAVE_TARGET_AVX2 void eval_v3(const typename LAW::Params *);    // AVX2 + FMA, chosen at run time
  template <class LAW, int MODEL, int NEWTON, int EVFLAG> void eval_batch(const typename LAW::Params *);
  template <class LAW, int MODEL, int NEWTON, int EVFLAG>
  GRANWAVE_TARGET_AVX2 void eval_batch_v3(const typename LAW::Params *);
  template <class LAW, int MODEL, int NEWTON, int EVFLAG>
  GRANWAVE_TARGET_AVX512 void eval_batch_v4(const typename LAW::Params *);
  void report_timescales();
  // what report_timescales() reads of the law (the linear law: its type pair's coefficients)
  virtual granwave::ContactParams stability_coefficients(int i, int j, double rsq);
  virtual std::string type_pair_report(int itype, int jtype, double mij);
  virtual const char *stiffness_note() const { return ""; }
  // a dilute list's pairs i, j, jj in list order, made again with the list, for the
  // loops that run over them (flat_pairs_of in the force loop's kernel)
  struct FlatPairs {
    std::vector<int> ij;
    // each pair's touch flag (fix history's pages), for a list the batched loop branches on
    // (fewer than FLAT_FILTER_CONTACTS of its pairs in contact): made by its first pass
    // over the list (flat_touch_of), empty until then
    std::vector<int *> touch;
    // the list they were made of: Neighbor::ncalls, which counts the builds of one run
    // (each run's init resets it), -1 = made again at the next pass
    bigint ncalls = -1;
    bool dilute = false;             // fewer than FLAT_PAIRS_PER_ATOM pairs per atom: run over its pairs
    bool either = false;             // up to FLAT_PAIRS_PER_ATOM_MAX: the batched loop times both (LoopTrial)
    double contact_fraction = 0.0;   // of the pairs in contact when the list was new (copied lists only)
  } flat_pairs;
  // The batched loop over the pairs or over the atoms of a list of FLAT_PAIRS_PER_ATOM to
  // FLAT_PAIRS_PER_ATOM_MAX pairs per atom: the same batches, so the same results bit for
  // bit, but which is faster depends on the scene (a flow: the pairs; a packing at rest,
  // whose pattern of contacts the branch predictor learns: the atoms).  Each is timed on a
  // block of TRIAL_PASSES passes (the shortest kept), the faster run until the next trial,
  // FIRST_INTERVAL passes later, twice as long each time the choice stays (to MAX_INTERVAL).
  struct LoopTrial {
    static constexpr int TRIAL_PASSES = 8, FIRST_INTERVAL = 64, MAX_INTERVAL = 4096;
    int left = 2 * TRIAL_PASSES;    // passes of the trial still to run; 0: decided
    int since = 0;                  // passes since the decision
    int interval = FIRST_INTERVAL;  // passes from a decision to the next trial
    bool pairs = true;              // the decision
    double best[2] = {0.0, 0.0};    // the shortest pass of each (over the atoms, over the pairs), s
    int forced = -1;                // GRANWAVE_LIST_LOOP: 0 atoms, 1 pairs, -1 timed
    bool over_pairs();              // the loop of this pass
    void timed(bool pairs_loop, double seconds);
  } loop_trial;
  // the last batch had a quarter or more of its contacts sliding or of large tilt: the next
  // starts with the pass that does them (granwave::batch_force; the same results either way)
  bool batch_mostly_rare = false;
  void count_contacts();    // pvector: sliding contacts, contacts, scalar-law contacts
  double scalar_law_census = -1.0;    // the batched loop's fallbacks on an energy step; -1: scalar loop
  bool loop_census = false;    // this pass's loop set pvector itself (batched, energy step of a run)
  void warn_friction_settings();
  double dtcrit_estimate = 0.0;    // of the last setup report, 0 if none
  // laws whose stiffness grows with the overlap (Hertz): the stiffest single
  // contact of the last force pass, (omega^2)^2, against the omega^2 at which dt
  // passes the setup estimate scaled with it (warned once a run)
  double contact_rate2_max = 0.0;
  double stiffening_limit = 0.0, setup_contact_rate = 0.0;
  bool stiffening_warned = false;
  void check_stiffening();
  bool dtcrit_by_damping = false;    // the dashpots, not the springs, set it
  int coeff_generation = 0, reported_generation = -1;    // pair_coeff calls, at the last report
  void error_one(const std::string &);
  __attribute__((noinline, cold)) void coincident(int, int);
  void begin_force_pass(int, int);    // compute(): before and after the loop
  void end_force_pass();
  const double *single_history(int, int) const;                  // for single()
  granwave::ContactInput single_input(int, int, double) const;    // for single()
  __attribute__((noinline, cold)) void unstable_contact(int, int, double);
  // pair_coeff, mixing, single(), stability estimates, restart files and data
  // files of a law, from its policy and descriptor (granwave::LinearLaw, ...)
  template <class LAW> void coeff_of(std::vector<typename LAW::Params> &, int, char **);
  template <class LAW> void mix_of(std::vector<typename LAW::Params> &);
  template <class LAW>
  double single_of(const std::vector<typename LAW::Params> &, int, int, int, int, double, double &);
  template <class LAW>
  granwave::ContactParams stability_of(const std::vector<typename LAW::Params> &, int, int, double);
  void coeff_pairs(int narg, char **arg, int &ilo, int &ihi, int &jlo, int &jhi);
  template <class P> void parse_law(const granwave::LawDescriptorOf<P> &, int, char **, P &, double &);
  template <class P> void write_law_restart(FILE *, const granwave::LawDescriptorOf<P> &, std::vector<P> &);
  template <class P> void read_law_restart(FILE *, const granwave::LawDescriptorOf<P> &, std::vector<P> &);
  template <class P> void write_law_data(FILE *, const granwave::LawDescriptorOf<P> &, std::vector<P> &);
  template <class P> void write_law_data_all(FILE *, const granwave::LawDescriptorOf<P> &, std::vector<P> &);
};

}    // namespace LAMMPS_NS

#endif

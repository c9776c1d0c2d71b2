/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   pair_style gran/hooke/stickslip: Mouraille & Luding 2006, eqs. 1-8.
------------------------------------------------------------------------- */

#include "pair_gran_hooke_stickslip.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_dummy.h"
#include "fix_neigh_history_granwave.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include "granwave_args.h"
#include "granwave_lammps_compat.h"

using granwave_args::parse_double;

#include <cmath>
#include <chrono>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using granwave::ContactParams;
using granwave::TangentialState;
using granwave::Vec3;

// The environment variable GRANWAVE_ISA = baseline | avx2 caps the instruction
// set chosen at run time (for tests and comparisons); unset: the best the CPU has.
enum { ISA_BASELINE, ISA_AVX2, ISA_ANY, ISA_UNKNOWN };
static int isa_cap()
{
  const char *cap = getenv("GRANWAVE_ISA");
  if (!cap || !*cap) return ISA_ANY;
  if (strcmp(cap, "baseline") == 0) return ISA_BASELINE;
  if (strcmp(cap, "avx2") == 0) return ISA_AVX2;
  return ISA_UNKNOWN;
}
#if GRANWAVE_X86_64_V3
static bool isa_allowed(const char *isa)
{
  const int cap = isa_cap();
  return cap == ISA_ANY || (cap == ISA_AVX2 && strcmp(isa, "avx2") == 0);
}
static bool cpu_has_avx2_fma()
{
  __builtin_cpu_init();    // may run before libgcc's own constructor
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && isa_allowed("avx2");
}
static const bool use_v3 = cpu_has_avx2_fma();
static bool cpu_has_avx512()
{
  __builtin_cpu_init();
  return use_v3 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512cd") && isa_allowed("avx512");
}
static const bool use_v4 = cpu_has_avx512();
// the instruction set of code built without a target attribute (the Hertz loop)
// the scalar loop has no AVX-512 build: eval_v3 serves it there
static const char *force_loop_isa(bool batched)
{
  return use_v4 && batched ? "AVX-512" : use_v3 ? "AVX2/FMA" : "x86-64 baseline";
}
#else
static const char *force_loop_isa(bool) { return "generic"; }
#endif
// a value of GRANWAVE_ISA other than avx2 or baseline is named in the setup report
static std::string isa_request_note()
{
  if (isa_cap() != ISA_UNKNOWN) return "";
  return fmt::format(" (GRANWAVE_ISA='{}' ignored: give avx2 or baseline)", getenv("GRANWAVE_ISA"));
}

// GRANWAVE_LIST_LOOP = atoms | pairs fixes the batched loop's choice for lists of
// FLAT_PAIRS_PER_ATOM to FLAT_PAIRS_PER_ATOM_MAX pairs per atom (for tests and
// comparisons: the results are the same); unset: the faster, timed (LoopTrial).
static int list_loop_request()
{
  const char *loop = getenv("GRANWAVE_LIST_LOOP");
  if (!loop || !*loop) return -1;
  if (strcmp(loop, "atoms") == 0) return 0;
  if (strcmp(loop, "pairs") == 0) return 1;
  return -2;
}
static std::string list_loop_note()
{
  const int request = list_loop_request();
  if (request == -1) return "";
  if (request == -2) return fmt::format(" (GRANWAVE_LIST_LOOP='{}' ignored: give atoms or pairs)", getenv("GRANWAVE_LIST_LOOP"));
  return fmt::format(" (GRANWAVE_LIST_LOOP={})", request ? "pairs" : "atoms");
}

bool PairGranwaveHookeStickslip::LoopTrial::over_pairs()
{
  if (forced >= 0) return forced == 1;
  if (left == 0 && ++since >= interval) {    // the scene may have changed: time both again
    left = 2 * TRIAL_PASSES;
    since = 0;
    best[0] = best[1] = 0.0;
  }
  // the atoms' block first, then the pairs': a block lets the branch predictor learn its loop
  return left > 0 ? left <= TRIAL_PASSES : pairs;
}

void PairGranwaveHookeStickslip::LoopTrial::timed(bool pairs_loop, double seconds)
{
  if (forced >= 0 || left == 0) return;
  double &shortest = best[pairs_loop ? 1 : 0];
  if (shortest == 0.0 || seconds < shortest) shortest = seconds;
  if (--left > 0) return;
  const bool before = pairs;
  pairs = best[1] < best[0];
  // the same choice again: time them less often
  interval = pairs == before ? MIN(2 * interval, MAX_INTERVAL) : FIRST_INTERVAL;
}

static double seconds_now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

#if defined(__GNUC__)
#define _noalias __restrict
#else
#define _noalias
#endif

static const granwave::LawDescriptor &LAW = granwave::MOURAILLE_LUDING_LAW;
static const int NSTIFF = 24;    // per-atom 3x3 sums: stiffness and damping, translation and rotation
static const int RESTART_FORMAT = 2;    // 2: coefficients, then cutoffs


// instability guard: a contact overlapping by more than this fraction of the
// smaller radius means the integration has gone unstable (doc/theory.md, "Critical time step")
static const double UNSTABLE_OVERLAP = 0.5;
/* ---------------------------------------------------------------------- */

PairGranwaveHookeStickslip::PairGranwaveHookeStickslip(LAMMPS *lmp) :
    Pair(lmp), atom_ntypes(0), dt(0.0), model(FRICTIONLESS), size_history(0), cutoff_global(-1.0),
    reported_dt(-1.0), fix_history(nullptr)
{
  single_enable = 1;
  no_virial_fdotr_compute = 1;
  finitecutflag = 1;
  loop_trial.forced = MAX(list_loop_request(), -1);    // an unknown value: timed (named in the report)
  restartinfo = 1;
  writedata = 1;
  single_extra = 7;
  svector = new double[single_extra];
  // compute pair gran/hooke/stickslip: [1] sliding contacts, [2] contacts,
  // [3] contacts done by the scalar law
  nextra = 3;
  pvector = new double[nextra];
  pvector[0] = pvector[1] = pvector[2] = 0.0;
  comm_reverse = NSTIFF;

  // the partner's history is -xi with the same stick/slip state
  nondefault_history_transfer = 1;

  // placeholder so that the history fix keeps the position of this pair_style
  fix_dummy = dynamic_cast<FixDummy *>(
      modify->add_fix("NEIGH_HISTORY_GWSS_DUMMY" + std::to_string(instance_me) + " all DUMMY"));
}

/* ---------------------------------------------------------------------- */

PairGranwaveHookeStickslip::~PairGranwaveHookeStickslip()
{
  if (copymode) return;
  delete[] svector;
  delete[] pvector;
  if (!fix_history)
    modify->delete_fix("NEIGH_HISTORY_GWSS_DUMMY" + std::to_string(instance_me));
  else
    modify->delete_fix("NEIGH_HISTORY_GWSS" + std::to_string(instance_me));
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

/* ---------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::allocate()
{
  allocated = 1;
  atom_ntypes = atom->ntypes;
  const int n = atom_ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  coeffs.assign((n + 1) * (n + 1), ContactParams{0, 0, 0, 0, 0, 0});
  cut_type.assign((n + 1) * (n + 1), -1.0);
  cut_pair.assign((n + 1) * (n + 1), -1.0);
  maxrad.assign(n + 1, 0.0);
}

/* ---------------------------------------------------------------------- */

// pair_style gran/hooke/stickslip [cutoff]: an optional global cutoff (distance units)
void PairGranwaveHookeStickslip::settings(int narg, char **arg)
{
  // pair_style gran/hooke/stickslip [cutoff] [loop auto|batched|scalar]
  cutoff_global = -1.0;
  loop_request = LOOP_AUTO;
  int iarg = 0;
  if (iarg < narg && strcmp(arg[iarg], "loop") != 0) {
    double c = 0.0;
    if (!parse_double(arg[iarg], c) || !(c > 0.0))
      error->all(FLERR, "{}: global cutoff must be finite and > 0, got '{}'", style_name, arg[iarg]);
    cutoff_global = c;
    iarg++;
  }
  if (iarg < narg && strcmp(arg[iarg], "loop") == 0) {
    if (iarg + 1 >= narg) error->all(FLERR, "{}: keyword 'loop' needs a value (auto, batched or scalar)", style_name);
    const std::string choice = arg[iarg + 1];
    if (choice == "auto") loop_request = LOOP_AUTO;
    else if (choice == "batched") loop_request = LOOP_BATCHED;
    else if (choice == "scalar") loop_request = LOOP_SCALAR;
    else error->all(FLERR, "{}: loop must be auto, batched or scalar, got '{}'", style_name, choice);
    iarg += 2;
  }
  if (iarg < narg)
    error->all(FLERR, "{}: unexpected argument '{}' (the style takes a global cutoff and 'loop auto|batched|scalar')",
               style_name, arg[iarg]);
}

/* ----------------------------------------------------------------------
   pair_coeff I J kn gamman kt gammat mus mud [cutoff C]
   pair_coeff I J kn K [gamman G] [kt K] [gammat G] [mu M | mus M mud M] [cutoff C]
   (the coefficients and their defaults: granwave::MOURAILLE_LUDING_LAW;
   gran/hertz/stickslip: granwave::HERTZ_MINDLIN_LAW, the same forms)
------------------------------------------------------------------------- */

// "kn gamman kt gammat mus mud", or with separator ", "
template <class P>
static std::string coefficient_names(const granwave::LawDescriptorOf<P> &law, const char *separator)
{
  std::string names;
  for (int c = 0; c < law.count; c++) names += (c ? separator : "") + std::string(law.coefficients[c].name);
  return names;
}

template <class P>
void PairGranwaveHookeStickslip::parse_law(const granwave::LawDescriptorOf<P> &law, int narg, char **arg, P &p,
                                           double &cutoff)
{
  const char *COEFF = coeff_name;
  const int ncoeff = law.count;
  std::vector<double> value(ncoeff, 0.0);
  std::vector<bool> given(ncoeff, false);
  cutoff = -1.0;                                   // automatic
  auto number = [&](const std::string &name, const char *text) {
    double v = 0.0;
    if (!utils::is_double(text))
      error->all(FLERR, "{}: {} must be a number, got '{}'", COEFF, name, text);
    if (!parse_double(text, v))
      error->all(FLERR,
                 "{}: {} must be a finite number within the normal "
                 "range of a double (no overflow, no denormal), got '{}'",
                 COEFF, name, text);
    if (!(v >= 0.0))
      error->all(FLERR, "{}: {} must be finite and >= 0, got '{}'", COEFF, name, text);
    return v;
  };

  int iarg = 0;
  const bool positional = narg > 0 && utils::is_double(arg[0]);
  if (positional) {
    // every coefficient in the table's order, then only 'cutoff C'
    if (narg != ncoeff && !(narg == ncoeff + 2 && strcmp(arg[ncoeff], "cutoff") == 0))
      error->all(FLERR,
                 "{}: expected {} values ({}), "
                 "optionally followed by 'cutoff C', or keywords; got {} values",
                 COEFF, ncoeff, coefficient_names(law, " "), narg);
    for (int c = 0; c < ncoeff; c++) {
      value[c] = number(law.coefficients[c].name, arg[c]);
      given[c] = true;
    }
    iarg = ncoeff;
  }
  for (; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg)
      error->all(FLERR, "{}: keyword '{}' needs a value", COEFF, key);
    if (key == "cutoff") {
      cutoff = number("cutoff", arg[iarg + 1]);
      if (!(cutoff > 0.0))
        error->all(FLERR, "{}: cutoff must be > 0, got '{}'", COEFF, arg[iarg + 1]);
      continue;
    }
    if (key == law.both_frictions) {
      const double mu = number(key, arg[iarg + 1]);
      for (int c = 0; c < ncoeff; c++)
        if (law.coefficients[c].field == &P::mus || law.coefficients[c].field == &P::mud) {
          value[c] = mu;
          given[c] = true;
        }
      continue;
    }
    int c = 0;
    while (c < ncoeff && key != law.coefficients[c].name) c++;
    if (c == ncoeff)
      error->all(FLERR,
                 "{}: unknown keyword '{}' (expected {}, {}, cutoff)",
                 COEFF, key, coefficient_names(law, ", "), law.both_frictions);
    value[c] = number(key, arg[iarg + 1]);
    given[c] = true;
  }
  for (int c = 0; c < ncoeff; c++) {
    const granwave::CoefficientOf<P> &coefficient = law.coefficients[c];
    if (given[c]) continue;
    if (coefficient.required)
      error->all(FLERR, "{}: keyword {} is required", COEFF, coefficient.name);
    if (coefficient.default_from >= 0) value[c] = value[coefficient.default_from];
  }
  p = P{};
  for (int c = 0; c < ncoeff; c++) p.*(law.coefficients[c].field) = value[c];
  const std::string why = granwave::coefficients_problem(p);
  if (!why.empty()) error->all(FLERR, "{}: {}", COEFF, why);
}

// pair_coeff I J ...: the type pairs it sets (ilo..ihi x max(jlo, i)..jhi), counted
void PairGranwaveHookeStickslip::coeff_pairs(int narg, char **arg, int &ilo, int &ihi, int &jlo, int &jhi)
{
  if (narg < 3) error->all(FLERR, "{}: expected I J and coefficients", coeff_name);
  if (!allocated) allocate();
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) count++;
  if (count == 0) error->all(FLERR, "{}: no type pair in {} {}", coeff_name, arg[0], arg[1]);
  coeff_generation++;    // the setup report is made again for the new coefficients
}

void PairGranwaveHookeStickslip::coeff(int narg, char **arg)
{
  coeff_of<granwave::LinearLaw>(coeffs, narg, arg);
}

// pair_coeff of a law into its table (ntypes+1)^2: parsed by the law's
// descriptor, its derived values prepared
template <class LAW>
void PairGranwaveHookeStickslip::coeff_of(std::vector<typename LAW::Params> &table, int narg, char **arg)
{
  int ilo, ihi, jlo, jhi;
  coeff_pairs(narg, arg, ilo, ihi, jlo, jhi);
  typename LAW::Params p;
  double cutoff;
  parse_law(LAW::descriptor(), narg - 2, &arg[2], p, cutoff);
  p = LAW::prepared(p);
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      table[i * (atom_ntypes + 1) + j] = p;
      cut_type[i * (atom_ntypes + 1) + j] = cutoff;
      setflag[i][j] = 1;
    }
}

// init_style: a type pair without pair_coeff takes the geometric means of I,I
// and J,J (the law's descriptor), its derived values prepared
template <class LAW> void PairGranwaveHookeStickslip::mix_of(std::vector<typename LAW::Params> &table)
{
  const int n1 = atom_ntypes + 1;
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = i + 1; j <= atom_ntypes; j++)
      if (!setflag[i][j] && setflag[i][i] && setflag[j][j])
        table[i * n1 + j] = LAW::prepared(granwave::mixed(LAW::descriptor(), table[i * n1 + i], table[j * n1 + j]));
}

/* ----------------------------------------------------------------------
   Tangential force needs friction and a spring or dashpot (model no more
   than the scene needs: doc/performance.md, of that title).
------------------------------------------------------------------------- */

int PairGranwaveHookeStickslip::choose_model() const
{
  int chosen = FRICTIONLESS;
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = i; j <= atom_ntypes; j++) {
      if (!setflag[i][j] && !(setflag[i][i] && setflag[j][j])) continue;
      const ContactParams &p = coeffs[i * (atom_ntypes + 1) + j];
      if (p.mus <= 0.0) continue;
      if (p.kt > 0.0) chosen = SPRING_FRICTION;
      else if (p.gammat > 0.0 && chosen == FRICTIONLESS) chosen = DASHPOT_FRICTION;
    }
  return chosen;
}

/* ----------------------------------------------------------------------
   Say what the coefficients give when friction is only half set up, and
   when torques act on particles whose rotations nothing integrates.
------------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::warn_friction_settings()
{
  if (comm->me != 0) return;
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = i; j <= atom_ntypes; j++) {
      if (!setflag[i][j] && !(setflag[i][i] && setflag[j][j])) continue;
      const ContactParams &p = law(i, j);
      if (p.mus > 0.0 && p.kt == 0.0 && p.gammat == 0.0)
        error->warning(FLERR, "{}: types {} {} have mus = {} but kt = gammat = 0: no tangential "
                              "force acts between them (frictionless for this pair)",
                       style_name, i, j, p.mus);
      if (p.mus == 0.0 && (p.kt > 0.0 || p.gammat > 0.0))
        error->warning(FLERR, "{}: types {} {} have kt = {}, gammat = {} but mus = 0: the Coulomb "
                              "limit is zero, so no tangential force acts between them (set mu)",
                       style_name, i, j, p.kt, p.gammat);
    }
  // the integrators are known when a run or minimisation starts, not at an
  // init of another command (balance, write_restart: whichflag 0)
  if (model == FRICTIONLESS || update->whichflag == 0) return;
  // integrators that advance omega: the sphere, asphere and rigid-body families
  bool rotations = false;
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    const Fix *fix = modify->fix[ifix];
    if (fix->time_integrate && (utils::strmatch(fix->style, "sphere") ||
                                utils::strmatch(fix->style, "^rigid") ||
                                utils::strmatch(fix->style, "asphere")))
      rotations = true;
  }
  if (!rotations)
    error->warning(FLERR, "{}: the contacts exert torques (friction with kt or gammat) but no fix "
                          "integrates rotations (e.g. fix nve/sphere): the particles do not turn, "
                          "and shear waves come out too fast (eq. 10 without rotations)",
                   style_name);
}

/* ---------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "{} requires per-atom radius and mass (atom_style sphere)", style_name);
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "{} requires ghost atoms to store velocity: use 'comm_modify vel yes'", style_name);

  // mixed pairs take their coefficients from I,I and J,J (geometric means; a
  // law of its own has mixed its table and derived this one from it already)
  mix_of<granwave::LinearLaw>(coeffs);
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = i + 1; j <= atom_ntypes; j++)
      if (!setflag[i][j] && setflag[i][i] && setflag[j][j]) {
        const int n1 = atom_ntypes + 1;
        cut_type[i * n1 + j] = MAX(cut_type[i * n1 + i], cut_type[j * n1 + j]);
      }

  model = choose_model();
  warn_friction_settings();
  const int needed_history = model == SPRING_FRICTION ? 4 : (model == DASHPOT_FRICTION ? 1 : 0);
  if (model != FRICTIONLESS && (!atom->omega_flag || !atom->torque_flag))
    error->all(FLERR, "{} with friction requires per-atom omega and torque (atom_style sphere)", style_name);
  if (fix_history && needed_history != size_history)
    error->all(FLERR,
               "{}: the coefficients now need {} history values per contact but {} were set up in "
               "an earlier run; use a new pair_style command",
               style_name, needed_history, size_history);
  size_history = needed_history;

  granwave_compat::request_size_list(neighbor, this, instance_me, size_history > 0);
  dt = update->dt;

  // the history fix replaces the placeholder, keeping the input-script order
  if (size_history > 0 && fix_history == nullptr) {
    auto cmd = fmt::format("NEIGH_HISTORY_GWSS{} all GRANWAVE/NEIGH_HISTORY {}", instance_me, size_history);
    fix_history = dynamic_cast<FixGranwaveNeighHistory *>(
        modify->replace_fix("NEIGH_HISTORY_GWSS_DUMMY" + std::to_string(instance_me), cmd, 1));
    fix_history->pair = this;
  }
  if (fix_history) {
    fix_history = dynamic_cast<FixGranwaveNeighHistory *>(
        granwave_compat::fix_by_id(modify, "NEIGH_HISTORY_GWSS" + std::to_string(instance_me)));
    if (!fix_history) error->all(FLERR, "{}: could not find its neighbor history fix", style_name);
  }

  // largest radius per type sets the cutoff: the atoms present and what
  // fix pour and fix deposit will insert (as the stock granular styles)
  std::vector<double> local(atom_ntypes + 1, 0.0);
  for (int i = 0; i < atom->nlocal; i++)
    local[atom->type[i]] = MAX(local[atom->type[i]], atom->radius[i]);
  for (const char *inserting : {"^pour", "^deposit"})
    for (auto *inserter : granwave_compat::fixes_by_style(modify, inserting))
      for (int itype = 1; itype <= atom_ntypes; itype++) {
        int t = itype;
        const auto *r = static_cast<const double *>(inserter->extract("radius", t));
        if (r && *r > 0.0) local[itype] = MAX(local[itype], *r);
      }
  MPI_Allreduce(local.data(), maxrad.data(), atom_ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  std::fill(cut_pair.begin(), cut_pair.end(), -1.0);
  cut_pair_min = -1.0;
  radius_scratch.assign(2 * (atom_ntypes + 1), 0.0);
  radii_may_change = !granwave_compat::fixes_by_style(modify, "^adapt").empty();
}

/* ---------------------------------------------------------------------- */

double PairGranwaveHookeStickslip::init_one(int i, int j)
{
  if (!setflag[i][j] && !(setflag[i][i] && setflag[j][j]))
    error->all(FLERR, "{}: pair_coeff for types {} {} is not set and cannot be mixed", style_name, i, j);
  law(j, i) = law(i, j);
  const int n1 = atom_ntypes + 1;
  double cut = cut_type[i * n1 + j] > 0.0 ? cut_type[i * n1 + j] : cutoff_global;
  // a set cutoff: two spheres that reach across the box are no contact to look for
  // (the largest box length: a thin shrink-wrapped side of a monolayer is no limit)
  double box = 0.0;
  for (int k = 0; k < domain->dimension; k++) box = MAX(box, domain->prd[k]);
  if (cut > box)
    error->all(FLERR, "{}: cutoff {} of types {} {} exceeds the largest box length {}", style_name, cut,
               i, j, box);
  if (cut <= 0.0) {
    if (maxrad[i] > 0.0 && maxrad[j] > 0.0) {
      cut = maxrad[i] + maxrad[j];
    } else {
      // no radius known for i or j (no atoms, none to be poured): the largest
      // pair cutoff, so that the neighbor bins are not sized by a zero
      cut = 0.0;
      for (int k = 1; k <= atom_ntypes; k++) cut = MAX(cut, 2.0 * maxrad[k]);
    }
  }
  cut_pair[i * n1 + j] = cut_pair[j * n1 + i] = cut;
  cut_pair_min = cut_pair_min < 0.0 ? cut : MIN(cut_pair_min, cut);
  return cut;
}

/* ----------------------------------------------------------------------
   A contact is found only within the cutoff (plus skin): radii that grow
   past it (fix adapt, or an insertion larger than announced) would pass
   through each other unseen.  Checked, on the steps radii can change (all
   with fix adapt, else the reneighboring ones that insert atoms), without
   communication: the largest local radius of type I plus the largest local
   or ghost radius of type J must fit the cutoff of I, J.
------------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::check_radii_fit_cutoffs()
{
  const int n1 = atom_ntypes + 1;
  const double *radius = atom->radius;
  const int *type = atom->type;
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  // first, without the types: twice the largest radius here fits the smallest cutoff
  // (four running maxima: no chain of dependent comparisons)
  double rmax[4] = {0.0, 0.0, 0.0, 0.0};
  int a = 0;
  for (; a + 4 <= nall; a += 4)
    for (int l = 0; l < 4; l++) rmax[l] = MAX(rmax[l], radius[a + l]);
  for (; a < nall; a++) rmax[0] = MAX(rmax[0], radius[a]);
  if (2.0 * MAX(MAX(rmax[0], rmax[1]), MAX(rmax[2], rmax[3])) <= cut_pair_min * (1.0 + 1e-12)) return;
  double *local = &radius_scratch[0], *all = &radius_scratch[n1];
  std::fill(radius_scratch.begin(), radius_scratch.end(), 0.0);
  for (int i = 0; i < nlocal; i++) local[type[i]] = MAX(local[type[i]], radius[i]);
  for (int t = 1; t <= atom_ntypes; t++) all[t] = local[t];
  for (int i = nlocal; i < nall; i++) all[type[i]] = MAX(all[type[i]], radius[i]);
  for (int itype = 1; itype <= atom_ntypes; itype++)
    for (int jtype = 1; jtype <= atom_ntypes; jtype++) {
      const double cut = cut_pair[itype * n1 + jtype];
      if (cut < 0.0 || local[itype] + all[jtype] <= cut * (1.0 + 1e-12)) continue;
      // the largest particle of type I here (there is one: local[itype] + all >= cut > 0
      // needs local[itype] > 0 or a single type-J radius above the cutoff)
      int i = 0;
      while (i < nall && !(type[i] == (local[itype] > 0.0 ? itype : jtype) &&
                           radius[i] == (local[itype] > 0.0 ? local[itype] : all[jtype])))
        i++;
      error_one(fmt::format(
          "{}: at step {} particle {} of type {} has radius {:.6g}, and particles of type {} up to "
          "{:.6g}: their sum exceeds the cutoff {:.6g} of types {} {}, set at the start of the run "
          "from the radii then, so their contacts would be missed. Radii changed during the run "
          "(fix adapt, or particles inserted larger than announced); set a cutoff that holds for "
          "the whole run: pair_style gran/hooke/stickslip <cutoff> or pair_coeff {} {} ... cutoff "
          "<cutoff>",
          style_name, update->ntimestep, i < nall ? std::to_string(atom->tag[i]) : std::string("?"), itype,
          local[itype], jtype, all[jtype], cut, MIN(itype, jtype), MAX(itype, jtype),
          MIN(itype, jtype), MAX(itype, jtype)));
    }
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   Cold paths of the force loop: coincident particles, and an overlap that
   only an unstable integration produces (doc/theory.md, "Critical time step").
------------------------------------------------------------------------- */

// error->one on one rank; flush the message before the abort that follows,
// which LAMMPS 29 Sep 2021 with exceptions does not do (piped output was lost)
void PairGranwaveHookeStickslip::error_one(const std::string &mesg)
{
  try {
    error->one(FLERR, mesg);
  } catch (...) {
    if (screen) fflush(screen);
    if (logfile) fflush(logfile);
    throw;
  }
}

void PairGranwaveHookeStickslip::coincident(int i, int j)
{
  error_one(fmt::format("{}: particles {} and {} are at the same position", style_name, atom->tag[i],
                        atom->tag[j]));
}

void PairGranwaveHookeStickslip::unstable_contact(int i, int j, double overlap)
{
  const double radi = atom->radius[i], radj = atom->radius[j];
  const char *driven = "particles driven together faster than their contact can stop them (a moving wall or "
                       "region, particles inserted or moved by a fix, a fast impact)";
  const std::string what = fmt::format("{}: particles {} and {} overlap by {:.4g} = {:.3g} of the smaller radius at step {}",
                                       style_name, atom->tag[i], atom->tag[j], overlap,
                                       overlap / MIN(radi, radj), update->ntimestep);
  // dt within the setup contacts' limit: the timestep is not the likely cause
  if (!dtcrit_by_damping && dtcrit_estimate > 0.0 && dt < dtcrit_estimate)
    error_one(fmt::format(
        "{}: the integration went unstable or particles were driven together. The timestep dt = {:.6g} = "
        "{:.4g} x the critical time step estimate 2/omega_max = {:.6g} of the setup contacts is within it, "
        "so the likely cause is not the timestep but {} or contacts much stiffer than at setup (the Hertz "
        "law stiffens with the overlap)", what, dt, dt / dtcrit_estimate, dtcrit_estimate, driven));
  const std::string why = dtcrit_by_damping
      ? fmt::format("dashpot: timestep dt = {:.6g} = {:.4g} x the damping limit 2/nu_max = {:.6g} "
                    "of the setup contacts (gamman, gammat too large for this dt)",
                    dt, dt / dtcrit_estimate, dtcrit_estimate)
      : dtcrit_estimate > 0.0
      ? fmt::format("timestep dt = {:.6g} = {:.4g} x the critical time step estimate 2/omega_max = {:.6g} "
                    "of the setup contacts", dt, dt / dtcrit_estimate, dtcrit_estimate)
      : fmt::format("timestep dt = {:.6g} (no critical time step estimate to check it against: no contacts "
                    "at setup), or {}", dt, driven);
  error_one(fmt::format(
      "{}: the integration went unstable. Likely cause: the {}; velocity Verlet needs dt < 2/omega_max "
      "(reduce the timestep; friction lowers the limit through the rotations)", what, why));
}

// A law whose tangent stiffness grows with the overlap (Hertz: (3/2) kn a): the
// setup estimate scaled by the stiffest single contact, omega_max^2 ~ omega_c^2,
// so dt_crit now = dt_crit(setup) sqrt(omega_c^2(setup)/omega_c^2); with no setup
// estimate, the exact limit of one undamped contact, 2/omega_c.  Local to the
// rank that sees the contact; once per run.
void PairGranwaveHookeStickslip::check_stiffening()
{
  if (stiffening_warned || stiffening_limit <= 0.0) return;
  stiffening_warned = true;
  const double rate = sqrt(contact_rate2_max);
  const double now = setup_contact_rate > 0.0 && dtcrit_estimate > 0.0 ? dtcrit_estimate * sqrt(setup_contact_rate / rate)
                                                                       : 2.0 / sqrt(rate);
  error->warning(FLERR,
                 "{}: at step {} the stiffest contact's tangent stiffness gives omega^2 = {:.6g} for a "
                 "single contact ({}): the critical time step estimate scaled with it is {:.6g} < dt = {:.6g}; "
                 "velocity Verlet will be unstable as overlaps grow (reduce the timestep)",
                 style_name, update->ntimestep, rate,
                 setup_contact_rate > 0.0 ? fmt::format("{:.6g} at setup", setup_contact_rate)
                                          : std::string("no contacts at setup"),
                 now, dt);
}

void PairGranwaveHookeStickslip::reset_dt()
{
  dt = update->dt;
}

/* ---------------------------------------------------------------------- */

// What every force pass of the granwave styles does before its loop: the
// history pages are about to be newer than the per-atom arrays (see
// fix_neigh_history_granwave.h), and the radii must still fit the cutoffs.
void PairGranwaveHookeStickslip::begin_force_pass(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  if (fix_history) fix_history->pages_ahead = true;
  if (radii_may_change || neighbor->ago == 0) check_radii_fit_cutoffs();
  // a run's first list has the build count of the last run's first list, and the atoms
  // may have been reordered or deleted between runs: the dilute list's pairs made again
  if (update->setupflag) flat_pairs.ncalls = -1;
}

// ... and after it: the census of pvector on energy steps (thermo, compute
// pair), the setup report again when the timestep changed or the last report
// had no contacts.
void PairGranwaveHookeStickslip::end_force_pass()
{
  if (eflag_global && !loop_census) count_contacts();    // unless the batched loop counted them
  loop_census = false;
  if (contact_rate2_max > stiffening_limit * stiffening_limit && !update->setupflag) check_stiffening();
  if (update->setupflag &&
      (dt != reported_dt || dtcrit_estimate == 0.0 || coeff_generation != reported_generation))
    report_timescales();
}

void PairGranwaveHookeStickslip::compute(int eflag, int vflag)
{
  begin_force_pass(eflag, vflag);
  force_loops<granwave::LinearLaw>(coeffs.data());
  end_force_pass();
}

// Whether every type pair's coefficients are those of type pair 1,1, bit for bit.
template <class LAW> bool PairGranwaveHookeStickslip::table_is_one_law(const typename LAW::Params *table) const
{
  static_assert(sizeof(typename LAW::Params) % sizeof(double) == 0, "a law's coefficients are doubles");
  const int n1 = atom_ntypes + 1;
  for (int i = 1; i <= atom_ntypes; i++)
    for (int j = 1; j <= atom_ntypes; j++)
      if (std::memcmp(&table[i * n1 + j], &table[n1 + 1], sizeof(typename LAW::Params)) != 0) return false;
  return true;
}

// The force pass of a law: the loop chosen by the model, the Newton setting,
// what is tallied, the atom types, the loop keyword and the instruction set.
template <class LAW> void PairGranwaveHookeStickslip::force_loops(const typename LAW::Params *table)
{
  const int newton = force->newton_pair;

  if (update->setupflag) {    // coefficients change only between runs (pair_coeff)
    one_law = table_is_one_law<LAW>(table);
    if (loop_request == LOOP_BATCHED && !one_law)
      error->all(FLERR,
                 "{}: loop batched needs one set of coefficients for every type pair (the batched loop "
                 "holds one), this system has {} atom types with different ones: use loop auto or scalar",
                 style_name, atom_ntypes);
  }
  const int onetype = atom_ntypes == 1;    // the scalar loop's coefficients hoisted
  const int batchable = one_law && loop_request != LOOP_SCALAR;
  scalar_law_census = -1.0;    // set by the batched loop on energy steps
  // per-atom virial only (compute stress/layer, stress/atom): tallied inside the loop
  const int vatom_only = evflag && vflag_atom && !eflag_either && !vflag_global && !cvflag_atom;
  // global energy and virial (thermo, and in LAMMPS 4 Jul 2026 every step a fix
  // ave/time samples a compute): batched too; per-atom energy and centroid stress not
  const int batch_global = evflag && !eflag_atom && !cvflag_atom;
#define GW_NEWTON(CALL_ON, CALL_OFF)                                           \
  if (newton) CALL_ON; else CALL_OFF;
  // one type (and not loop scalar) without per-atom energy or centroid stress: the batched loop
  // (GW_BATCH); otherwise the scalar loop, with hoisted coefficients for one type
#define GW_DISPATCH_ISA(E, B, M)                                               \
  if (batchable && !evflag) {                                                  \
    GW_NEWTON((B<LAW, M, 1, EV_NONE>(table)), (B<LAW, M, 0, EV_NONE>(table)))                      \
  } else if (batchable && vatom_only) {                                        \
    GW_NEWTON((B<LAW, M, 1, EV_VATOM>(table)), (B<LAW, M, 0, EV_VATOM>(table)))                    \
  } else if (batchable && batch_global) {                                      \
    GW_NEWTON((B<LAW, M, 1, EV_GLOBAL>(table)), (B<LAW, M, 0, EV_GLOBAL>(table)))                  \
  } else if (!evflag) {                                                        \
    GW_NEWTON((E<LAW, M, 1, EV_NONE, 0>(table)), (E<LAW, M, 0, EV_NONE, 0>(table)))                \
  } else if (vatom_only) {                                                     \
    GW_NEWTON((E<LAW, M, 1, EV_VATOM, 0>(table)), (E<LAW, M, 0, EV_VATOM, 0>(table)))              \
  } else if (onetype) {                                                        \
    GW_NEWTON((E<LAW, M, 1, EV_GENERIC, 1>(table)), (E<LAW, M, 0, EV_GENERIC, 1>(table)))          \
  } else {                                                                     \
    GW_NEWTON((E<LAW, M, 1, EV_GENERIC, 0>(table)), (E<LAW, M, 0, EV_GENERIC, 0>(table)))          \
  }
#if GRANWAVE_X86_64_V3
#define GW_DISPATCH(M)                                                         \
  if (use_v4) {                                                                \
    GW_DISPATCH_ISA(eval_v3, eval_batch_v4, M)                                 \
  } else if (use_v3) {                                                         \
    GW_DISPATCH_ISA(eval_v3, eval_batch_v3, M)                                 \
  } else {                                                                     \
    GW_DISPATCH_ISA(eval, eval_batch, M)                                       \
  }
#else
#define GW_DISPATCH(M) GW_DISPATCH_ISA(eval, eval_batch, M)
#endif
  if (model == FRICTIONLESS) {
    GW_DISPATCH(FRICTIONLESS)
  } else if (model == DASHPOT_FRICTION) {
    GW_DISPATCH(DASHPOT_FRICTION)
  } else {
    GW_DISPATCH(SPRING_FRICTION)
  }
#undef GW_DISPATCH
#undef GW_DISPATCH_ISA
#undef GW_NEWTON
}

// EV_VATOM: the pair virial r_ij (x) f_ij, summed for atom i (halved once at the
// end) and half to atom j (vatom_j null: j is a ghost with newton off), as
// Pair::ev_tally_xyz.  Inlined into the force loops of either instruction set.
__attribute__((always_inline)) static inline void tally_pair_virial(double *vi, double *vatom_j,
                                                                    double dx, double dy, double dz,
                                                                    double fx, double fy, double fz)
{
  const double w[6] = {dx * fx, dy * fy, dz * fz, dx * fy, dx * fz, dy * fz};
  for (int m = 0; m < 6; m++) vi[m] += w[m];
  if (vatom_j)
    for (int m = 0; m < 6; m++) vatom_j[m] += 0.5 * w[m];
}

// The force loop, compiled for baseline x86-64 and, where the compiler can,
// for CPUs with AVX2 and FMA, chosen at run time.
#define GW_EVAL eval
#define GW_BATCH eval_batch
#define GW_TARGET
#define GW_LANES 2
#include "pair_gran_hooke_stickslip_kernel.inc"
#undef GW_LANES
#undef GW_EVAL
#undef GW_BATCH
#undef GW_TARGET
#if GRANWAVE_X86_64_V3
#define GW_EVAL eval_v3
#define GW_BATCH eval_batch_v3
#define GW_TARGET GRANWAVE_TARGET_AVX2
#define GW_LANES 4
#include "pair_gran_hooke_stickslip_kernel.inc"
#undef GW_LANES
#undef GW_EVAL
#undef GW_BATCH
#undef GW_TARGET
// AVX-512: the batched loop only (no GW_EVAL: eval_v3 serves)
#define GW_BATCH eval_batch_v4
#define GW_TARGET GRANWAVE_TARGET_AVX512
#define GW_NO_EVAL 1
#define GW_LANES 8
#include "pair_gran_hooke_stickslip_kernel.inc"
#undef GW_LANES
#undef GW_NO_EVAL
#undef GW_BATCH
#undef GW_TARGET
#endif

/* ----------------------------------------------------------------------
   What report_timescales() reads of a law: the coefficients of one contact
   (i, j at distance^2 rsq) and the report line of a type pair.  The linear
   law's are its type pair's, paper section 2.1.
------------------------------------------------------------------------- */

ContactParams PairGranwaveHookeStickslip::stability_coefficients(int i, int j, double rsq)
{
  return stability_of<granwave::LinearLaw>(coeffs, i, j, rsq);
}

// the law linearised at the contact of i and j at distance^2 rsq
template <class LAW>
ContactParams PairGranwaveHookeStickslip::stability_of(const std::vector<typename LAW::Params> &table, int i, int j,
                                                        double rsq)
{
  const typename LAW::Params &p = table[atom->type[i] * (atom_ntypes + 1) + atom->type[j]];
  const double radi = atom->radius[i], radj = atom->radius[j];
  const double mi = atom->rmass[i], mj = atom->rmass[j];
  return LAW::linearised(p, granwave::effective_radius(radi, radj), mi * mj / (mi + mj), radi + radj - sqrt(rsq));
}

std::string PairGranwaveHookeStickslip::type_pair_report(int i, int j, double mij)
{
  const granwave::CollisionTimes c = granwave::collision_times(law(i, j).kn, law(i, j).gamman, mij);
  if (c.omega > 0.0)
    return fmt::format("  types {} {}: m_ij = {:.6g}, contact duration tc = {:.6g}, "
                       "restitution r = {:.6g}, dt/tc = {:.4g}\n",
                       i, j, mij, c.duration, c.restitution, dt / c.duration);
  return fmt::format("  types {} {}: m_ij = {:.6g}, overdamped contact (no rebound)\n", i, j, mij);
}

/* ----------------------------------------------------------------------
   Largest eigenvalue of a symmetric 3x3 matrix (xx yy zz xy xz yz).
------------------------------------------------------------------------- */

static double max_eigenvalue_sym3(const double *s)
{
  const double p1 = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
  const double q = (s[0] + s[1] + s[2]) / 3.0;
  if (p1 <= 1e-30 * (q * q + 1e-300)) return MAX(s[0], MAX(s[1], s[2]));
  const double p2 = (s[0] - q) * (s[0] - q) + (s[1] - q) * (s[1] - q) + (s[2] - q) * (s[2] - q) +
      2.0 * p1;
  const double p = sqrt(p2 / 6.0);
  const double b0 = (s[0] - q) / p, b1 = (s[1] - q) / p, b2 = (s[2] - q) / p;
  const double b3 = s[3] / p, b4 = s[4] / p, b5 = s[5] / p;
  double rdet = 0.5 * (b0 * (b1 * b2 - b5 * b5) - b3 * (b3 * b2 - b5 * b4) + b4 * (b3 * b5 - b1 * b4));
  rdet = MAX(-1.0, MIN(1.0, rdet));
  return q + 2.0 * p * cos(acos(rdet) / 3.0);
}

/* ----------------------------------------------------------------------
   Paper section 2.1: two-particle contact duration and restitution per
   type pair, and an estimate of the critical velocity-Verlet step of the
   current contacts: omega_max^2 = max_i max(2 lambda(K_i)/m_i, lambda(R_i)/I_i)
   with K_i = sum_c kn nn + kt (1 - nn) and R_i = sum_c kt a_i (a_i + a_j)(1 - nn).
   For frictionless contacts this bounds the true omega_max^2 from above.
------------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::report_timescales()
{
  reported_dt = dt;
  reported_generation = coeff_generation;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int *type = atom->type;
  double **x = atom->x;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;

  // mean particle mass per type
  std::vector<double> msum(2 * (atom_ntypes + 1), 0.0), mall(2 * (atom_ntypes + 1), 0.0);
  for (int i = 0; i < nlocal; i++) {
    msum[2 * type[i]] += rmass[i];
    msum[2 * type[i] + 1] += 1.0;
  }
  MPI_Allreduce(msum.data(), mall.data(), (int) msum.size(), MPI_DOUBLE, MPI_SUM, world);

  stiffness_sum.assign((size_t) NSTIFF * MAX(nall, 1), 0.0);
  double w2max[3] = {0.0, 0.0, 0.0};    // translation, rotation, single contact
  double numax[3] = {0.0, 0.0, 0.0};    // damping rates, the same three
  // one contact alone, exact: velocity Verlet with the dashpot fed the half-step
  // velocity is stable iff (k dt^2 + 2 gamma dt) minv < 4 (spring part, dashpot part)
  double pairmax[2] = {0.0, 0.0};
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = list->firstneigh[i][jj] & NEIGHMASK;
      const double del[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const double rsq = del[0] * del[0] + del[1] * del[1] + del[2] * del[2];
      const double radsum = radius[i] + radius[j];
      if (rsq >= radsum * radsum || rsq == 0.0) continue;
      const double rinv = 1.0 / sqrt(rsq);
      const double n[3] = {del[0] * rinv, del[1] * rinv, del[2] * rinv};
      const ContactParams p = stability_coefficients(i, j, rsq);
      const double kt = (model != FRICTIONLESS && p.mus > 0.0) ? p.kt : 0.0;
      const double gt = (model != FRICTIONLESS && p.mus > 0.0) ? p.gammat : 0.0;
      // a contact alone: kn (1/m_i + 1/m_j), and kt (1/m_i + 1/m_j + a_i^2/I_i + a_j^2/I_j)
      // = 3.5 kt (1/m_i + 1/m_j) for spheres (I = 0.4 m a^2): exact for two particles
      const double minv = 1.0 / rmass[i] + 1.0 / rmass[j];
      w2max[2] = MAX(w2max[2], MAX(p.kn, 3.5 * kt) * minv);
      numax[2] = MAX(numax[2], MAX(p.gamman, 3.5 * gt) * minv);
      const double springs = MAX(p.kn, 3.5 * kt) * minv * dt * dt;
      const double dashpots = 2.0 * MAX(p.gamman, 3.5 * gt) * minv * dt;
      if (springs + dashpots > pairmax[0] + pairmax[1]) pairmax[0] = springs, pairmax[1] = dashpots;
      const int a[6] = {0, 1, 2, 0, 0, 1}, b[6] = {0, 1, 2, 1, 2, 2};
      for (int m = 0; m < 6; m++) {
        const double nn = n[a[m]] * n[b[m]], delta = m < 3 ? 1.0 : 0.0;
        const double ktrans = p.kn * nn + kt * (delta - nn);
        const double krot = kt * (delta - nn) * radsum;
        stiffness_sum[NSTIFF * i + m] += ktrans;
        stiffness_sum[NSTIFF * i + 6 + m] += krot * radius[i];
        stiffness_sum[NSTIFF * j + m] += ktrans;
        stiffness_sum[NSTIFF * j + 6 + m] += krot * radius[j];
        // the dashpots, summed like the springs
        const double gtrans = p.gamman * nn + gt * (delta - nn);
        const double grot = gt * (delta - nn) * radsum;
        stiffness_sum[NSTIFF * i + 12 + m] += gtrans;
        stiffness_sum[NSTIFF * i + 18 + m] += grot * radius[i];
        stiffness_sum[NSTIFF * j + 12 + m] += gtrans;
        stiffness_sum[NSTIFF * j + 18 + m] += grot * radius[j];
      }
    }
  }
  if (force->newton_pair) granwave_compat::reverse_comm_pair(comm, this);

  for (int i = 0; i < nlocal; i++) {
    const double inertia = 0.4 * rmass[i] * radius[i] * radius[i];
    w2max[0] = MAX(w2max[0], 2.0 * max_eigenvalue_sym3(&stiffness_sum[NSTIFF * i]) / rmass[i]);
    w2max[1] = MAX(w2max[1], max_eigenvalue_sym3(&stiffness_sum[NSTIFF * i + 6]) / inertia);
    numax[0] = MAX(numax[0], 2.0 * max_eigenvalue_sym3(&stiffness_sum[NSTIFF * i + 12]) / rmass[i]);
    numax[1] = MAX(numax[1], max_eigenvalue_sym3(&stiffness_sum[NSTIFF * i + 18]) / inertia);
  }
  double w2all[3], nuall[3];
  MPI_Allreduce(w2max, w2all, 3, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(numax, nuall, 3, MPI_DOUBLE, MPI_MAX, world);
  // the worst single contact over all ranks (its spring and dashpot parts)
  struct {
    double value;
    int rank;
  } worst_local = {pairmax[0] + pairmax[1], comm->me}, worst;
  MPI_Allreduce(&worst_local, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  MPI_Bcast(pairmax, 2, MPI_DOUBLE, worst.rank, world);
  const double w2 = MAX(w2all[2], MAX(w2all[0], w2all[1]));
  const double nu = MAX(nuall[2], MAX(nuall[0], nuall[1]));
  // velocity Verlet damps with the half-step velocity: one mode of rate nu and
  // frequency omega is stable iff omega^2 dt^2 + 2 nu dt < 4, i.e.
  // dt < 4/(nu + sqrt(nu^2 + 4 omega^2)) (2/omega without, 2/nu without springs);
  // per channel, with both at their largest: conservative
  const double dt_spring = w2 > 0.0 ? 2.0 / sqrt(w2) : 0.0;
  const double dt_damping = nu > 0.0 ? 2.0 / nu : 0.0;
  dtcrit_by_damping = dt_damping > 0.0 && (dt_spring == 0.0 || dt_damping < dt_spring);
  dtcrit_estimate = 0.0;
  for (int c = 0; c < 3; c++) {
    if (w2all[c] <= 0.0 && nuall[c] <= 0.0) continue;
    const double dtc = 4.0 / (nuall[c] + sqrt(nuall[c] * nuall[c] + 4.0 * w2all[c]));
    dtcrit_estimate = dtcrit_estimate > 0.0 ? MIN(dtcrit_estimate, dtc) : dtc;
  }
  // the omega^2 of the stiffest single contact at which dt passes the estimate
  // scaled with it (check_stiffening; only laws that track it reach it)
  setup_contact_rate = w2all[2];
  stiffening_limit = dtcrit_estimate > 0.0 && w2all[2] > 0.0
      ? w2all[2] * (dtcrit_estimate / dt) * (dtcrit_estimate / dt)
      : 4.0 / (dt * dt);
  stiffening_warned = false;
  // a single contact past its exact limit cannot be stable in any packing
  if (pairmax[0] + pairmax[1] > 4.0) {
    const bool dashpot = pairmax[1] > pairmax[0];
    error->all(FLERR,
               "{}: timestep dt = {:.6g} makes a single contact unstable: (k dt^2 + 2 gamma dt)"
               "(1/m_i + 1/m_j) = {:.6g} + {:.6g} > 4 (springs + dashpots, the larger of normal and "
               "3.5 x tangential); {}",
               style_name, dt, pairmax[0], pairmax[1],
               dashpot ? "the dashpot makes velocity Verlet unstable: reduce gamman/gammat or the timestep"
                       : "reduce the timestep (or kn, kt)");
  }

  if (comm->me == 0) {
    std::string mesg = fmt::format("{}: model {}\n", style_name,
                                   model == FRICTIONLESS ? "frictionless (no history, no rotations)"
                                       : model == DASHPOT_FRICTION ? "friction, tangential dashpot only (history: stick/slip state)"
                                                                   : "friction with tangential spring (history: spring + stick/slip state)");
    const bool batched = one_law && loop_request != LOOP_SCALAR;
    mesg += fmt::format("  force loop: {}{}{}, {}\n", force_loop_isa(batched), isa_request_note(), list_loop_note(),
                        loop_request == LOOP_SCALAR ? "scalar (loop scalar)"
                        : !batched ? "scalar (atom types with different coefficients)"
                        : atom_ntypes == 1
                            ? "batched (one atom type; scalar on steps with per-atom energy or centroid stress)"
                            : "batched (one set of coefficients for every type pair; scalar on steps with "
                              "per-atom energy or centroid stress)");
    for (int i = 1; i <= atom_ntypes; i++)
      for (int j = i; j <= atom_ntypes; j++) {
        if (mall[2 * i + 1] == 0.0 || mall[2 * j + 1] == 0.0) continue;
        const double mi = mall[2 * i] / mall[2 * i + 1], mj = mall[2 * j] / mall[2 * j + 1];
        mesg += type_pair_report(i, j, mi * mj / (mi + mj));
      }
    if (w2 > 0.0) {
      const double dtcrit = 2.0 / sqrt(w2);
      mesg += fmt::format("  critical time step estimate 2/omega_max = {:.6g} (omega_max^2: "
                          "translation {:.6g}, rotation {:.6g}, single contact {:.6g}){}; dt = {:.6g} = {:.4g} dt_crit\n",
                          dtcrit, w2all[0], w2all[1], w2all[2], stiffness_note(), dt, dt / dtcrit);
      if (nu > 0.0)
        mesg += fmt::format("  damping limit 2/nu_max = {:.6g} (nu_max: translation {:.6g}, rotation "
                            "{:.6g}, single contact {:.6g}); with the springs 4/(nu + sqrt(nu^2 + 4 "
                            "omega^2)) = {:.6g}; dt = {:.6g} = {:.4g} of it\n",
                            dt_damping, nuall[0], nuall[1], nuall[2], dtcrit_estimate, dt,
                            dt / dtcrit_estimate);
      utils::logmesg(lmp, mesg);
      if (dt > dtcrit_estimate) {
        if (dtcrit_by_damping)
          error->warning(FLERR, "{}: timestep {:.6g} exceeds the damping limit of the dashpots "
                                "(gamman, gammat) with the springs, {:.6g}: velocity Verlet will be "
                                "unstable; reduce gamman/gammat or the timestep",
                         style_name, dt, dtcrit_estimate);
        else
          error->warning(FLERR, "{}: timestep {:.6g} exceeds the critical time step estimate {:.6g} "
                                "of the current contacts{}; velocity Verlet will be unstable",
                         style_name, dt, dtcrit_estimate, nu > 0.0 ? " (springs with the dashpots)" : "");
      }
    } else {
      mesg += "  no contacts yet: no critical time step estimate\n";
      utils::logmesg(lmp, mesg);
    }
  }
}

/* ---------------------------------------------------------------------- */

int PairGranwaveHookeStickslip::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < NSTIFF; k++) buf[m++] = stiffness_sum[NSTIFF * i + k];
  return m;
}

void PairGranwaveHookeStickslip::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < NSTIFF; k++) stiffness_sum[NSTIFF * list[i] + k] += buf[m++];
}

/* ----------------------------------------------------------------------
   History of the partner: spring -xi, same stick/slip state.
------------------------------------------------------------------------- */

#if LAMMPS_VERSION_NUMBER >= 20220324
void PairGranwaveHookeStickslip::transfer_history(double *source, double *target, int, int)
#else
void PairGranwaveHookeStickslip::transfer_history(double *source, double *target)
#endif
{
  granwave::partner_history(source, target, size_history);
}

/* ----------------------------------------------------------------------
   The law at the current positions, velocities and stored state; the state
   is not changed.  fforce*del is the normal force; svector holds
   fn, overlap, ft (3), |ft|, sliding.  Returns the elastic energy.
------------------------------------------------------------------------- */

// single(): the stored history of pair i, j in i's list (nullptr: none or no
// history), and the law's input at the current positions and velocities
const double *PairGranwaveHookeStickslip::single_history(int i, int j) const
{
  if (model == FRICTIONLESS) return nullptr;
  const int jnum = list->numneigh[i];
  const int *jlist = list->firstneigh[i];
  for (int jj = 0; jj < jnum; jj++)
    if ((jlist[jj] & NEIGHMASK) == j) return &fix_history->firstvalue[i][size_history * jj];
  return nullptr;
}

granwave::ContactInput PairGranwaveHookeStickslip::single_input(int i, int j, double rsq) const
{
  double **x = atom->x, **v = atom->v, **omega = atom->omega;
  const double radi = atom->radius[i], radj = atom->radius[j];
  const Vec3 zero = {0.0, 0.0, 0.0};
  return {{x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]}, rsq, radi + radj,
          {v[i][0] - v[j][0], v[i][1] - v[j][1], v[i][2] - v[j][2]},
          model == FRICTIONLESS ? zero
                                : granwave::lever_sum(radi * Vec3{omega[i][0], omega[i][1], omega[i][2]}, radj,
                                                      Vec3{omega[j][0], omega[j][1], omega[j][2]})};
}

double PairGranwaveHookeStickslip::single(int i, int j, int itype, int jtype, double rsq, double,
                                          double, double &fforce)
{
  return single_of<granwave::LinearLaw>(coeffs, i, j, itype, jtype, rsq, fforce);
}

// single() of a law: the stored spring is the one of the last force evaluation,
// no further increment (dt = 0); returns the elastic energy
template <class LAW>
double PairGranwaveHookeStickslip::single_of(const std::vector<typename LAW::Params> &table, int i, int j, int itype,
                                             int jtype, double rsq, double &fforce)
{
  for (int m = 0; m < single_extra; m++) svector[m] = 0.0;
  fforce = 0.0;
  const double radi = atom->radius[i], radj = atom->radius[j];
  const double radsum = radi + radj;
  if (rsq >= radsum * radsum || rsq == 0.0) return 0.0;

  const typename LAW::Params &p = table[itype * (atom_ntypes + 1) + jtype];
  const double *h = single_history(i, j);
  const Vec3 zero = {0.0, 0.0, 0.0};
  const granwave::ContactInput in = single_input(i, j, rsq);
  const double reff = granwave::effective_radius(radi, radj);
  const double mij = atom->rmass[i] * atom->rmass[j] / (atom->rmass[i] + atom->rmass[j]);
  granwave::ContactStep c;
  TangentialState stored = {zero, 0.0};
  if (model == SPRING_FRICTION) {
    if (h) stored = granwave::load_history<SPRING_FRICTION>(h);
    c = LAW::template step<SPRING_FRICTION>(p, in, reff, mij, stored, 0.0);
  } else if (model == DASHPOT_FRICTION) {
    if (h) stored = granwave::load_history<DASHPOT_FRICTION>(h);
    c = LAW::template step<DASHPOT_FRICTION>(p, in, reff, mij, stored, 0.0);
  } else {
    c = LAW::template step<FRICTIONLESS>(p, in, reff, mij, stored, 0.0);
  }
  const double overlap = c.k.overlap;
  fforce = c.k.fn / sqrt(rsq);
  svector[0] = c.k.fn;
  svector[1] = overlap;
  if (model != FRICTIONLESS) {
    svector[2] = c.ft.x;
    svector[3] = c.ft.y;
    svector[4] = c.ft.z;
    svector[5] = sqrt(granwave::norm2(c.ft));
    svector[6] = stored.sliding;
  }
  return LAW::energy(p, overlap, reff, c.spring);
}

/* ---------------------------------------------------------------------- */

// format number, law name, coefficient count and global cutoff, then per
// type pair: setflag, the coefficients and the pair cutoff (-1: automatic)
template <class P>
void PairGranwaveHookeStickslip::write_law_restart(FILE *fp, const granwave::LawDescriptorOf<P> &LAW, std::vector<P> &coefficients)
{
  auto table = [&](int i, int j) -> P & { return coefficients[i * (atom_ntypes + 1) + j]; };
  fwrite(&RESTART_FORMAT, sizeof(int), 1, fp);
  char law_name[32] = {0};
  strncpy(law_name, LAW.name, sizeof(law_name) - 1);
  fwrite(law_name, sizeof(char), sizeof(law_name), fp);
  fwrite(&LAW.count, sizeof(int), 1, fp);
  fwrite(&cutoff_global, sizeof(double), 1, fp);
  const int n1 = atom->ntypes + 1;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        for (int c = 0; c < LAW.count; c++) fwrite(&(table(i, j).*(LAW.coefficients[c].field)), sizeof(double), 1, fp);
        fwrite(&cut_type[i * n1 + j], sizeof(double), 1, fp);
      }
    }
}

template <class P>
void PairGranwaveHookeStickslip::read_law_restart(FILE *fp, const granwave::LawDescriptorOf<P> &LAW, std::vector<P> &coefficients)
{
  auto table = [&](int i, int j) -> P & { return coefficients[i * (atom_ntypes + 1) + j]; };
  allocate();
  const int me = comm->me;
  int format = 0;
  if (me == 0) utils::sfread(FLERR, &format, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&format, 1, MPI_INT, 0, world);
  if (format != RESTART_FORMAT)
    error->all(FLERR,
               "{}: the restart file holds its coefficients in format {}, this plugin reads format "
               "{} (written by another granwave version): redefine the pair style and pair_coeff "
               "after read_restart",
               style_name, format, RESTART_FORMAT);
  char law_name[32] = {0};
  int ncoeff = 0;
  if (me == 0) {
    utils::sfread(FLERR, law_name, sizeof(char), sizeof(law_name), fp, nullptr, error);
    utils::sfread(FLERR, &ncoeff, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(law_name, sizeof(law_name), MPI_CHAR, 0, world);
  MPI_Bcast(&ncoeff, 1, MPI_INT, 0, world);
  law_name[sizeof(law_name) - 1] = '\0';
  if (strcmp(law_name, LAW.name) != 0 || ncoeff != LAW.count)
    error->all(FLERR,
               "{}: the restart file holds {} coefficients of the law '{}', this plugin reads {} of "
               "'{}': redefine the pair style and pair_coeff after read_restart",
               style_name, ncoeff, law_name, LAW.count, LAW.name);
  if (me == 0) utils::sfread(FLERR, &cutoff_global, sizeof(double), 1, fp, nullptr, error);
  MPI_Bcast(&cutoff_global, 1, MPI_DOUBLE, 0, world);
  const int n1 = atom->ntypes + 1;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (setflag[i][j]) {
        std::vector<double> value(LAW.count);
        if (me == 0) {
          utils::sfread(FLERR, value.data(), sizeof(double), LAW.count, fp, nullptr, error);
          utils::sfread(FLERR, &cut_type[i * n1 + j], sizeof(double), 1, fp, nullptr, error);
        }
        MPI_Bcast(value.data(), LAW.count, MPI_DOUBLE, 0, world);
        for (int c = 0; c < LAW.count; c++) table(i, j).*(LAW.coefficients[c].field) = value[c];
        MPI_Bcast(&cut_type[i * n1 + j], 1, MPI_DOUBLE, 0, world);
      }
    }
}

// the coefficients in the positional order of pair_coeff
template <class P> static void write_coefficients(FILE *fp, const granwave::LawDescriptorOf<P> &LAW, const P &p)
{
  for (int c = 0; c < LAW.count; c++) fprintf(fp, " %.17g", p.*(LAW.coefficients[c].field));
}

template <class P>
void PairGranwaveHookeStickslip::write_law_data(FILE *fp, const granwave::LawDescriptorOf<P> &LAW, std::vector<P> &coefficients)
{
  auto table = [&](int i, int j) -> P & { return coefficients[i * (atom_ntypes + 1) + j]; };
  for (int i = 1; i <= atom->ntypes; i++) {
    fprintf(fp, "%d", i);
    write_coefficients(fp, LAW, table(i, i));
    const double cut = cut_type[i * (atom->ntypes + 1) + i];
    if (cut > 0.0) fprintf(fp, " cutoff %.17g", cut);
    fputc('\n', fp);
  }
}

template <class P>
void PairGranwaveHookeStickslip::write_law_data_all(FILE *fp, const granwave::LawDescriptorOf<P> &LAW, std::vector<P> &coefficients)
{
  auto table = [&](int i, int j) -> P & { return coefficients[i * (atom_ntypes + 1) + j]; };
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fprintf(fp, "%d %d", i, j);
      write_coefficients(fp, LAW, table(i, j));
      const double cut = cut_type[i * (atom->ntypes + 1) + j];
      if (cut > 0.0) fprintf(fp, " cutoff %.17g", cut);
      fputc('\n', fp);
    }
}

void PairGranwaveHookeStickslip::write_restart(FILE *fp)
{
  write_law_restart(fp, LAW, coeffs);
}
void PairGranwaveHookeStickslip::read_restart(FILE *fp)
{
  read_law_restart(fp, LAW, coeffs);
}
void PairGranwaveHookeStickslip::write_data(FILE *fp)
{
  write_law_data(fp, LAW, coeffs);
}
void PairGranwaveHookeStickslip::write_data_all(FILE *fp)
{
  write_law_data_all(fp, LAW, coeffs);
}
// every law's (GRANWAVE_LAWS, contact_law.h; the styles of PairGranwaveLaw)
#define GW_LAW_MEMBERS(L)                                                                                    \
  template void PairGranwaveHookeStickslip::force_loops<granwave::L>(const granwave::L::Params *);         \
  template void PairGranwaveHookeStickslip::coeff_of<granwave::L>(std::vector<granwave::L::Params> &, int,  \
                                                                  char **);                                \
  template void PairGranwaveHookeStickslip::mix_of<granwave::L>(std::vector<granwave::L::Params> &);        \
  template double PairGranwaveHookeStickslip::single_of<granwave::L>(const std::vector<granwave::L::Params> &, \
                                                                     int, int, int, int, double, double &);  \
  template ContactParams PairGranwaveHookeStickslip::stability_of<granwave::L>(                            \
      const std::vector<granwave::L::Params> &, int, int, double);                                         \
  template void PairGranwaveHookeStickslip::write_law_restart(                                             \
      FILE *, const granwave::LawDescriptorOf<granwave::L::Params> &, std::vector<granwave::L::Params> &);  \
  template void PairGranwaveHookeStickslip::read_law_restart(                                              \
      FILE *, const granwave::LawDescriptorOf<granwave::L::Params> &, std::vector<granwave::L::Params> &);  \
  template void PairGranwaveHookeStickslip::write_law_data(                                                \
      FILE *, const granwave::LawDescriptorOf<granwave::L::Params> &, std::vector<granwave::L::Params> &);  \
  template void PairGranwaveHookeStickslip::write_law_data_all(                                            \
      FILE *, const granwave::LawDescriptorOf<granwave::L::Params> &, std::vector<granwave::L::Params> &);
GRANWAVE_LAWS(GW_LAW_MEMBERS)
#undef GW_LAW_MEMBERS

/* ---------------------------------------------------------------------- */

double PairGranwaveHookeStickslip::memory_usage()
{
  return (double) stiffness_sum.capacity() * sizeof(double) +
      (double) coeffs.capacity() * sizeof(ContactParams);
}

/* ----------------------------------------------------------------------
   pvector[0] = sliding contacts (stick/slip state of the history, eq. 6-8),
   pvector[1] = contacts with overlap > 0 (eq. 1),
   pvector[2] = contacts whose law the scalar code evaluated this step: in the
   batched loop those with a tilted spring (> 1e-3 rad) or sliding, in the
   scalar loop all.  A pair with a ghost j counts 1/2 with newton off (it is
   in both ranks' lists), as energies do.
------------------------------------------------------------------------- */

void PairGranwaveHookeStickslip::count_contacts()
{
  const double *const *const x = atom->x;
  const double *const radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  const int state = size_history - 1;
  int **firsttouch = fix_history ? fix_history->firstflag : nullptr;
  double **firsthistory = fix_history ? fix_history->firstvalue : nullptr;
  double sliding = 0.0, contacts = 0.0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
      const double radsum = radius[i] + radius[j];
      if (dx * dx + dy * dy + dz * dz >= radsum * radsum) continue;
      const double w = (newton || j < nlocal) ? 1.0 : 0.5;
      contacts += w;
      if (state >= 0 && firsttouch && firsttouch[i][jj] && firsthistory[i][size_history * jj + state] != 0.0)
        sliding += w;
    }
  }
  pvector[0] = sliding;
  pvector[1] = contacts;
  pvector[2] = scalar_law_census >= 0.0 ? scalar_law_census : contacts;
}

// "dtcrit": the critical time step estimate of the last setup (0: none);
// "granwave_elastic_energy": non-null, the style tallies the contacts' elastic
// energy (fix wave/source's energy-balance guard reads it)
void *PairGranwaveHookeStickslip::extract(const char *name, int &dim)
{
  dim = 0;
  static int tallies = 1;
  if (strcmp(name, "dtcrit") == 0) return (void *) &dtcrit_estimate;
  if (strcmp(name, "granwave_elastic_energy") == 0) return (void *) &tallies;
  return nullptr;
}

#if GRANWAVE_PAIR_HAS_RADII2CUT
double PairGranwaveHookeStickslip::atom2cut(int i)
{
  return 2.0 * atom->radius[i];
}

double PairGranwaveHookeStickslip::radii2cut(double r1, double r2)
{
  return r1 + r2;
}
#endif

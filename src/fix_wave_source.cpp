/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   fix wave/source: excite a plane wave by moving a layer (paper section 2.2 B).
------------------------------------------------------------------------- */

#include "fix_wave_source.h"

#include "atom.h"
#include "compute.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "pair.h"
#include "memory.h"
#include "modify.h"
#include "update.h"

#include "granwave_args.h"
#include "granwave_lammps_compat.h"
#include "wave_source.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char *STYLE = "fix wave/source";
using granwave::wave::NPERATOM;
static const int GUARD_EVERY = 500;         // steps between energy-balance checks
static const double GUARD_TOLERANCE = 1.0;    // energy created / |source work|

/* ----------------------------------------------------------------------
   fix ID group wave/source waveform args [polarisation px py pz] [start t0]
   waveform = step A | ramp A T | halfsine A T | ricker A f0 | velocity V
------------------------------------------------------------------------- */

FixGranwaveWaveSource::FixGranwaveWaveSource(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), param(0.0), work(0.0), force_p(0.0), kicked(0),
    guard_every(GUARD_EVERY), guard_tolerance(GUARD_TOLERANCE), energy_setup(0.0), work_setup(0.0),
    created(0.0), id_pe(nullptr), pe(nullptr), reference(nullptr)
{
  // the arguments of both engines (wave_source.h), and this engine's guard keyword
  struct Engine {
    FixGranwaveWaveSource *fix;
    int narg;
    char **arg;
    const char *keywords = "polarisation, start or guard";
    double number(const char *name, const char *text) { return granwave_args::number(fix->error, STYLE, name, text); }
    void fail(const std::string &message) { fix->error->all(FLERR, "{}", message); }
    int keyword(int iarg)
    {
      if (std::strcmp(arg[iarg], "guard") != 0) return iarg;
      if (iarg + 2 > narg) fail(fmt::format("{}: keyword guard needs 'no' or N [tolerance]", STYLE));
      fix->guard_explicit = 1;
      if (std::strcmp(arg[iarg + 1], "no") == 0) {
        fix->guard_every = 0;
        return iarg + 2;
      }
      if (!granwave_args::parse_int(arg[iarg + 1], fix->guard_every) || fix->guard_every <= 0)
        fail(fmt::format("{}: guard interval must be a number of steps > 0 (or 'no'), got '{}'", STYLE,
                         arg[iarg + 1]));
      iarg += 2;
      if (iarg < narg && utils::is_double(arg[iarg])) {
        if (!granwave_args::parse_double(arg[iarg], fix->guard_tolerance) || !(fix->guard_tolerance > 0.0))
          fail(fmt::format("{}: guard tolerance must be finite and > 0, got '{}'", STYLE, arg[iarg]));
        iarg++;
      }
      return iarg;
    }
  } engine{this, narg, arg};
  const granwave::wave::SourceArgs args =
      granwave::wave::parse_source(narg, arg, domain->dimension, STYLE, engine);
  clock = args.clock;
  waveform = clock.waveform;
  amplitude = clock.amplitude;
  param = clock.param;
  for (int k = 0; k < 3; k++) pol[k] = args.pol[k];
  clock.elapsed = args.has_start ? current_time() - args.start : 0.0;

  scalar_flag = 1;
  extscalar = 1;
  vector_flag = 1;
  size_vector = 4;
  extvector = 0;
  global_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  time_integrate = (waveform != VELOCITY);
  nevery = guard_every > 0 ? guard_every : 1;
  if (guard_every > 0) {
    // the potential energy of the check steps (the compute asks LAMMPS to tally it)
    id_pe = utils::strdup(std::string(id) + "_GUARD_PE");
    pe = modify->add_compute(fmt::format("{} all pe", id_pe));
  }

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);

  double **x = atom->x;
  imageint *image = atom->image;
  for (int i = 0; i < atom->nlocal; i++) {
    if (atom->mask[i] & groupbit) domain->unmap(x[i], image[i], reference[i]);
    else reference[i][0] = reference[i][1] = reference[i][2] = 0.0;
    reference[i][3] = 0.0;
  }
}

/* ---------------------------------------------------------------------- */

FixGranwaveWaveSource::~FixGranwaveWaveSource()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(reference);
  if (id_pe && granwave_compat::compute_by_id(modify, id_pe)) modify->delete_compute(id_pe);
  delete[] id_pe;
}

int FixGranwaveWaveSource::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= FINAL_INTEGRATE;
  mask |= PRE_FORCE;    // for setup_pre_force(): place the source before the first forces
  mask |= POST_FORCE;
  if (guard_every > 0) mask |= END_OF_STEP;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixGranwaveWaveSource::init()
{
  if (group->count(igroup) == 0) error->all(FLERR, "{}: group {} is empty", STYLE, group->names[igroup]);

  // the energy balance counts this source's work only: other fixes that put
  // energy in (or take it out as potential energy compute pe does not see)
  // would trip it, so the default guard steps aside for them
  if (guard_every > 0 && !guard_explicit) {
    static const char *sources[] = {"^gravity", "^langevin", "^addforce", "^aveforce", "^wave/source",
                                    "^pour", "^deposit", "^move", "^efield", "^spring", "^temp/",
                                    "^nvt", "^npt", "^nph", "^heat", "^press/", "^box/relax"};
    // the stock granular pair styles tally no potential energy: the balance
    // would miss the springs' energy (granwave's styles say they tally it)
    int dim = 0;
    const bool tallies_elastic = force->pair && force->pair->extract("granwave_elastic_energy", dim);
    if (force->pair && force->pair_match("^gran", 0) && !tallies_elastic) {
      if (comm->me == 0)
        error->warning(FLERR, "{} {}: energy-balance guard off: pair_style {} tallies no potential "
                              "energy; give 'guard N' to check anyway",
                       STYLE, id, force->pair_style);
      guard_every = 0;
    }
    for (int ifix = 0; ifix < modify->nfix && guard_every > 0; ifix++) {
      Fix *other = modify->fix[ifix];
      if (other == this) continue;
      for (const char *pattern : sources)
        if (utils::strmatch(other->style, pattern)) {
          if (comm->me == 0)
            error->warning(FLERR, "{} {}: energy-balance guard off: fix {} ({}) also changes the "
                                  "packing's energy; give 'guard N' to check anyway",
                           STYLE, id, other->id, other->style);
          guard_every = 0;
          break;
        }
    }
  }

  // a shift of the order of the particles is no small perturbation (and
  // Ricker arguments in the wrong order give one)
  if (waveform != VELOCITY && atom->radius_flag) {
    double local = INFINITY, smallest;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) local = MIN(local, atom->radius[i]);
    MPI_Allreduce(&local, &smallest, 1, MPI_DOUBLE, MPI_MIN, world);
    if (fabs(amplitude) >= smallest)
      error->all(FLERR, "{} {}: amplitude {} is not smaller than the smallest radius {} of the source "
                 "group: the source would pass through its neighbours (waveform arguments: {})",
                 STYLE, id, amplitude, smallest,
                 waveform == RICKER ? "ricker A f0" : (waveform == STEP ? "step A" : "A T"));
    if (fabs(amplitude) > 0.1 * smallest && comm->me == 0)
      error->warning(FLERR, "{} {}: amplitude {} is {:.3g} of the smallest source radius: not a small "
                     "perturbation", STYLE, id, amplitude, fabs(amplitude) / smallest);
  }
  if (waveform == RICKER) {
    const double steps_per_period = 1.0 / (param * update->dt);
    if (steps_per_period < 2.0)
      error->all(FLERR, "{} {}: ricker f0 = {} gives {:.3g} steps per period at dt = {}: below 2 the "
                 "pulse cannot be resolved (arguments: ricker A f0)", STYLE, id, param, steps_per_period,
                 update->dt);
    if (steps_per_period < 20.0 && comm->me == 0)
      error->warning(FLERR, "{} {}: ricker f0 = {} gives only {:.3g} steps per period at dt = {}",
                     STYLE, id, param, steps_per_period, update->dt);
  }

  // a prescribed source must not be moved by another integrator as well
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *other = modify->fix[ifix];
    if (other == this || !other->time_integrate) continue;
    int local = 0, shared = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && (atom->mask[i] & other->groupbit)) local++;
    MPI_Allreduce(&local, &shared, 1, MPI_INT, MPI_SUM, world);
    if (shared && waveform != VELOCITY)
      error->all(FLERR, "{} {}: {} source atoms are also integrated by fix {} ({}); exclude the source group from it",
                 STYLE, id, shared, other->id, other->style);
  }
}

/* ---------------------------------------------------------------------- */

double FixGranwaveWaveSource::current_time() const
{
  return update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

double FixGranwaveWaveSource::displacement(int waveform, double a, double param, double tau)
{
  return granwave::wave::displacement(waveform, a, param, tau);
}

double FixGranwaveWaveSource::displacement_rate(int waveform, double a, double param, double tau)
{
  return granwave::wave::displacement_rate(waveform, a, param, tau);
}

/* ----------------------------------------------------------------------
   Rigid motion of the group: x = x_ref + u pol, v = udot pol, no spin.
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::place_source(double u, double udot)
{
  Domain *const dom = domain;
  granwave::wave::place_rigid(atom->nlocal, atom->mask, groupbit, reference, u, udot, pol, atom->x, atom->v,
                              atom->omega_flag ? atom->omega : nullptr,
                              [dom](double *x, double *xold) { dom->remap_near(x, xold); });
}

/* ----------------------------------------------------------------------
   Hold the source: record the packing's force on it, accumulate the work
   -sum f.dx by the trapezoidal rule (exact for linear springs), zero f, t.
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::hold_source(int accumulate)
{
  double local[2] = {0.0, 0.0};    // work increment, force along pol
  granwave::wave::hold(atom->nlocal, atom->mask, groupbit, pol, clock.du, accumulate, reference, atom->f,
                       atom->torque_flag ? atom->torque : nullptr, local);
  double global[2];
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, world);
  work += global[0];
  force_p = global[1];
}

/* ---------------------------------------------------------------------- */

void FixGranwaveWaveSource::setup_pre_force(int)
{
  if (waveform == VELOCITY) {
    if (kicked || clock.elapsed < 0.0) return;
    // paper section 3.1: drive by an initial velocity, then let the layer move freely
    const double local = force->mvv2e * granwave::wave::kick(atom->nlocal, atom->mask, groupbit, amplitude, pol,
                                                             atom->rmass_flag ? atom->rmass : nullptr, atom->mass,
                                                             atom->type, atom->v);
    double given;
    MPI_Allreduce(&local, &given, 1, MPI_DOUBLE, MPI_SUM, world);
    work += given;
    kicked = 1;
    return;
  }
  const double u = clock.setup_displacement();
  place_source(u, clock.rate());
}

/* ----------------------------------------------------------------------
   Before the waveform starts the packing must be static: an integrated
   particle with a net force of the order of a contact force means a source
   that leaves contacts unbalanced (one plane thick along x, where in-plane
   neighbours at +-d reach two planes) or a packing that is not relaxed.
   Threshold 1e-3 of the mean force on a source particle: a static lattice
   has round-off forces of ~1e-10 of it, a missing contact ~0.1-1.
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::check_static_start()
{
  int integrated = 0;    // group bits of the other time integrators
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (modify->fix[ifix] != this && modify->fix[ifix]->time_integrate)
      integrated |= modify->fix[ifix]->groupbit;
  double **f = atom->f;
  const int *mask = atom->mask;
  double local[3] = {0.0, 0.0, 0.0};    // largest |f| integrated, sum |f| source, source count
  for (int i = 0; i < atom->nlocal; i++) {
    const double fi = sqrt(f[i][0] * f[i][0] + f[i][1] * f[i][1] + f[i][2] * f[i][2]);
    if (mask[i] & groupbit) {
      local[1] += fi;
      local[2] += 1.0;
    } else if (mask[i] & integrated) {
      local[0] = MAX(local[0], fi);
    }
  }
  double largest, sums[2];
  MPI_Allreduce(&local[0], &largest, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&local[1], sums, 2, MPI_DOUBLE, MPI_SUM, world);
  const double mean_source = sums[1] > 0.0 ? sums[0] / sums[1] : 0.0;
  if (mean_source > 0.0 && largest > 1e-3 * mean_source && comm->me == 0)
    error->warning(FLERR,
                   "{} {}: the packing is not static before the source starts: an integrated "
                   "particle carries a net force of {:.4g}, {:.3g} of the mean force {:.4g} on a "
                   "source particle, so the wave mixes with the packing's own motion. A source one "
                   "plane thick along x leaves the next plane unbalanced (in-plane neighbours at "
                   "+-d reach two planes): make it two planes thick; otherwise relax the packing first",
                   STYLE, id, largest, largest / mean_source, mean_source);
}

void FixGranwaveWaveSource::setup(int)
{
  if (waveform != VELOCITY && !checked_static && clock.elapsed <= 0.0) check_static_start();
  checked_static = 1;
  if (waveform != VELOCITY) hold_source(0);
  if (guard_every > 0) {
    pe = granwave_compat::compute_by_id(modify, id_pe);
    if (!pe) error->all(FLERR, "{} {}: its energy compute {} was deleted", STYLE, id, id_pe);
    energy_setup = packing_energy();
    work_setup = work;
    created = 0.0;
    pe->addstep((update->ntimestep / guard_every + 1) * guard_every);
  }
}

/* ----------------------------------------------------------------------
   Kinetic (translation and sphere rotation) and potential energy of the
   packing; a prescribed source's own motion is not the packing's energy.
------------------------------------------------------------------------- */

double FixGranwaveWaveSource::packing_energy()
{
  double **v = atom->v;
  double **omega = atom->omega_flag ? atom->omega : nullptr;
  const double *radius = atom->radius_flag ? atom->radius : nullptr;
  const int *mask = atom->mask;
  double local = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (waveform != VELOCITY && (mask[i] & groupbit)) continue;
    const double m = atom->rmass_flag ? atom->rmass[i] : atom->mass[atom->type[i]];
    local += 0.5 * m * (v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    if (omega && radius)
      local += 0.2 * m * radius[i] * radius[i] *
          (omega[i][0] * omega[i][0] + omega[i][1] * omega[i][1] + omega[i][2] * omega[i][2]);
  }
  double kinetic;
  MPI_Allreduce(&local, &kinetic, 1, MPI_DOUBLE, MPI_SUM, world);
  return kinetic * force->mvv2e + pe->compute_scalar();
}

/* ----------------------------------------------------------------------
   Energy balance: what the packing gained since the setup of the run,
   minus the work the source did in that time.  Damping and sliding only
   take energy out; a stable velocity-Verlet run keeps it within the
   integrator's O((omega dt)^2) fluctuation; an unstable one grows without
   bound (see doc/fix_wave_source.rst).
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::end_of_step()
{
  const bigint step = update->ntimestep;
  if (guard_every <= 0 || step % guard_every) return;
  const double energy = packing_energy();
  pe->addstep(step + guard_every);
  created = (energy - energy_setup) - (work - work_setup);
  const double allowed = guard_tolerance * fabs(work) + 1e-6 * fabs(energy_setup);
  if (created <= allowed) return;

  int dim = 0;
  const double *dtcrit = force->pair ? static_cast<const double *>(force->pair->extract("dtcrit", dim)) : nullptr;
  const double dt = update->dt;
  const std::string limit = dtcrit && *dtcrit > 0.0
      ? fmt::format("timestep dt = {:.6g} = {:.4g} x the critical time step estimate {:.6g} of "
                    "pair_style gran/hooke/stickslip", dt, dt / *dtcrit, *dtcrit)
      : fmt::format("timestep dt = {:.6g} (no critical time step estimate from the pair style)", dt);
  error->all(FLERR,
             "{} {}: energy balance broken at step {}: the packing gained {:.6g} more energy than the "
             "{:.6g} the source did as work since step {} (allowed: {:.3g} x |work| = {:.6g}): the "
             "integration is unstable. {}; reduce the timestep (friction lowers the limit through "
             "the rotations). Switch the check off with 'guard no'",
             STYLE, id, step, created, work - work_setup, update->beginstep, guard_tolerance, allowed,
             limit);
}

void FixGranwaveWaveSource::initial_integrate(int)
{
  if (waveform == VELOCITY) {
    clock.elapsed += update->dt;
    return;
  }
  const double u = clock.advance(update->dt);
  place_source(u, clock.du / update->dt);    // the half-step velocity (wave_source.h)
}

void FixGranwaveWaveSource::final_integrate()
{
  if (waveform == VELOCITY) return;
  // full-step velocity at the end of the step (kinetic energy, output)
  const double rate = clock.rate();
  granwave::wave::set_velocity(atom->nlocal, atom->mask, groupbit, rate, pol, atom->v);
}

void FixGranwaveWaveSource::post_force(int)
{
  if (waveform != VELOCITY) hold_source(1);
}

/* ---------------------------------------------------------------------- */

double FixGranwaveWaveSource::compute_scalar()
{
  return work;
}

double FixGranwaveWaveSource::compute_vector(int n)
{
  if (n == 3) return created;
  if (waveform == VELOCITY) return n == 1 ? amplitude * kicked : 0.0;
  if (n == 0) return clock.u_last;
  if (n == 1) return clock.rate();
  return force_p;
}

/* ---------------------------------------------------------------------- */

void FixGranwaveWaveSource::write_restart(FILE *fp)
{
  // own clock: LAMMPS 29 Sep 2021 resets the simulation time on read_restart
  // Modify::write_restart() calls every rank; only rank 0 holds the file
  if (comm->me != 0) return;
  double list[5] = {clock.elapsed, clock.u_last, work, (double) kicked, (double) waveform};
  int size = 5 * sizeof(double);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 5, fp);
}

void FixGranwaveWaveSource::restart(char *buf)
{
  auto list = (double *) buf;
  if ((int) list[4] != waveform)
    error->all(FLERR, "{} {}: the restart file holds another waveform for this fix", STYLE, id);
  clock.elapsed = list[0];
  clock.u_last = list[1];
  work = list[2];
  kicked = (int) list[3];
}

/* ---------------------------------------------------------------------- */

double FixGranwaveWaveSource::memory_usage()
{
  return (double) atom->nmax * NPERATOM * sizeof(double);
}

void FixGranwaveWaveSource::grow_arrays(int nmax)
{
  memory->grow(reference, nmax, NPERATOM, "wave/source:reference");
}

void FixGranwaveWaveSource::copy_arrays(int i, int j, int)
{
  granwave::wave::pack_row(reference[i], reference[j]);
}

int FixGranwaveWaveSource::pack_exchange(int i, double *buf)
{
  return granwave::wave::pack_row(reference[i], buf);
}

int FixGranwaveWaveSource::unpack_exchange(int nlocal, double *buf)
{
  return granwave::wave::pack_row(buf, reference[nlocal]);
}

int FixGranwaveWaveSource::pack_restart(int i, double *buf)
{
  return granwave::wave::pack_restart_row(reference[i], buf);
}

void FixGranwaveWaveSource::unpack_restart(int nlocal, int nth)
{
  granwave::wave::unpack_restart_row(atom->extra[nlocal], nth, reference[nlocal]);
}

int FixGranwaveWaveSource::size_restart(int)
{
  return NPERATOM + 1;
}

int FixGranwaveWaveSource::maxsize_restart()
{
  return NPERATOM + 1;
}

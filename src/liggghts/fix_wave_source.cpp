/* ----------------------------------------------------------------------
   granwave - LIGGGHTS 3.8 fix wave/source (see fix_wave_source.h).
   The same steps as the LAMMPS fix (src/fix_wave_source.cpp): place the
   source before the first forces, move it in initial_integrate by the
   clock of src/wave_source.h, hold it (record its force, zero it) after
   the forces, set its full-step velocity in final_integrate.
------------------------------------------------------------------------- */

#include "fix_wave_source.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "output.h"
#include "update.h"

#include "granwave_liggghts.h"

#include <cmath>
#include <cstring>
#include <string>

using namespace LAMMPS_NS;
using namespace FixConst;
using granwave_liggghts::fail;
namespace wave = granwave::wave;

static const char *STYLE = "fix wave/source";
using granwave::wave::NPERATOM;

/* ----------------------------------------------------------------------
   fix ID group wave/source waveform args [polarisation px py pz] [start t0]
   waveform = step A | ramp A T | halfsine A T | ricker A f0 | velocity V
------------------------------------------------------------------------- */

FixGranwaveWaveSource::FixGranwaveWaveSource(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), work(0.0), force_p(0.0), kicked(0), reference(NULL)
{
  // the arguments of both engines (wave_source.h); guard is the LAMMPS fix's
  struct Engine {
    Error *error;
    char **arg;
    const char *keywords = "polarisation or start";
    double number(const char *name, const char *text) { return granwave_liggghts::number(error, STYLE, name, text); }
    void fail(const std::string &message) { granwave_liggghts::fail(error, FLERR, "{}", message); }
    int keyword(int iarg)
    {
      if (std::strcmp(arg[iarg], "guard") == 0)
        fail(std::string(STYLE) + ": keyword guard (the energy balance) exists in the LAMMPS fix only");
      return iarg;
    }
  } engine{error, arg};
  const wave::SourceArgs args = wave::parse_source(narg, arg, domain->dimension, STYLE, engine);
  clock = args.clock;
  for (int k = 0; k < 3; k++) pol[k] = args.pol[k];
  clock.elapsed = args.has_start ? update->atime + (update->ntimestep - update->atimestep) * update->dt - args.start : 0.0;
  const bool velocity = clock.waveform == wave::VELOCITY;

  scalar_flag = 1;
  extscalar = 1;
  vector_flag = 1;
  size_vector = 3;
  extvector = 0;
  global_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  time_integrate = velocity ? 0 : 1;

  grow_arrays(atom->nmax);
  atom->add_callback(0);    // grow
  atom->add_callback(1);    // restart

  for (int i = 0; i < atom->nlocal; i++) {
    if (atom->mask[i] & groupbit) domain->unmap(atom->x[i], atom->image[i], reference[i]);
    else reference[i][0] = reference[i][1] = reference[i][2] = 0.0;
    reference[i][3] = 0.0;
  }
}

FixGranwaveWaveSource::~FixGranwaveWaveSource()
{
  atom->delete_callback(id, 0);
  atom->delete_callback(id, 1);
  memory->destroy(reference);
}

int FixGranwaveWaveSource::setmask()
{
  int mask = 0;
  mask |= INITIAL_INTEGRATE;
  mask |= FINAL_INTEGRATE;
  mask |= PRE_FORCE;    // for setup_pre_force(): place the source before the first forces
  mask |= POST_FORCE;
  mask |= END_OF_STEP;    // restart steps: the contact history of this step (end_of_step())
  return mask;
}

void FixGranwaveWaveSource::init()
{
  if (group->count(igroup) == 0) fail(error, FLERR, "{}: group {} is empty", STYLE, group->names[igroup]);
  if (clock.waveform != wave::VELOCITY && atom->radius_flag) {
    double local = INFINITY, smallest;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) local = MIN(local, atom->radius[i]);
    MPI_Allreduce(&local, &smallest, 1, MPI_DOUBLE, MPI_MIN, world);
    if (fabs(clock.amplitude) >= smallest)
      fail(error, FLERR,
           "{} {}: amplitude {} is not smaller than the smallest radius {} of the source group: the "
           "source would pass through its neighbours",
           STYLE, id, clock.amplitude, smallest);
  }
  if (clock.waveform == wave::RICKER && 1.0 / (clock.param * update->dt) < 2.0)
    fail(error, FLERR, "{} {}: ricker f0 = {} gives fewer than 2 steps per period at dt = {}", STYLE, id,
         clock.param, update->dt);
  // a prescribed source must not be moved by another integrator as well
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *other = modify->fix[ifix];
    if (other == this || !other->time_integrate || clock.waveform == wave::VELOCITY) continue;
    int local = 0, shared = 0;
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && (atom->mask[i] & other->groupbit)) local++;
    MPI_Allreduce(&local, &shared, 1, MPI_INT, MPI_SUM, world);
    if (shared)
      fail(error, FLERR,
           "{} {}: {} source atoms are also integrated by fix {} ({}); exclude the source group from it",
           STYLE, id, shared, other->id, other->style);
  }
}

/* ----------------------------------------------------------------------
   Rigid motion of the group: x = x_ref + u pol, v = udot pol, no spin.
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::place_source(double u, double udot)
{
  Domain *const dom = domain;
  granwave::wave::place_rigid(atom->nlocal, atom->mask, groupbit, reference, u, udot, pol, atom->x, atom->v,
                              atom->omega_flag ? atom->omega : NULL,
                              [dom](double *x, double *xold) { dom->remap_near(x, xold); });
}

// record the packing's force on the source, accumulate its work, zero f and torque
void FixGranwaveWaveSource::hold_source(int accumulate)
{
  double local[2] = {0.0, 0.0};    // work increment, force along pol
  granwave::wave::hold(atom->nlocal, atom->mask, groupbit, pol, clock.du, accumulate, reference, atom->f,
                       atom->torque_flag ? atom->torque : NULL, local);
  double global[2];
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_SUM, world);
  work += global[0];
  force_p = global[1];
}

void FixGranwaveWaveSource::setup_pre_force(int)
{
  if (clock.waveform == wave::VELOCITY) {
    if (kicked || clock.elapsed < 0.0) return;
    // paper section 3.1: drive by an initial velocity, then let the layer move freely
    const double local = force->mvv2e * granwave::wave::kick(atom->nlocal, atom->mask, groupbit, clock.amplitude, pol,
                                                             atom->rmass_flag ? atom->rmass : NULL, atom->mass,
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

void FixGranwaveWaveSource::setup(int)
{
  if (clock.waveform != wave::VELOCITY) hold_source(0);
}

void FixGranwaveWaveSource::initial_integrate(int)
{
  if (clock.waveform == wave::VELOCITY) {
    clock.elapsed += update->dt;
    return;
  }
  const double u = clock.advance(update->dt);
  place_source(u, clock.du / update->dt);    // the half-step velocity (wave_source.h)
}

void FixGranwaveWaveSource::final_integrate()
{
  if (clock.waveform == wave::VELOCITY) return;
  const double rate = clock.rate();    // full-step velocity at the end of the step
  granwave::wave::set_velocity(atom->nlocal, atom->mask, groupbit, rate, pol, atom->v);
}

void FixGranwaveWaveSource::post_force(int)
{
  if (clock.waveform != wave::VELOCITY) hold_source(1);
}

/* ----------------------------------------------------------------------
   LIGGGHTS writes a periodic restart file at the end of a step with the
   per-atom copy of the contact history that fix contacthistory made at the
   step's start (pre_exchange, on the forced re-neighbouring), i.e. one
   force update old: a resumed run would continue every spring and
   stick/slip state one step behind.  Refresh the copy before the file is
   written (end_of_step precedes output); the write_restart command does
   the same through setup_pre_exchange.
------------------------------------------------------------------------- */

void FixGranwaveWaveSource::end_of_step()
{
  if (!output->restart_requested(update->ntimestep)) return;    // as Neighbor::decide() asks
  for (int ifix = 0; ifix < modify->nfix; ifix++)
    if (std::strcmp(modify->fix[ifix]->style, "contacthistory") == 0) modify->fix[ifix]->pre_exchange();
}

double FixGranwaveWaveSource::compute_scalar() { return work; }

// [1] displacement u, [2] its rate, [3] the packing's force on the source along pol
double FixGranwaveWaveSource::compute_vector(int n)
{
  if (clock.waveform == wave::VELOCITY) return n == 1 ? clock.amplitude * kicked : 0.0;
  if (n == 0) return clock.u_last;
  if (n == 1) return clock.rate();
  return force_p;
}

/* ---------------------------------------------------------------------- */

void FixGranwaveWaveSource::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  double list[5] = {clock.elapsed, clock.u_last, work, (double) kicked, (double) clock.waveform};
  int size = 5 * sizeof(double);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 5, fp);
}

void FixGranwaveWaveSource::restart(char *buf)
{
  double *list = (double *) buf;
  if ((int) list[4] != clock.waveform)
    fail(error, FLERR, "{} {}: the restart file holds another waveform for this fix", STYLE, id);
  clock.elapsed = list[0];
  clock.u_last = list[1];
  work = list[2];
  kicked = (int) list[3];
}

double FixGranwaveWaveSource::memory_usage() { return (double) atom->nmax * NPERATOM * sizeof(double); }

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

int FixGranwaveWaveSource::size_restart(int) { return NPERATOM + 1; }

int FixGranwaveWaveSource::maxsize_restart() { return NPERATOM + 1; }

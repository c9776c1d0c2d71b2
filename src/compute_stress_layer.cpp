/* ----------------------------------------------------------------------
   granwave - sound propagation in granular materials
   compute stress/layer: per-layer stress, displacement and velocity.
------------------------------------------------------------------------- */

#include "compute_stress_layer.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "bond.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "pair.h"
#include "update.h"

#include "granwave_args.h"
#include "granwave_lammps_compat.h"
#include "stress_layer.h"

#if GRANWAVE_HAVE_FIX_STORE_ATOM
#include "fix_store_atom.h"
using GranwaveFixStore = LAMMPS_NS::FixStoreAtom;
#define GRANWAVE_STORE_ARGS "STORE/ATOM 4 0 0 1"
#else
#include "fix_store.h"
using GranwaveFixStore = LAMMPS_NS::FixStore;
#define GRANWAVE_STORE_ARGS "STORE peratom 1 4"
#endif

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

using namespace granwave::layers;

static const char *STYLE = "compute stress/layer";

/* ----------------------------------------------------------------------
   compute ID group stress/layer dim z spacing l0 [origin z0] [nlayers N] [stress yes|no]
------------------------------------------------------------------------- */

ComputeGranwaveStressLayer::ComputeGranwaveStressLayer(LAMMPS *lmp, int narg, char **arg) :
    Compute(lmp, narg, arg), dim(-1), spacing(0.0), origin(NAN), nlayers(0), store(nullptr),
    virial(nullptr), nmax(0), warned_outside(0), stress_flag(1)
{
  // the arguments of both engines (stress_layer.h)
  struct Engine {
    Error *error;
    double number(const char *name, const char *text) { return granwave_args::number(error, STYLE, name, text); }
    int integer(const char *name, const char *text) { return granwave_args::integer(error, STYLE, name, text); }
    void fail(const std::string &message) { error->all(FLERR, "{}", message); }
  } engine{error};
  LayerArgs args = parse_layers(3, narg, arg, domain->triclinic, domain->dimension, STYLE, engine);
  default_layers(args, atom->nlocal, atom->mask, groupbit, atom->x, world, STYLE, group->names[igroup], engine);
  dim = args.dim;
  spacing = args.spacing;
  origin = args.origin;
  nlayers = args.nlayers;
  stress_flag = args.stress ? 1 : 0;

  array_flag = 1;
  size_array_rows = nlayers;
  size_array_cols = NCOLUMNS;
  extarray = 0;
  memory->create(array, nlayers, NCOLUMNS, "stress/layer:array");
  local.assign((size_t) nlayers * NSUM, 0.0);
  global.assign((size_t) nlayers * NSUM, 0.0);

  // the per-atom virial splits each contact half-half between its particles;
  // stress no: none is asked for (the pair style skips its tally)
  pressatomflag = stress_flag;
  timeflag = 1;
  comm_reverse = stress_flag ? 6 : 0;

  // reference positions, set at the first invocation, kept in restart files
  id_store = std::string(id) + "_GW_STORE";
  store = granwave_compat::fix_by_id(modify, id_store);
  if (!store)
    store = modify->add_fix(fmt::format("{} {} " GRANWAVE_STORE_ARGS, id_store, group->names[igroup]));
  auto fs = dynamic_cast<GranwaveFixStore *>(store);
  if (fs->restart_reset) fs->restart_reset = 0;
  else
    for (int i = 0; i < atom->nlocal; i++) fs->astore[i][3] = 0.0;
}

/* ---------------------------------------------------------------------- */

ComputeGranwaveStressLayer::~ComputeGranwaveStressLayer()
{
  if (copymode) return;
  memory->destroy(array);
  memory->destroy(virial);
  if (granwave_compat::fix_by_id(modify, id_store)) modify->delete_fix(id_store);
}

void ComputeGranwaveStressLayer::init()
{
  store = granwave_compat::fix_by_id(modify, id_store);
  if (!store) error->all(FLERR, "{} {}: its internal fix {} was deleted", STYLE, id, id_store);
}

/* ---------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   per-atom virial of pair, bond and fixes (as compute stress/atom), ghosts
   summed back to their owners
------------------------------------------------------------------------- */

void ComputeGranwaveStressLayer::sum_virial()
{
  if (update->vflag_atom != update->ntimestep)
    error->all(FLERR, "{} {}: per-atom virial was not tallied on step {}; invoke it through "
               "fix ave/time or thermo output", STYLE, id, update->ntimestep);
  if (atom->nmax > nmax) {
    memory->destroy(virial);
    nmax = atom->nmax;
    memory->create(virial, nmax, 6, "stress/layer:virial");
  }
  const int nlocal = atom->nlocal;
  const int npair = force->newton ? nlocal + atom->nghost : nlocal;
  const int nbond = force->newton_bond ? nlocal + atom->nghost : nlocal;
  const int nrows = MAX(npair, nbond);
  int copied = 0;    // rows set from the pair virial (contiguous [n][6] arrays)
  if (force->pair && force->pair->compute_flag && force->pair->vatom && npair > 0) {
    std::memcpy(virial[0], force->pair->vatom[0], sizeof(double) * 6 * npair);
    copied = npair;
  }
  if (nrows > copied) std::memset(virial[copied], 0, sizeof(double) * 6 * (nrows - copied));
  if (force->bond && force->bond->vatom)
    for (int i = 0; i < nbond; i++)
      for (int k = 0; k < 6; k++) virial[i][k] += force->bond->vatom[i][k];
  for (int ifix = 0; ifix < modify->nfix; ifix++) {
    Fix *fix = modify->fix[ifix];
    if (fix->virial_peratom_flag && fix->thermo_virial && fix->vatom)
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < 6; k++) virial[i][k] += fix->vatom[i][k];
  }
  if (force->newton) granwave_compat::reverse_comm_compute(comm, this);
}

/* ---------------------------------------------------------------------- */

void ComputeGranwaveStressLayer::compute_array()
{
  invoked_array = update->ntimestep;
  if (stress_flag) sum_virial();

  double **reference = dynamic_cast<GranwaveFixStore *>(store)->astore;
  double **x = atom->x;
  const imageint *image = atom->image;
  const double *prd = domain->prd;
  Domain *const dom = domain;
  // domain->unmap, inlined for an orthogonal box (the constructor refuses triclinic ones)
  auto unmap = [=](int i, double *out) {
    if (dom->triclinic) return dom->unmap(x[i], image[i], out);
    const imageint im = image[i];
    out[0] = x[i][0] + prd[0] * (double) ((int) (im & IMGMASK) - IMGMAX);
    out[1] = x[i][1] + prd[1] * (double) ((int) (im >> IMGBITS & IMGMASK) - IMGMAX);
    out[2] = x[i][2] + prd[2] * (double) ((int) (im >> IMG2BITS) - IMGMAX);
  };
  const int outside = granwave::layers::accumulate(local, atom->nlocal, atom->mask, groupbit, unmap, reference, atom->v,
                                 atom->rmass_flag ? atom->rmass : nullptr, atom->mass, atom->type,
                                 stress_flag ? virial : nullptr, dim, origin, spacing, nlayers, force->mvv2e,
                                 force->nktv2p);
  MPI_Allreduce(local.data(), global.data(), (int) local.size(), MPI_DOUBLE, MPI_SUM, world);
  int alloutside;
  MPI_Allreduce(&outside, &alloutside, 1, MPI_INT, MPI_SUM, world);
  if (alloutside && !warned_outside && comm->me == 0) {
    error->warning(FLERR, "{} {}: {} atoms of group {} lie outside layers 0..{} and are not counted",
                   STYLE, id, alloutside, group->names[igroup], nlayers - 1);
    warned_outside = 1;
  }

  // a spacing that does not fit the packing's layers gives empty or uneven layers
  if (!warned_layers && comm->me == 0) {
    double lo, hi;
    int empty;
    count_range(global, nlayers, lo, hi, empty);
    if (lo != hi)
      error->warning(FLERR,
                     "{} {}: its {} layers hold {} to {} atoms ({} empty): spacing {} and origin {} "
                     "do not fit the layers of the packing, or the group does not fill them",
                     STYLE, id, nlayers, lo, hi, empty, spacing, origin);
  }
  warned_layers = 1;

  const double volume = layer_volume(spacing, domain->prd, dim, domain->dimension);
  fill_rows(array, global, nlayers, origin, spacing, volume, stress_flag);
}

int ComputeGranwaveStressLayer::pack_reverse_comm(int n, int first, double *buf)
{
  return pack_virial(virial, n, first, buf);
}

void ComputeGranwaveStressLayer::unpack_reverse_comm(int n, int *list, double *buf)
{
  unpack_virial(virial, n, list, buf);
}

double ComputeGranwaveStressLayer::memory_usage()
{
  return (double) (nlayers * NCOLUMNS + 2 * local.size() + 6 * nmax) * sizeof(double);
}
